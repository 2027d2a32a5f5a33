// Float WAVs with non-finite samples (NaN, +-inf): the session format admits float WAV, so the
// reader accepts them, says where they are, and the detector gives the frames holding them no
// evidence (docs/detection.md, "Frames without evidence").
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "SessionTestUtil.h"
#include "io/AudioFile.h"
#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "model/EventDetector.h"
#include "sim/SessionSimulator.h"

using namespace actuate;
using actuate::test::scratchFolder;
namespace fs = std::filesystem;

namespace {

// libsndfile directly: the project's own writer refuses non-finite samples.
void writeFloatWavWithAnything(const fs::path& file, const AudioSignal& signal) {
  SF_INFO info{};
  info.samplerate = static_cast<int>(signal.sampleRate);
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(file.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  const auto n = static_cast<sf_count_t>(signal.samples.size());
  EXPECT_EQ(sf_writef_float(f, signal.samples.data(), n), n);
  sf_close(f);
}

std::string seconds(double t) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4f s", t);
  return text;
}

}  // namespace

TEST(AudioNonFinite, FloatSessionWithNaNAndInfinityLoadsWarnsAndKeepsTheOtherTrials) {
  SimulatorParams sim;
  sim.trials = 8;
  sim.seed = 4;
  Session simulated = simulateSession(makeDrill(), sim);
  simulated.files.model.clear();  // no model file: the only warning is the audio's
  const fs::path cleanDir = scratchFolder("clean"), badDir = scratchFolder("bad");
  writeSession(simulated, cleanDir, {"float32"});
  writeSession(simulated, badDir, {"float32"});
  const Session clean = readSession(cleanDir);
  ASSERT_TRUE(clean.warnings.empty()) << clean.warnings.front();
  EventDetector cleanDetector(clean);
  const DetectionResult before = cleanDetector.detect(DetectionParams{});

  // The first actuated trial: a 20 ms NaN burst starting 30 ms into its confirming run (the
  // tool's sound goes on). Another trial: one +inf sample in its localization stage, outside
  // every audio window.
  const double rate = clean.audio.sampleRate;
  std::size_t hit = 0;
  while (hit < before.trials.size() && !before.trials[hit].actuated) ++hit;
  ASSERT_LT(hit, before.trials.size()) << "no simulated trial actuates (seed 4)";
  const std::size_t other = (hit + 3) % before.trials.size();
  const TrialDetection& t2 = before.trials[hit];
  const auto nanFirst = static_cast<std::size_t>(std::llround((t2.actuationTime + 0.030) * rate));
  const auto nanLast = nanFirst + static_cast<std::size_t>(0.020 * rate) - 1;
  const Trial& trial5 = clean.trials[other];
  const auto infAt = static_cast<std::size_t>(std::llround((trial5.localizeStart + 0.2) * rate));
  ASSERT_LT(trial5.localizeStart + 0.2, trial5.actuateStart - 0.5 - 0.05);
  AudioSignal audio = clean.audio;
  for (std::size_t i = nanFirst; i <= nanLast; ++i)
    audio.samples[i] = std::numeric_limits<float>::quiet_NaN();
  audio.samples[infAt] = std::numeric_limits<float>::infinity();
  writeFloatWavWithAnything(badDir / "audio.wav", audio);

  const Session bad = readSession(badDir);  // accepted
  ASSERT_EQ(bad.audio.samples.size(), clean.audio.samples.size());
  EXPECT_TRUE(std::isnan(bad.audio.samples[nanFirst]));
  EXPECT_TRUE(std::isinf(bad.audio.samples[infAt]));
  ASSERT_EQ(bad.warnings.size(), 1u);
  const std::string& w = bad.warnings[0];
  const std::size_t nanCount = nanLast - nanFirst + 1;
  EXPECT_NE(w.find("audio.wav: " + std::to_string(nanCount + 1) + " non-finite samples (" +
                   std::to_string(nanCount) + " NaN, 1 infinite) in 2 runs"),
            std::string::npos)
      << w;
  const std::string range = seconds(nanFirst / rate);
  EXPECT_NE(w.find(range.substr(0, range.size() - 2) + "-" + seconds(nanLast / rate)),
            std::string::npos)
      << w;
  EXPECT_NE(w.find(", " + seconds(infAt / rate)), std::string::npos) << w;

  const NonFiniteSamples found = findNonFiniteSamples(bad.audio);
  EXPECT_EQ(found.count, nanCount + 1);
  EXPECT_EQ(found.runs, 2u);
  ASSERT_EQ(found.ranges.size(), 2u);
  EXPECT_DOUBLE_EQ(found.ranges[0].first, nanFirst / rate);
  EXPECT_DOUBLE_EQ(found.ranges[0].second, nanLast / rate);
  EXPECT_DOUBLE_EQ(found.ranges[1].first, infAt / rate);

  EventDetector detector(bad);
  const DetectionResult after = detector.detect(DetectionParams{});
  ASSERT_EQ(after.trials.size(), before.trials.size());
  for (std::size_t i = 0; i < after.trials.size(); ++i) {
    const TrialDetection &a = after.trials[i], &b = before.trials[i];
    EXPECT_EQ(a.actuated, b.actuated) << "trial " << i;
    if (b.actuated) {
      EXPECT_EQ(a.actuationTime, b.actuationTime) << "trial " << i;
    }
    ASSERT_EQ(a.touches.size(), b.touches.size());
    for (std::size_t k = 0; k < a.touches.size(); ++k) {
      EXPECT_EQ(a.touches[k].touched, b.touches[k].touched) << "trial " << i;
      if (b.touches[k].touched) {
        EXPECT_EQ(a.touches[k].time, b.touches[k].time) << "trial " << i;
      }
    }
    if (i != hit) {
      EXPECT_EQ(a.audioStageFramesLost + a.audioBackgroundFramesLost, 0u) << "trial " << i;
      EXPECT_EQ(cleanDetector.audioCounts(i, DetectionParams{}), detector.audioCounts(i, DetectionParams{}))
          << "trial " << i;
    }
  }
  // The burst's trial keeps its event and its time (the lost frames neither deviate nor end the run); it
  // lost exactly the frames that overlap the burst, and says so.
  const Spectrogram& S = detector.spectrogram();
  std::size_t overlapping = 0;
  for (std::size_t f = 0; f < S.frames; ++f) {
    const std::size_t a = f * static_cast<std::size_t>(S.hop), b = a + static_cast<std::size_t>(S.frameLength) - 1;
    overlapping += (a <= nanLast && b >= nanFirst) || (a <= infAt && b >= infAt) ? 1 : 0;
  }
  EXPECT_EQ(S.noEvidenceFrames, overlapping);
  EXPECT_EQ(after.trials[hit].audioStageFramesLost, S.noEvidenceFrames - 2);  // the inf's two frames are elsewhere
  ASSERT_EQ(after.warnings.size(), 1u);
  EXPECT_EQ(after.warnings[0].rfind("trial " + std::to_string(clean.trials[hit].index) + ": ", 0), 0u)
      << after.warnings[0];
}

