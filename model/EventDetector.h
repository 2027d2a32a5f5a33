#pragma once
// Audio and tactile event detection (the paper's method) and the event clouds T, A+, A-.
//
// A background model holds each channel's (audio band or tactile cell) mean and standard
// deviation over a window before a stage. A sample deviates when at least k channels are at least
// sigma standard deviations from their means; n consecutive deviating samples make an event.
//
// Thresholds are cheap to change: EventDetector precomputes, for every sample of every searched
// stage, its channels' deviations sorted in descending order. A sample deviates for (k, sigma)
// exactly when its k-th largest deviation is >= sigma, so re-detection is one lookup per sample.
// Only a change of spectrogram or background parameters redoes that precomputation.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "Annotations.h"
#include "Session.h"
#include "Spectrogram.h"

namespace actuate {

struct ChannelDetectorParams {
  double sigma = 2.5;
  int k = -1;  // channels that must deviate; -1: ceil(channels / 3), i.e. 86 of 256, 8 of 24
  int n = 5;   // consecutive deviating samples
  bool twoSided = true;
  double backgroundSeconds = 0.5;
  double stdFloor = 0.5;  // standard deviations below this are raised to it (dB or raw units)

  // The background-dependent part; a change here redoes the precomputation.
  bool sameBackground(const ChannelDetectorParams& o) const {
    return twoSided == o.twoSided && backgroundSeconds == o.backgroundSeconds && stdFloor == o.stdFloor;
  }
};

// Which frames of deviating audio make an actuation event (docs/detection.md, "Short sounds").
enum class AudioRule {
  Paper,      // audio.n consecutive deviating frames: the paper's rule, the default
  Transient,  // at least transient.n deviating frames among transient.m consecutive frames
};
std::string toString(AudioRule rule);                // "paper", "transient"
AudioRule audioRuleFromString(const std::string& s);  // throws Error on an unknown name

// The transient rule's numbers: n deviating frames within a window of m (m >= n >= 1). The
// default, one frame, is an onset rule: with the 13.3 ms hop and 26.6 ms frame a 10 ms click
// sounds in at most 3 frames, and in the second of them often too faintly (docs/detection.md).
struct TransientRuleParams {
  int n = 1;
  int m = 1;
  bool operator==(const TransientRuleParams& o) const { return n == o.n && m == o.m; }
};

// Free-space points (EventClouds::freeSpace): the array centres' recorded positions on the way
// to a trial's touch. An array's path ends at its own touch time, or (an array that did not
// touch: it may still have been pressed against the tool undetected) at the trial's latest
// touch, or at localize_end when nothing touched. Only positions at least `margin` from the
// array's position at that end are kept (a pressed-in or undetected contact stays out), thinned
// so that consecutive kept points lie at least `spacing` apart, walking back from the end (the
// points nearest the surface first), at most `maxPerArrayTrial` of them.
struct FreeSpaceParams {
  double margin = 0.01;     // m
  double spacing = 0.005;   // m
  int maxPerArrayTrial = 20;
  bool operator==(const FreeSpaceParams& o) const {
    return margin == o.margin && spacing == o.spacing && maxPerArrayTrial == o.maxPerArrayTrial;
  }
};

struct DetectionParams {
  SpectrogramParams spectrogram;
  ChannelDetectorParams audio{2.5, -1, 5, true, 0.5, 0.5};
  ChannelDetectorParams tactile{2.5, -1, 5, true, 1.0, 1.0};
  bool densePerCell = false;  // T gets one point per deviating cell instead of one per touch
  AudioRule audioRule = AudioRule::Paper;  // selectable per tool; the paper's rule by default
  TransientRuleParams transient;           // used only by AudioRule::Transient
  FreeSpaceParams freeSpace;               // EventClouds::freeSpace
  // A trial whose actuation array touched nothing gives no A+/A- point; true: a point at the
  // array's centre, as before issue 15.
  bool actuationPointWithoutTouch = false;
};

// k actually used for a detector with `channels` channels.
int effectiveK(const ChannelDetectorParams& p, int channels);

// A background model: each channel's mean and (population) standard deviation over a window of
// rows (tactile samples), the standard deviation floored at stdFloor. The detector's own: what
// it measured deviations against, so that a view showing z-scores shows the same numbers.
struct ChannelBackground {
  std::size_t begin = 0, end = 0;  // the window: rows [begin, end)
  std::vector<float> mean, std;    // per channel; empty when the window holds no row
  bool empty() const { return mean.empty(); }
  // Channel c's reading v in standard deviations from its mean, signed.
  float z(std::size_t c, float v) const { return (v - mean[c]) / std[c]; }
};

// What the detector compares with sigma: |z| (two-sided) or z (one-sided).
inline float deviation(float z, bool twoSided) { return twoSided ? std::abs(z) : z; }

struct ArrayTouch {
  int array = -1;  // index into Session::arrays
  bool touched = false;
  double time = std::numeric_limits<double>::quiet_NaN();  // first sample of the run
  std::vector<int> cells;           // cells deviating over the confirming run
  std::vector<float> cellWeights;   // their largest deviation (sigmas) over the run
  Eigen::Vector3d centroidLocal = Eigen::Vector3d::Zero();  // weighted, array frame
  Eigen::Vector3d pointRobot = Eigen::Vector3d::Zero();     // mapped by the pose at `time`
  double firstSampleTime = 0;  // of the localization stage
};

struct TrialDetection {
  int trial = 0;
  bool actuated = false;
  double actuationTime = std::numeric_limits<double>::quiet_NaN();
  // The rule that decided (the parameters' audioRule) and, when it fired, its confirming window:
  // frames [actuationTime's frame, actuationEndTime's frame] (n frames for the paper's rule; at
  // most m for the transient rule, from its first to its last deviating frame).
  AudioRule audioRule = AudioRule::Paper;
  double actuationEndTime = std::numeric_limits<double>::quiet_NaN();
  int actuationDeviatingFrames = 0;  // deviating frames in that window
  double firstFrameTime = 0;  // first frame of the actuation stage
  std::size_t firstFrame = 0;
  int k = 0;  // audio k used
  std::vector<ArrayTouch> touches;  // one per array of Session::arrays (untouched ones too)
  // One per array of Session::arrays: the tactile background the touches were detected against
  // (the window before localize_start; empty where it holds no sample).
  std::vector<ChannelBackground> tactileBackgrounds;
  bool backgroundShort = false;  // a background window was cut short
  // Audio frames without evidence (non-finite samples; docs/detection.md, "Frames without
  // evidence") in the audio background window and in the actuation stage, left out of both.
  std::size_t audioBackgroundFramesLost = 0, audioStageFramesLost = 0;

