#include "EventDetector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "Error.h"

namespace actuate {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Mean and (population) standard deviation of each of `channels` channels over rows
// [begin, end) of a row-major table, with the standard deviation floored. Rows for which
// skip(r) holds (audio frames without evidence) are left out.
template <typename RowFn, typename SkipFn>
ChannelBackground makeBackground(std::size_t begin, std::size_t end, int channels, double stdFloor,
                                 RowFn row, SkipFn skip) {
  ChannelBackground bg;
  bg.begin = begin;
  bg.end = std::max(begin, end);
  std::size_t used = 0;
  std::vector<double> sum(static_cast<std::size_t>(channels), 0.0), sq(sum);
  for (std::size_t r = begin; r < end; ++r) {
    if (skip(r)) continue;
    ++used;
    const float* v = row(r);
    for (int c = 0; c < channels; ++c) {
      sum[static_cast<std::size_t>(c)] += v[c];
      sq[static_cast<std::size_t>(c)] += double(v[c]) * v[c];
    }
  }
  bg.mean.resize(static_cast<std::size_t>(channels));
  bg.std.resize(static_cast<std::size_t>(channels));
  for (int c = 0; c < channels; ++c) {
    const auto i = static_cast<std::size_t>(c);
    const double n = std::max<double>(1.0, static_cast<double>(used));
    const double m = sum[i] / n;
    const double var = std::max(0.0, sq[i] / n - m * m);
    bg.mean[i] = static_cast<float>(m);
    bg.std[i] = static_cast<float>(std::max(std::sqrt(var), stdFloor));
  }
  return bg;
}

template <typename RowFn>
ChannelBackground makeBackground(std::size_t begin, std::size_t end, int channels, double stdFloor,
                                 RowFn row) {
  return makeBackground(begin, end, channels, stdFloor, row, [](std::size_t) { return false; });
}

// Deviations of one row against a background, in sigmas.
inline void deviations(const float* v, const ChannelBackground& bg, int channels, bool twoSided,
                       float* out) {
  for (int c = 0; c < channels; ++c)
    out[c] = deviation(bg.z(static_cast<std::size_t>(c), v[c]), twoSided);
}

// Number of entries >= sigma in a descending row.
inline int countAtLeast(const float* sortedDesc, int channels, double sigma) {
  const float s = static_cast<float>(sigma);
  return static_cast<int>(std::upper_bound(sortedDesc, sortedDesc + channels, s,
                                           [](float x, float v) { return x > v; }) -
                          sortedDesc);
}

// First index i such that rows i..i+n-1 all deviate, or nullopt.
template <typename DeviatesFn>
std::optional<std::size_t> firstRun(std::size_t rows, int n, DeviatesFn deviates) {
  int run = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    run = deviates(r) ? run + 1 : 0;
    if (run >= std::max(n, 1)) return r + 1 - static_cast<std::size_t>(std::max(n, 1));
  }
  return std::nullopt;
}

// The transient rule: the first window of m consecutive rows holding at least n deviating rows.
// Returns the window's first and last deviating rows (the last is where the count reached n).
template <typename DeviatesFn>
std::optional<std::pair<std::size_t, std::size_t>> firstWindow(std::size_t rows, int n, int m,
                                                               DeviatesFn deviates) {
  n = std::max(n, 1);
  m = std::max(m, n);
  std::vector<std::size_t> hits;  // deviating rows, in order
  for (std::size_t r = 0; r < rows; ++r) {
    if (!deviates(r)) continue;
    hits.push_back(r);
    if (hits.size() < static_cast<std::size_t>(n)) continue;
    const std::size_t first = hits[hits.size() - static_cast<std::size_t>(n)];
    if (r - first < static_cast<std::size_t>(m)) return std::make_pair(first, r);
  }
  return std::nullopt;
}

// What detect() says about a trial whose audio lost frames to non-finite samples.
std::string lostFramesWarning(int trial, std::size_t lostBackground, std::size_t lostStage,
                              std::size_t stageFrames, bool noBackground) {
  std::string w = "trial " + std::to_string(trial) + ": ";
  if (lostStage > 0)
    w += std::to_string(lostStage) + " of " + std::to_string(stageFrames) +
         " actuation-stage frames";
  if (lostStage > 0 && lostBackground > 0) w += " and ";
  if (lostBackground > 0) w += std::to_string(lostBackground) + " audio-background frames";
  w += " hold non-finite audio samples and were left out (no evidence)";
  if (noBackground)
    w += "; no audio background frame is left, so nothing can be detected";
  else if (stageFrames > 0 && lostStage == stageFrames)
    w += "; no actuation-stage frame is left, so nothing can be detected";
  return w;
}

std::size_t lowerTime(const std::vector<double>& t, double x) {
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), x) - t.begin());
}

}  // namespace

