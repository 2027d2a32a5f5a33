// The spectrogram over ranges (issue 18): the detector computes only the frames it reads, the
// timeline reads any range through an LRU of tiles. The ground truth is the whole spectrogram
// (every frame, as before): frames must be bit-identical to it and the detection identical to the
// whole-spectrogram detector's, field by field, on simulated sessions and several parameter sets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>

#include "model/Error.h"
#include "model/EventDetector.h"
#include "model/Random.h"
#include "model/TrialTimeline.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;

namespace {

// Bitwise equality: NaN == NaN (both quiet NaNs from the same code), -0 != +0.
template <typename T>
bool bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
bool bitsV(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}
template <typename T>
bool bitsVec(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Noise with a few loud stretches and, where asked, NaN and infinite samples.
std::vector<float> testSignal(std::size_t n, bool nonFinite) {
  Random rng(11);
  std::vector<float> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = static_cast<float>(0.05 * std::sin(i * 0.031) + 0.01 * (rng.uniform() - 0.5) +
                              ((i / 9000) % 3 == 1 ? 0.2 * (rng.uniform() - 0.5) : 0.0));
  if (nonFinite) {
    for (std::size_t i = 20000; i < 20300; ++i) x[i] = std::numeric_limits<float>::quiet_NaN();
    x[61234] = std::numeric_limits<float>::infinity();
    x[n - 5] = -std::numeric_limits<float>::infinity();
  }
  return x;
}

void expectSameFrames(const Spectrogram& whole, const Spectrogram& part, const std::string& what) {
  const auto bins = static_cast<std::size_t>(whole.bins);
  ASSERT_EQ(part.frames, whole.frames) << what;
  ASSERT_EQ(part.bins, whole.bins) << what;
  EXPECT_EQ(part.hop, whole.hop) << what;
  EXPECT_EQ(part.frameLength, whole.frameLength) << what;
  EXPECT_EQ(part.fftSize, whole.fftSize) << what;
  for (const FrameSpan& sp : part.spans)
    for (std::size_t f = sp.begin; f < sp.end; ++f)
      ASSERT_EQ(std::memcmp(part.frame(f), whole.frame(f), bins * sizeof(float)), 0)
          << what << ": computed frame " << f;
  // No sample overflows a float's power here, so the flags agree on every frame.
  EXPECT_TRUE(bitsVec(part.noEvidence, whole.noEvidence)) << what;
  EXPECT_EQ(part.noEvidenceFrames, whole.noEvidenceFrames) << what;
}

SpectrogramParams paramSet(int i) {
  SpectrogramParams p;
  if (i == 1) p.backend = FftBackend::OpenCV;
  if (i == 2) {
    p.bins = 128;
    p.window = WindowKind::Hamming;
    p.frameSeconds = 0.02;
    p.hopSeconds = 0.007;
    p.threads = 1;
  }
  if (i == 3) {
    p.backend = FftBackend::OpenCV;
    p.window = WindowKind::Rectangular;
    p.hopSeconds = 0.03;  // a hop longer than the frame: samples between frames are read by none
    p.threads = 2;
  }
  return p;
}

}  // namespace

TEST(SpectrogramRanges, ComputedFramesAreBitIdenticalToTheWholeSpectrogram) {
  const std::vector<float> x = testSignal(44100 * 6, true);
  for (int i = 0; i < 4; ++i) {
    const SpectrogramParams p = paramSet(i);
    const Spectrogram whole = computeSpectrogram(x, 44100, p);
    ASSERT_EQ(whole.spans.size(), 1u);
    EXPECT_EQ(whole.computedFrames(), whole.frames);
    EXPECT_FALSE(whole.source);  // nothing left to compute
    ASSERT_GE(whole.noEvidenceFrames, 2u) << "params " << i;  // the NaN run and the infinity
    const std::size_t F = whole.frames;
    // Unordered, overlapping, adjacent, empty and out-of-range ranges, one holding the NaN run.
    const std::vector<FrameRange> ranges = {
        {F / 2, F / 2 + 37}, {3, 40}, {30, 55}, {55, 60}, {100, 100}, {F - 7, F + 50}, {F + 3, F + 9}};
    const Spectrogram part = computeSpectrogram(x, 44100, p, ranges);
    const std::string what = "params " + std::to_string(i);
    // Sorted, merged and clipped: [3, 60), [F/2, F/2+37), [F-7, F).
    ASSERT_EQ(part.spans.size(), 3u) << what;
    EXPECT_EQ(part.spans[0].begin, 3u);
    EXPECT_EQ(part.spans[0].end, 60u);
    EXPECT_EQ(part.spans[2].end, F);
    EXPECT_EQ(part.computedFrames(), 57u + 37u + 7u) << what;
    EXPECT_EQ(part.db.size(), part.computedFrames() * static_cast<std::size_t>(p.bins)) << what;
    EXPECT_TRUE(part.computed(3) && !part.computed(2) && !part.computed(60)) << what;
    expectSameFrames(whole, part, what);
    // A frame outside the ranges is computed when read, identically (the NaN run's, too).
    const std::size_t nanFrame = 20100 / static_cast<std::size_t>(whole.hop);
    for (std::size_t f : {std::size_t{0}, std::size_t{61}, nanFrame, F / 2 + 37, F - 8})
      EXPECT_EQ(std::memcmp(part.frame(f), whole.frame(f), whole.bins * sizeof(float)), 0)
          << what << ": frame " << f;
    // The timeline's path: a range streamed through the LRU, spans and gaps alike.
    std::size_t visited = 0, expected = 0;
    part.forEachFrame(1, F, [&](std::size_t f, const float* row) {
      EXPECT_EQ(f, expected + 1) << what;
      expected = f;
      ++visited;
      ASSERT_EQ(std::memcmp(row, whole.frame(f), whole.bins * sizeof(float)), 0) << what << ": frame " << f;
    });
    EXPECT_EQ(visited, F - 1) << what;
  }
}

namespace {

void expectSameTrial(const TrialDetection& a, const TrialDetection& b, const std::string& w) {
  EXPECT_EQ(a.trial, b.trial) << w;
  EXPECT_EQ(a.actuated, b.actuated) << w;
  EXPECT_TRUE(bits(a.actuationTime, b.actuationTime)) << w;
  EXPECT_EQ(a.audioRule, b.audioRule) << w;
  EXPECT_TRUE(bits(a.actuationEndTime, b.actuationEndTime)) << w;
  EXPECT_EQ(a.actuationDeviatingFrames, b.actuationDeviatingFrames) << w;
  EXPECT_TRUE(bits(a.firstFrameTime, b.firstFrameTime)) << w;
  EXPECT_EQ(a.firstFrame, b.firstFrame) << w;
  EXPECT_EQ(a.k, b.k) << w;
  ASSERT_EQ(a.touches.size(), b.touches.size()) << w;
  for (std::size_t i = 0; i < a.touches.size(); ++i) {
    const ArrayTouch &x = a.touches[i], &y = b.touches[i];
    EXPECT_EQ(x.array, y.array) << w;
    EXPECT_EQ(x.touched, y.touched) << w;
    EXPECT_TRUE(bits(x.time, y.time)) << w;
    EXPECT_EQ(x.cells, y.cells) << w;
    EXPECT_TRUE(bitsVec(x.cellWeights, y.cellWeights)) << w;
    EXPECT_TRUE(bitsV(x.centroidLocal, y.centroidLocal)) << w;
    EXPECT_TRUE(bitsV(x.pointRobot, y.pointRobot)) << w;
    EXPECT_TRUE(bits(x.firstSampleTime, y.firstSampleTime)) << w;
  }
  ASSERT_EQ(a.tactileBackgrounds.size(), b.tactileBackgrounds.size()) << w;
  for (std::size_t i = 0; i < a.tactileBackgrounds.size(); ++i) {
    EXPECT_EQ(a.tactileBackgrounds[i].begin, b.tactileBackgrounds[i].begin) << w;
    EXPECT_EQ(a.tactileBackgrounds[i].end, b.tactileBackgrounds[i].end) << w;
    EXPECT_TRUE(bitsVec(a.tactileBackgrounds[i].mean, b.tactileBackgrounds[i].mean)) << w;
    EXPECT_TRUE(bitsVec(a.tactileBackgrounds[i].std, b.tactileBackgrounds[i].std)) << w;
  }
  EXPECT_EQ(a.backgroundShort, b.backgroundShort) << w;
  EXPECT_EQ(a.audioBackgroundFramesLost, b.audioBackgroundFramesLost) << w;
  EXPECT_EQ(a.audioStageFramesLost, b.audioStageFramesLost) << w;
  EXPECT_EQ(a.excluded, b.excluded) << w;
  EXPECT_EQ(a.actuatedManual, b.actuatedManual) << w;
  EXPECT_EQ(a.touchManual, b.touchManual) << w;
  EXPECT_EQ(a.note, b.note) << w;
  EXPECT_EQ(a.detected.actuated, b.detected.actuated) << w;
  EXPECT_TRUE(bits(a.detected.actuationTime, b.detected.actuationTime)) << w;
  EXPECT_EQ(a.detected.touched, b.detected.touched) << w;
  EXPECT_TRUE(bitsVec(a.detected.touchTimes, b.detected.touchTimes)) << w;
}

void expectSamePoints(const std::vector<CloudPoint>& a, const std::vector<CloudPoint>& b,
                      const std::string& w) {
  ASSERT_EQ(a.size(), b.size()) << w;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(bitsV(a[i].position, b[i].position)) << w << " point " << i;
    EXPECT_TRUE(bitsV(a[i].normal, b[i].normal)) << w << " point " << i;
    EXPECT_EQ(a[i].trial, b[i].trial) << w;
    EXPECT_EQ(a[i].array, b[i].array) << w;
    EXPECT_TRUE(bits(a[i].time, b[i].time)) << w;
  }
}

// counts: also compare the per-frame counts (both detectors keep their sorted rows).
void expectSameDetection(const EventDetector& dA, const DetectionResult& a, const EventDetector& dB,
                         const DetectionResult& b, const DetectionParams& p, const Session& s,
                         const std::string& w, bool counts = true) {
  EXPECT_EQ(a.audioK, b.audioK) << w;
  EXPECT_EQ(a.warnings, b.warnings) << w;
  ASSERT_EQ(a.trials.size(), b.trials.size()) << w;
  for (std::size_t t = 0; t < a.trials.size(); ++t) {
    expectSameTrial(a.trials[t], b.trials[t], w + ", trial " + std::to_string(t));
    if (!counts) continue;
    EXPECT_EQ(dA.audioCounts(t, p), dB.audioCounts(t, p)) << w << ", trial " << t;
    for (std::size_t arr = 0; arr < s.arrays.size(); ++arr)
      EXPECT_EQ(dA.tactileCounts(t, arr, p), dB.tactileCounts(t, arr, p)) << w << ", trial " << t;
  }
  expectSamePoints(a.clouds.tactile, b.clouds.tactile, w + ", T");
  expectSamePoints(a.clouds.positive, b.clouds.positive, w + ", A+");
  expectSamePoints(a.clouds.negative, b.clouds.negative, w + ", A-");
  ASSERT_EQ(a.clouds.freeSpace.size(), b.clouds.freeSpace.size()) << w;
  for (std::size_t i = 0; i < a.clouds.freeSpace.size(); ++i) {
    EXPECT_TRUE(bitsV(a.clouds.freeSpace[i].position, b.clouds.freeSpace[i].position)) << w;
    EXPECT_TRUE(bits(a.clouds.freeSpace[i].time, b.clouds.freeSpace[i].time)) << w;
  }
}

// The parameter sets: each changes what the detector reads or how it decides.
std::vector<std::pair<std::string, DetectionParams>> parameterSets() {
  std::vector<std::pair<std::string, DetectionParams>> sets;
  sets.emplace_back("defaults", DetectionParams{});
  DetectionParams p;
  p.audio.sigma = 2.0;
  p.audio.k = 60;
  p.audio.n = 3;
  p.tactile.sigma = 3.0;
  p.tactile.n = 2;
  sets.emplace_back("thresholds", p);
  p = {};
  p.audioRule = AudioRule::Transient;
  p.transient = {2, 4};
  sets.emplace_back("transient 2 of 4", p);
  p = {};
  p.audio.backgroundSeconds = 0.3;
  sets.emplace_back("background 0.3 s", p);
  p = {};
  p.audio.backgroundSeconds = 1.4;  // wider: frames the first sets did not read
  p.audio.twoSided = false;
  p.audio.stdFloor = 1.0;
  sets.emplace_back("background 1.4 s one-sided", p);
  p = {};
  p.audio.backgroundSeconds = 30.0;  // reaches the recording's start: cut short
  sets.emplace_back("background 30 s", p);
  p = {};
  p.spectrogram.bins = 128;
  p.spectrogram.window = WindowKind::Hamming;
  p.spectrogram.backend = FftBackend::OpenCV;
  p.audioRule = AudioRule::Transient;
  sets.emplace_back("128 bins hamming opencv", p);
  return sets;
}

Session simulated(const char* tool, std::uint64_t seed, bool dropouts) {
  SimulatorParams sim;
  sim.trials = 16;
  sim.seed = seed;
  Session s = simulateSession(builtinToolModel(tool), sim);
  if (dropouts) {  // NaN runs in a background window and in a stage, an infinity elsewhere
    auto& x = s.audio.samples;
    const double r = s.audio.sampleRate;
    const auto at = [&](double t) { return std::min(x.size() - 1, static_cast<std::size_t>(t * r)); };
    for (std::size_t i = at(s.trials[1].actuateStart - 0.2); i < at(s.trials[1].actuateStart - 0.19); ++i)
      x[i] = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = at(s.trials[3].actuateStart + 0.1); i < at(s.trials[3].actuateStart + 0.13); ++i)
      x[i] = std::numeric_limits<float>::quiet_NaN();
    x[at(s.trials[5].localizeStart + 0.05)] = std::numeric_limits<float>::infinity();
  }
  return s;
}

}  // namespace

