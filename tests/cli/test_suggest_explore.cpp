// suggest and explore (issue 15), end to end on a simulated stapler whose 40 trials leave the
// registration ambiguous.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>

#include "CliTestSupport.h"

namespace actuate::test {
namespace {

const fs::path& staplerSession() {
  static const fs::path dir = [] {
    const fs::path d = workDir() / "stapler40";
    const CliRun r = runCli("simulate --object stapler --trials 40 --seed 2 --quiet --force --out " + quoted(d));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return d;
  }();
  return dir;
}

const fs::path& staplerResult() {
  static const fs::path dir = [] {
    const fs::path d = workDir() / "stapler40-result";
    const CliRun r = runCli("process " + quoted(staplerSession()) +
                            " --method global --next-touches 3 --quiet --out " + quoted(d));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return d;
  }();
  return dir;
}

Eigen::Vector3d vec(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

double angleDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d r = a.topLeftCorner<3, 3>() * b.topLeftCorner<3, 3>().transpose();
  return Eigen::AngleAxisd(r).angle() * 180.0 / M_PI;
}

TEST(Suggest, ProcessStoresTouchesInBothFramesAndSuggestWritesThemOrComputesMore) {
  const nlohmann::json transform = readJson(staplerResult() / "transform.json");
  ASSERT_FALSE(transform["confident"].get<bool>()) << "40 stapler trials should leave it ambiguous";
  const nlohmann::json& stored = transform["next_touches"];
  ASSERT_EQ(stored.size(), 3u);
  EXPECT_EQ(transform["next_touches_count"], 3);
  EXPECT_EQ(readJson(staplerResult() / "report.json")["registration"]["next_touches"], stored);
  // The robot frame is the model frame under the best hypothesis (matrix maps robot -> model).
  const Eigen::Affine3d modelFromRobot(matrixFromJson(transform["matrix"]));
  for (const auto& t : stored) {
    EXPECT_EQ(t["array"], "palm");
    EXPECT_NEAR(vec(t["robot_approach"]).norm(), 1.0, 1e-9);
    EXPECT_LT((modelFromRobot * vec(t["robot_point"]) - vec(t["model_point"])).norm(), 1e-6);
    EXPECT_LT((modelFromRobot.linear() * vec(t["robot_approach"]) + vec(t["model_normal"])).norm(), 1e-6);
    EXPECT_GT(t["gain"].get<double>(), 0.0);
  }

  const fs::path dir = testFolder();
  const CliRun two = runCli("suggest " + quoted(staplerResult()) + " --count 2 --out " + quoted(dir / "two.json"));
  ASSERT_EQ(two.exitCode, 0) << two.err;
  const nlohmann::json twoFile = readJson(dir / "two.json");
  EXPECT_EQ(twoFile["format"], "actuate-touches");
  EXPECT_EQ(twoFile["version"], 1);
  ASSERT_EQ(twoFile["touches"].size(), 2u);
  // The same touches (the reader normalises the approach: equal to rounding).
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& a = twoFile["touches"][i];
    const auto& b = stored[i];
    for (const char* key : {"model_point", "model_normal", "robot_point", "robot_approach"})
      EXPECT_LT((vec(a[key]) - vec(b[key])).norm(), 1e-12) << i << " " << key;
    EXPECT_EQ(a["array"], b["array"]);
    EXPECT_EQ(a["gain_kind"], b["gain_kind"]);
    EXPECT_DOUBLE_EQ(a["gain"].get<double>(), b["gain"].get<double>());
  }

