// actuate-cli evaluate on process output: a registration seeded with the ground truth must stay
// near it, and the scores must come out in text and JSON.
#include "CliTestSupport.h"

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

  const CliRun text = runCli("evaluate " + quoted(out));
  ASSERT_EQ(text.exitCode, 0) << text.err;
  for (const char* expected :
       {"rotation error", "translation error", "precision", "recall", "functional point"})
    EXPECT_NE(text.out.find(expected), std::string::npos) << expected << " in\n" << text.out;
}

TEST(Evaluate, RefusesAFolderWithoutReport) {
  const CliRun run = runCli("evaluate " + quoted(testFolder()));
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("report.json"), std::string::npos) << run.err;
}

}  // namespace actuate::test