TEST(SpectrogramRanges, DetectionIsIdenticalToTheWholeSpectrogramsOnSimulatedSessions) {
  struct Case {
    const char* tool;
    std::uint64_t seed;
    bool dropouts;
  };
  for (const Case& c : {Case{"drill", 1, false}, Case{"stapler", 2, true}, Case{"flashlight", 3, false}}) {
    const Session s = simulated(c.tool, c.seed, c.dropouts);
    // One ranged detector through every set in turn (its caches reused and extended), against
    // a fresh whole-spectrogram detector per set.
    EventDetector ranged(s);
    for (const auto& [name, p] : parameterSets()) {
      const std::string w = std::string(c.tool) + " seed " + std::to_string(c.seed) + ", " + name;
      EventDetector whole(s, EventDetectorOptions{true});
      const DetectionResult expected = whole.detect(p);
      const DetectionResult got = ranged.detect(p);
      expectSameDetection(ranged, got, whole, expected, p, s, w);
      // The whole detector holds every frame, the ranged one none (its tables hold what the
      // thresholds need), and transformed fewer than the recording's.
      EXPECT_EQ(whole.spectrogram().computedFrames(), whole.spectrogram().frames) << w;
      EXPECT_EQ(ranged.spectrogram().computedFrames(), 0u) << w;
      EXPECT_EQ(ranged.spectrogram().noEvidenceFrames, whole.spectrogram().noEvidenceFrames) << w;
      if (c.dropouts) {
        EXPECT_FALSE(got.warnings.empty()) << w;
      }
      // So is a fresh ranged detector (no cache history).
      EventDetector fresh(s);
      expectSameDetection(fresh, fresh.detect(p), whole, expected, p, s, w + " (fresh)");
    }
    EXPECT_EQ(ranged.counters().spectrograms, 2) << "default parameters, then 128 bins";
    // Tables for the defaults, the 0.3, 1.4 and 30 s backgrounds and the 128 bins; the
    // thresholds and transient sets reuse the defaults' tables.
    EXPECT_EQ(ranged.counters().audioTables, 5);
  }
}