std::string toString(AudioRule rule) {
  return rule == AudioRule::Transient ? "transient" : "paper";
}

AudioRule audioRuleFromString(const std::string& s) {
  if (s == "paper") return AudioRule::Paper;
  if (s == "transient") return AudioRule::Transient;
  throw Error("unknown audio rule '" + s + "' (paper, transient)");
}

int effectiveK(const ChannelDetectorParams& p, int channels) {
  if (p.k > 0) return std::min(p.k, channels);
  // ceil(channels / 3): 86 of 256 bands and 8 of 24 cells, the paper's numbers. (The paper
  // writes floor(256/3) = 86, but floor gives 85; its 86 is what we keep.)
  return std::max(1, (channels + 2) / 3);
}

struct EventDetector::Cache {
  std::optional<SpectrogramParams> spectrogramParams;
  Spectrogram spectrogram;

  // Audio: per trial, the actuation stage's frames with their band deviations sorted.
  struct AudioTable {
    std::size_t firstFrame = 0, frames = 0;
    // frames x bins, each row descending (a frame without evidence: all -infinity); frames x 1,
    // the row's k-th largest, without keepSortedRows.
    std::vector<float> sorted;
    bool shortBackground = false;
    // Offsets (from firstFrame) of the stage's frames with evidence, in order: the sequence the
    // rules run over (every frame when the audio is finite). Frames without evidence are left
    // out of it, of the background, and counted here.
    std::vector<std::size_t> evidence;
    std::size_t lostBackground = 0, lostStage = 0;
    std::size_t stageFrames = 0;  // the stage's frames, with evidence or not
    bool noBackground = false;    // the window holds no frame with evidence
  };
  std::optional<ChannelDetectorParams> audioBackground;
  std::vector<AudioTable> audio;

  // Tactile: per trial and array, the localization stage's samples.
  struct TactileTable {
    std::size_t firstSample = 0, samples = 0;
    // samples x cells, each row descending (samples x 1, the k-th largest, without
    // keepSortedRows). The unsorted deviations are not kept (they would double the table): a
    // touch's confirming run recomputes its n rows (the same arithmetic).
    std::vector<float> sorted;
    std::vector<float> atActuation;  // cells' deviations at actuate_start (empty if no sample)
    double actuationSampleTime = 0;
    bool shortBackground = false;
    ChannelBackground background;  // empty when the window holds no sample
  };
  std::optional<ChannelDetectorParams> tactileBackground;
  std::vector<std::vector<TactileTable>> tactile;  // [trial][array]
  // Without keepSortedRows: the k each table row was reduced to (audio; tactile per array).
  int audioK = 0;
  std::vector<int> tactileK;

  Timings timings;
  Counters counters;
};

EventDetector::EventDetector(const Session& session) : EventDetector(session, EventDetectorOptions{}) {}
EventDetector::EventDetector(const Session& session, EventDetectorOptions options)
    : session_(session), options_(options), cache_(std::make_unique<Cache>()) {}
EventDetector::~EventDetector() = default;

const Spectrogram& EventDetector::spectrogram() const { return cache_->spectrogram; }

std::vector<FrameRange> EventDetector::detectionFrames(const Spectrogram& S,
                                                       const ChannelDetectorParams& audio) const {
  std::vector<FrameRange> ranges;
  if (options_.wholeSpectrogram) return {{0, S.frames}};
  ranges.reserve(session_.trials.size());
  // Exactly the frames prepare() reads: [b0, b1) for the background, [b1, s1) searched. No
  // rule looks past them: the paper's n consecutive frames and the transient rule's window of
  // m both run over the stage's frames only.
  for (const Trial& t : session_.trials) {
    const std::size_t b0 = S.frameAtOrAfter(std::max(0.0, t.actuateStart - audio.backgroundSeconds));
    const std::size_t b1 = S.frameAtOrAfter(t.actuateStart);
    const std::size_t s1 = S.frameAtOrAfter(t.actuateEnd);
    ranges.emplace_back(std::min(b0, b1), std::max(b1, s1));
  }
  return ranges;
}
EventDetector::Timings EventDetector::lastTimings() const { return cache_->timings; }
EventDetector::Counters EventDetector::counters() const { return cache_->counters; }