  // Annotations (model/Annotations.h) applied by EventDetector::detect. Where a value is manual,
  // `actuated`/`actuationTime`/`touches[a]` above hold the researcher's value and `detected`
  // below the detector's own, so a view can show both and say when they disagree.
  bool excluded = false;            // left out of every cloud (an annotation's exclude: true)
  bool actuatedManual = false;      // actuated (and actuationTime) come from an annotation
  std::vector<char> touchManual;    // one per array: touches[a] comes from an annotation
  std::string note;                 // the annotation's note
  struct Detected {
    bool actuated = false;
    double actuationTime = std::numeric_limits<double>::quiet_NaN();
    std::vector<char> touched;      // one per array
    std::vector<double> touchTimes; // one per array; NaN where untouched
  } detected;                       // always filled, manual values or not
  // A manual verdict or touch, an exclusion or a note applies to the trial.
  bool anyManual() const;
  // A manual actuation verdict that the detector contradicts (manual yes, detector no, or the
  // reverse), or a manual touch/no-touch the detector contradicts.
  bool actuationDisagrees() const;
  bool touchDisagrees(std::size_t array) const;
  bool disagrees() const;
};

struct CloudPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // robot frame
  int trial = 0;
  int array = -1;
  double time = 0;
  // The object's outward surface normal at the point, robot frame: the array's -z at `time`
  // (session format: the array's +z points into what it touches). Zero when unknown.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

// A point an array passed through before it touched: outside the object.
struct FreeSpacePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // robot frame
  int trial = 0;
  int array = -1;
  double time = 0;
};

struct EventClouds {
  std::vector<CloudPoint> tactile;  // T
  std::vector<CloudPoint> positive; // A+
  std::vector<CloudPoint> negative; // A-
  std::vector<FreeSpacePoint> freeSpace;  // approach paths (registration's free-space term)
};

struct DetectionResult {
  std::vector<TrialDetection> trials;
  EventClouds clouds;
  int audioK = 0;
  // The parameters detect() was given (the defaults for a result read back from events.csv,
  // which carries no backgrounds either).
  DetectionParams params;
  // One line per trial whose audio lost frames to non-finite samples (empty for finite audio).
  std::vector<std::string> warnings;
  // What the annotations changed (all zero without annotations).
  AnnotationCounts annotationCounts;
};