TEST(SpectrogramRanges, ComputesExactlyTheFramesTheDetectionReadsAndKeepsTheCaches) {
  const Session s = simulated("drill", 4, false);
  EventDetector d(s);
  DetectionParams p;
  // The frames the detection reads: per trial [first background frame, end of the stage).
  const auto framesRead = [&](double backgroundSeconds) {
    const Spectrogram shape = spectrogramShape(s.audio.samples.size(), s.audio.sampleRate, p.spectrogram);
    std::vector<char> read(shape.frames, 0);
    for (const Trial& t : s.trials) {
      const std::size_t b0 = shape.frameAtOrAfter(std::max(0.0, t.actuateStart - backgroundSeconds));
      for (std::size_t f = b0; f < shape.frameAtOrAfter(t.actuateEnd); ++f) read[f] = 1;
    }
    std::size_t n = 0;
    for (char r : read) n += r;
    return std::make_pair(n, shape.frames);
  };
  d.detect(p);
  const auto [expected, frames] = framesRead(p.audio.backgroundSeconds);
  ASSERT_GT(expected, 0u);
  EXPECT_LT(2 * expected, frames);  // stages are a minority of the recording here
  EXPECT_EQ(d.counters().spectrogramFrames, expected);
  EXPECT_EQ(d.spectrogram().computedFrames(), 0u);  // none kept
  // A threshold change and annotations rerun only the thresholding (issue 17).
  p.audio.sigma = 3.0;
  p.audio.k = 40;
  p.tactile.sigma = 4.0;
  d.detect(p);
  Annotations ann;
  ann[s.trials[0].index].trial = s.trials[0].index;
  ann[s.trials[0].index].actuated = false;
  d.detect(p, ann);
  EXPECT_EQ(d.counters().spectrograms, 1);
  EXPECT_EQ(d.counters().spectrogramFrames, expected);
  EXPECT_EQ(d.counters().audioTables, 1);
  EXPECT_EQ(d.counters().tactileTables, 1);
  // A background change transforms the frames its tables read, no other.
  p.audio.backgroundSeconds = 0.9;
  d.detect(p);
  EXPECT_EQ(d.counters().spectrograms, 1);
  EXPECT_EQ(d.counters().audioTables, 2);
  EXPECT_EQ(d.counters().spectrogramFrames, expected + framesRead(0.9).first);
}

