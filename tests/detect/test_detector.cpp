#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>

#include "SyntheticSession.h"
#include "model/EventDetector.h"

using namespace actuate;
using namespace actuate::testing;

namespace {

constexpr int H = kExactHop;

DetectionParams exactParams() {
  DetectionParams p;
  p.spectrogram.frameSeconds = kExactFrame / kExactRate;
  p.spectrogram.hopSeconds = H / kExactRate;
  p.spectrogram.window = WindowKind::Rectangular;
  return p;
}

// A burst of all bands that overlaps exactly `frames` frames, starting with frame f0: each
// boundary sits half a hop inside or outside a frame, so no frame overlaps it by a sliver.
void addBurst(Session& s, std::size_t f0, int frames) {
  const std::size_t begin = (f0 + 2) * H - H / 2;
  const std::size_t end = (f0 + frames - 1) * H + H / 2;
  raiseBands(s, bandRange(1, 254), 20.0, begin, end);
}

}  // namespace

TEST(AudioDetector, BurstIsAnEventExactlyFromNFrames) {
  const std::size_t f0 = 230;  // frame centre at 2.31 s, inside the actuation stage
  for (int frames : {3, 4, 5, 6, 9}) {
    Session s = oneTrial();
    addBurst(s, f0, frames);
    EventDetector detector(s);
    const DetectionResult r = detector.detect(exactParams());
    ASSERT_EQ(r.trials.size(), 1u);
    const TrialDetection& t = r.trials[0];
    EXPECT_EQ(t.actuated, frames >= 5) << frames << " frames";
    if (frames >= 5) {
      EXPECT_NEAR(t.actuationTime, detector.spectrogram().frameTime(f0), 1e-9);
    }
    // The per-frame counts show exactly `frames` frames over the k line.
    int over = 0;
    for (auto c : detector.audioCounts(0, exactParams())) over += static_cast<int>(c) >= r.audioK ? 1 : 0;
    EXPECT_EQ(over, frames);
  }
}

TEST(AudioDetector, NIsAdjustable) {
  Session s = oneTrial();
  addBurst(s, 230, 4);
  EventDetector detector(s);
  DetectionParams p = exactParams();
  EXPECT_FALSE(detector.detect(p).trials[0].actuated);
  p.audio.n = 4;
  EXPECT_TRUE(detector.detect(p).trials[0].actuated);
}

// The detector with its sorted rows (the workbench's) and with each row's k-th deviation only
// (actuate-cli's, EventDetectorOptions::keepSortedRows): the boundaries below hold for both.
EventDetectorOptions withSortedRows(bool keep) {
  EventDetectorOptions o;
  o.keepSortedRows = keep;
  return o;
}

TEST(AudioDetector, KBoundary) {
  for (const bool keep : {true, false})
  for (int raised : {85, 86, 87}) {
    Session s = oneTrial();
    raiseBands(s, bandRange(20, raised), 10.0, static_cast<std::size_t>(2.5 * kExactRate),
               static_cast<std::size_t>(3.0 * kExactRate));
    EventDetector detector(s, withSortedRows(keep));
    const DetectionResult r = detector.detect(exactParams());
    EXPECT_EQ(r.audioK, 86);  // ceil(256 / 3), the paper's 86
    EXPECT_EQ(r.trials[0].actuated, raised >= 86) << raised << " bands, sorted rows " << keep;
    if (raised >= 86) {
      EXPECT_NEAR(r.trials[0].actuationTime, 2.5, 2.0 * H / kExactRate);
    }
  }
}

TEST(AudioDetector, SigmaBoundary) {
  // The background is identical in every frame, so each band's std is the floor (1 dB here);
  // bands raised by 3 dB deviate by exactly 3 sigma.
  Session s = oneTrial();
  raiseBands(s, bandRange(10, 120), 3.0, static_cast<std::size_t>(2.5 * kExactRate),
             static_cast<std::size_t>(3.0 * kExactRate));
  for (const bool keep : {true, false}) {
    EventDetector detector(s, withSortedRows(keep));
    DetectionParams p = exactParams();
    p.audio.stdFloor = 1.0;
    p.audio.sigma = 2.9;
    EXPECT_TRUE(detector.detect(p).trials[0].actuated) << keep;
    p.audio.sigma = 3.1;
    EXPECT_FALSE(detector.detect(p).trials[0].actuated) << keep;
    // 120 bands raised: k = 120 still sees them, k = 121 does not (a k change, same tables
    // with sorted rows, new ones without).
    p.audio.sigma = 2.9;
    p.audio.k = 120;
    EXPECT_TRUE(detector.detect(p).trials[0].actuated) << keep;
    p.audio.k = 121;
    EXPECT_FALSE(detector.detect(p).trials[0].actuated) << keep;
    p.audio.k = 0;
    // One-sided: a drop in level is no event, a rise is.
    p.audio.sigma = 2.5;
    p.audio.twoSided = false;
    EXPECT_TRUE(detector.detect(p).trials[0].actuated) << keep;
  }
}

