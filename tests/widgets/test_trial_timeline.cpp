// model/TrialTimeline: what the views are given, against the session, the spectrogram and the
// detector, computed here directly from the recorded samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "SimulatedDrill.h"
#include "model/Error.h"
#include "model/TrialTimeline.h"

namespace actuate {
namespace {

using testing::simulatedDrill;

std::size_t lowerTime(const std::vector<double>& t, double x) {
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), x) - t.begin());
}

bool sameTime(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The shared drill detected with other parameters, by a detector of its own (the shared one
// stays prepared with the paper's): the spectrogram once per process, the tactile tables anew.
EventDetector& spareDetector() {
  static EventDetector* detector = new EventDetector(simulatedDrill().session);
  return *detector;
}
DetectionResult detectedWith(const DetectionParams& params) {
  return spareDetector().detect(params);
}

TEST(TrialTimeline, FixtureHasActuatedAndQuietTrials) {
  const auto& d = simulatedDrill();
  ASSERT_EQ(d.session.trials.size(), 6u);
  ASSERT_TRUE(d.session.groundTruth);
  int actuated = 0;
  for (const auto& t : d.session.groundTruth->trials) actuated += t.actuated ? 1 : 0;
  EXPECT_GE(actuated, 2);
  EXPECT_LE(actuated, 4);
  EXPECT_TRUE(d.session.groundTruth->trials[testing::kShownTrial].actuated);
}

TEST(TrialTimeline, StageSpansAreTheTrialTimesAndTheDetectorsBackgroundWindows) {
  const auto& d = simulatedDrill();
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    const Trial& t = d.session.trials[ti];
    const TrialTimeline tl = buildTrialTimeline(d.session, *d.detector, d.params, d.result, ti);
    ASSERT_EQ(tl.trials.size(), 1u);
    const TimelineTrial& m = tl.current();
    EXPECT_EQ(m.trial, ti);
    EXPECT_EQ(m.index, t.index);
    ASSERT_EQ(m.stages.size(), 4u);
    EXPECT_EQ(m.stage(StageKind::Localization).start, t.localizeStart);
    EXPECT_EQ(m.stage(StageKind::Localization).end, t.localizeEnd);
    EXPECT_EQ(m.stage(StageKind::Actuation).start, t.actuateStart);
    EXPECT_EQ(m.stage(StageKind::Actuation).end, t.actuateEnd);
    EXPECT_DOUBLE_EQ(m.stage(StageKind::TactileBackground).start,
                     std::max(0.0, t.localizeStart - d.params.tactile.backgroundSeconds));
    EXPECT_EQ(m.stage(StageKind::TactileBackground).end, t.localizeStart);
    EXPECT_DOUBLE_EQ(m.stage(StageKind::AudioBackground).start,
                     t.actuateStart - d.params.audio.backgroundSeconds);
    EXPECT_EQ(m.stage(StageKind::AudioBackground).end, t.actuateStart);
    // The span holds all stages with the margin, inside the recording.
    EXPECT_GE(tl.t0, 0.0);
    EXPECT_NEAR(tl.t0, std::max(0.0, m.stage(StageKind::TactileBackground).start - 0.3), 1e-12);
    EXPECT_NEAR(tl.t1, std::min(d.session.duration(), t.actuateEnd + 0.3), 1e-12);
  }
}

TEST(TrialTimeline, CountsOneValuePerSearchedFrameMatchingADirectComputation) {
  const auto& d = simulatedDrill();
  const Spectrogram& S = d.detector->spectrogram();
  const auto bins = static_cast<std::size_t>(S.bins);
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    const Trial& t = d.session.trials[ti];
    const TrialTimeline tl = buildTrialTimeline(d.session, *d.detector, d.params, d.result, ti);
    const TimelineTrial& m = tl.current();
    EXPECT_EQ(tl.k, 86);
    EXPECT_EQ(tl.k, effectiveK(d.params.audio, S.bins));
    EXPECT_EQ(tl.sigma, d.params.audio.sigma);
    // The searched frames: centres in [actuateStart, actuateEnd).
    const std::size_t f0 = S.frameAtOrAfter(t.actuateStart), f1 = S.frameAtOrAfter(t.actuateEnd);
    ASSERT_EQ(m.counts.size(), f1 - f0);
    ASSERT_EQ(m.countTimes.size(), m.counts.size());
    ASSERT_GT(m.counts.size(), 100u);  // 1.5-2 s of 13.3 ms hops
    EXPECT_GE(m.countTimes.front(), t.actuateStart);
    EXPECT_LT(m.countTimes.back(), t.actuateEnd);
    // Background over the frames of the 0.5 s before actuateStart, population std floored, then
    // the bands at least sigma away, frame by frame (float, as the detector does).
    const std::size_t b0 = S.frameAtOrAfter(t.actuateStart - d.params.audio.backgroundSeconds);
    std::vector<float> mean(bins), sd(bins);
    for (std::size_t b = 0; b < bins; ++b) {
      double s = 0, sq = 0;
      for (std::size_t f = b0; f < f0; ++f)
        s += S.frame(f)[b], sq += double(S.frame(f)[b]) * S.frame(f)[b];
      const double n = double(f0 - b0), mu = s / n;
      mean[b] = float(mu);
      sd[b] = float(std::max(std::sqrt(std::max(0.0, sq / n - mu * mu)), d.params.audio.stdFloor));
    }
    for (std::size_t i = 0; i < m.counts.size(); ++i) {
      EXPECT_EQ(m.countTimes[i], S.frameTime(f0 + i));
      std::uint32_t count = 0;
      for (std::size_t b = 0; b < bins; ++b)
        count += std::abs((S.frame(f0 + i)[b] - mean[b]) / sd[b]) >= float(d.params.audio.sigma);
      ASSERT_EQ(m.counts[i], count) << "trial " << ti << " frame " << i;
    }
    // A detected actuation is the first of n frames in a row at or above k.
    if (m.actuated) {
      const auto first = static_cast<std::size_t>(
          std::find(m.countTimes.begin(), m.countTimes.end(), m.actuationTime) -
          m.countTimes.begin());
      ASSERT_LT(first + 5, m.counts.size());
      for (std::size_t i = first; i < first + 5; ++i) EXPECT_GE(static_cast<int>(m.counts[i]), tl.k);
      for (std::size_t i = 0; i < first; ++i) {  // and no earlier run
        bool run = true;
        for (std::size_t j = i; j < i + 5; ++j) run = run && static_cast<int>(m.counts[j]) >= tl.k;
        EXPECT_FALSE(run) << "an earlier run at frame " << i;
      }
    }
  }
}

