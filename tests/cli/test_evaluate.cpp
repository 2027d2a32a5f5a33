// actuate-cli evaluate on process output: a registration seeded with the ground truth must stay
// near it, and the scores must come out in text and JSON.
#include "CliTestSupport.h"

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
  // ICP moves off the truth only as far as the simulated forward-kinematics error pulls it.
  EXPECT_LT(ev.at("registration").at("rotation_error_deg").get<double>(), 5.0);
  EXPECT_LT(ev.at("registration").at("translation_error_m").get<double>(), 0.01);
  EXPECT_EQ(ev.at("detection").at("trials_compared"), 30);
  EXPECT_GE(ev.at("detection").at("actuation").at("precision").get<double>(), 0.8);
  EXPECT_GE(ev.at("detection").at("actuation").at("recall").get<double>(), 0.8);
  EXPECT_GE(ev.at("detection").at("touch").at("recall").get<double>(), 0.8);
  EXPECT_TRUE(ev.at("detection").at("touch").at("arrays").contains("f3"));
  const auto& density = ev.at("density");
  const auto& maxF = density.at("f_peak");
  EXPECT_EQ(maxF.at("min_evidence"), 5);
  ASSERT_FALSE(maxF.at("point").is_null());
  EXPECT_GE(maxF.at("n_plus").get<int>() + maxF.at("n_minus").get<int>(), 5);
  EXPECT_GT(maxF.at("distance_m").get<double>(), 0.0);
  // The drill is about 25 cm long: a peak anywhere on it is within 30 cm of the trigger.
  EXPECT_LT(maxF.at("distance_m").get<double>(), 0.3);
  // The pipeline's own estimate, from report.json.
  if (!density.at("peak").is_null()) {
    EXPECT_LT(density.at("peak").at("distance_m").get<double>(), 0.3);
  }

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