TEST(AudioDetector, OneSidedIgnoresQuieterFrames) {
  Session s = oneTrial();
  // Cancel the background in 150 bands (a 60 dB drop) for half a second.
  raiseBands(s, bandRange(50, 150), -200.0, static_cast<std::size_t>(2.5 * kExactRate),
             static_cast<std::size_t>(3.0 * kExactRate));
  EventDetector detector(s);
  DetectionParams p = exactParams();
  EXPECT_TRUE(detector.detect(p).trials[0].actuated);
  p.audio.twoSided = false;
  EXPECT_FALSE(detector.detect(p).trials[0].actuated);
}

TEST(AudioDetector, ThresholdChangesReuseThePrecomputation) {
  Session s = oneTrial();
  addBurst(s, 230, 6);
  EventDetector detector(s);
  DetectionParams p = exactParams();
  detector.detect(p);
  p.audio.sigma = 3.5;
  p.audio.k = 100;
  p.audio.n = 3;
  p.tactile.sigma = 4;
  p.tactile.k = 3;
  detector.detect(p);
  EXPECT_EQ(detector.counters().spectrograms, 1);
  EXPECT_EQ(detector.counters().audioTables, 1);
  EXPECT_EQ(detector.counters().tactileTables, 1);
  p.audio.backgroundSeconds = 0.3;  // the audio background only
  detector.detect(p);
  EXPECT_EQ(detector.counters().spectrograms, 1);
  EXPECT_EQ(detector.counters().audioTables, 2);
  EXPECT_EQ(detector.counters().tactileTables, 1);
  p.spectrogram.bins = 128;
  detector.detect(p);
  EXPECT_EQ(detector.counters().spectrograms, 2);
}

TEST(AudioDetector, SilenceAndConstantChannelsGiveNoEventAndNoNaN) {
  Session s = oneTrial();
  std::fill(s.audio.samples.begin(), s.audio.samples.end(), 0.0f);
  EventDetector detector(s);
  const DetectionResult r = detector.detect(exactParams());
  EXPECT_FALSE(r.trials[0].actuated);
  const auto counts = detector.audioCounts(0, exactParams());
  EXPECT_FALSE(counts.empty());
  for (auto c : counts) EXPECT_EQ(c, 0);
  for (auto c : detector.tactileCounts(0, 0, exactParams())) EXPECT_EQ(c, 0);
  for (const auto& t : r.trials[0].touches) EXPECT_FALSE(t.touched);
  // f3 touched nothing: no A point (issue 15); the old point at its centre, when asked, is finite.
  EXPECT_TRUE(r.clouds.negative.empty());
  EXPECT_TRUE(r.clouds.positive.empty());
  DetectionParams withCentre = exactParams();
  withCentre.actuationPointWithoutTouch = true;
  const DetectionResult old = detector.detect(withCentre);
  ASSERT_EQ(old.clouds.negative.size(), 1u);
  EXPECT_TRUE(old.clouds.negative[0].position.allFinite());
}

TEST(AudioDetector, BackgroundWindowCutShort) {
  // Actuation at 0.2 s leaves 0.2 s of the 0.5 s audio background; detection still works from
  // what there is, and the trial is flagged.
  Session s = exactSession(3.0, {{0, 0.05, 0.2, 0.2, 2.0}});
  addBurst(s, 100, 8);
  EventDetector detector(s);
  const DetectionResult r = detector.detect(exactParams());
  EXPECT_TRUE(r.trials[0].backgroundShort);
  EXPECT_TRUE(r.trials[0].actuated);
  // A stage that starts before the first frame has no background at all: no event, flagged.
  Session none = exactSession(3.0, {{0, 0.001, 0.002, 0.005, 2.0}});
  addBurst(none, 100, 8);
  EventDetector d2(none);
  const DetectionResult r2 = d2.detect(exactParams());
  EXPECT_TRUE(r2.trials[0].backgroundShort);
  EXPECT_FALSE(r2.trials[0].actuated);
}