TEST(TrialTimeline, DetectedEventsAreTheResults) {
  const auto& d = simulatedDrill();
  int actuated = 0;
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    const TrialTimeline tl = buildTrialTimeline(d.session, *d.detector, d.params, d.result, ti);
    const TimelineTrial& m = tl.current();
    const TrialDetection& td = d.result.trials[ti];
    EXPECT_EQ(m.actuated, td.actuated);
    EXPECT_TRUE(sameTime(m.actuationTime, td.actuationTime))
        << m.actuationTime << " vs " << td.actuationTime;
    EXPECT_EQ(m.actuated, !std::isnan(m.actuationTime));
    actuated += m.actuated;
    // The simulator's truth: the detected onset follows the tool's sound closely.
    const auto& gt = d.session.groundTruth->trials[ti];
    EXPECT_EQ(m.actuated, gt.actuated) << "trial " << ti;
    if (m.actuated && gt.actuationTime) {
      EXPECT_NEAR(m.actuationTime, *gt.actuationTime, 0.1);
    }
    ASSERT_EQ(m.touches.size(), d.session.arrays.size());
    for (std::size_t a = 0; a < m.touches.size(); ++a) {
      EXPECT_EQ(m.touches[a].name, d.session.arrays[a].name);
      EXPECT_EQ(m.touches[a].touched, td.touches[a].touched);
      EXPECT_TRUE(sameTime(m.touches[a].time, td.touches[a].time));
    }
  }
  EXPECT_GE(actuated, 2);
}

