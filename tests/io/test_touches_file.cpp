// The actuate-touches file (io/TouchesFile.h) and ground_truth.json's "simulator" section.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "io/TouchesFile.h"
#include "model/Error.h"

namespace actuate {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("actuate_touches_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

std::string errorOf(const fs::path& file, const std::vector<std::string>& known = {}) {
  try {
    readTouchesFile(file, known);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::vector<NextTouch> twoTouches() {
  NextTouch a;
  a.modelPoint = {0.01, -0.02, 0.03};
  a.modelNormal = Eigen::Vector3d(1, 2, 2).normalized();
  a.robotPoint = {0.5, 0.125, 0.2};
  a.robotApproach = Eigen::Vector3d(0.3, -0.4, -0.5).normalized();
  a.array = "f3";
  a.gain = 1.25e-5;
  a.gainKind = "min_eigenvalue";
  NextTouch b = a;
  b.robotPoint = {0.45, -0.1, 0.15};
  b.robotApproach = -Eigen::Vector3d::UnitZ();
  b.array = "palm";
  b.gain = 0.004;
  b.gainKind = "hypothesis_separation_m";
  return {a, b};
}

TEST(TouchesFile, RoundTripsEveryField) {
  const fs::path file = scratch("touches.json");
  const auto touches = twoTouches();
  writeTouchesFile(file, touches);
  const auto back = readTouchesFile(file);
  ASSERT_EQ(back.size(), touches.size());
  for (std::size_t i = 0; i < touches.size(); ++i) {
    EXPECT_TRUE(back[i].modelPoint.isApprox(touches[i].modelPoint, 1e-15));
    EXPECT_TRUE(back[i].modelNormal.isApprox(touches[i].modelNormal, 1e-15));
    EXPECT_TRUE(back[i].robotPoint.isApprox(touches[i].robotPoint, 1e-15));
    EXPECT_TRUE(back[i].robotApproach.isApprox(touches[i].robotApproach, 1e-15));
    EXPECT_EQ(back[i].array, touches[i].array);
    EXPECT_DOUBLE_EQ(back[i].gain, touches[i].gain);
    EXPECT_EQ(back[i].gainKind, touches[i].gainKind);
  }
  // No temporary left beside it.
  for (const auto& entry : fs::directory_iterator(file.parent_path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(TouchesFile, ReadsNextTouchesOfATransformAndAReport) {
  nlohmann::ordered_json list = touchesToJson(twoTouches());
  const fs::path transform = scratch("transform.json");
  write(transform, nlohmann::ordered_json{{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}},
                                          {"next_touches", list}}
                       .dump());
  const fs::path report = scratch("report.json");
  write(report, nlohmann::ordered_json{{"registration", {{"fitness", 1.0}, {"next_touches", list}}}}.dump());
  for (const fs::path& file : {transform, report}) {
    const auto touches = readTouchesFile(file);
    ASSERT_EQ(touches.size(), 2u) << file;
    EXPECT_EQ(touches[1].array, "palm");
    EXPECT_TRUE(touches[1].robotPoint.isApprox(Eigen::Vector3d(0.45, -0.1, 0.15)));
  }
  // Only robot_point, robot_approach and array are needed; the approach is normalised.
  const fs::path minimal = scratch("minimal.json");
  write(minimal, R"({"format": "actuate-touches", "version": 1, "touches": [
    {"robot_point": [0.5, 0, 0.2], "robot_approach": [0, 0, -2], "array": "f1"}]})");
  const auto touches = readTouchesFile(minimal);
  ASSERT_EQ(touches.size(), 1u);
  EXPECT_TRUE(touches[0].robotApproach.isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_EQ(touches[0].gain, 0);
  EXPECT_NE(errorOf(report.parent_path() / "absent.json").find("absent.json"), std::string::npos);
}

TEST(TouchesFile, BadEntriesNameTheFileAndTheEntry) {
  const fs::path file = scratch("bad.json");
  const auto check = [&](const std::string& text, const std::string& expected,
                         const std::vector<std::string>& known = {}) {
    write(file, text);
    const std::string e = errorOf(file, known);
    EXPECT_NE(e.find(expected), std::string::npos) << "got: " << e;
    EXPECT_NE(e.find(file.string()), std::string::npos) << "got: " << e;
  };
  const std::string good = R"({"robot_point": [0.5, 0, 0.2], "robot_approach": [0, 0, -1], "array": "f1"})";
  const auto doc = [](const std::string& entries) {
    return R"({"format": "actuate-touches", "version": 1, "touches": [)" + entries + "]}";
  };
  check(doc(good + R"(, {"robot_point": [0.5, 0, 0.2], "array": "f1"})"),
        "touches[1]: no robot_approach");
  check(doc(good + "," + good + R"(, {"robot_point": [0.5, 0, 0.2], "robot_approach": [0, 0, 0], "array": "f1"})"),
        "touches[2]: robot_approach is a zero vector");
  check(doc(R"({"robot_point": [0.5, "x", 0.2], "robot_approach": [0, 0, -1], "array": "f1"})"),
        "touches[0]: robot_point is not three finite numbers");
  check(doc(R"({"robot_point": [0.5, 0.2], "robot_approach": [0, 0, -1], "array": "f1"})"),
        "touches[0]: robot_point is not three finite numbers");
  check(doc(R"({"robot_point": [0.5, 0, 0.2], "robot_approach": [0, 0, -1]})"), "touches[0]: no array");
  check(doc(good + R"(, {"robot_point": [0.5, 0, 0.2], "robot_approach": [0, 0, -1], "array": "f9"})"),
        "touches[1]: unknown array 'f9' (known: f1, f2, f3, palm)", {"f1", "f2", "f3", "palm"});
  check(R"({"format": "actuate-camera", "version": 1, "touches": []})",
        "format: is \"actuate-camera\", not \"actuate-touches\"");
  check(R"({"format": "actuate-touches", "version": 2, "touches": []})",
        "version: is 2: this actuate reads version 1");
  check(R"({"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})", "format: missing");
  check(R"({"next_touches": [{"robot_point": [0.5, 0, 0.2], "robot_approach": [0, 0, 0], "array": "f1"}]})",
        "next_touches[0]: robot_approach is a zero vector");
}

TEST(GroundTruthSimulator, TheSectionRoundTripsAndOldFilesHaveNone) {
  GroundTruth truth;
  truth.trials.push_back({});
  const fs::path plain = scratch("gt_plain.json");
  writeGroundTruth(truth, plain);
  EXPECT_FALSE(readGroundTruth(plain).simulator.has_value());

  SimulatorRecord r;
  r.seed = 18446744073709551557ull;  // beyond a signed 64-bit integer
  r.trials = 7;
  r.object = "widget";
  r.model = "/data/widget.stl";
  r.functionalPoint = Eigen::Vector3d(0.01, 0.02, -0.03);
  r.functionalRadius = 0.02;
  r.exploreRadius = 0.04;
  r.behavior = "press";
  r.fkSigma = 0.002;
  r.fkRotationSigmaDeg = 0.25;
  r.tactileNoise = 2.5;
  r.probes.push_back({Eigen::Vector3d(0.5, 0.1, 0.2), Eigen::Vector3d(0, 0.6, -0.8), "palm"});
  truth.simulator = r;
  const fs::path file = scratch("gt.json");
  writeGroundTruth(truth, file);
  const GroundTruth back = readGroundTruth(file);
  ASSERT_TRUE(back.simulator.has_value());
  const SimulatorRecord& b = *back.simulator;
  EXPECT_EQ(b.seed, r.seed);
  EXPECT_EQ(b.trials, 7);
  EXPECT_EQ(b.object, "widget");
  EXPECT_EQ(b.model, r.model);
  ASSERT_TRUE(b.functionalPoint.has_value());
  EXPECT_EQ(*b.functionalPoint, *r.functionalPoint);
  EXPECT_EQ(b.functionalRadius, 0.02);
  EXPECT_EQ(b.exploreRadius, 0.04);
  EXPECT_EQ(b.behavior, "press");
  EXPECT_EQ(b.fkSigma, 0.002);
  EXPECT_EQ(b.fkRotationSigmaDeg, 0.25);
  EXPECT_EQ(b.tactileNoise, 2.5);
  ASSERT_EQ(b.probes.size(), 1u);
  EXPECT_EQ(b.probes[0].point, r.probes[0].point);
  EXPECT_EQ(b.probes[0].approach, r.probes[0].approach);
  EXPECT_EQ(b.probes[0].array, "palm");
}

}  // namespace
}  // namespace actuate