namespace {
// Raises `cells` of array 0 by `amount` for tactile samples [first, first + count).
void pressCells(Session& s, const std::vector<int>& cells, float amount, std::size_t first,
                std::size_t count) {
  for (std::size_t i = first; i < first + count; ++i)
    for (int c : cells) s.tactile.values[i * 24 + static_cast<std::size_t>(c)] += amount;
}
}  // namespace

TEST(TactileDetector, KAndNBoundaries) {
  // Localization [1, 2) s = samples 100..199. Constant cells: the std is the floor (1.0), so
  // +10 is 10 sigma.
  struct Case {
    int cells;
    std::size_t samples;
    bool touch;
  };
  for (const bool keep : {true, false})
  for (const Case& c : {Case{8, 5, true}, Case{7, 5, false}, Case{8, 4, false}, Case{24, 30, true}}) {
    Session s = oneTrial();
    std::vector<int> cells(static_cast<std::size_t>(c.cells));
    std::iota(cells.begin(), cells.end(), 0);
    pressCells(s, cells, 10.0f, 150, c.samples);
    EventDetector detector(s, withSortedRows(keep));
    const DetectionResult r = detector.detect(exactParams());
    const ArrayTouch& t = r.trials[0].touches[0];
    EXPECT_EQ(t.touched, c.touch) << c.cells << " cells, " << c.samples << " samples, sorted rows " << keep;
    if (c.touch) {
      EXPECT_NEAR(t.time, 1.50, 1e-9);
      if (keep) {  // Localization starts at sample 100; the pressed samples count exactly c.cells.
        const auto counts = detector.tactileCounts(0, 0, exactParams());
        EXPECT_EQ(counts[49], 0);
        EXPECT_EQ(counts[50], c.cells);
      }
      EXPECT_EQ(t.cells.size(), static_cast<std::size_t>(c.cells));
      ASSERT_EQ(r.clouds.tactile.size(), 1u);
      EXPECT_EQ(r.clouds.tactile[0].trial, 0);
      EXPECT_EQ(r.clouds.tactile[0].array, 0);
    } else {
      EXPECT_TRUE(r.clouds.tactile.empty());
    }
    // k = the cells pressed still touches, one more does not (24 of 24 has no more).
    if (c.touch && c.cells < 24) {
      DetectionParams p = exactParams();
      p.tactile.k = c.cells + 1;
      EXPECT_FALSE(detector.detect(p).trials[0].touches[0].touched) << c.cells << " cells, k + 1, " << keep;
      p.tactile.k = c.cells;
      EXPECT_TRUE(detector.detect(p).trials[0].touches[0].touched) << c.cells << " cells, k = cells, " << keep;
    }
  }
}

TEST(TactileDetector, CentroidIsWeightedAndMappedByThePose) {
  Session s = oneTrial();
  // Cells 7..10 and 13..16 of a 4x6 array (rows 1-2, cols 1-4), plus cell 8 pressed harder.
  const std::vector<int> cells = {7, 8, 9, 10, 13, 14, 15, 16};
  pressCells(s, cells, 10.0f, 150, 40);
  pressCells(s, {8}, 10.0f, 150, 40);
  EventDetector detector(s);
  const DetectionResult r = detector.detect(exactParams());
  const ArrayTouch& t = r.trials[0].touches[0];
  ASSERT_TRUE(t.touched);
  const TactileArrayLayout& layout = s.arrays[0];
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  double total = 0;
  for (int c : cells) {
    const double w = c == 8 ? 20.0 : 10.0;
    expected += w * layout.cellCentre(c);
    total += w;
  }
  expected /= total;
  EXPECT_LT((t.centroidLocal - expected).norm(), 1e-6);
  const Pose pose = s.poses.at("f3").at(t.time);
  EXPECT_LT((r.clouds.tactile[0].position - pose.apply(expected)).norm(), 1e-6);
  // A+/A-: the actuation array's contact at actuate_start (still pressed at 2.0 s? no: released
  // at 1.9 s), so its touch centroid is used; no audio event, so the point goes to A-.
  ASSERT_EQ(r.clouds.negative.size(), 1u);
  EXPECT_LT((r.clouds.negative[0].position - pose.apply(expected)).norm(), 1e-6);

  DetectionParams dense = exactParams();
  dense.densePerCell = true;
  EXPECT_EQ(detector.detect(dense).clouds.tactile.size(), cells.size());
}