  // More than were stored: computed again from the session report.json names; the greedy
  // choice is sequential, so the first three are the stored ones.
  const CliRun five = runCli("suggest " + quoted(staplerResult()) + " --count 5 --out " + quoted(dir / "five.json"));
  ASSERT_EQ(five.exitCode, 0) << five.err;
  const nlohmann::json fiveTouches = readJson(dir / "five.json")["touches"];
  ASSERT_EQ(fiveTouches.size(), 5u);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_LT((vec(fiveTouches[i]["robot_point"]) - vec(stored[i]["robot_point"])).norm(), 1e-9) << i;
}

TEST(Suggest, ABadStoredTouchIsAnErrorNamingTheEntry) {
  const fs::path dir = testFolder();
  fs::create_directories(dir / "result");
  nlohmann::json transform = readJson(staplerResult() / "transform.json");
  transform["next_touches"][1]["robot_approach"] = {0.0, 0.0, 0.0};
  writeText(dir / "result" / "transform.json", transform.dump());
  const CliRun r = runCli("suggest " + quoted(dir / "result") + " --out " + quoted(dir / "t.json"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("transform.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("next_touches[1]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robot_approach"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "t.json"));
}

TEST(Explore, EachRoundSimulatesTheTouchesTheLastOneSuggestedAndScoresItAgainstTheTruth) {
  const fs::path dir = testFolder();
  const CliRun r = runCli("explore " + quoted(staplerSession()) +
                          " --rounds 1 --touches-per-round 3 --no-snapshot --out " + quoted(dir / "ex"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json summary = readJson(dir / "ex" / "explore.json");
  EXPECT_EQ(summary["format"], "actuate-explore");
  EXPECT_EQ(summary["strategy"], "suggested");
  ASSERT_EQ(summary["rounds"].size(), 2u) << "round 0 is not confident, so round 1 must run";
  const nlohmann::json round0 = readJson(dir / "ex" / "round_0" / "round.json");
  const nlohmann::json round1 = readJson(dir / "ex" / "round_1" / "round.json");
  EXPECT_EQ(round0["trials"], 40);
  EXPECT_EQ(round1["trials"], 43);
  EXPECT_EQ(round1["probe_trials"], 3);
  EXPECT_EQ(round1["next_touches"].size(), 0u) << "the last round suggests nothing";
  // Round 1's session holds round 0's touches as its probes, and the first 40 trials unchanged.
  const nlohmann::json truth1 = readJson(dir / "ex" / "round_1" / "session" / "ground_truth.json");
  ASSERT_EQ(truth1["simulator"]["probes"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((vec(truth1["simulator"]["probes"][i]["point"]) - vec(round0["next_touches"][i]["robot_point"])).norm(),
              1e-9);
  }
  const nlohmann::json truth0 = readJson(staplerSession() / "ground_truth.json");
  for (std::size_t i = 0; i < 40; ++i) EXPECT_EQ(truth1["trials"][i], truth0["trials"][i]) << i;
  // The errors are those of the round's transform against the ground truth.
  for (const auto& [round, truth] : {std::pair<int, const nlohmann::json*>{0, &truth0}, {1, &truth1}}) {
    const nlohmann::json rj = readJson(dir / "ex" / ("round_" + std::to_string(round)) / "round.json");
    const Eigen::Matrix4d estimate =
        matrixFromJson(readJson(dir / "ex" / ("round_" + std::to_string(round)) / "result" / "transform.json")["matrix"]);
    const Eigen::Matrix4d truthMatrix = matrixFromJson((*truth)["model_from_robot"]);
    EXPECT_NEAR(rj["rotation_error_deg"].get<double>(), angleDeg(estimate, truthMatrix), 1e-6) << round;
    EXPECT_EQ(rj["confident"], readJson(dir / "ex" / ("round_" + std::to_string(round)) / "result" /
                                        "transform.json")["confident"]);
  }
}

TEST(Explore, ASessionThatDoesNotSayHowItWasSimulatedIsRefused) {
  const fs::path dir = testFolder();
  fs::copy(staplerSession(), dir / "session", fs::copy_options::recursive);
  nlohmann::json truth = readJson(dir / "session" / "ground_truth.json");
  truth.erase("simulator");
  writeText(dir / "session" / "ground_truth.json", truth.dump());
  const CliRun r = runCli("explore " + quoted(dir / "session") + " --no-snapshot --out " + quoted(dir / "ex"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("ground_truth.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("simulator"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace actuate::test