void EventDetector::prepare(const DetectionParams& params,
                            const std::function<bool(double)>& progress) {
  Cache& c = *cache_;
  c.timings = {};
  const bool needSpectrogram = !c.spectrogramParams || !(*c.spectrogramParams == params.spectrogram);
  const bool keep = options_.keepSortedRows;
  // Without the sorted rows, a table answers for one k only.
  std::vector<int> tactileK;
  for (const auto& layout : session_.arrays) tactileK.push_back(effectiveK(params.tactile, layout.cellCount()));
  const int audioK = effectiveK(params.audio, params.spectrogram.bins);
  const bool needAudio = needSpectrogram || !c.audioBackground ||
                         !c.audioBackground->sameBackground(params.audio) || (!keep && c.audioK != audioK);
  const bool needTactile = !c.tactileBackground || !c.tactileBackground->sameBackground(params.tactile) ||
                           (!keep && c.tactileK != tactileK);
  // Progress shares: the whole spectrogram dominates when it has to be computed; otherwise the
  // audio tables do (they compute their frames).
  const double specShare = needSpectrogram && options_.wholeSpectrogram ? 0.8 : 0.0;
  auto report = [&](double f) { return !progress || progress(f); };
  const std::vector<float>& samples = session_.audio.samples;
  const double rate = session_.audio.sampleRate;

  if (needSpectrogram) {
    const auto t0 = Clock::now();
    c.spectrogramParams.reset();
    c.spectrogram = Spectrogram{};  // the old one's memory goes before the new one's comes
    // Ranged: no frame yet (the audio tables compute theirs below), only the geometry and the
    // flags of the frames that hold non-finite samples.
    c.spectrogram =
        options_.wholeSpectrogram
            ? computeSpectrogram(samples, rate, params.spectrogram,
                                 [&](double f) { return report(f * specShare); })
            : computeSpectrogram(samples, rate, params.spectrogram, std::vector<FrameRange>{});
    if (options_.wholeSpectrogram) c.counters.spectrogramFrames += c.spectrogram.frames;
    c.spectrogramParams = params.spectrogram;
    ++c.counters.spectrograms;
    c.timings.spectrogramSeconds = secondsSince(t0);
  }
  const auto t1 = Clock::now();
  Spectrogram& S = c.spectrogram;
  const int bins = S.bins;
  const std::size_t nTrials = session_.trials.size();

  if (needAudio) {
    c.audioBackground.reset();
    c.audio.assign(nTrials, {});
    // The frames each trial reads are computed a batch of trials at a time (all threads on a
    // batch), turned into the trial's sorted table and dropped: the tables are all the
    // thresholds need, so the spectrogram's frames are never all held at once (issue 18). A
    // background change computes them again; a threshold change or annotations do not.
    const std::vector<FrameRange> ranges = detectionFrames(S, params.audio);
    std::vector<float> scratch(keep ? 0 : static_cast<std::size_t>(bins));  // a row, without keepSortedRows
    constexpr std::size_t kTrialsPerBatch = 32;
    for (std::size_t batch = 0; batch < nTrials; batch += kTrialsPerBatch) {
      const std::size_t batchEnd = std::min(nTrials, batch + kTrialsPerBatch);
      Spectrogram computed;
      if (!options_.wholeSpectrogram) {
        const auto tf = Clock::now();
        computed = computeSpectrogram(
            samples, rate, params.spectrogram,
            std::vector<FrameRange>(ranges.begin() + static_cast<std::ptrdiff_t>(batch),
                                    ranges.begin() + static_cast<std::ptrdiff_t>(batchEnd)),
            {}, false);
        // A computed frame's flag is the whole story (a power overflow too).
        for (const FrameSpan& sp : computed.spans)
          for (std::size_t f = sp.begin; f < sp.end; ++f) S.noEvidence[f] = computed.noEvidence[f];
        c.counters.spectrogramFrames += computed.computedFrames();
        c.timings.spectrogramSeconds += secondsSince(tf);
      }
      const Spectrogram& F = options_.wholeSpectrogram ? S : computed;
      for (std::size_t ti = batch; ti < batchEnd; ++ti) {
        const Trial& t = session_.trials[ti];
        Cache::AudioTable& tab = c.audio[ti];
        const double bgStart = t.actuateStart - params.audio.backgroundSeconds;
        const std::size_t b0 = S.frameAtOrAfter(std::max(0.0, bgStart));
        const std::size_t b1 = S.frameAtOrAfter(t.actuateStart);
        const std::size_t s1 = S.frameAtOrAfter(t.actuateEnd);
        // Frames without evidence (non-finite samples) are neither background nor searched.
        const auto lost = [&](std::size_t f) { return S.noEvidence[f] != 0; };
        for (std::size_t f = b0; f < b1; ++f) tab.lostBackground += lost(f) ? 1 : 0;
        for (std::size_t f = b1; f < s1; ++f) tab.lostStage += lost(f) ? 1 : 0;
        // Short: the window lost more than a hop to the recording's start or to frames without
        // evidence (or has no frames).
        const double expected = params.audio.backgroundSeconds * S.sampleRate / S.hop;
        const std::size_t usable = b1 - b0 - tab.lostBackground;
        tab.shortBackground = bgStart < 0 || double(usable) + 1.0 < expected;
        tab.firstFrame = b1;
        tab.stageFrames = s1 - b1;
        tab.noBackground = usable == 0;
        if (usable == 0) continue;  // no background at all: nothing can be detected
        const ChannelBackground bg = makeBackground(
            b0, b1, bins, params.audio.stdFloor, [&](std::size_t r) { return F.frame(r); }, lost);
        tab.frames = s1 > b1 ? s1 - b1 : 0;
        const std::size_t stride = keep ? static_cast<std::size_t>(bins) : 1;
        tab.sorted.resize(tab.frames * stride);
        tab.evidence.reserve(tab.frames - tab.lostStage);
        for (std::size_t f = 0; f < tab.frames; ++f) {
          float* row = keep ? tab.sorted.data() + f * stride : scratch.data();
          if (lost(b1 + f)) {  // no deviation at all, and no NaN for the sort
            std::fill(row, row + bins, -std::numeric_limits<float>::infinity());
          } else {
            tab.evidence.push_back(f);
            deviations(F.frame(b1 + f), bg, bins, params.audio.twoSided, row);
            if (keep) {
              std::sort(row, row + bins, std::greater<float>());
            } else {  // the value the sorted row would hold at k-1
              std::nth_element(row, row + (audioK - 1), row + bins, std::greater<float>());
            }
          }
          if (!keep) tab.sorted[f] = row[audioK - 1];
        }
      }
      if (!report(specShare + (1 - specShare) * 0.5 * batchEnd / nTrials)) throw Error("cancelled");
    }
    S.noEvidenceFrames = 0;
    for (std::uint8_t flag : S.noEvidence) S.noEvidenceFrames += flag;
    c.audioBackground = params.audio;
    c.audioK = keep ? 0 : audioK;
    ++c.counters.audioTables;
  }

  if (needTactile) {
    c.tactileBackground.reset();
    c.tactile.assign(nTrials, {});
    const TactileData& D = session_.tactile;
    for (std::size_t ti = 0; ti < nTrials; ++ti) {
      const Trial& t = session_.trials[ti];
      c.tactile[ti].resize(session_.arrays.size());
      const double bgStart = t.localizeStart - params.tactile.backgroundSeconds;
      const std::size_t b0 = lowerTime(D.times, std::max(0.0, bgStart));
      const std::size_t b1 = lowerTime(D.times, t.localizeStart);
      const std::size_t s1 = lowerTime(D.times, t.localizeEnd);
      // The actuation-stage contact is read at the last sample at or before actuate_start.
      std::size_t actIndex = lowerTime(D.times, t.actuateStart);
      if (actIndex < D.times.size() && D.times[actIndex] > t.actuateStart && actIndex > 0) --actIndex;
      for (std::size_t a = 0; a < session_.arrays.size(); ++a) {
        const int cells = session_.arrays[a].cellCount();
        const int offset = session_.columnOffset(static_cast<int>(a));
        Cache::TactileTable& tab = c.tactile[ti][a];
        tab.firstSample = b1;
        tab.shortBackground = bgStart < 0 || b1 - b0 < 2;
        tab.background.begin = b0;
        tab.background.end = std::max(b0, b1);
        if (b1 <= b0) continue;
        auto row = [&](std::size_t r) {
          return D.values.data() + r * static_cast<std::size_t>(D.totalCells) + offset;
        };
        tab.background = makeBackground(b0, b1, cells, params.tactile.stdFloor, row);
        const ChannelBackground& bg = tab.background;
        tab.samples = s1 > b1 ? s1 - b1 : 0;
        const std::size_t stride = keep ? static_cast<std::size_t>(cells) : 1;
        const int k = tactileK[a];
        tab.sorted.resize(tab.samples * stride);
        std::vector<float> scratch(keep ? 0 : static_cast<std::size_t>(cells));
        for (std::size_t s = 0; s < tab.samples; ++s) {
          float* srt = keep ? tab.sorted.data() + s * stride : scratch.data();
          deviations(row(b1 + s), bg, cells, params.tactile.twoSided, srt);
          if (keep) {
            std::sort(srt, srt + cells, std::greater<float>());
          } else {
            std::nth_element(srt, srt + (k - 1), srt + cells, std::greater<float>());
            tab.sorted[s] = srt[k - 1];
          }
        }
        if (actIndex < D.times.size()) {
          tab.atActuation.resize(static_cast<std::size_t>(cells));
          deviations(row(actIndex), bg, cells, params.tactile.twoSided, tab.atActuation.data());
          tab.actuationSampleTime = D.times[actIndex];
        }
      }
      if (ti % 16 == 0 && !report(specShare + (1 - specShare) * (0.5 + 0.5 * ti / nTrials)))
        throw Error("cancelled");
    }
    c.tactileBackground = params.tactile;
    c.tactileK = keep ? std::vector<int>{} : tactileK;
    ++c.counters.tactileTables;
  }
  c.timings.backgroundSeconds = secondsSince(t1);
  report(1.0);
}