TEST(SpectrogramRanges, TimelineSpectrogramIsTheWholeSpectrogramsSlice) {
  const Session s = simulated("drill", 5, true);
  const DetectionParams p;
  EventDetector ranged(s), whole(s, EventDetectorOptions{true});
  const DetectionResult rr = ranged.detect(p), rw = whole.detect(p);
  TimelineOptions few;
  few.maxColumns = 300;  // decimated: every frame of the session read, through the LRU
  for (const bool wholeSession : {false, true})
    for (std::size_t trial : {std::size_t{0}, std::size_t{7}}) {
      const TrialTimeline a = buildTrialTimeline(s, ranged, p, rr, trial, wholeSession);
      const TrialTimeline b = buildTrialTimeline(s, whole, p, rw, trial, wholeSession);
      EXPECT_EQ(a.spectrogram.columns, b.spectrogram.columns);
      EXPECT_GT(a.spectrogram.columns, 0u);
      EXPECT_TRUE(bitsVec(a.spectrogram.db, b.spectrogram.db)) << "trial " << trial << " whole " << wholeSession;
      EXPECT_TRUE(bitsVec(a.spectrogram.times, b.spectrogram.times));
      const TrialTimeline c = buildTrialTimeline(s, ranged, p, rr, trial, wholeSession, few);
      const TrialTimeline d = buildTrialTimeline(s, whole, p, rw, trial, wholeSession, few);
      EXPECT_TRUE(bitsVec(c.spectrogram.db, d.spectrogram.db));
    }
  // The timeline kept none of the frames it streamed (the LRU is bounded), nor did the detector.
  EXPECT_EQ(ranged.spectrogram().computedFrames(), 0u);
}