TEST(TrialTimeline, CarriesTheAudioRuleAndItsConfirmingWindow) {
  const auto& d = simulatedDrill();
  const Spectrogram& S = d.detector->spectrogram();
  const double hop = S.hop / S.sampleRate;
  // The paper's rule: the window is the run of n frames.
  const TrialTimeline paper = buildTrialTimeline(d.session, *d.detector, d.params, d.result, testing::kShownTrial);
  EXPECT_EQ(paper.rule, AudioRule::Paper);
  ASSERT_TRUE(paper.current().actuated);
  EXPECT_NEAR(paper.current().actuationEndTime - paper.current().actuationTime, (d.params.audio.n - 1) * hop, 1e-9);
  // The transient rule, 2 of 4: the window the detection reports, and the rule's numbers.
  DetectionParams params = d.params;
  params.audioRule = AudioRule::Transient;
  params.transient = {2, 4};
  const DetectionResult result = d.detector->detect(params);
  const TrialTimeline tl = buildTrialTimeline(d.session, *d.detector, params, result, testing::kShownTrial);
  EXPECT_EQ(tl.rule, AudioRule::Transient);
  EXPECT_EQ(tl.transientN, 2);
  EXPECT_EQ(tl.transientM, 4);
  const TrialDetection& td = result.trials[testing::kShownTrial];
  ASSERT_TRUE(td.actuated);
  EXPECT_TRUE(sameTime(tl.current().actuationEndTime, td.actuationEndTime));
  EXPECT_GE(td.actuationEndTime - td.actuationTime, hop - 1e-9);
  EXPECT_LE(td.actuationEndTime - td.actuationTime, 3 * hop + 1e-9);
  // A trial without an event has no window.
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    if (result.trials[ti].actuated) continue;
    EXPECT_TRUE(std::isnan(
        buildTrialTimeline(d.session, *d.detector, params, result, ti).current().actuationEndTime));
  }
}

TEST(TrialTimeline, TrialSpectrogramIsEveryFrameOfTheSpan) {
  const auto& d = simulatedDrill();
  const Spectrogram& S = d.detector->spectrogram();
  const TrialTimeline tl =
      buildTrialTimeline(d.session, *d.detector, d.params, d.result, testing::kShownTrial);
  const TimelineSpectrogram& s = tl.spectrogram;
  EXPECT_EQ(s.framesPerColumn, 1u);
  EXPECT_EQ(s.bins, S.bins);
  ASSERT_EQ(s.columns, s.frames);
  ASSERT_GT(s.columns, 0u);
  EXPECT_GE(s.times.front(), tl.t0);
  EXPECT_LE(s.times.back(), tl.t1);
  EXPECT_LT(S.frameTime(s.firstFrame - 1), tl.t0);         // no frame left out before
  EXPECT_GT(S.frameTime(s.firstFrame + s.frames), tl.t1);  // ... nor after
  EXPECT_NEAR(s.columnSeconds, S.hop / S.sampleRate, 1e-12);
  for (std::size_t c = 0; c < s.columns; c += 37) {
    EXPECT_EQ(s.times[c], S.frameTime(s.firstFrame + c));
    for (int b = 0; b < S.bins; b += 17) EXPECT_EQ(s.value(c, b), S.frame(s.firstFrame + c)[b]);
  }
  ASSERT_EQ(s.binEdgesHz.size(), static_cast<std::size_t>(S.bins) + 1);
  EXPECT_EQ(s.binEdgesHz.front(), 0.0);
  EXPECT_DOUBLE_EQ(s.binEdgesHz.back(), S.sampleRate / 2);
  EXPECT_DOUBLE_EQ(s.binEdgesHz[1], S.sampleRate / 2 / S.bins);
}