std::vector<std::uint32_t> EventDetector::audioCounts(std::size_t trial,
                                                     const DetectionParams& params) const {
  const Cache& c = *cache_;
  if (!options_.keepSortedRows)
    throw Error("audioCounts: this detector keeps only each frame's k-th deviation (keepSortedRows)");
  if (trial >= c.audio.size()) throw Error("audioCounts: no such trial (prepare first?)");
  const auto& at = c.audio[trial];
  const auto bins = static_cast<std::size_t>(c.spectrogram.bins);
  std::vector<std::uint32_t> out(at.frames);
  for (std::size_t f = 0; f < at.frames; ++f)
    out[f] = static_cast<std::uint32_t>(
        countAtLeast(at.sorted.data() + f * bins, c.spectrogram.bins, params.audio.sigma));
  return out;
}

std::vector<std::uint32_t> EventDetector::tactileCounts(std::size_t trial, std::size_t array,
                                                       const DetectionParams& params) const {
  const Cache& c = *cache_;
  if (!options_.keepSortedRows)
    throw Error("tactileCounts: this detector keeps only each sample's k-th deviation (keepSortedRows)");
  if (trial >= c.tactile.size() || array >= c.tactile[trial].size())
    throw Error("tactileCounts: no such trial or array (prepare first?)");
  const auto& tab = c.tactile[trial][array];
  const int cells = session_.arrays[array].cellCount();
  std::vector<std::uint32_t> out(tab.samples);
  for (std::size_t s = 0; s < tab.samples; ++s)
    out[s] = static_cast<std::uint32_t>(countAtLeast(
        tab.sorted.data() + s * static_cast<std::size_t>(cells), cells, params.tactile.sigma));
  return out;
}

