// A session written by another program (tests/data/write_session.py, which follows the format page
// alone) loads; broken copies of it are refused with the right message; its 24-bit PCM and 32-bit
// float variants load as the same signal and detect the same events. The script runs under
// Debian's python (ACTUATE_PYTHON, from CMake), not whatever python3 is first on PATH.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "SessionTestUtil.h"
#include "model/EventDetector.h"

namespace actuate::test {
namespace {

using ::testing::HasSubstr;

class ThirdPartySession : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    fs::remove_all(original_);
    for (const auto& [encoding, folder] : variants_) fs::remove_all(folder);
  }

  static void SetUpTestSuite() {
    available_ = std::system("\"" ACTUATE_PYTHON "\" --version > /dev/null 2>&1") == 0;
    if (!available_) return;
    // Per process: CTest runs each test case in its own process, in parallel.
    const fs::path work = fs::path(ACTUATE_TEST_WORK_DIR);
    const std::string pid = std::to_string(getpid());
    original_ = work / ("ThirdPartySession.original." + pid);
    written_ = write(original_, "pcm16");
    for (const char* encoding : {"pcm24", "float32"}) {
      variants_[encoding] = work / ("ThirdPartySession." + std::string(encoding) + "." + pid);
      written_ = written_ && write(variants_[encoding], encoding);
    }
  }

  static bool write(const fs::path& folder, const std::string& encoding) {
    fs::remove_all(folder);
    const std::string command = "\"" ACTUATE_PYTHON "\" \"" ACTUATE_TEST_DATA_DIR
                                "/write_session.py\" \"" +
                                folder.string() + "\" --encoding " + encoding;
    return std::system(command.c_str()) == 0;
  }

  void SetUp() override {
    if (!available_) GTEST_SKIP() << ACTUATE_PYTHON " is not available";
    ASSERT_TRUE(written_) << "write_session.py failed";
  }

  // A copy of the original to break.
  fs::path copy() const {
    const fs::path folder = scratchFolder();
    fs::copy(original_, folder, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return folder;
  }

  static bool available_, written_;
  static fs::path original_;                        // 16-bit PCM
  static std::map<std::string, fs::path> variants_;  // by encoding: pcm24, float32
};

bool ThirdPartySession::available_ = false;
bool ThirdPartySession::written_ = false;
fs::path ThirdPartySession::original_;
std::map<std::string, fs::path> ThirdPartySession::variants_;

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

// The 24-bit and float files carry the 16-bit file's signal at a finer resolution: the 16-bit one
// truncates each level toward zero, so the two differ by less than one 16-bit step (2^-15) at
// every sample, and by a fraction of a step in RMS (uniform truncation error: 2^-15 / sqrt(3)).
// Detection on them must then be the same: the same actuated trials with onsets within one
// spectrogram frame (one hop), the same touches at the same times (the tactile files are the
// same bytes), the same cloud points.
TEST_F(ThirdPartySession, EveryEncodingLoadsAsTheSameSignalAndDetectsTheSameEvents) {
  const Session ref = readSession(original_);
  ASSERT_EQ(ref.audio.encoding, "pcm16");
  EventDetector refDetector(ref);
  const DetectionResult want = refDetector.detect(DetectionParams{});
  const double hopSeconds = refDetector.spectrogram().hop / ref.audio.sampleRate;
  // The comparison says little unless the 16-bit session has events of both kinds.
  int actuated = 0, touches = 0;
  for (const TrialDetection& t : want.trials) {
    actuated += t.actuated;
    for (const ArrayTouch& touch : t.touches) touches += touch.touched;
  }
  EXPECT_EQ(actuated, 3);
  EXPECT_GE(touches, 3);

  constexpr double step16 = 1.0 / 32768;
  for (const auto& [encoding, folder] : variants_) {
    SCOPED_TRACE(encoding);
    const Session s = readSession(folder);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    EXPECT_EQ(s.audio.encoding, encoding);
    EXPECT_EQ(s.audio.sampleRate, ref.audio.sampleRate);
    EXPECT_EQ(s.audio.channel, 1);
    EXPECT_EQ(s.audio.channelCount, 2);
    ASSERT_EQ(s.audio.samples.size(), ref.audio.samples.size());
    double worst = 0, sumSquares = 0;
    for (std::size_t i = 0; i < s.audio.samples.size(); ++i) {
      const double d = double(s.audio.samples[i]) - double(ref.audio.samples[i]);
      worst = std::max(worst, std::abs(d));
      sumSquares += d * d;
    }
    const double rms = std::sqrt(sumSquares / double(s.audio.samples.size()));
    std::printf("[ figures  ] %s against pcm16: max |difference| %.3f steps, RMS %.3f steps\n",
                encoding.c_str(), worst / step16, rms / step16);
    EXPECT_LT(worst, step16 * 1.001);
    EXPECT_GT(rms, step16 * 0.45);  // finer than 16 bits (not the 16-bit levels padded)
    EXPECT_LT(rms, step16 * 0.70);
    EXPECT_EQ(s.tactile.values, ref.tactile.values);

    EventDetector detector(s);
    const DetectionResult got = detector.detect(DetectionParams{});
    ASSERT_EQ(got.trials.size(), want.trials.size());
    for (std::size_t t = 0; t < got.trials.size(); ++t) {
      SCOPED_TRACE("trial " + std::to_string(t));
      const TrialDetection &g = got.trials[t], &w = want.trials[t];
      EXPECT_EQ(g.actuated, w.actuated);
      if (g.actuated && w.actuated) {
        EXPECT_LE(std::abs(g.actuationTime - w.actuationTime), hopSeconds * 1.0001);
      }
      ASSERT_EQ(g.touches.size(), w.touches.size());
      for (std::size_t a = 0; a < g.touches.size(); ++a) {
        EXPECT_EQ(g.touches[a].touched, w.touches[a].touched) << "array " << a;
        if (g.touches[a].touched && w.touches[a].touched) {
          EXPECT_EQ(g.touches[a].time, w.touches[a].time) << "array " << a;
          EXPECT_EQ(g.touches[a].cells, w.touches[a].cells) << "array " << a;
        }
      }
    }
    EXPECT_EQ(got.clouds.tactile.size(), want.clouds.tactile.size());
    EXPECT_EQ(got.clouds.positive.size(), want.clouds.positive.size());
    EXPECT_EQ(got.clouds.negative.size(), want.clouds.negative.size());
  }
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