TEST(TrialTimeline, WholeSessionHasEveryTrialAndDecimatesByTheMaximum) {
  const auto& d = simulatedDrill();
  const Spectrogram& S = d.detector->spectrogram();
  const auto t0 = std::chrono::steady_clock::now();
  const TrialTimeline whole =
      buildTrialTimeline(d.session, *d.detector, d.params, d.result, 2, true);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[ figures  ] whole-session timeline of %.0f s (%zu frames -> %zu columns): %.1f ms\n",
      d.session.duration(), whole.spectrogram.frames, whole.spectrogram.columns, seconds * 1e3);
  EXPECT_TRUE(whole.wholeSession);
  EXPECT_EQ(whole.t0, 0.0);
  EXPECT_EQ(whole.t1, d.session.duration());
  EXPECT_EQ(whole.trial, 2u);
  EXPECT_EQ(whole.current().trial, 2u);
  ASSERT_EQ(whole.trials.size(), d.session.trials.size());
  for (std::size_t ti = 0; ti < whole.trials.size(); ++ti) {
    EXPECT_EQ(whole.trials[ti].trial, ti);
    EXPECT_EQ(whole.trials[ti].stage(StageKind::Actuation).start,
              d.session.trials[ti].actuateStart);
  }
  EXPECT_EQ(whole.spectrogram.frames, S.frames);  // the whole recording
  EXPECT_LE(whole.spectrogram.columns, 4000u);

  TimelineOptions few;
  few.maxColumns = 500;
  const TrialTimeline small =
      buildTrialTimeline(d.session, *d.detector, d.params, d.result, 0, true, few);
  const TimelineSpectrogram& s = small.spectrogram;
  ASSERT_EQ(s.frames, S.frames);
  EXPECT_EQ(s.framesPerColumn, (S.frames + 499) / 500);
  EXPECT_LE(s.columns, 500u);
  EXPECT_EQ(s.columns, (S.frames + s.framesPerColumn - 1) / s.framesPerColumn);
  EXPECT_NEAR(s.columnSeconds, s.framesPerColumn * S.hop / S.sampleRate, 1e-12);
  for (std::size_t c = 0; c < s.columns; c += 41) {
    const std::size_t a = c * s.framesPerColumn, b = std::min(S.frames, a + s.framesPerColumn);
    EXPECT_DOUBLE_EQ(s.times[c], 0.5 * (S.frameTime(a) + S.frameTime(b - 1)));
    for (int bin = 0; bin < S.bins; bin += 23) {
      float mx = -1e30f;
      for (std::size_t f = a; f < b; ++f) mx = std::max(mx, S.frame(f)[bin]);
      EXPECT_EQ(s.value(c, bin), mx);
    }
  }
}

TEST(TrialTimeline, ErrorsNameTheProblem) {
  const auto& d = simulatedDrill();
  const std::size_t n = d.session.trials.size();
  EXPECT_THROW(buildTrialTimeline(d.session, *d.detector, d.params, d.result, n), Error);
  EXPECT_THROW(tactileFrameAt(d.session, d.result, n, 1.0), Error);
  try {
    tactileFrameAt(d.session, d.result, 99, 1.0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos) << e.what();
  }
  EventDetector unprepared(d.session);
  EXPECT_THROW(buildTrialTimeline(d.session, unprepared, d.params, d.result, 0), Error);
  DetectionResult wrong = d.result;
  wrong.trials.pop_back();
  EXPECT_THROW(buildTrialTimeline(d.session, *d.detector, d.params, wrong, 0), Error);
  EXPECT_THROW(tactileFrameAt(d.session, wrong, 0, 1.0), Error);
  // A detection without backgrounds (as read back from events.csv) is refused, not read past.
  DetectionResult bare = d.result;
  for (auto& t : bare.trials) t.tactileBackgrounds.clear();
  EXPECT_THROW(tactileFrameAt(d.session, bare, 0, 1.0), Error);
}

// Mean and std of a column over rows [b0, b1), two-pass in double: an independent computation.
void columnStats(const TactileData& D, int column, std::size_t b0, std::size_t b1, double& mean,
                 double& sd) {
  double s = 0;
  for (std::size_t r = b0; r < b1; ++r) s += D.value(r, column);
  mean = s / double(b1 - b0);
  double v = 0;
  for (std::size_t r = b0; r < b1; ++r)
    v += (D.value(r, column) - mean) * (D.value(r, column) - mean);
  sd = std::sqrt(v / double(b1 - b0));
}