namespace {

// The object's outward surface normal under an array at `pose`: the array's -z (session format:
// its +z points from the sensing face into what it touches), robot frame.
Eigen::Vector3d outwardNormal(const Pose& pose) {
  return -(pose.rotation.normalized() * Eigen::Vector3d::UnitZ());
}

// The recorded positions of `track` in [begin, end) that FreeSpaceParams keeps, in time order.
void appendFreeSpace(const PoseTrack& track, double begin, double end, const FreeSpaceParams& p,
                     int trial, int array, std::vector<FreeSpacePoint>& out) {
  if (!(end > begin) || p.maxPerArrayTrial <= 0) return;
  const Eigen::Vector3d endPosition = track.at(end).position;
  const auto& times = track.times();
  const auto& poses = track.poses();
  const auto lo = static_cast<std::size_t>(
      std::lower_bound(times.begin(), times.end(), begin) - times.begin());
  const auto hi = static_cast<std::size_t>(
      std::lower_bound(times.begin(), times.end(), end) - times.begin());
  std::vector<FreeSpacePoint> kept;
  for (std::size_t i = hi; i-- > lo;) {
    const Eigen::Vector3d& q = poses[i].position;
    if (!q.allFinite() || (q - endPosition).norm() < p.margin) continue;
    if (!kept.empty() && (q - kept.back().position).norm() < p.spacing) continue;
    kept.push_back({q, trial, array, times[i]});
    if (static_cast<int>(kept.size()) >= p.maxPerArrayTrial) break;
  }
  out.insert(out.end(), kept.rbegin(), kept.rend());
}


// The cells that deviate by at least sigma in `rows` consecutive rows of deviations (`dev`, rows
// x cells), each weighted by its largest deviation over them, and their weighted centroid (the
// array's centre when none deviates); then the centroid mapped by the array's pose at
// touch.time. The detector's confirming run and a manual touch are located alike.
void locateTouch(const Session& session, std::size_t a, const float* dev, std::size_t rows,
                 float sigma, ArrayTouch& touch) {
  const TactileArrayLayout& layout = session.arrays[a];
  const auto ucells = static_cast<std::size_t>(layout.cellCount());
  std::vector<float> weight(ucells, 0.0f);
  for (std::size_t s = 0; s < rows; ++s)
    for (std::size_t cidx = 0; cidx < ucells; ++cidx) {
      const float d = dev[s * ucells + cidx];
      if (d >= sigma) weight[cidx] = std::max(weight[cidx], d);
    }
  double total = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t cidx = 0; cidx < ucells; ++cidx)
    if (weight[cidx] > 0) {
      touch.cells.push_back(static_cast<int>(cidx));
      touch.cellWeights.push_back(weight[cidx]);
      centroid += weight[cidx] * layout.cellCentre(static_cast<int>(cidx));
      total += weight[cidx];
    }
  touch.centroidLocal = total > 0 ? Eigen::Vector3d(centroid / total) : Eigen::Vector3d::Zero();
  const auto poseIt = session.poses.find(layout.name);
  const Pose pose = poseIt != session.poses.end() ? poseIt->second.at(touch.time) : Pose{};
  touch.pointRobot = pose.apply(touch.centroidLocal);
}

