// Detection with the paper's defaults on sounds this project did not make: recorded sounds that
// Debian ships (sound-theme-freedesktop) mixed at known times into some trials' actuation stages
// over pink noise, and absent from others (tests/data/write_sound_session.py, which also states
// how the mix is made and what the SNR means). Each sound class at each SNR gets an expectation
// that is today's truth, measured first (seeds 1 to 3 of the script agree; this test runs
// seed 1): broadband sounds are found with their onset, tonal sounds and a 5 ms click are missed by
// the paper's rule (at least 86 of 256 bands over 2.5 sigma for 5 frames). A miss that starts
// to be found is an improvement: update its row and say why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/SessionReader.h"
#include "model/DetectionEvaluation.h"
#include "model/EventDetector.h"

using namespace actuate;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kRecorded = {
    "camera-shutter",      "bell",    "complete",   "dialog-warning",
    "alarm-clock-elapsed", "message", "trash-empty"};

struct MixRow {
  int trial = 0;
  std::string sound;  // empty: background only
  double onset = 0, snr = 0;
};

std::vector<MixRow> readMix(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header: trial,sound,onset,end,snr_db
  std::vector<MixRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string field; std::getline(s, field, ',');) f.push_back(field);
    f.resize(5);
    MixRow r;
    r.trial = std::stoi(f[0]);
    r.sound = f[1];
    if (!r.sound.empty()) {
      r.onset = std::stod(f[2]);
      r.snr = std::stod(f[4]);
    }
    rows.push_back(r);
  }
  return rows;
}

bool succeeds(const std::string& command) {
  return std::system((command + " > /dev/null 2>&1").c_str()) == 0;
}

// What each sound class does today at each SNR, over its 5 trials. `found` counts the trials
// detected as actuated with an onset error (detected - true) in [lo, hi] ms; `detected` any
// actuation detected in the trial, at any time.
struct Expectation {
  const char* sound;
  double snr;
  int minFound, maxFound;
  double lo, hi;  // ms
  int maxDetected;
};

constexpr double kAny = std::numeric_limits<double>::infinity();

// Measured (seed 1; seeds 2 and 3 in brackets where they differ), then asserted with a margin of
// one trial of five and about one spectrogram hop (13.3 ms) beyond the largest onset error seen:
const Expectation kExpected[] = {
    // Broadband: found, onset within a frame of the first sample at 5% of the peak.
    // Measured 5/5, errors -5..+8 ms.
    {"camera-shutter", 20, 4, 5, -20, 20, 5},
    // Its onset is late: its first 50 ms are quieter than its body. 5/5, +51..+63 ms.
    {"trash-empty", 20, 4, 5, 0, 80, 5},
    // At 10 dB later still: 5/5, +148..+251 ms.
    {"trash-empty", 10, 4, 5, 0, 300, 5},
    // At 10 dB the shutter's first click is missed: 1/5 detected (1/5, 3/5), all but one (seed 3)
    // at its second click, 170..220 ms later.
    {"camera-shutter", 10, 0, 1, -20, 20, 3},
    // Tonal or short: missed by the paper's rule at both SNRs (0/5 at every seed; at 40 dB SNR
    // only "complete" reaches 2/5, so it is the rule, not the level).
    {"bell", 10, 0, 1, -kAny, kAny, 1},
    {"bell", 20, 0, 1, -kAny, kAny, 1},
    {"complete", 10, 0, 1, -kAny, kAny, 1},
    {"complete", 20, 0, 1, -kAny, kAny, 1},
    {"dialog-warning", 10, 0, 1, -kAny, kAny, 1},
    {"dialog-warning", 20, 0, 1, -kAny, kAny, 1},
    {"alarm-clock-elapsed", 10, 0, 1, -kAny, kAny, 1},
    {"alarm-clock-elapsed", 20, 0, 1, -kAny, kAny, 1},
    {"message", 10, 0, 1, -kAny, kAny, 1},
    {"message", 20, 0, 1, -kAny, kAny, 1},
    {"chirp", 10, 0, 1, -kAny, kAny, 1},
    {"chirp", 20, 0, 1, -kAny, kAny, 1},
    // 5 ms of white noise: fewer frames than n = 5 see it.
    {"click", 10, 0, 1, -kAny, kAny, 1},
    {"click", 20, 0, 1, -kAny, kAny, 1},
};

class RecordedSounds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // What the script needs, in the order a reader would fix it.
    if (!succeeds("\"" ACTUATE_PYTHON "\" --version")) {
      skip_ = ACTUATE_PYTHON " is not available";
      return;
    }
    if (!succeeds("\"" ACTUATE_PYTHON "\" -c 'import numpy'")) {
      skip_ = "numpy is not available to " ACTUATE_PYTHON " (Debian package python3-numpy)";
      return;
    }
    if (!succeeds("sox --version")) {
      skip_ = "sox is not available (Debian package sox)";
      return;
    }
    for (const std::string& name : kRecorded) {
      const fs::path file = fs::path(ACTUATE_SOUNDS_DIR) / (name + ".oga");
      if (!fs::exists(file)) {
        skip_ = file.string() + " is missing (Debian package sound-theme-freedesktop)";
        return;
      }
    }
    // Per process: CTest may run other cases of this executable in parallel.
    folder_ = fs::path(ACTUATE_TEST_WORK_DIR) / ("RecordedSounds." + std::to_string(getpid()));
    fs::remove_all(folder_);
    const std::string command =
        "\"" ACTUATE_PYTHON "\" \"" ACTUATE_TEST_DATA_DIR "/write_sound_session.py\" \"" +
        folder_.string() + "\" --seed 1 --snr-db 10,20 --repeats 5 --silent 20 --sounds \"" +
        ACTUATE_SOUNDS_DIR "\"";
    written_ = std::system(command.c_str()) == 0;
  }
  static void TearDownTestSuite() {
    if (!folder_.empty()) fs::remove_all(folder_);
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
    ASSERT_TRUE(written_) << "write_sound_session.py failed";
  }

  static std::string skip_;
  static bool written_;
  static fs::path folder_;
};