// actuate-cli's detectors keep each row's k-th deviation only (keepSortedRows = false): the same
// detection as the sorted rows give, through every parameter set in turn; a change of k (audio
// or tactile) builds the tables again, a change of sigma or n does not.
TEST(SpectrogramRanges, OneShotTablesDetectAsTheSortedRowsDo) {
  EventDetectorOptions oneShot;
  oneShot.keepSortedRows = false;
  for (const auto& [tool, seed, dropouts] :
       {std::tuple{"drill", 5, false}, std::tuple{"stapler", 6, true}, std::tuple{"flashlight", 7, false}}) {
    const Session s = simulated(tool, static_cast<std::uint64_t>(seed), dropouts);
    EventDetector compact(s, oneShot);
    auto sets = parameterSets();
    DetectionParams tactileK;
    tactileK.tactile.k = 5;  // 5 of 24 cells, not ceil(24/3)
    tactileK.tactile.sigma = 2.0;
    sets.emplace_back("tactile k 5", tactileK);
    sets.emplace_back("defaults again", DetectionParams{});
    int touched = 0, actuated = 0;
    for (const auto& [name, p] : sets) {
      const std::string w = std::string(tool) + " seed " + std::to_string(seed) + ", " + name;
      EventDetector sorted(s);
      const DetectionResult expected = sorted.detect(p);
      expectSameDetection(compact, compact.detect(p), sorted, expected, p, s, w, false);
      for (const TrialDetection& td : expected.trials) {
        actuated += td.actuated ? 1 : 0;
        for (const ArrayTouch& t : td.touches) touched += t.touched ? 1 : 0;
      }
    }
    // The comparison is not of empty detections.
    EXPECT_GT(actuated, 20) << tool;
    EXPECT_GT(touched, 40) << tool;
    // Audio tables: defaults, k 60 (thresholds), k 86 again (transient), the three
    // backgrounds, 128 bins, and 256 bins again (the tactile k 5 set, whose audio parameters
    // the last set shares).
    EXPECT_EQ(compact.counters().audioTables, 8) << tool;
    EXPECT_EQ(compact.counters().tactileTables, 3) << tool << ": defaults, k 5, defaults";
    EXPECT_THROW(compact.audioCounts(0, DetectionParams{}), actuate::Error);
    EXPECT_THROW(compact.tactileCounts(0, 0, DetectionParams{}), actuate::Error);
  }
}