TEST(TactileDetector, UntouchedActuationArrayGivesNoPointOrItsCentreWhenAsked) {
  Session s = oneTrial();
  addBurst(s, 230, 6);
  EventDetector detector(s);
  // By default (issue 15) a trial whose actuation array touched nothing gives no A point.
  const DetectionResult none = detector.detect(exactParams());
  EXPECT_TRUE(none.trials[0].actuated);
  EXPECT_TRUE(none.clouds.positive.empty());
  EXPECT_TRUE(none.clouds.negative.empty());
  DetectionParams params = exactParams();
  params.actuationPointWithoutTouch = true;
  const DetectionResult r = detector.detect(params);
  ASSERT_EQ(r.clouds.positive.size(), 1u);
  EXPECT_TRUE(r.clouds.negative.empty());
  const Pose pose = s.poses.at("f3").at(2.0);
  EXPECT_LT((r.clouds.positive[0].position - pose.position).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(r.clouds.positive[0].time, 2.0);
}

// --- Frames without evidence: non-finite audio samples (docs/detection.md) ---

namespace {
// Sets sample `i` to `v` (NaN or infinity). With the exact set-up (rectangular window, frames of
// two hops), a sample in [f*H + H, f*H + 2H) lies in frames f and f + 1 only.
void poison(Session& s, std::size_t i, float v) { s.audio.samples[i] = v; }
std::size_t inFramesFrom(std::size_t f) { return f * H + H + H / 2; }  // in frames f, f + 1
}  // namespace

TEST(AudioDetector, NonFiniteFramesNeitherDeviateNorEndARun) {
  // A burst over frames 230..236 (7 frames); a NaN sample takes frames 233 and 234 away. The
  // five frames with evidence that deviate (230-232, 235, 236) are consecutive once the lost
  // frames are left out, so the run of n = 5 holds, timed at frame 230. (A lost frame that
  // ended the run would leave runs of 3 and 2: no event; one that deviated would make 7.)
  const std::size_t f0 = 230;
  Session s = oneTrial();
  addBurst(s, f0, 7);
  poison(s, inFramesFrom(233), std::numeric_limits<float>::quiet_NaN());
  EventDetector detector(s);
  const DetectionResult r = detector.detect(exactParams());
  const TrialDetection& t = r.trials[0];
  EXPECT_TRUE(t.actuated);
  EXPECT_NEAR(t.actuationTime, detector.spectrogram().frameTime(f0), 1e-9);
  EXPECT_EQ(t.audioStageFramesLost, 2u);
  EXPECT_EQ(t.audioBackgroundFramesLost, 0u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("trial 0: 2 of 200 actuation-stage frames"), std::string::npos)
      << r.warnings[0];
  // The lost frames count no deviating band; the rest as on a clean signal.
  const auto counts = detector.audioCounts(0, exactParams());
  const std::size_t first = t.firstFrame;
  ASSERT_GT(counts.size(), f0 + 7 - first);
  for (std::size_t f = f0; f < f0 + 7; ++f) {
    if (f == 233 || f == 234)
      EXPECT_EQ(counts[f - first], 0u) << "frame " << f;
    else
      EXPECT_GE(static_cast<int>(counts[f - first]), r.audioK) << "frame " << f;
  }
  // n = 6 needs six frames with evidence: there are five.
  DetectionParams six = exactParams();
  six.audio.n = 6;
  EXPECT_FALSE(detector.detect(six).trials[0].actuated);
}

TEST(AudioDetector, NonFiniteFramesFakeNoEvent) {
  // Half a second of NaN and infinities in the actuation stage, nothing else: no event (had the
  // lost frames deviated, 38 of them in a row would be one).
  Session s = oneTrial();
  const auto a = static_cast<std::size_t>(2.5 * kExactRate), b = static_cast<std::size_t>(3.0 * kExactRate);
  for (std::size_t i = a; i < b; ++i)
    poison(s, i, i % 3 == 0 ? std::numeric_limits<float>::infinity()
                            : i % 3 == 1 ? -std::numeric_limits<float>::infinity()
                                         : std::numeric_limits<float>::quiet_NaN());
  EventDetector detector(s);
  const DetectionResult r = detector.detect(exactParams());
  EXPECT_FALSE(r.trials[0].actuated);
  EXPECT_GT(r.trials[0].audioStageFramesLost, 30u);
  EXPECT_EQ(r.warnings.size(), 1u);
  for (auto c : detector.audioCounts(0, exactParams())) EXPECT_EQ(c, 0u);
}

TEST(AudioDetector, NonFiniteBackgroundFramesAreLeftOutOfTheBackground) {
  // A NaN and an infinity in the audio background window [1.5, 2.0) s: the background is made of
  // the other frames, so the burst is found exactly as on the clean signal, and a trial without
  // a burst stays quiet. (With the lost frames in the mean, every band's mean is NaN: no frame
  // deviates at all.)
  for (bool burst : {true, false}) {
    Session clean = oneTrial();
    if (burst) addBurst(clean, 230, 6);
    Session s = clean;
    poison(s, inFramesFrom(160), std::numeric_limits<float>::quiet_NaN());
    poison(s, inFramesFrom(180), std::numeric_limits<float>::infinity());
    EventDetector dc(clean), d(s);
    const TrialDetection tc = dc.detect(exactParams()).trials[0];
    const DetectionResult r = d.detect(exactParams());
    const TrialDetection& t = r.trials[0];
    EXPECT_EQ(t.actuated, burst);
    EXPECT_EQ(t.actuated, tc.actuated);
    if (burst) {
      EXPECT_EQ(t.actuationTime, tc.actuationTime);
    }
    EXPECT_EQ(t.audioBackgroundFramesLost, 4u);
    EXPECT_EQ(t.audioStageFramesLost, 0u);
    // 46 of the window's 50 frames are left: short by more than a hop, so flagged.
    EXPECT_TRUE(t.backgroundShort);
    EXPECT_FALSE(tc.backgroundShort);
    EXPECT_EQ(d.audioCounts(0, exactParams()), dc.audioCounts(0, exactParams()));
  }
}

TEST(AudioDetector, ABackgroundWithoutEvidenceDetectsNothing) {
  Session s = oneTrial();
  addBurst(s, 230, 8);
  for (std::size_t i = static_cast<std::size_t>(1.4 * kExactRate); i < 2 * kExactRate; ++i)
    poison(s, i, std::numeric_limits<float>::quiet_NaN());
  EventDetector detector(s);
  const DetectionResult r = detector.detect(exactParams());
  EXPECT_FALSE(r.trials[0].actuated);
  EXPECT_TRUE(r.trials[0].backgroundShort);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("no audio background frame is left"), std::string::npos)
      << r.warnings[0];
}