std::string RecordedSounds::skip_;
bool RecordedSounds::written_ = false;
fs::path RecordedSounds::folder_;

TEST_F(RecordedSounds, PaperDefaultsAgainstKnownTimesPerSound) {
  const Session session = readSession(folder_ / "session");
  ASSERT_TRUE(session.groundTruth);
  EXPECT_EQ(session.audio.sampleRate, 44100);
  const std::vector<MixRow> mix = readMix(folder_ / "mix.csv");
  ASSERT_EQ(mix.size(), session.trials.size());

  const DetectionParams params;  // the paper's defaults
  EventDetector detector(session);
  const DetectionResult result = detector.detect(params);
  ASSERT_EQ(result.trials.size(), mix.size());
  EXPECT_EQ(result.audioK, 86);

  // The ground truth the script wrote agrees with mix.csv, and the project's own evaluation sees
  // the background-only trials as negatives.
  const DetectionEvaluation ev = evaluateDetection(session, result);
  EXPECT_EQ(ev.trialsCompared, static_cast<int>(mix.size()));

  struct Tally {
    int trials = 0, detected = 0;
    std::vector<double> errors;       // ms, of detected trials
    std::vector<unsigned> peakBands;  // per trial: most bands deviating in any frame of the stage
    std::vector<int> longestRun;      // per trial: most consecutive frames with >= k bands (n: 5)
  };
  std::map<std::pair<std::string, double>, Tally> tally;
  int silent = 0, falseAlarms = 0, touches = 0;
  for (const MixRow& row : mix) {
    const TrialDetection& det = result.trials[static_cast<std::size_t>(row.trial)];
    touches += det.touches.at(0).touched;
    if (row.sound.empty()) {
      ++silent;
      falseAlarms += det.actuated;
      continue;
    }
    Tally& t = tally[{row.sound, row.snr}];
    ++t.trials;
    const auto counts = detector.audioCounts(static_cast<std::size_t>(row.trial), params);
    t.peakBands.push_back(
        counts.empty() ? 0u
                       : static_cast<unsigned>(*std::max_element(counts.begin(), counts.end())));
    int run = 0, longest = 0;
    for (const auto c : counts) {
      run = static_cast<int>(c) >= result.audioK ? run + 1 : 0;
      longest = std::max(longest, run);
    }
    t.longestRun.push_back(longest);
    if (det.actuated) {
      ++t.detected;
      t.errors.push_back((det.actuationTime - row.onset) * 1000);
    }
  }

  // Precision: stationary background alone never makes an actuation.
  EXPECT_EQ(silent, 20);
  EXPECT_EQ(falseAlarms, 0) << "actuations detected in background-only trials";
  EXPECT_EQ(ev.actuation.falsePositive, 0);
  // The tactile side works on this session too (every trial presses), so the audio is the only
  // thing that differs between the classes.
  EXPECT_EQ(touches, static_cast<int>(mix.size()));

  ASSERT_EQ(tally.size(), std::size(kExpected));
  for (const Expectation& e : kExpected) {
    SCOPED_TRACE(std::string(e.sound) + " at " + std::to_string(int(e.snr)) + " dB");
    const auto it = tally.find({e.sound, e.snr});
    ASSERT_NE(it, tally.end());
    const Tally& t = it->second;
    int found = 0;
    for (double err : t.errors) found += err >= e.lo && err <= e.hi;
    std::string errors;
    for (double err : t.errors)
      errors += (errors.empty() ? "" : " ") + std::to_string(std::lround(err));
    std::string bands;
    for (unsigned b : t.peakBands) bands += (bands.empty() ? "" : " ") + std::to_string(b);
    std::string runs;
    for (int r : t.longestRun) runs += (runs.empty() ? "" : " ") + std::to_string(r);
    std::printf(
        "[ figures  ] %-20s %2.0f dB: detected %d/%d, on time %d, onset error ms [%s], "
        "most bands deviating [%s] (k %d), longest run of frames with k [%s] (n %d)\n",
        e.sound, e.snr, t.detected, t.trials, found, errors.c_str(), bands.c_str(), result.audioK,
        runs.c_str(), params.audio.n);
    EXPECT_EQ(t.trials, 5);
    EXPECT_GE(found, e.minFound);
    EXPECT_LE(found, e.maxFound);
    EXPECT_LE(t.detected, e.maxDetected);
  }
}

}  // namespace
