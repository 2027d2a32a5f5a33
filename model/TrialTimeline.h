#pragma once
// What the timeline and tactile views show for one trial (or the whole session), as plain data:
// the spectrogram slice, the stages, the audio detector's per-frame counts, the detected events,
// and the tactile arrays' readings against their background at one instant. No Qt, no VTK: the
// views (widgets/TimelineView, widgets/TactileHeatmapView) only draw what these functions return,
// and the tests check these numbers against the session and the detector directly.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "EventDetector.h"
#include "Session.h"

namespace actuate {

enum class StageKind { TactileBackground, Localization, AudioBackground, Actuation };
// "tactile background", "localization", "audio background", "actuation".
const char* stageName(StageKind kind);

struct StageSpan {
  StageKind kind = StageKind::Localization;
  double start = 0, end = 0;  // seconds
};

struct TimelineTouch {
  int array = -1;  // index into Session::arrays
  std::string name;
  bool touched = false;
  double time = std::numeric_limits<double>::quiet_NaN();  // the touch time in use
  // The touch (or its absence) is the researcher's (TrialDetection::touchManual); then
  // detectedTouched/detectedTime are the detector's own, drawn faintly beside it.
  bool manual = false;
  bool detectedTouched = false;
  double detectedTime = std::numeric_limits<double>::quiet_NaN();
};

// One trial's marks on the timeline.
struct TimelineTrial {
  std::size_t trial = 0;  // position in Session::trials
  int index = 0;          // Trial::index
  // Always four, in this order: tactile background [max(0, localizeStart - tactile
  // backgroundSeconds), localizeStart], localization [localizeStart, localizeEnd], audio
  // background [max(0, actuateStart - audio backgroundSeconds), actuateStart], actuation
  // [actuateStart, actuateEnd]. The background windows are those EventDetector uses.
  std::vector<StageSpan> stages;
  bool actuated = false;
  double actuationTime = std::numeric_limits<double>::quiet_NaN();  // detected; NaN when none
  // The last frame of the window that confirmed it (TrialDetection::actuationEndTime): the
  // timeline shades [actuationTime, actuationEndTime] as the rule's window. NaN when none.
  double actuationEndTime = std::numeric_limits<double>::quiet_NaN();
  // The verdict and onset are the researcher's (TrialDetection::actuatedManual); the detector's
  // own beside them. `excluded`: the trial is left out of the clouds (drawn hatched).
  bool actuationManual = false;
  bool detectedActuated = false;
  double detectedActuationTime = std::numeric_limits<double>::quiet_NaN();
  bool excluded = false;
  std::vector<TimelineTouch> touches;  // one per array of Session::arrays
  // The audio detector's searched frames (the actuation stage's): per frame, how many bands
  // deviate by at least sigma (EventDetector::audioCounts), and the frame's centre time.
  std::vector<double> countTimes;
  std::vector<std::uint32_t> counts;
  bool backgroundShort = false;

  const StageSpan& stage(StageKind kind) const;
};

// A slice of the spectrogram: `columns` columns of `bins` bands each. Without decimation a column
// is one frame; when the span holds more frames than TimelineOptions::maxColumns, consecutive
// frames are merged `framesPerColumn` at a time, each column taking the largest dB value of its
// frames per band, so that short sounds stay visible in a whole-session overview.
struct TimelineSpectrogram {
  std::size_t columns = 0;
  int bins = 0;
  std::vector<float> db;       // columns x bins, row-major, dB
  std::vector<double> times;   // centre time of each column (a frame's centre time when 1:1)
  double columnSeconds = 0;    // time one column covers (framesPerColumn * hop / rate)
  std::size_t firstFrame = 0;  // first spectrogram frame in the slice
  std::size_t frames = 0;      // spectrogram frames in the slice
  std::size_t framesPerColumn = 1;
  std::vector<double> binEdgesHz;  // bins + 1 edges: band b covers [edge b, edge b+1)