TEST(AudioDetector, CountsReachTheLargestNumberOfBands) {
  // 65,536 bands (the most the parameters allow) and an impulse over silence: every band of the
  // two frames holding it deviates, and the count says so exactly (a 16-bit count wrapped to 0).
  constexpr double rate = 131072.0;
  Session s = exactSession(8.0, {{0, 1.0, 2.0, 4.0, 7.0}}, rate);
  std::fill(s.audio.samples.begin(), s.audio.samples.end(), 0.0f);
  s.audio.samples[static_cast<std::size_t>(5.25 * rate)] = 0.5f;
  DetectionParams p;
  p.spectrogram.bins = 65536;
  p.spectrogram.frameSeconds = 1.0;  // 131,072 samples: the FFT size 2 x bins asks for
  p.spectrogram.hopSeconds = 0.5;
  p.spectrogram.window = WindowKind::Rectangular;
  p.audio.backgroundSeconds = 2.0;
  p.audio.n = 2;
  EventDetector detector(s);
  const DetectionResult r = detector.detect(p);
  const Spectrogram& S = detector.spectrogram();
  ASSERT_EQ(S.bins, 65536);
  ASSERT_EQ(S.fftSize, 131072);
  const auto counts = detector.audioCounts(0, p);
  ASSERT_EQ(counts.size(), 6u);  // frames 7..12, centres 4.0 .. 6.5 s
  for (std::size_t i = 0; i < counts.size(); ++i)
    EXPECT_EQ(counts[i], i == 2 || i == 3 ? 65536u : 0u) << "frame " << 7 + i;
  EXPECT_EQ(r.audioK, 21846);
  EXPECT_TRUE(r.trials[0].actuated);
  EXPECT_DOUBLE_EQ(r.trials[0].actuationTime, S.frameTime(9));
}