// How the detector computes its spectrogram.
struct EventDetectorOptions {
  // false (the default): only the frames the detection reads, each trial's audio background
  // window and actuation stage, computed a batch of trials at a time and dropped once their
  // sorted tables are built (issue 18: none of an hour's 277 MB is held). true: every frame of
  // the recording, computed once and kept, as before; the detection is identical either way
  // (tests/detect/test_spectrogram_ranges.cpp), this is the reference it is checked against.
  bool wholeSpectrogram = false;
  // true (the default): every row of the tables keeps all its deviations sorted, so any k and
  // sigma re-detect by lookup, and audioCounts/tactileCounts work (the workbench's sliders and
  // plots). false: each row keeps only its k-th largest deviation, for the k of the last
  // prepare(), which is all detect() reads: a one-shot detection (actuate-cli) holds 1/256 of
  // an hour's 78 MB audio table and 1/24 of its tactile one. The detection is the same either way;
  // a change of k prepares the tables again, and audioCounts/tactileCounts throw Error.
  bool keepSortedRows = true;
};

class EventDetector {
 public:
  // Keeps a reference: the session must outlive the detector.
  explicit EventDetector(const Session& session);
  EventDetector(const Session& session, EventDetectorOptions options);
  ~EventDetector();
  EventDetector(const EventDetector&) = delete;
  EventDetector& operator=(const EventDetector&) = delete;

  // Computes what `params` needs and is not cached yet (spectrogram, backgrounds, sorted
  // deviations). progress(fraction) may return false to cancel (throws Error("cancelled")).
  void prepare(const DetectionParams& params, const std::function<bool(double)>& progress = {});
  // Thresholds the precomputed tables (preparing first if needed) and builds the clouds.
  DetectionResult detect(const DetectionParams& params,
                         const std::function<bool(double)>& progress = {});
  // The same with the researcher's annotations applied (model/Annotations.h): manual verdicts,
  // onsets and touches replace the detector's, excluded trials contribute to no cloud. A manual
  // touch at time t takes the cells that deviate (>= tactile sigma, against the trial's tactile
  // background) over the n samples from t, weighted as the detector weighs them; when none
  // does, the array's centre. Annotations must be valid for the session (validateAnnotations);
  // an annotation of a trial the session lacks is ignored. Only thresholding reruns: the
  // precomputed tables are reused, so re-applying annotations costs what a threshold change does.
  DetectionResult detect(const DetectionParams& params, const Annotations& annotations,
                         const std::function<bool(double)>& progress = {});

  // Per sample of a trial's searched stage, how many channels deviate by at least sigma (what
  // the GUI plots against the k line). Separate from detect(): they cost a binary search per
  // sample, several times the detection itself. Need a prepare()d detector that keeps its
  // sorted rows (EventDetectorOptions::keepSortedRows); otherwise they throw Error.
  std::vector<std::uint32_t> audioCounts(std::size_t trial, const DetectionParams& params) const;
  std::vector<std::uint32_t> tactileCounts(std::size_t trial, std::size_t array,
                                           const DetectionParams& params) const;

  // The detector's spectrogram: its geometry and every frame's noEvidence flag; its frames are
  // computed when read (Spectrogram::frame, forEachFrame), or all held with wholeSpectrogram.
  const Spectrogram& spectrogram() const;
  // The frames the detection reads with these background parameters: per trial, from the first
  // frame of its audio background window to the end of its actuation stage.
  std::vector<FrameRange> detectionFrames(const Spectrogram& shape,
                                          const ChannelDetectorParams& audio) const;
  // Times spent in the last prepare(), for reports and benchmarks.
  struct Timings {
    double spectrogramSeconds = 0, backgroundSeconds = 0;
  };
  Timings lastTimings() const;
  // How often each precomputation has run (to check what a parameter change invalidates).
  // spectrograms: how often new spectrogram parameters were taken up. spectrogramFrames:
  // frames transformed in all. The detector keeps the audio tables, not the frames they came
  // from (issue 18: a one-hour session's stages would hold 99 MB besides the tables' 77 MB), so
  // a background change (audioTables) transforms its trials' frames again; a threshold change
  // or annotations transform nothing.
  struct Counters {
    int spectrograms = 0, audioTables = 0, tactileTables = 0;
    std::size_t spectrogramFrames = 0;
  };
  Counters counters() const;

 private:
  struct Cache;
  const Session& session_;
  EventDetectorOptions options_;
  std::unique_ptr<Cache> cache_;
};

}  // namespace actuate
