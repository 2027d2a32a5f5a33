// actuate-cli detect: events.csv and the T, A+, A- clouds, as other tools read them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "sim/ClickSession.h"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

int cli(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = std::string(ACTUATE_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf{};
  std::string text;
  while (std::fgets(buf.data(), buf.size(), p)) text += buf.data();
  const int status = pclose(p);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

// The PLY header as text, up to end_header.
std::string plyHeader(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::string header;
  for (std::string l; std::getline(in, l);) {
    header += l + "\n";
    if (l == "end_header") break;
  }
  return header;
}

class DetectCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: CTest runs each test case in its own process, in parallel.
    root_ = fs::path(ACTUATE_TEST_WORK_DIR) / ("cli_detect." + std::to_string(getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    ASSERT_EQ(cli("simulate --object drill --trials 20 --seed 2 --quiet --out " + (root_ / "s").string()), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
};
fs::path DetectCommand::root_;

}  // namespace

TEST_F(DetectCommand, WritesEventsCsvAndCloudsMatchingTheGroundTruth) {
  const fs::path out = root_ / "default";
  std::string text;
  ASSERT_EQ(cli("detect --quiet " + (root_ / "s").string() + " --out " + out.string(), &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("trials      20"));
  const auto rows = lines(out / "events.csv");
  ASSERT_EQ(rows.size(), 21u);
  EXPECT_EQ(rows[0],
            "trial,actuated,actuation_time,touch_f1,touch_f2,touch_f3,touch_palm,actuated_source,"
            "touch_f1_source,touch_f2_source,touch_f3_source,touch_palm_source,excluded");
  const actuate::Session session = actuate::readSession(root_ / "s");
  int positives = 0, touches = 0, agree = 0;
  // A+ / A- hold a point only for trials in which the actuation array touched (issue 15).
  const int actuationColumn = 3 + session.arrayIndex(session.actuationArray);
  int positivePoints = 0, negativePoints = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto f = split(rows[i]);
    ASSERT_EQ(f.size(), 13u) << rows[i];  // 7 values, 5 sources, excluded
    EXPECT_EQ(std::stoi(f[0]), static_cast<int>(i - 1));
    const bool actuated = f[1] == "1";
    EXPECT_EQ(actuated, !f[2].empty());  // a time exactly when actuated
    positives += actuated;
    if (!f[static_cast<std::size_t>(actuationColumn)].empty()) ++(actuated ? positivePoints : negativePoints);
    agree += actuated == session.groundTruth->trials[i - 1].actuated;
    const auto& trial = session.trials[i - 1];
    if (actuated) {
      EXPECT_GE(std::stod(f[2]), trial.actuateStart);
      EXPECT_LT(std::stod(f[2]), trial.actuateEnd);
    }
    for (int a = 3; a < 7; ++a)
      if (!f[static_cast<std::size_t>(a)].empty()) {
        ++touches;
        EXPECT_GE(std::stod(f[static_cast<std::size_t>(a)]), trial.localizeStart);
        EXPECT_LT(std::stod(f[static_cast<std::size_t>(a)]), trial.localizeEnd);
      }
  }
  EXPECT_GE(agree, 19);  // >= 95% of trials right, as the detector's own tests require
  const std::string t = plyHeader(out / "T.ply"), ap = plyHeader(out / "A_plus.ply"),
                    am = plyHeader(out / "A_minus.ply");
  for (const std::string* h : {&t, &ap, &am}) {
    EXPECT_THAT(*h, HasSubstr("format binary_little_endian 1.0"));
    for (const char* prop : {"property double x", "property double y", "property double z",
                             "property int trial", "property int array", "property double time"})
      EXPECT_THAT(*h, HasSubstr(prop));
  }
  EXPECT_THAT(t, HasSubstr("element vertex " + std::to_string(touches) + "\n"));
  EXPECT_GE(positivePoints + negativePoints, 19);
  EXPECT_THAT(ap, HasSubstr("element vertex " + std::to_string(positivePoints) + "\n"));
  EXPECT_THAT(am, HasSubstr("element vertex " + std::to_string(negativePoints) + "\n"));
}

TEST_F(DetectCommand, ThresholdFlagsAndParamsFileChangeTheResult) {
  const fs::path out = root_ / "strict";
  // sigma 1000 cannot be reached: nothing is detected.
  ASSERT_EQ(cli("detect --quiet --audio-sigma 1000 --tactile-sigma 1000 " + (root_ / "s").string() +
                " --out " + out.string()), 0);
  for (std::size_t i = 1; i < 21; ++i) EXPECT_EQ(split(lines(out / "events.csv")[i])[1], "0");
  // The same through a params file.
  const fs::path params = root_ / "params.json";
  std::ofstream(params) << R"({"detection": {"audio": {"sigma": 1000}, "tactile": {"k": 24, "sigma": 1000}}})";
  ASSERT_EQ(cli("detect --quiet --params " + params.string() + " " + (root_ / "s").string() +
                " --out " + (root_ / "file").string()), 0);
  EXPECT_EQ(lines(root_ / "file" / "events.csv"), lines(out / "events.csv"));
}

TEST_F(DetectCommand, BadParametersNameTheKey) {
  const fs::path params = root_ / "bad.json";
  std::ofstream(params) << R"({"detection": {"audio": {"sigmaa": 3}}})";
  std::string text;
  EXPECT_EQ(cli("detect --params " + params.string() + " " + (root_ / "s").string() + " --out " +
                (root_ / "x").string(), &text), 1);
  EXPECT_THAT(text, HasSubstr("bad.json: detection.audio.sigmaa: unknown parameter"));
  EXPECT_EQ(cli("detect --audio-n 0 " + (root_ / "s").string() + " --out " + (root_ / "y").string(), &text), 1);
  EXPECT_THAT(text, HasSubstr("audio.n: must be at least 1"));
}

// --audio-rule transient: a session of 20 ms clicks, which the paper's rule misses (5 frames in a
// row) and the transient rule finds, trial by trial as the ground truth says.
TEST_F(DetectCommand, AudioRuleFlagSelectsTheTransientRule) {
  actuate::ClickSessionParams p;
  p.trials = 12;
  p.clickSeconds = 0.02;
  p.clickGainsDb = {-12};
  const actuate::Session s = actuate::makeClickSession(p);
  actuate::writeSession(s, root_ / "clicks");
  auto actuatedColumn = [](const fs::path& events) {
    std::vector<std::string> out;
    const auto rows = lines(events);
    for (std::size_t i = 1; i < rows.size(); ++i) out.push_back(split(rows[i])[1]);
    return out;
  };
  std::vector<std::string> truth;
  for (const auto& t : s.groundTruth->trials) truth.push_back(t.actuated ? "1" : "0");
  ASSERT_EQ(cli("detect --quiet " + (root_ / "clicks").string() + " --out " + (root_ / "paper").string()), 0);
  const auto paper = actuatedColumn(root_ / "paper" / "events.csv");
  EXPECT_EQ(std::count(paper.begin(), paper.end(), "1"), 0);
  ASSERT_EQ(cli("detect --quiet --audio-rule transient " + (root_ / "clicks").string() + " --out " +
                (root_ / "transient").string()), 0);
  EXPECT_EQ(actuatedColumn(root_ / "transient" / "events.csv"), truth);
  // The same through a params file, and n of m from the flags.
  const fs::path params = root_ / "transient.json";
  std::ofstream(params) << R"({"detection": {"audio_rule": "transient", "transient": {"n": 1, "m": 2}}})";
  ASSERT_EQ(cli("detect --quiet --params " + params.string() + " " + (root_ / "clicks").string() +
                " --out " + (root_ / "file").string()), 0);
  EXPECT_EQ(actuatedColumn(root_ / "file" / "events.csv"), truth);
  ASSERT_EQ(cli("detect --quiet --audio-rule transient --transient-n 3 --transient-m 3 " +
                (root_ / "clicks").string() + " --out " + (root_ / "three").string()), 0);
  const auto three = actuatedColumn(root_ / "three" / "events.csv");
  EXPECT_LT(std::count(three.begin(), three.end(), "1"), std::count(truth.begin(), truth.end(), "1"));
  std::string text;
  EXPECT_EQ(cli("detect --audio-rule clicky " + (root_ / "clicks").string() + " --out " + (root_ / "z").string(), &text), 1);
  EXPECT_THAT(text, HasSubstr("audio_rule: unknown audio rule 'clicky' (paper, transient)"));
  EXPECT_EQ(cli("detect --audio-rule transient --transient-n 0 " + (root_ / "clicks").string() + " --out " +
                (root_ / "z").string(), &text), 1);
  EXPECT_THAT(text, HasSubstr("transient.n: must be at least 1"));
}