// --- The paper's settings: 44.1 kHz, 26.6 ms frames every 13.3 ms, 256 bands, Hann ---

namespace {
constexpr double kPaperRate = 44100.0;
constexpr std::size_t kPaperHop = 587;  // round(0.0133 * 44100); the frame is 1173 = 2 hops - 1

// The phases of paperSession's tones (index m: the tone at m * 44100 / 587 Hz).
std::vector<double> paperPhases() {
  Random rng(7);
  std::vector<double> phase(294);
  for (auto& p : phase) p = rng.uniform(0, 2 * M_PI);
  return phase;
}

// One trial (localization [1, 2), actuation [2, 4)) whose audio repeats every 587 samples: tones
// at m * 44100 / 587 Hz (every band holds one or two), so every frame, being hop-aligned, holds
// the same samples and has bit-identical band values: the background's std is the floor, its
// mean each band's value exactly. Samples [a, b) are scaled by `gain`.
Session paperSession(std::size_t a, std::size_t b, float gain) {
  Session s = exactSession(4.0, {{0, 1.0, 2.0, 2.0, 4.0}}, kPaperRate);
  std::vector<float> period(kPaperHop);
  const std::vector<double> phase = paperPhases();
  for (std::size_t i = 0; i < kPaperHop; ++i) {
    double v = 0;
    for (int m = 1; m < 294; ++m)
      v += std::cos(2 * M_PI * m * double(i) / kPaperHop + phase[static_cast<std::size_t>(m)]);
    period[i] = static_cast<float>(0.001 * v);
  }
  for (std::size_t i = 0; i < s.audio.samples.size(); ++i)
    s.audio.samples[i] = period[i % kPaperHop] * (i >= a && i < b ? gain : 1.0f);
  return s;
}
}  // namespace

TEST(AudioDetectorPaperSettings, SigmaBoundaryIsExact) {
  // Half a second raised by 10 dB. Frames wholly inside are identical, and so are the
  // background's; a frame deviates exactly when its k-th largest |v - mean| / std, computed in
  // float as the detector does, is >= sigma: at that value an event, one float step above none.
  const std::size_t a = 2500 * kPaperHop / 13, b = a + 60 * kPaperHop;  // about 2.5 s to 3.3 s
  Session s = paperSession(a, b, std::pow(10.0f, 0.5f));
  DetectionParams p;  // the paper's spectrogram, Hann
  EventDetector detector(s);
  detector.prepare(p);
  const Spectrogram& S = detector.spectrogram();
  ASSERT_EQ(S.frameLength, 1173);
  ASSERT_EQ(S.hop, 587);
  ASSERT_EQ(S.fftSize, 1200);
  const std::size_t inside = a / kPaperHop + 3, background = S.frameAtOrAfter(1.7);
  std::vector<float> dev(256);
  for (int band = 0; band < 256; ++band)
    dev[static_cast<std::size_t>(band)] = std::abs(
        (S.frame(inside)[band] - S.frame(background)[band]) / static_cast<float>(p.audio.stdFloor));
  std::sort(dev.begin(), dev.end(), std::greater<float>());
  const float kth = dev[85];  // k = 86
  ASSERT_GT(kth, 10.0f);      // 10 dB over a 0.5 dB floor: about 20 sigma
  p.audio.sigma = kth;
  const TrialDetection at = detector.detect(p).trials[0];
  EXPECT_TRUE(at.actuated);
  EXPECT_NEAR(at.actuationTime, S.frameTime(a / kPaperHop), 1.5 * kPaperHop / kPaperRate);
  p.audio.sigma = std::nextafter(kth, std::numeric_limits<float>::infinity());
  EXPECT_FALSE(detector.detect(p).trials[0].actuated);
}