TEST(AudioNonFinite, DescribeNamesCountsAndFirstRanges) {
  AudioSignal s;
  s.sampleRate = 1000;
  s.samples.assign(10000, 0.0f);
  for (std::size_t r = 0; r < 8; ++r) s.samples[1000 * r + 10] = std::numeric_limits<float>::quiet_NaN();
  s.samples[1011] = -std::numeric_limits<float>::infinity();
  const NonFiniteSamples f = findNonFiniteSamples(s, 3);
  EXPECT_EQ(f.count, 9u);
  EXPECT_EQ(f.nan, 8u);
  EXPECT_EQ(f.runs, 8u);
  ASSERT_EQ(f.ranges.size(), 3u);
  EXPECT_DOUBLE_EQ(f.ranges[1].first, 1.010);
  EXPECT_DOUBLE_EQ(f.ranges[1].second, 1.011);
  const std::string d = describeNonFiniteSamples(f, "audio.wav");
  EXPECT_EQ(d.rfind("audio.wav: 9 non-finite samples (8 NaN, 1 infinite) in 8 runs, at 0.0100 s, "
                    "1.0100-1.0110 s, 2.0100 s and 5 more run(s)",
                    0),
            0u)
      << d;
  EXPECT_TRUE(describeNonFiniteSamples(findNonFiniteSamples(AudioSignal{}), "x").empty());
}
