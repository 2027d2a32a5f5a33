#include "TrialTimeline.h"

#include <algorithm>
#include <cmath>

#include "Error.h"

namespace actuate {

namespace {

std::size_t lowerTime(const std::vector<double>& t, double x) {
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), x) - t.begin());
}

void checkTrial(const Session& session, std::size_t trial, const char* what) {
  if (trial >= session.trials.size())
    throw Error(std::string(what) + ": no trial " + std::to_string(trial) + " (the session has " +
                std::to_string(session.trials.size()) + ")");
}

TimelineTrial trialMarks(const Session& session, const EventDetector& prepared,
                         const DetectionParams& params, const DetectionResult& result,
                         std::size_t ti) {
  const Trial& t = session.trials[ti];
  const Spectrogram& S = prepared.spectrogram();
  TimelineTrial m;
  m.trial = ti;
  m.index = t.index;
  m.stages = {
      {StageKind::TactileBackground,
       std::max(0.0, t.localizeStart - params.tactile.backgroundSeconds), t.localizeStart},
      {StageKind::Localization, t.localizeStart, t.localizeEnd},
      {StageKind::AudioBackground, std::max(0.0, t.actuateStart - params.audio.backgroundSeconds),
       t.actuateStart},
      {StageKind::Actuation, t.actuateStart, t.actuateEnd},
  };
  const TrialDetection& td = result.trials[ti];
  m.actuated = td.actuated;
  m.actuationTime = td.actuationTime;
  m.actuationEndTime = td.actuationEndTime;
  m.backgroundShort = td.backgroundShort;
  m.actuationManual = td.actuatedManual;
  // Where nothing is manual the detector's values are those in use (a result read back from
  // events.csv may not fill `detected` at all).
  m.detectedActuated = td.actuatedManual ? td.detected.actuated : td.actuated;
  m.detectedActuationTime = td.actuatedManual ? td.detected.actuationTime : td.actuationTime;
  m.excluded = td.excluded;
  m.touches.resize(session.arrays.size());
  for (std::size_t a = 0; a < session.arrays.size(); ++a) {
    TimelineTouch& touch = m.touches[a];
    touch.array = static_cast<int>(a);
    touch.name = session.arrays[a].name;
    if (a < td.touches.size()) {
      touch.touched = td.touches[a].touched;
      touch.time = td.touches[a].time;
    }
    touch.manual = a < td.touchManual.size() && td.touchManual[a];
    const bool known = touch.manual && a < td.detected.touched.size() &&
                       a < td.detected.touchTimes.size();
    touch.detectedTouched = known ? td.detected.touched[a] != 0 : touch.touched;
    touch.detectedTime = known ? td.detected.touchTimes[a] : touch.time;
  }
  // The detector's searched frames start at the first frame at or after actuate_start.
  m.counts = prepared.audioCounts(ti, params);
  const std::size_t first = S.frameAtOrAfter(t.actuateStart);
  m.countTimes.resize(m.counts.size());
  for (std::size_t f = 0; f < m.counts.size(); ++f) m.countTimes[f] = S.frameTime(first + f);
  return m;
}