TEST(AudioDetectorPaperSettings, NBoundaryIsExact) {
  // Raised by 10 dB from 7 samples before the end of frame f0 - 1's window (where the Hann window
  // is below 3e-4) to 6 samples into frame f1 + 1's: frames f0..f1 hold at least half the raised
  // window energy (+7 dB or more: 14 sigma), f0 - 1 and f1 + 1 under 1e-7 of it. So exactly
  // f1 - f0 + 1 frames deviate: 4 frames no event, 5 an event at frame f0.
  const std::size_t f0 = 190;  // centre at 2.55 s, in the actuation stage
  for (std::size_t frames : {4u, 5u, 6u}) {
    const std::size_t f1 = f0 + frames - 1;
    const std::size_t a = f0 * kPaperHop + 1166 - kPaperHop, b = (f1 + 1) * kPaperHop + 6;
    Session s = paperSession(a, b, std::pow(10.0f, 0.5f));
    EventDetector detector(s);
    const DetectionResult r = detector.detect(DetectionParams{});
    EXPECT_EQ(r.trials[0].actuated, frames >= 5) << frames << " frames";
    if (frames >= 5) {
      EXPECT_DOUBLE_EQ(r.trials[0].actuationTime, detector.spectrogram().frameTime(f0));
    }
    const auto counts = detector.audioCounts(0, DetectionParams{});
    const std::size_t first = r.trials[0].firstFrame;
    for (std::size_t f = first; f < first + counts.size(); ++f)
      EXPECT_EQ(static_cast<int>(counts[f - first]) >= 86, f >= f0 && f <= f1)
          << frames << " frames, frame " << f << ": " << counts[f - first] << " bands";
  }
}

namespace {
// Adds, from sample `from` to the end of the recording, tones in phase with paperSession's tones
// m1..m2 (inclusive), raising each by `gainDb`. The sum still repeats every hop.
void raiseHarmonics(Session& s, int m1, int m2, double gainDb, std::size_t from) {
  const std::vector<double> phase = paperPhases();
  const double extra = 0.001 * (std::pow(10.0, gainDb / 20.0) - 1.0);
  std::vector<double> period(kPaperHop, 0.0);
  for (std::size_t i = 0; i < kPaperHop; ++i)
    for (int m = m1; m <= m2; ++m)
      period[i] += extra * std::cos(2 * M_PI * m * double(i) / kPaperHop +
                                    phase[static_cast<std::size_t>(m)]);
  for (std::size_t i = from; i < s.audio.samples.size(); ++i)
    s.audio.samples[i] += static_cast<float>(period[i % kPaperHop]);
}

// The 256 band levels (dB) of the frame starting at sample `start`, computed independently of
// model/Spectrogram.cpp, in double, by a direct DFT, as Spectrogram.h defines them: 1173 samples
// times the periodic Hann window, zero-padded to 1200, power |X_j|^2 / sum(w^2) for j = 0..600,
// band floor(j * 512 / 1200) (the Nyquist bin into band 255), 10*log10(mean + 1e-12).
std::vector<double> paperBandsDb(const std::vector<float>& x, std::size_t start) {
  constexpr int L = 1173, N = 1200, bins = 256;
  std::vector<std::complex<double>> twiddle(N);
  for (int t = 0; t < N; ++t)
    twiddle[static_cast<std::size_t>(t)] = std::polar(1.0, -2 * M_PI * t / N);
  std::vector<double> xw(L);
  double energy = 0;
  for (int i = 0; i < L; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2 * M_PI * i / L);
    energy += w * w;
    xw[static_cast<std::size_t>(i)] = double(x[start + static_cast<std::size_t>(i)]) * w;
  }
  std::vector<double> sum(bins, 0.0);
  std::vector<int> count(bins, 0);
  for (int j = 0; j <= N / 2; ++j) {
    std::complex<double> X = 0;
    for (int i = 0; i < L; ++i)
      X += xw[static_cast<std::size_t>(i)] * twiddle[static_cast<std::size_t>(i * j % N)];
    const int b = std::min(bins - 1, j * 2 * bins / N);
    sum[static_cast<std::size_t>(b)] += std::norm(X) / energy;
    ++count[static_cast<std::size_t>(b)];
  }
  for (std::size_t b = 0; b < sum.size(); ++b) sum[b] = 10 * std::log10(sum[b] / count[b] + 1e-12);
  return sum;
}
}  // namespace