// A touch of array `a` at `time` set by hand: located over the n samples from the first at or
// after `time`, their deviations measured against the trial's tactile background `bg` as the
// detector measures them. The samples may lie outside the localization stage (the precomputed
// table's span), so they are read from the session itself.
void manualTouch(const Session& session, std::size_t a, double time, const ChannelBackground& bg,
                 const ChannelDetectorParams& p, ArrayTouch& touch) {
  const TactileData& D = session.tactile;
  const int cells = session.arrays[a].cellCount();
  const auto ucells = static_cast<std::size_t>(cells);
  touch.touched = true;
  touch.time = time;
  touch.cells.clear();
  touch.cellWeights.clear();
  std::vector<float> dev;
  std::size_t rows = 0;
  if (bg.mean.size() == ucells && bg.std.size() == ucells) {
    const std::size_t first = lowerTime(D.times, time);
    rows = std::min(static_cast<std::size_t>(std::max(1, p.n)),
                    D.times.size() > first ? D.times.size() - first : 0);
    dev.resize(rows * ucells);
    const int offset = session.columnOffset(static_cast<int>(a));
    for (std::size_t s = 0; s < rows; ++s)
      deviations(D.values.data() + (first + s) * static_cast<std::size_t>(D.totalCells) + offset,
                 bg, cells, p.twoSided, dev.data() + s * ucells);
  }
  locateTouch(session, a, dev.data(), rows, static_cast<float>(p.sigma), touch);
}