TimelineSpectrogram slice(const Spectrogram& S, double t0, double t1, std::size_t maxColumns) {
  TimelineSpectrogram out;
  out.bins = S.bins;
  out.binEdgesHz.resize(static_cast<std::size_t>(std::max(0, S.bins)) + 1);
  for (int b = 0; b <= S.bins; ++b) out.binEdgesHz[static_cast<std::size_t>(b)] = S.bandLowHz(b);
  if (S.frames == 0 || S.bins <= 0) return out;
  const std::size_t f0 = S.frameAtOrAfter(t0);
  std::size_t f1 = S.frameAtOrAfter(t1);
  while (f1 < S.frames && S.frameTime(f1) <= t1) ++f1;
  if (f1 <= f0) return out;
  out.firstFrame = f0;
  out.frames = f1 - f0;
  const std::size_t cap = std::max<std::size_t>(1, maxColumns);
  out.framesPerColumn = (out.frames + cap - 1) / cap;
  const std::size_t stride = out.framesPerColumn;
  out.columns = (out.frames + stride - 1) / stride;
  out.columnSeconds = stride * double(S.hop) / S.sampleRate;
  const auto bins = static_cast<std::size_t>(S.bins);
  out.db.resize(out.columns * bins);
  out.times.resize(out.columns);
  // The detector computes only the frames it reads; the others of the span come through the
  // spectrogram's LRU of tiles (Spectrogram::forEachFrame), so a view of any range, the whole
  // session's included, holds its columns and a few tiles, never the whole spectrogram.
  S.forEachFrame(f0, f1, [&](std::size_t f, const float* src) {
    const std::size_t c = (f - f0) / stride;
    float* dst = out.db.data() + c * bins;
    if ((f - f0) % stride == 0)
      std::copy(src, src + bins, dst);
    else
      for (std::size_t i = 0; i < bins; ++i) dst[i] = std::max(dst[i], src[i]);
  });
  for (std::size_t c = 0; c < out.columns; ++c) {
    const std::size_t a = f0 + c * stride;
    const std::size_t b = std::min(f1, a + stride);
    out.times[c] = 0.5 * (S.frameTime(a) + S.frameTime(b - 1));
  }
  return out;
}

}  // namespace

const char* stageName(StageKind kind) {
  switch (kind) {
    case StageKind::TactileBackground:
      return "tactile background";
    case StageKind::Localization:
      return "localization";
    case StageKind::AudioBackground:
      return "audio background";
    case StageKind::Actuation:
      return "actuation";
  }
  return "?";
}

const StageSpan& TimelineTrial::stage(StageKind kind) const {
  for (const auto& s : stages)
    if (s.kind == kind) return s;
  throw Error(std::string("TimelineTrial: no ") + stageName(kind) + " stage");
}

const TimelineTrial& TrialTimeline::current() const {
  for (const auto& t : trials)
    if (t.trial == trial) return t;
  throw Error("TrialTimeline: the chosen trial is not in the timeline");
}

TrialTimeline buildTrialTimeline(const Session& session, const EventDetector& prepared,
                                 const DetectionParams& params, const DetectionResult& result,
                                 std::size_t trial, bool wholeSession,
                                 const TimelineOptions& options) {
  checkTrial(session, trial, "buildTrialTimeline");
  if (result.trials.size() != session.trials.size())
    throw Error("buildTrialTimeline: the detection result has " +
                std::to_string(result.trials.size()) + " trials, the session " +
                std::to_string(session.trials.size()));
  const Spectrogram& S = prepared.spectrogram();
  if (S.frames == 0 && !session.audio.samples.empty())
    throw Error("buildTrialTimeline: the detector has not been prepared");

  TrialTimeline tl;
  tl.trial = trial;
  tl.wholeSession = wholeSession;
  tl.k = effectiveK(params.audio, S.bins);
  tl.sigma = params.audio.sigma;
  tl.n = params.audio.n;
  tl.rule = params.audioRule;
  tl.transientN = std::max(1, params.transient.n);
  tl.transientM = std::max(tl.transientN, params.transient.m);
  const double duration = session.duration();
  if (wholeSession) {
    tl.trials.reserve(session.trials.size());
    for (std::size_t ti = 0; ti < session.trials.size(); ++ti)
      tl.trials.push_back(trialMarks(session, prepared, params, result, ti));
    tl.t0 = 0;
    tl.t1 = duration;
  } else {
    tl.trials.push_back(trialMarks(session, prepared, params, result, trial));
    const TimelineTrial& m = tl.trials.front();
    double lo = m.stages.front().start, hi = m.stages.front().end;
    for (const auto& s : m.stages) {
      lo = std::min(lo, s.start);
      hi = std::max(hi, s.end);
    }
    tl.t0 = std::max(0.0, lo - options.marginSeconds);
    tl.t1 = hi + options.marginSeconds;
    if (duration > 0) tl.t1 = std::min(tl.t1, duration);
    tl.t1 = std::max(tl.t1, tl.t0);
  }
  tl.spectrogram = slice(S, tl.t0, tl.t1, options.maxColumns);
  return tl;
}