TEST(TactileFrame, BackgroundIsTheMeanAndFlooredStdOverTheDetectorsWindow) {
  const auto& d = simulatedDrill();
  const TactileData& D = d.session.tactile;
  for (double floor : {1.0, 4.0}) {
    DetectionParams params = d.params;
    params.tactile.stdFloor = floor;
    const DetectionResult detection = detectedWith(params);
    for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
      const Trial& t = d.session.trials[ti];
      const TactileFrame f = tactileFrameAt(d.session, detection, ti, t.localizeStart + 0.5);
      const std::size_t b0 = lowerTime(D.times, t.localizeStart - 1.0),
                        b1 = lowerTime(D.times, t.localizeStart);
      ASSERT_EQ(f.backgroundBegin, b0);
      ASSERT_EQ(f.backgroundEnd, b1);
      ASSERT_GE(b1 - b0, 95u);  // about 1 s at 100 Hz
      ASSERT_EQ(f.arrays.size(), d.session.arrays.size());
      int floored = 0;
      for (std::size_t a = 0; a < f.arrays.size(); ++a) {
        const TactileArrayFrame& af = f.arrays[a];
        ASSERT_EQ(af.cellCount(), 24);
        EXPECT_EQ(af.name, d.session.arrays[a].name);
        const int offset = d.session.columnOffset(static_cast<int>(a));
        for (int c = 0; c < 24; ++c) {
          double mean, sd;
          columnStats(D, offset + c, b0, b1, mean, sd);
          EXPECT_NEAR(af.mean[static_cast<std::size_t>(c)], mean, 1e-3);
          EXPECT_NEAR(af.stddev[static_cast<std::size_t>(c)], std::max(sd, floor), 1e-3);
          floored += sd < floor;
        }
      }
      // With the simulator's noise of 3 units, a floor of 4 takes most cells and 1 none.
      if (floor == 1.0) {
        EXPECT_EQ(floored, 0);
      }
      if (floor == 4.0) {
        EXPECT_GT(floored, 48);
      }
    }
  }
}

TEST(TactileFrame, RawValuesAreTheNearestSampleAndZScoresFollow) {
  const auto& d = simulatedDrill();
  const TactileData& D = d.session.tactile;
  const Trial& t = d.session.trials[testing::kShownTrial];
  for (double time :
       {t.localizeStart - 0.3337, t.localizeStart + 1.2041, t.actuateStart + 0.5, -5.0, 1e6}) {
    const TactileFrame f = tactileFrameAt(d.session, d.result, testing::kShownTrial, time);
    ASSERT_TRUE(f.hasSample);
    // Nearest: no other sample is closer.
    for (std::size_t s : {f.sample - 1, f.sample + 1})
      if (s < D.times.size()) {
        EXPECT_LE(std::abs(f.sampleTime - time), std::abs(D.times[s] - time));
      }
    EXPECT_EQ(f.sampleTime, D.times[f.sample]);
    for (std::size_t a = 0; a < f.arrays.size(); ++a) {
      const auto& af = f.arrays[a];
      int count = 0;
      for (int c = 0; c < 24; ++c) {
        const auto uc = static_cast<std::size_t>(c);
        EXPECT_EQ(af.raw[uc], D.value(f.sample, d.session.columnOffset(int(a)) + c));
        EXPECT_NEAR(af.z[uc], (af.raw[uc] - af.mean[uc]) / af.stddev[uc], 1e-4);
        EXPECT_EQ(af.deviating[uc] != 0, std::abs(af.z[uc]) >= 2.5f);
        count += af.deviating[uc];
      }
      EXPECT_EQ(af.deviatingCount, count);
      EXPECT_EQ(af.k, 8);
    }
  }
  // One-sided: only readings above the background count.
  DetectionParams one = d.params;
  one.tactile.twoSided = false;
  const TactileFrame f =
      tactileFrameAt(d.session, detectedWith(one), testing::kShownTrial, t.actuateStart + 0.5);
  EXPECT_FALSE(f.twoSided);
  for (const auto& af : f.arrays)
    for (std::size_t c = 0; c < 24; ++c) EXPECT_EQ(af.deviating[c] != 0, af.z[c] >= 2.5f);
}