bool sameTime(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

bool TrialDetection::anyManual() const {
  if (actuatedManual || excluded || !note.empty()) return true;
  return std::any_of(touchManual.begin(), touchManual.end(), [](char m) { return m != 0; });
}

bool TrialDetection::actuationDisagrees() const {
  return actuatedManual && actuated != detected.actuated;
}

bool TrialDetection::touchDisagrees(std::size_t array) const {
  if (array >= touchManual.size() || !touchManual[array] || array >= touches.size()) return false;
  const bool detectedTouched = array < detected.touched.size() && detected.touched[array];
  return touches[array].touched != detectedTouched;
}

bool TrialDetection::disagrees() const {
  if (actuationDisagrees()) return true;
  for (std::size_t a = 0; a < touchManual.size(); ++a)
    if (touchDisagrees(a)) return true;
  return false;
}

DetectionResult EventDetector::detect(const DetectionParams& params,
                                      const std::function<bool(double)>& progress) {
  return detect(params, Annotations{}, progress);
}

DetectionResult EventDetector::detect(const DetectionParams& params, const Annotations& annotations,
                                      const std::function<bool(double)>& progress) {
  prepare(params, progress);
  const Cache& c = *cache_;
  const Spectrogram& S = c.spectrogram;
  DetectionResult out;
  out.params = params;
  out.audioK = effectiveK(params.audio, S.bins);
  const int actuationArray = session_.arrayIndex(session_.actuationArray);
  std::vector<char> localizes(session_.arrays.size(), 0);
  for (const auto& name : session_.localizationArrays) {
    const int i = session_.arrayIndex(name);
    if (i >= 0) localizes[static_cast<std::size_t>(i)] = 1;
  }
  AnnotationCounts& counts = out.annotationCounts;

  out.trials.resize(session_.trials.size());
  for (std::size_t ti = 0; ti < session_.trials.size(); ++ti) {
    const Trial& trial = session_.trials[ti];
    TrialDetection& td = out.trials[ti];
    td.trial = trial.index;
    td.k = out.audioK;

    // Audio: the actuation stage.
    const auto& at = c.audio[ti];
    td.firstFrame = at.firstFrame;
    td.firstFrameTime = S.frames ? S.frameTime(std::min(at.firstFrame, S.frames - 1)) : 0;
    td.backgroundShort = at.shortBackground;
    td.audioBackgroundFramesLost = at.lostBackground;
    td.audioStageFramesLost = at.lostStage;
    if (at.lostBackground + at.lostStage > 0)
      out.warnings.push_back(lostFramesWarning(trial.index, at.lostBackground, at.lostStage,
                                               at.stageFrames, at.noBackground));
    const std::size_t bins = static_cast<std::size_t>(S.bins);
    const float sigmaA = static_cast<float>(params.audio.sigma);
    // The rules run over the frames with evidence only: row r is frame at.evidence[r] of the
    // stage, so a frame without evidence neither deviates nor ends a run.
    const std::size_t rows = at.evidence.size();
    const auto frameOf = [&](std::size_t r) { return at.firstFrame + at.evidence[r]; };
    // A row's k-th largest deviation: in the sorted row, or all the row keeps.
    const bool keep = options_.keepSortedRows;
    const std::size_t stride = keep ? bins : 1, col = keep ? static_cast<std::size_t>(out.audioK - 1) : 0;
    auto frameDeviates = [&](std::size_t r) { return at.sorted[at.evidence[r] * stride + col] >= sigmaA; };
    td.audioRule = params.audioRule;
    if (params.audioRule == AudioRule::Transient) {
      if (const auto w = firstWindow(rows, params.transient.n, params.transient.m, frameDeviates)) {
        td.actuated = true;
        td.actuationTime = S.frameTime(frameOf(w->first));
        td.actuationEndTime = S.frameTime(frameOf(w->second));
        td.actuationDeviatingFrames = std::max(1, params.transient.n);
      }
    } else if (const auto run = firstRun(rows, params.audio.n, frameDeviates)) {
      td.actuated = true;
      td.actuationTime = S.frameTime(frameOf(*run));
      td.actuationEndTime =
          S.frameTime(frameOf(*run + static_cast<std::size_t>(std::max(1, params.audio.n)) - 1));
      td.actuationDeviatingFrames = std::max(1, params.audio.n);
    }

    // Tactile: the localization stage, per array.
    td.touches.resize(session_.arrays.size());
    td.tactileBackgrounds.resize(session_.arrays.size());
    for (std::size_t a = 0; a < session_.arrays.size(); ++a) {
      const int cells = session_.arrays[a].cellCount();
      const auto& tab = c.tactile[ti][a];
      td.tactileBackgrounds[a] = tab.background;
      ArrayTouch& touch = td.touches[a];
      touch.array = static_cast<int>(a);
      td.backgroundShort = td.backgroundShort || tab.shortBackground;
      const int k = effectiveK(params.tactile, cells);
      const float sigmaT = static_cast<float>(params.tactile.sigma);
      const std::size_t ucells = static_cast<std::size_t>(cells);
      if (tab.firstSample < session_.tactile.times.size())
        touch.firstSampleTime = session_.tactile.times[tab.firstSample];
      const std::size_t tstride = keep ? ucells : 1, tcol = keep ? static_cast<std::size_t>(k - 1) : 0;
      const auto trun = firstRun(tab.samples, params.tactile.n,
                                 [&](std::size_t s) { return tab.sorted[s * tstride + tcol] >= sigmaT; });
      if (!trun) continue;
      touch.touched = true;
      touch.time = session_.tactile.times[tab.firstSample + *trun];
      // Cells that deviate during the confirming run, weighted by their largest deviation: the
      // run's deviations recomputed as prepare() computed them (the table keeps them sorted).
      const auto runRows = static_cast<std::size_t>(std::max(1, params.tactile.n));
      std::vector<float> dev(runRows * ucells);
      const int offset = session_.columnOffset(static_cast<int>(a));
      for (std::size_t s = 0; s < runRows; ++s)
        deviations(session_.tactile.values.data() +
                       (tab.firstSample + *trun + s) * static_cast<std::size_t>(session_.tactile.totalCells) +
                       offset,
                   tab.background, cells, params.tactile.twoSided, dev.data() + s * ucells);
      locateTouch(session_, a, dev.data(), runRows, sigmaT, touch);
    }

    // The detector's own verdicts, kept whatever the annotations say.
    td.detected.actuated = td.actuated;
    td.detected.actuationTime = td.actuationTime;
    td.detected.touched.resize(session_.arrays.size());
    td.detected.touchTimes.resize(session_.arrays.size());
    for (std::size_t a = 0; a < session_.arrays.size(); ++a) {
      td.detected.touched[a] = td.touches[a].touched ? 1 : 0;
      td.detected.touchTimes[a] = td.touches[a].touched ? td.touches[a].time
                                                        : std::numeric_limits<double>::quiet_NaN();
    }
    td.touchManual.assign(session_.arrays.size(), 0);

    // The researcher's labels replace the detector's values before any cloud is built, so the
    // clouds follow them exactly as they follow detected events.
    const auto annIt = annotations.find(trial.index);
    if (annIt != annotations.end()) {
      const TrialAnnotation& ann = annIt->second;
      td.note = ann.note;
      td.excluded = ann.excluded();
      if (ann.actuated || ann.actuationTime) {
        td.actuatedManual = true;
        const bool yes = ann.actuated.value_or(true);
        // A manual "yes" without an onset keeps the detector's onset when it has one.
        const double onset =
            !yes                ? std::numeric_limits<double>::quiet_NaN()
            : ann.actuationTime ? *ann.actuationTime
                                : td.detected.actuationTime;
        // The confirming window describes the detector's onset only.
        if (!(yes && td.detected.actuated && sameTime(onset, td.detected.actuationTime))) {
          td.actuationEndTime = std::numeric_limits<double>::quiet_NaN();
          td.actuationDeviatingFrames = 0;
        }
        td.actuated = yes;
        td.actuationTime = onset;
      }
      for (const auto& [name, time] : ann.touches) {
        const int ai = session_.arrayIndex(name);
        if (ai < 0) continue;  // validateAnnotations refuses these; here they are ignored
        const auto a = static_cast<std::size_t>(ai);
        td.touchManual[a] = 1;
        ArrayTouch& touch = td.touches[a];
        if (time) {
          manualTouch(session_, a, *time, td.tactileBackgrounds[a], params.tactile, touch);
        } else {
          const double firstSampleTime = touch.firstSampleTime;
          touch = ArrayTouch{};
          touch.array = ai;
          touch.firstSampleTime = firstSampleTime;
        }
      }
      if (!ann.empty()) ++counts.trials;
      if (td.actuatedManual) ++counts.actuated;
      for (char m : td.touchManual) counts.touches += m ? 1 : 0;
      if (td.excluded) ++counts.excluded;
      if (!td.note.empty()) ++counts.notes;
      if (td.disagrees()) ++counts.disagreements;
    }
    if (td.excluded) continue;  // an excluded trial says nothing about the object

    // T: the localization arrays' touches.
    for (std::size_t a = 0; a < session_.arrays.size(); ++a) {
      const ArrayTouch& touch = td.touches[a];
      if (!touch.touched || !localizes[a]) continue;
      const TactileArrayLayout& layout = session_.arrays[a];
      const auto poseIt = session_.poses.find(layout.name);
      const bool hasPose = poseIt != session_.poses.end();
      const Pose pose = hasPose ? poseIt->second.at(touch.time) : Pose{};
      const Eigen::Vector3d normal = hasPose ? outwardNormal(pose) : Eigen::Vector3d::Zero();
      if (params.densePerCell) {
        for (int cell : touch.cells)
          out.clouds.tactile.push_back({pose.apply(layout.cellCentre(cell)), trial.index,
                                        static_cast<int>(a), touch.time, normal});
      } else {
        out.clouds.tactile.push_back(
            {touch.pointRobot, trial.index, static_cast<int>(a), touch.time, normal});
      }
    }

    // A+ / A-: the actuation array's contact centroid at actuate_start. A trial in which that
    // array touched nothing gives no point (it says nothing about a place on the tool), unless
    // actuationPointWithoutTouch asks for the old point at the array's centre.
    if (actuationArray >= 0 &&
        (td.touches[static_cast<std::size_t>(actuationArray)].touched ||
         params.actuationPointWithoutTouch)) {
      const auto a = static_cast<std::size_t>(actuationArray);
      const TactileArrayLayout& layout = session_.arrays[a];
      const auto& tab = c.tactile[ti][a];
      Eigen::Vector3d local = Eigen::Vector3d::Zero();
      if (td.touches[a].touched) {
        local = td.touches[a].centroidLocal;
        double total = 0;
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        const float sigmaT = static_cast<float>(params.tactile.sigma);
        for (std::size_t cidx = 0; cidx < tab.atActuation.size(); ++cidx)
          if (tab.atActuation[cidx] >= sigmaT) {
            sum += tab.atActuation[cidx] * layout.cellCentre(static_cast<int>(cidx));
            total += tab.atActuation[cidx];
          }
        if (total > 0) local = sum / total;
      }
      const auto poseIt = session_.poses.find(layout.name);
      const Pose pose = poseIt != session_.poses.end() ? poseIt->second.at(trial.actuateStart) : Pose{};
      CloudPoint p{pose.apply(local), trial.index, actuationArray, trial.actuateStart,
                   poseIt != session_.poses.end() ? outwardNormal(pose) : Eigen::Vector3d::Zero()};
      (td.actuated ? out.clouds.positive : out.clouds.negative).push_back(p);
    }

    // Free space: every array's path from localize_start to its touch (or the trial's latest
    // touch, or localize_end), the positions near its end left out (FreeSpaceParams).
    double latestTouch = std::numeric_limits<double>::quiet_NaN();
    for (const ArrayTouch& touch : td.touches)
      if (touch.touched && !(touch.time <= latestTouch)) latestTouch = touch.time;
    for (std::size_t a = 0; a < session_.arrays.size(); ++a) {
      const auto poseIt = session_.poses.find(session_.arrays[a].name);
      if (poseIt == session_.poses.end() || poseIt->second.empty()) continue;
      const ArrayTouch& touch = td.touches[a];
      const double end = touch.touched              ? touch.time
                         : std::isfinite(latestTouch) ? latestTouch
                                                      : trial.localizeEnd;
      appendFreeSpace(poseIt->second, trial.localizeStart, end, params.freeSpace, trial.index,
                      static_cast<int>(a), out.clouds.freeSpace);
    }
  }
  if (progress) progress(1.0);
  return out;
}

}  // namespace actuate
