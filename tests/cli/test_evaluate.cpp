// actuate-cli evaluate on process output: a registration seeded with the ground truth must stay
// near it, and the scores must come out in text and JSON.
#include "CliTestSupport.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace actuate::test {

TEST(Evaluate, GroundTruthSeedStaysNearTheTruth) {
  const fs::path dir = testFolder();
  const nlohmann::json truth = readJson(simulatedSession() / "ground_truth.json");
  writeText(dir / "truth.json", nlohmann::json{{"matrix", truth.at("model_from_robot")}}.dump());
  const fs::path out = dir / "out";
  const CliRun process =
      runCli("process " + quoted(simulatedSession()) + " --quiet --seed-transform " +
             quoted(dir / "truth.json") + " --out " + quoted(out));
  ASSERT_EQ(process.exitCode, 0) << process.err;
  EXPECT_NE(process.out.find("icp from the seed transform"), std::string::npos) << process.out;
  EXPECT_EQ(readJson(out / "transform.json").at("initial_from"), "seed transform");

  const CliRun json = runCli("evaluate " + quoted(out) + " --json");
  ASSERT_EQ(json.exitCode, 0) << json.err;
  const nlohmann::json ev = nlohmann::json::parse(json.out);
  const double rotationError = ev.at("registration").at("rotation_error_deg").get<double>();
  const double translationError = ev.at("registration").at("translation_error_m").get<double>();
  const auto& density = ev.at("density");
  const auto& maxF = density.at("f_peak");
  ASSERT_FALSE(maxF.at("point").is_null());
  ASSERT_FALSE(density.at("peak").is_null());
  const double fPeak = maxF.at("distance_m").get<double>();
  const double peak = density.at("peak").at("distance_m").get<double>();
  std::printf("[ figures  ] evaluate: %.3f deg, %.2f mm; F peak %.1f mm, peak %.1f mm\n", rotationError,
              translationError * 1000, fPeak * 1000, peak * 1000);
  // ICP moves off the truth only as far as the simulated forward-kinematics error pulls it:
  // measured 0.73 deg and 6.1 mm on this session (simulate seed 2, 30 trials); bounds with
  // about 0.8 deg and 3 mm of room.
  EXPECT_LT(rotationError, 1.5);
  EXPECT_LT(translationError, 0.009);
  EXPECT_EQ(ev.at("detection").at("trials_compared"), 30);
  EXPECT_GE(ev.at("detection").at("actuation").at("precision").get<double>(), 0.8);
  EXPECT_GE(ev.at("detection").at("actuation").at("recall").get<double>(), 0.8);
  EXPECT_GE(ev.at("detection").at("touch").at("recall").get<double>(), 0.8);
  EXPECT_TRUE(ev.at("detection").at("touch").at("arrays").contains("f3"));
  EXPECT_EQ(maxF.at("min_evidence"), 5);
  EXPECT_GE(maxF.at("n_plus").get<int>() + maxF.at("n_minus").get<int>(), 5);
  // F's own maximum sits at the rim of the explored region, not at the trigger (the 6 cm
  // window's edge effect, docs/registration.md): measured 47.6 mm, held to +-1 cm. The
  // pipeline's peak (A+ votes) finds the trigger: measured 3.7 mm, bound 8 mm (the trigger's
  // functional radius is 15 mm; the drill is 25 cm long).
  EXPECT_NEAR(fPeak, 0.0476, 0.01);
  EXPECT_LT(peak, 0.008);

  // What the registration knew: a result this close to the truth is right, and not a
  // confident wrong answer whatever it reports.
  const auto& reg = ev.at("registration");
  EXPECT_EQ(reg.at("within_5deg_1cm"), rotationError <= 5 && translationError <= 0.01);
  EXPECT_EQ(reg.at("right"), true);
  EXPECT_EQ(reg.at("truth_among_hypotheses"), true);
  EXPECT_EQ(reg.at("along_unconstrained"), true);
  EXPECT_EQ(reg.at("confident_wrong"), false);
  EXPECT_TRUE(reg.at("confident").is_boolean());
  EXPECT_LT(reg.at("add_s_m").get<double>(), translationError + 0.005);
  EXPECT_LT(reg.at("functional_point_moved_m").get<double>(), 0.02);

  const CliRun text = runCli("evaluate " + quoted(out));
  ASSERT_EQ(text.exitCode, 0) << text.err;
  for (const char* expected :
       {"rotation error", "translation error", "precision", "recall", "functional point",
        "within 5 deg / 1 cm", "ADD-S", "truth among them", "confident"})
    EXPECT_NE(text.out.find(expected), std::string::npos) << expected << " in\n" << text.out;
}

namespace {

Eigen::Matrix4d turnAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double deg) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()).toRotationMatrix();
  m.topLeftCorner<3, 3>() = R;
  m.topRightCorner<3, 1>() = point - R * point;
  return m;
}

nlohmann::json rows(const Eigen::Matrix4d& m) {
  nlohmann::json r = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) r.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return r;
}

