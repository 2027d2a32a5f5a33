// simulate --touches and --extend (issue 15), end to end.
#include <gtest/gtest.h>

#include <string>

#include "CliTestSupport.h"

namespace actuate::test {
namespace {

constexpr const char* kBase = "simulate --object drill --trials 3 --seed 5 --quiet";

// A touches file with one probe from above at `point` (robot frame) by `array`.
fs::path touchesFile(const fs::path& folder, const std::string& name, const Eigen::Vector3d& point,
                     const std::string& array) {
  nlohmann::json doc = {{"format", "actuate-touches"}, {"version", 1}};
  doc["touches"] = nlohmann::json::array(
      {{{"robot_point", {point.x(), point.y(), point.z()}}, {"robot_approach", {0, 0, -1}}, {"array", array}}});
  const fs::path file = folder / name;
  writeText(file, doc.dump());
  return file;
}

// The model's origin in the robot frame, from ground_truth.json.
Eigen::Vector3d objectOrigin(const fs::path& session) {
  const Eigen::Matrix4d modelFromRobot = matrixFromJson(readJson(session / "ground_truth.json")["model_from_robot"]);
  return Eigen::Affine3d(modelFromRobot).inverse().translation();
}

TEST(SimulateTouches, ProbesAppendAndExtendGivesTheSameSessionAsAllProbesAtOnce) {
  const fs::path dir = testFolder();
  const CliRun plain = runCli(std::string(kBase) + " --out " + quoted(dir / "plain"));
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  const Eigen::Vector3d origin = objectOrigin(dir / "plain");
  const fs::path t1 = touchesFile(dir, "t1.json", origin + Eigen::Vector3d(0, 0, 0.25), "f3");
  const fs::path t2 = touchesFile(dir, "t2.json", origin + Eigen::Vector3d(0, 0.4, 0.1), "f1");

  const CliRun one = runCli(std::string(kBase) + " --touches " + quoted(t1) + " --out " + quoted(dir / "one"));
  ASSERT_EQ(one.exitCode, 0) << one.err;
  const nlohmann::json truth = readJson(dir / "one" / "ground_truth.json");
  ASSERT_EQ(truth["trials"].size(), 4u);
  const nlohmann::json& sim = truth["simulator"];
  EXPECT_EQ(sim["seed"], 5);
  EXPECT_EQ(sim["trials"], 3);
  EXPECT_EQ(sim["object"], "drill");
  ASSERT_EQ(sim["probes"].size(), 1u);
  EXPECT_EQ(sim["probes"][0]["array"], "f3");
  // The random trials are the plain session's.
  const nlohmann::json plainTruth = readJson(dir / "plain" / "ground_truth.json");
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(truth["trials"][i], plainTruth["trials"][i]) << i;

  const CliRun extended = runCli("simulate --quiet --extend " + quoted(dir / "one") + " --touches " +
                                 quoted(t2) + " --out " + quoted(dir / "extended"));
  ASSERT_EQ(extended.exitCode, 0) << extended.err;
  const CliRun direct = runCli(std::string(kBase) + " --touches " + quoted(t1) + " --touches " + quoted(t2) +
                               " --out " + quoted(dir / "direct"));
  ASSERT_EQ(direct.exitCode, 0) << direct.err;
  EXPECT_EQ(readJson(dir / "extended" / "ground_truth.json")["trials"].size(), 5u);
  for (const char* file : {"session.json", "ground_truth.json", "trials.csv", "poses.csv",
                           "tactile.csv", "audio.wav", "drill.ply"})
    EXPECT_EQ(sha256sum(dir / "extended" / file), sha256sum(dir / "direct" / file)) << file;
}

TEST(SimulateTouches, BadTouchesAndSessionsWithoutASimulatorSectionAreErrors) {
  const fs::path dir = testFolder();
  const fs::path bad = dir / "bad.json";
  writeText(bad, R"({"format": "actuate-touches", "version": 1, "touches": [
    {"robot_point": [0.5, 0, 0.3], "robot_approach": [0, 0, -1], "array": "f3"},
    {"robot_point": [0.5, 0, 0.3], "robot_approach": [0, 0, -1], "array": "thumb"}]})");
  const CliRun unknown = runCli(std::string(kBase) + " --touches " + quoted(bad) + " --out " + quoted(dir / "x"));
  EXPECT_NE(unknown.exitCode, 0);
  EXPECT_NE(unknown.err.find("bad.json: touches[1]: unknown array 'thumb' (known: f1, f2, f3, palm)"),
            std::string::npos)
      << unknown.err;
  EXPECT_FALSE(fs::exists(dir / "x" / "session.json"));

  const CliRun plain = runCli(std::string(kBase) + " --out " + quoted(dir / "plain"));
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  nlohmann::json truth = readJson(dir / "plain" / "ground_truth.json");
  truth.erase("simulator");
  writeText(dir / "plain" / "ground_truth.json", truth.dump());
  const CliRun old = runCli("simulate --quiet --extend " + quoted(dir / "plain") + " --out " + quoted(dir / "y"));
  EXPECT_NE(old.exitCode, 0);
  EXPECT_NE(old.err.find("ground_truth.json: simulator: missing"), std::string::npos) << old.err;
  const CliRun mixed = runCli("simulate --quiet --extend " + quoted(dir / "plain") + " --seed 3 --out " +
                              quoted(dir / "z"));
  EXPECT_NE(mixed.exitCode, 0);
  EXPECT_NE(mixed.err.find("--seed cannot be given with --extend"), std::string::npos) << mixed.err;
}

}  // namespace
}  // namespace actuate::test