TEST(TactileFrame, PressedCellsDeviateAtTheTouchAndNotInTheBackground) {
  const auto& d = simulatedDrill();
  const auto& gt = *d.session.groundTruth;
  const TactileData& D = d.session.tactile;
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    const Trial& t = d.session.trials[ti];
    const auto& truth = gt.trials[ti];
    ASSERT_TRUE(truth.touchTime);
    ASSERT_FALSE(truth.touched.empty());
    // 0.1 s after the pads reach the object (the pressure rises over 30-60 ms).
    const double touchedAt = *truth.touchTime + 0.1;
    ASSERT_LT(touchedAt, t.localizeEnd);
    const TactileFrame at = tactileFrameAt(d.session, d.result, ti, touchedAt);
    for (const auto& name : truth.touched) {
      const int a = d.session.arrayIndex(name);
      ASSERT_GE(a, 0);
      const auto& af = at.arrays[static_cast<std::size_t>(a)];
      EXPECT_GE(af.deviatingCount, af.k) << "trial " << ti << " " << name;
      EXPECT_TRUE(af.touched) << "trial " << ti << " " << name;
      EXPECT_LE(af.touchTime, touchedAt);
      EXPECT_GE(af.touchTime, *truth.touchTime - 0.02);
    }
    // Every background sample: fewer than k cells of any array deviate, and no touch yet.
    for (std::size_t s = at.backgroundBegin; s < at.backgroundEnd; ++s) {
      const TactileFrame bg = tactileFrameAt(d.session, d.result, ti, D.times[s]);
      ASSERT_EQ(bg.sample, s);
      for (const auto& af : bg.arrays) {
        EXPECT_LT(af.deviatingCount, af.k) << "trial " << ti << " " << af.name << " sample " << s;
        EXPECT_FALSE(af.touched);
      }
    }
  }
}

TEST(TactileFrame, TouchTimesAreTheDetectors) {
  const auto& d = simulatedDrill();
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    const Trial& t = d.session.trials[ti];
    const TactileFrame before = tactileFrameAt(d.session, d.result, ti, t.localizeStart);
    const TactileFrame after = tactileFrameAt(d.session, d.result, ti, t.actuateEnd);
    for (std::size_t a = 0; a < before.arrays.size(); ++a) {
      const ArrayTouch& touch = d.result.trials[ti].touches[a];
      EXPECT_TRUE(sameTime(after.arrays[a].touchTime, touch.time))
          << "trial " << ti << " array " << a;
      EXPECT_FALSE(before.arrays[a].touched);
      EXPECT_EQ(after.arrays[a].touched, touch.touched);
    }
  }
}