TactileFrame tactileFrameAt(const Session& session, const DetectionResult& detection,
                            std::size_t trial, double time) {
  checkTrial(session, trial, "tactileFrameAt");
  if (detection.trials.size() != session.trials.size())
    throw Error("tactileFrameAt: the detection result has " +
                std::to_string(detection.trials.size()) + " trials, the session " +
                std::to_string(session.trials.size()));
  const TrialDetection& td = detection.trials[trial];
  if (td.tactileBackgrounds.size() != session.arrays.size() ||
      td.touches.size() != session.arrays.size())
    throw Error("tactileFrameAt: the detection of trial " + std::to_string(trial) +
                " has no tactile background for the session's " +
                std::to_string(session.arrays.size()) + " arrays (not made by EventDetector?)");
  const TactileData& D = session.tactile;
  const ChannelDetectorParams& P = detection.params.tactile;
  TactileFrame out;
  out.trial = trial;
  out.time = time;
  out.sigma = P.sigma;
  out.twoSided = P.twoSided;
  out.n = std::max(1, P.n);
  out.hasSample = !D.times.empty();
  if (out.hasSample) {
    std::size_t i = lowerTime(D.times, time);
    if (i >= D.times.size()) i = D.times.size() - 1;
    if (i > 0 && std::abs(D.times[i - 1] - time) <= std::abs(D.times[i] - time)) --i;
    out.sample = i;
    out.sampleTime = D.times[i];
  }
  // The detector's window (the same for every array of the trial).
  if (!td.tactileBackgrounds.empty()) {
    out.backgroundBegin = td.tactileBackgrounds.front().begin;
    out.backgroundEnd = td.tactileBackgrounds.front().end;
  }
  const float sigma = static_cast<float>(P.sigma);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  out.arrays.resize(session.arrays.size());
  for (std::size_t a = 0; a < session.arrays.size(); ++a) {
    const TactileArrayLayout& layout = session.arrays[a];
    const ChannelBackground& bg = td.tactileBackgrounds[a];
    TactileArrayFrame& f = out.arrays[a];
    const int cells = layout.cellCount();
    const auto ucells = static_cast<std::size_t>(cells);
    const int offset = session.columnOffset(static_cast<int>(a));
    f.array = static_cast<int>(a);
    f.name = layout.name;
    f.rows = layout.rows;
    f.cols = layout.cols;
    f.k = effectiveK(P, cells);
    const float* row =
        out.hasSample
            ? D.values.data() + out.sample * static_cast<std::size_t>(D.totalCells) + offset
            : nullptr;
    f.raw.assign(ucells, nan);
    if (row) std::copy(row, row + cells, f.raw.begin());

    // The detector's background, as it measured the deviations.
    const bool hasBg = !bg.empty() && bg.mean.size() == ucells && bg.std.size() == ucells;
    f.mean = hasBg ? bg.mean : std::vector<float>(ucells, nan);
    f.stddev = hasBg ? bg.std : std::vector<float>(ucells, nan);
    f.z.assign(ucells, nan);
    f.deviating.assign(ucells, 0);
    if (hasBg && row) {
      for (std::size_t c = 0; c < ucells; ++c) {
        f.z[c] = bg.z(c, row[c]);
        f.deviating[c] = deviation(f.z[c], P.twoSided) >= sigma ? 1 : 0;
        f.deviatingCount += f.deviating[c];
      }
    }

    // The detector's touch.
    const ArrayTouch& touch = td.touches[a];
    if (touch.touched) f.touchTime = touch.time;
    f.touched = !std::isnan(f.touchTime) && f.touchTime <= time;
  }
  return out;
}

}  // namespace actuate