TEST(AudioDetectorPaperSettings, KBoundaryIsExact) {
  // From 168 samples into frame 200's window (2.67 s, in the actuation stage) to the end of the
  // recording, paperSession's tones m1..204 (about 8.1 to 15.3 kHz) are raised by 20 dB: with
  // m1 = 108 that raises exactly 86 bands, with m1 = 109 exactly 85. The bands are found by an
  // independent DFT: in the frames wholly inside the burst (201 on, all bit-identical) every band
  // is more than 4 sigma from its background or less than 1 (measured: over 26 and under 0.13),
  // so the count of deviating bands c does not hang on rounding. Frames 199 and 200 hold the
  // onset (199 in its last 418 samples, its window 0.81 there; 200 from its 169th, 0.19): no
  // clean split there, but their counts are what the DFT says too, every band at least 0.1 sigma
  // off 2.5 (measured: 0.23; the DFT and the float FFT agree to 2e-5 sigma). The background frames
  // repeat every hop, so they are bit-identical: each band's std is the floor, its mean the value.
  // With k = c an event at the first frame of the first run of five frames with >= k bands; with
  // k = c + 1 none (frames 199 and 200 may reach c + 1, but never five in a row).
  constexpr std::size_t f0 = 200, onset = f0 * kPaperHop + 168;
  for (const int m1 : {108, 109}) {
    Session s = paperSession(0, 0, 1.0f);
    raiseHarmonics(s, m1, 204, 20.0, onset);
    DetectionParams p;  // the paper's settings: sigma 2.5, k = 86 of 256 bands, n = 5, Hann
    EventDetector detector(s);
    detector.prepare(p);
    const Spectrogram& S = detector.spectrogram();
    ASSERT_EQ(S.frameLength, 1173);
    ASSERT_EQ(S.hop, 587);
    ASSERT_EQ(S.fftSize, 1200);
    ASSERT_EQ(S.frames, 299u);
    const std::size_t b0 = S.frameAtOrAfter(2.0 - p.audio.backgroundSeconds),
                      b1 = S.frameAtOrAfter(2.0);
    ASSERT_EQ(b1, 150u);
    for (std::size_t f = b0; f < b1; ++f)
      for (int band = 0; band < 256; ++band) ASSERT_EQ(S.frame(f)[band], S.frame(b0)[band]) << f;

    // Expected counts from the independent DFT.
    const std::vector<double> background = paperBandsDb(s.audio.samples, b0 * kPaperHop);
    const auto expectedCount = [&](std::size_t f, double margin, bool inside) {
      const std::vector<double> v = paperBandsDb(s.audio.samples, f * kPaperHop);
      int c = 0;
      for (int band = 0; band < 256; ++band) {
        const double z = std::abs(v[static_cast<std::size_t>(band)] -
                                  background[static_cast<std::size_t>(band)]) /
                         p.audio.stdFloor;
        if (inside)
          EXPECT_TRUE(z > 4.0 || z < 1.0)
              << "tones " << m1 << "..204, frame " << f << ", band " << band << ": z " << z;
        else
          EXPECT_GT(std::abs(z - p.audio.sigma), margin)
              << "tones " << m1 << "..204, frame " << f << ", band " << band;
        c += z >= p.audio.sigma ? 1 : 0;
      }
      return c;
    };
    const int c = expectedCount(f0 + 1, 0, true);
    const int c199 = expectedCount(f0 - 1, 0.1, false), c200 = expectedCount(f0, 0.1, false);
    ASSERT_EQ(c, m1 == 108 ? 86 : 85);  // the design

    // The detector counts exactly those bands in every frame of the stage.
    const std::vector<std::uint32_t> counts = detector.audioCounts(0, p);
    ASSERT_EQ(counts.size(), S.frames - b1);
    for (std::size_t f = b1; f < S.frames; ++f) {
      const int want = f < f0 - 1 ? 0 : f == f0 - 1 ? c199 : f == f0 ? c200 : c;
      EXPECT_EQ(static_cast<int>(counts[f - b1]), want) << "tones " << m1 << "..204, frame " << f;
    }

    // k = c: an event at the first frame from which every frame has >= c bands; k = c + 1: none.
    for (const int k : {c, c + 1}) {
      p.audio.k = k;
      const TrialDetection t = detector.detect(p).trials[0];
      const std::size_t first = c200 < k ? f0 + 1 : c199 < k ? f0 : f0 - 1;
      EXPECT_EQ(t.actuated, k == c) << "k " << k << ", c " << c;
      EXPECT_EQ(t.k, k);
      if (k == c) {
        EXPECT_DOUBLE_EQ(t.actuationTime, S.frameTime(first)) << "k " << k;
      }
    }
    // The default k (86): an event with 86 bands, none with 85.
    p.audio.k = -1;
    const DetectionResult r = detector.detect(p);
    EXPECT_EQ(r.audioK, 86);
    EXPECT_EQ(r.trials[0].actuated, c >= 86) << "c " << c;
  }
}