  float value(std::size_t column, int bin) const {
    return db[column * static_cast<std::size_t>(bins) + static_cast<std::size_t>(bin)];
  }
};

struct TrialTimeline {
  double t0 = 0, t1 = 0;  // the time span shown, seconds
  bool wholeSession = false;
  std::size_t trial = 0;  // the chosen trial (position in Session::trials)
  TimelineSpectrogram spectrogram;
  // The audio detector's thresholds: a frame deviates when at least k bands are sigma away.
  int k = 0;
  double sigma = 0;
  int n = 0;
  // The audio rule that decided (DetectionParams::audioRule) and the transient rule's n of m.
  AudioRule rule = AudioRule::Paper;
  int transientN = 0, transientM = 0;
  // The chosen trial alone, or (wholeSession) every trial of the session in order.
  std::vector<TimelineTrial> trials;

  // The chosen trial's marks.
  const TimelineTrial& current() const;
};

struct TimelineOptions {
  std::size_t maxColumns = 4000;  // spectrogram columns at most (decimation above)
  double marginSeconds = 0.3;     // shown before the earliest background and after actuateEnd
};

// The timeline of trial `trial` (a position in session.trials): the span from the earlier of its
// two background windows to actuateEnd, widened by the margin and clipped to the recording, or
// the whole recording when `wholeSession` is set (then every trial's marks are included).
// `prepared` must have been prepare()d (or detect()ed) with `params` on `session`, and `result`
// must be its detection with `params`. Throws actuate::Error when the trial is out of range,
// the detector is not prepared, or the result does not match the session.
TrialTimeline buildTrialTimeline(const Session& session, const EventDetector& prepared,
                                 const DetectionParams& params, const DetectionResult& result,
                                 std::size_t trial, bool wholeSession = false,
                                 const TimelineOptions& options = {});

// One tactile array at one sample, against the trial's tactile background: the detector's own
// (TrialDetection::tactileBackgrounds), so the heatmap shows the numbers the detection used.
struct TactileArrayFrame {
  int array = -1;  // index into Session::arrays
  std::string name;
  int rows = 0, cols = 0;
  std::vector<float> raw;     // rows*cols readings at the sample (cell r*cols + c)
  std::vector<float> mean;    // background mean per cell; NaN when there is no background
  std::vector<float> stddev;  // background (population) std, floored at stdFloor; NaN likewise
  std::vector<float> z;       // (raw - mean) / std; NaN when there is no background
  std::vector<std::uint8_t> deviating;  // |z| >= sigma (two-sided) or z >= sigma (one-sided)
  int deviatingCount = 0;
  int k = 0;  // cells that must deviate for a touch (effectiveK of the tactile params)
  // The detector's touch event of this array in this trial (first run of n samples of the
  // localization stage with at least k deviating cells): its time (NaN when none), and whether
  // it has happened by the frame's time.
  double touchTime = std::numeric_limits<double>::quiet_NaN();
  bool touched = false;

  int cellCount() const { return rows * cols; }
};

struct TactileFrame {
  std::size_t trial = 0;   // position in Session::trials
  double time = 0;         // the time asked for
  bool hasSample = false;  // false when the session has no tactile samples
  std::size_t sample = 0;  // the sample nearest `time`
  double sampleTime = 0;
  // Tactile background: samples [backgroundBegin, backgroundEnd), those with times in
  // [max(0, localizeStart - backgroundSeconds), localizeStart), as EventDetector took them.
  std::size_t backgroundBegin = 0, backgroundEnd = 0;
  bool hasBackground() const { return backgroundEnd > backgroundBegin; }
  // The detection's tactile parameters (DetectionResult::params).
  double sigma = 0;
  bool twoSided = true;
  int n = 0;                              // consecutive samples that make a touch
  std::vector<TactileArrayFrame> arrays;  // one per Session::arrays, in order
};

// The tactile arrays of trial `trial` at `time` against `detection`'s backgrounds, parameters
// and touches: one source of truth, so the heatmap never disagrees with the detection it is
// shown beside (it recomputes nothing from the current parameters, which may be newer than the
// detection while a re-detection runs or after one failed). `detection` must be
// EventDetector::detect()'s on `session`. Throws actuate::Error when the trial is out of range
// or the detection does not match the session (or carries no backgrounds). Cheap (a few
// thousand operations per array), so that a view can call it for every cursor move.
TactileFrame tactileFrameAt(const Session& session, const DetectionResult& detection,
                            std::size_t trial, double time);

}  // namespace actuate
