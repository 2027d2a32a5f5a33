// A session written by another program (tests/data/write_session.py, which follows the format page
// alone) loads; broken copies of it are refused with the right message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>

#include "SessionTestUtil.h"

namespace actuate::test {
namespace {

using ::testing::HasSubstr;

class ThirdPartySession : public ::testing::Test {
 protected:
  static void TearDownTestSuite() { fs::remove_all(original_); }

  static void SetUpTestSuite() {
    available_ = std::system("python3 --version > /dev/null 2>&1") == 0;
    if (!available_) return;
    // Per process: CTest runs each test case in its own process, in parallel.
    original_ = fs::path(ACTUATE_TEST_WORK_DIR) / ("ThirdPartySession.original." + std::to_string(getpid()));
    fs::remove_all(original_);
    const std::string command =
        "python3 \"" ACTUATE_TEST_DATA_DIR "/write_session.py\" \"" + original_.string() + "\"";
    written_ = std::system(command.c_str()) == 0;
  }

  void SetUp() override {
    if (!available_) GTEST_SKIP() << "python3 is not available";
    ASSERT_TRUE(written_) << "write_session.py failed";
  }

  // A copy of the original to break.
  fs::path copy() const {
    const fs::path folder = scratchFolder();
    fs::copy(original_, folder, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return folder;
  }

  static bool available_, written_;
  static fs::path original_;
};

bool ThirdPartySession::available_ = false;
bool ThirdPartySession::written_ = false;
fs::path ThirdPartySession::original_;

TEST_F(ThirdPartySession, Loads) {
  const Session s = readSession(original_);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_EQ(s.object, "drill");
  ASSERT_EQ(s.arrays.size(), 4u);
  EXPECT_EQ(s.arrays[3].name, "palm");
  EXPECT_EQ(s.arrays[3].pitchX, 0.009);
  EXPECT_EQ(s.tactile.totalCells, 96);
  EXPECT_NEAR(static_cast<double>(s.tactile.sampleCount()), 1000, 50);
  EXPECT_EQ(s.files.audio, "mic.wav");
  EXPECT_EQ(s.audio.channel, 1);
  EXPECT_EQ(s.audio.channelCount, 2);
  EXPECT_EQ(s.audio.sampleRate, 16000);
  EXPECT_DOUBLE_EQ(s.duration(), 10.0);
  ASSERT_EQ(s.trials.size(), 3u);
  EXPECT_EQ(s.trials[2].actuateEnd, 9.7);

  // Channel 1 holds the tone while actuating, only noise before.
  const auto rms = [&](double from, double to) {
    double sum = 0;
    const auto a = static_cast<std::size_t>(from * 16000), b = static_cast<std::size_t>(to * 16000);
    for (std::size_t i = a; i < b; ++i) sum += s.audio.samples[i] * s.audio.samples[i];
    return std::sqrt(sum / static_cast<double>(b - a));
  };
  EXPECT_GT(rms(2.6, 3.4), 0.3);
  EXPECT_LT(rms(0.5, 1.4), 0.02);

  // The frame the manifest does not know is ignored; quaternions come out normalised.
  EXPECT_EQ(s.poses.size(), 4u);
  EXPECT_EQ(s.poses.at("f2").size(), 500u);
  for (const Pose& p : s.poses.at("f1").poses()) ASSERT_NEAR(p.rotation.norm(), 1.0, 1e-12);
  // Unknown keys, at the top and in sections, are kept.
  EXPECT_THAT(s.unknownManifestKeys, HasSubstr("\"recorder\""));
  EXPECT_THAT(s.unknownManifestKeys, HasSubstr("\"gain_db\""));
  EXPECT_TRUE(s.tactile.values[0] > 400 && s.tactile.values[0] < 600);

  // Our writer writes it back and it reads the same.
  const fs::path again = scratchFolder("again");
  writeSession(s, again);
  const Session back = readSession(again);
  EXPECT_EQ(back.tactile.times, s.tactile.times);
  EXPECT_EQ(back.tactile.values, s.tactile.values);
  EXPECT_THAT(back.unknownManifestKeys, HasSubstr("\"gain_db\""));
}

TEST_F(ThirdPartySession, RowsOfOtherFramesAreNotRead) {
  const fs::path folder = copy();
  auto lines = readLines(folder / "poses.csv");
  for (auto& line : lines)
    if (line.find(",wrist,") != std::string::npos) line = "nan,wrist,x,y,z,0,0,0,0";
  writeLines(folder / "poses.csv", lines);
  EXPECT_EQ(readSession(folder).poses.count("wrist"), 0u);
}

TEST_F(ThirdPartySession, BrokenCopiesAreRefused) {
  {
    SCOPED_TRACE("NaN in tactile");
    const fs::path folder = copy();
    setCsvField(folder / "tactile.csv", 5, "f2_3", "nan");
    EXPECT_THAT(readError(folder), HasSubstr("tactile.csv:5: f2_3: 'nan' is not a finite number"));
  }
  {
    SCOPED_TRACE("zero quaternion");
    const fs::path folder = copy();
    // The first f2 row after the first few (rows of the unknown frame would be ignored).
    const auto lines = readLines(folder / "poses.csv");
    int line = 10;
    while (lines.at(static_cast<std::size_t>(line - 1)).find(",f2,") == std::string::npos) ++line;
    for (const char* q : {"qx", "qy", "qz", "qw"})
      setCsvField(folder / "poses.csv", line, q, "0.0");
    EXPECT_THAT(readError(folder),
                HasSubstr("poses.csv:" + std::to_string(line) + ": qx,qy,qz,qw: zero quaternion"));
  }
  {
    SCOPED_TRACE("overlapping trials");
    const fs::path folder = copy();
    setCsvField(folder / "trials.csv", 3, "localize_start", "3.0");
    EXPECT_THAT(readError(folder),
                HasSubstr("trials.csv:3: localize_start: trial 1 starts at 3 s, before trial 0 "
                          "ends (3.5 s): overlaps trial 0"));
  }
  {
    SCOPED_TRACE("path leaving the folder");
    const fs::path folder = copy();
    editJson(folder / "session.json",
             [](auto& d) { d["tactile"]["file"] = "../other/tactile.csv"; });
    EXPECT_THAT(
        readError(folder),
        HasSubstr("session.json: tactile.file: '../other/tactile.csv' leaves the session folder"));
  }
  {
    SCOPED_TRACE("version 2");
    const fs::path folder = copy();
    editJson(folder / "session.json", [](auto& d) { d["version"] = 2; });
    EXPECT_THAT(
        readError(folder),
        HasSubstr("session.json: version: version 2 is newer than this reader supports (1)"));
  }
  {
    SCOPED_TRACE("channel the WAV does not have");
    const fs::path folder = copy();
    editJson(folder / "session.json", [](auto& d) { d["audio"]["channel"] = 2; });
    EXPECT_THAT(readError(folder),
                HasSubstr("session.json: audio.channel: channel 2 does not exist: mic.wav has 2 "
                          "channels (0 to 1)"));
  }
  {
    SCOPED_TRACE("truncated tactile row");
    const fs::path folder = copy();
    auto lines = readLines(folder / "tactile.csv");
    lines.back() = lines.back().substr(0, lines.back().size() / 2);
    writeLines(folder / "tactile.csv", lines, "\r\n");
    EXPECT_THAT(readError(folder),
                HasSubstr("tactile.csv:" + std::to_string(lines.size()) + ": too few fields"));
  }
}

}  // namespace
}  // namespace actuate::test