// The heatmap shows the detection it sits beside. The window used to pass the document's current
// parameters and tactileFrameAt recomputed a background from them, so after an edit whose
// re-detection was pending, failed or cancelled, its z-scores and deviating cells were not the
// detector's. Here the detection's std floor, one-sidedness, window, sigma and n differ from the
// paper's (the parameters the shared drill was detected with, which stand for the current ones):
// at every localization sample the z-scores, thresholded at several levels, give exactly the
// detector's own per-sample counts (its sorted tables, read through tactileCounts), and at each
// touch the deviating cells and their z-scores are the touch's cells and weights (n = 1: the
// weights are that sample's deviations).
TEST(TactileFrame, ZScoresAndDeviatingCellsAreTheDetectors) {
  const auto& d = simulatedDrill();
  const TactileData& D = d.session.tactile;
  DetectionParams made = d.params;
  made.tactile.stdFloor = 4.0;  // most cells floored (the simulator's noise is 3 units)
  made.tactile.twoSided = false;
  made.tactile.backgroundSeconds = 0.6;
  made.tactile.sigma = 2.0;
  made.tactile.n = 1;
  EventDetector& detector = spareDetector();
  const DetectionResult detection = detector.detect(made);
  const std::vector<double> thresholds = {-2.0, 0.0, 1.0, 2.0, 3.5, 6.0, 12.0};
  std::size_t samples = 0, disagree = 0;
  int touches = 0;
  for (std::size_t ti = 0; ti < d.session.trials.size(); ++ti) {
    const Trial& t = d.session.trials[ti];
    const std::size_t first = lowerTime(D.times, t.localizeStart);
    const std::size_t last = lowerTime(D.times, t.localizeEnd);
    // counts[j][a]: the detector's deviating cells per localization sample at thresholds[j].
    std::vector<std::vector<std::vector<std::uint32_t>>> counts(thresholds.size());
    for (std::size_t j = 0; j < thresholds.size(); ++j)
      for (std::size_t a = 0; a < d.session.arrays.size(); ++a) {
        DetectionParams at = made;
        at.tactile.sigma = thresholds[j];
        counts[j].push_back(detector.tactileCounts(ti, a, at));
        ASSERT_EQ(counts[j][a].size(), last - first);
      }
    for (std::size_t s = first; s < last; ++s) {
      const TactileFrame f = tactileFrameAt(d.session, detection, ti, D.times[s]);
      ASSERT_EQ(f.sample, s);
      EXPECT_EQ(f.backgroundBegin, lowerTime(D.times, t.localizeStart - 0.6));
      EXPECT_EQ(f.backgroundEnd, first);
      EXPECT_FALSE(f.twoSided);
      EXPECT_EQ(f.sigma, 2.0);
      EXPECT_EQ(f.n, 1);
      // What the old recompute from the paper's parameters showed at this sample.
      const TactileFrame paper = tactileFrameAt(d.session, d.result, ti, D.times[s]);
      ++samples;
      for (std::size_t a = 0; a < f.arrays.size(); ++a) {
        const TactileArrayFrame& af = f.arrays[a];
        for (std::size_t j = 0; j < thresholds.size(); ++j) {
          std::uint32_t above = 0;
          for (float z : af.z) above += z >= static_cast<float>(thresholds[j]);
          ASSERT_EQ(above, counts[j][a][s - first])
              << "trial " << ti << " array " << a << " sample " << s << " threshold "
              << thresholds[j];
        }
        ASSERT_EQ(af.deviatingCount, counts[3][a][s - first]);  // thresholds[3] is sigma
        int deviating = 0;
        for (std::size_t c = 0; c < af.z.size(); ++c) {
          EXPECT_EQ(af.deviating[c] != 0, af.z[c] >= 2.0f);
          deviating += af.deviating[c];
        }
        EXPECT_EQ(deviating, af.deviatingCount);
        disagree += paper.arrays[a].deviatingCount != af.deviatingCount;
      }
    }
    // At each touch: the touch's cells deviate, no other, with z equal to its weights.
    for (std::size_t a = 0; a < d.session.arrays.size(); ++a) {
      const ArrayTouch& touch = detection.trials[ti].touches[a];
      if (!touch.touched) continue;
      ++touches;
      const TactileArrayFrame af = tactileFrameAt(d.session, detection, ti, touch.time).arrays[a];
      EXPECT_TRUE(af.touched);
      EXPECT_EQ(af.touchTime, touch.time);
      std::vector<int> cells;
      for (std::size_t c = 0; c < af.deviating.size(); ++c)
        if (af.deviating[c]) cells.push_back(static_cast<int>(c));
      EXPECT_EQ(cells, touch.cells) << "trial " << ti << " array " << a;
      for (std::size_t i = 0; i < touch.cells.size() && i < touch.cellWeights.size(); ++i)
        EXPECT_EQ(af.z[static_cast<std::size_t>(touch.cells[i])], touch.cellWeights[i]);
    }
  }
  EXPECT_GT(samples, 500u);
  EXPECT_GE(touches, 6);
  // The case matters: a background from the current parameters disagrees at many samples.
  EXPECT_GT(disagree, samples / 10) << disagree << " of " << samples * d.session.arrays.size();
}

}  // namespace
}  // namespace actuate