// The processed folder's results with transform.json replaced by `transform`, then evaluated.
nlohmann::json evaluateWith(const nlohmann::json& transform, const std::string& name) {
  const fs::path dir = testFolder() / name;
  fs::create_directories(dir);
  for (const char* file : {"report.json", "events.csv", "density.ply"})
    fs::copy_file(processedFolder() / file, dir / file);
  writeText(dir / "transform.json", transform.dump(2));
  const CliRun run = runCli("evaluate " + quoted(dir) + " --json");
  EXPECT_EQ(run.exitCode, 0) << run.err;
  return nlohmann::json::parse(run.out).at("registration");
}

}  // namespace

TEST(Evaluate, HypothesesUnconstrainedDirectionsAndConfidentWrongAnswers) {
  // The drill's truth turned by 90 deg about the model's z axis through the functional point:
  // wrong (the tool is not symmetric about it), yet the functional point stays where it was.
  const nlohmann::json truthFile = readJson(simulatedSession() / "ground_truth.json");
  const Eigen::Matrix4d truth = matrixFromJson(truthFile.at("model_from_robot"));
  const nlohmann::json& fp = truthFile.at("functional_point");
  const Eigen::Vector3d f(fp[0].get<double>(), fp[1].get<double>(), fp[2].get<double>());
  const Eigen::Matrix4d wrong = turnAbout(Eigen::Vector3d::UnitZ(), f, 90) * truth;
  const nlohmann::json roll = {
      {"type", "rotation"}, {"axis", {0, 0, -1}}, {"point", {f.x(), f.y(), f.z() + 0.05}},
      {"range", nullptr}};

  // Confident, one hypothesis, nothing unconstrained: a confident wrong answer.
  nlohmann::json t = {{"matrix", rows(wrong)},
                      {"initial_from", "global search"},
                      {"confident", true},
                      {"hypotheses", {{{"matrix", rows(wrong)}, {"cost", 1e-5}}}},
                      {"unconstrained", nlohmann::json::array()}};
  nlohmann::json r = evaluateWith(t, "confident");
  EXPECT_EQ(r.at("method"), "global");
  EXPECT_NEAR(r.at("rotation_error_deg").get<double>(), 90, 1e-6);
  EXPECT_EQ(r.at("within_5deg_1cm"), false);
  EXPECT_LT(r.at("functional_point_moved_m").get<double>(), 1e-9);
  EXPECT_GT(r.at("add_s_m").get<double>(), 0.005);
  EXPECT_EQ(r.at("right"), false);
  EXPECT_EQ(r.at("hypotheses"), 1);
  EXPECT_EQ(r.at("truth_among_hypotheses"), false);
  EXPECT_EQ(r.at("along_unconstrained"), false);
  EXPECT_EQ(r.at("confident"), true);
  EXPECT_EQ(r.at("confident_wrong"), true);

  // The same matrix with the truth as the second hypothesis and the turn reported: honest.
  t["confident"] = false;
  t["hypotheses"].push_back({{"matrix", rows(truth)}, {"cost", 1.2e-5}});
  t["unconstrained"] = {roll};
  r = evaluateWith(t, "honest");
  EXPECT_EQ(r.at("truth_among_hypotheses"), true);
  EXPECT_EQ(r.at("along_unconstrained"), true);
  // acos near 1 (rotationErrorDeg) resolves about 1e-6 deg.
  EXPECT_LT(r.at("residual_rotation_deg").get<double>(), 1e-4);
  ASSERT_EQ(r.at("unconstrained_components").size(), 1u);
  EXPECT_NEAR(std::abs(r.at("unconstrained_components")[0].at("amount").get<double>()), 90, 1e-6);
  EXPECT_EQ(r.at("confident_wrong"), false);

  // The turn reported with a 30 deg range: the truth lies outside it.
  t["unconstrained"][0]["range"] = 30;
  r = evaluateWith(t, "range");
  EXPECT_EQ(r.at("along_unconstrained"), false);
  EXPECT_EQ(r.at("unconstrained_components")[0].at("within_range"), false);

  // Confident and right (the truth moved 3 mm): no confident wrong answer.
  Eigen::Matrix4d near = truth;
  near(0, 3) += 0.003;
  r = evaluateWith({{"matrix", rows(near)}, {"confident", true},
                    {"hypotheses", {{{"matrix", rows(near)}, {"cost", 5e-6}}}}},
                   "right");
  EXPECT_EQ(r.at("within_5deg_1cm"), true);
  EXPECT_EQ(r.at("right"), true);
  EXPECT_EQ(r.at("confident"), true);
  EXPECT_EQ(r.at("confident_wrong"), false);
  EXPECT_NEAR(r.at("functional_point_moved_m").get<double>(), 0.003, 1e-9);

  // A file written before these keys: only the matrix, judged by itself.
  r = evaluateWith({{"matrix", rows(wrong)}}, "old");
  EXPECT_EQ(r.at("hypotheses"), 0);
  EXPECT_EQ(r.at("truth_among_hypotheses"), false);
  EXPECT_EQ(r.at("confident"), false);
  EXPECT_EQ(r.at("confident_wrong"), false);
  EXPECT_TRUE(r.at("method").is_null());
}

TEST(Evaluate, RefusesAFolderWithoutReport) {
  const CliRun run = runCli("evaluate " + quoted(testFolder()));
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("report.json"), std::string::npos) << run.err;
}

}  // namespace actuate::test
