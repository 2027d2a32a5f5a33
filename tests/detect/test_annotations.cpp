// Manual annotations (issue 17, model/Annotations.h): the researcher's verdicts, touches and
// exclusions replace the detector's before the clouds are built. Checked on a session built in
// code, where a manual touch's cells and weights are known exactly, and on simulated sessions,
// against the unannotated detection of the same session (everything not annotated must stay
// exactly as it was) and the session's own raw data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "SyntheticSession.h"
#include "model/Annotations.h"
#include "model/Error.h"
#include "model/EventDetector.h"
#include "model/Pipeline.h"
#include "model/TrialTimeline.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

namespace actuate {
namespace {

bool samePoint(const CloudPoint& a, const CloudPoint& b) {
  return a.position == b.position && a.trial == b.trial && a.array == b.array && a.time == b.time &&
         a.normal == b.normal;
}
bool samePoint(const FreeSpacePoint& a, const FreeSpacePoint& b) {
  return a.position == b.position && a.trial == b.trial && a.array == b.array && a.time == b.time;
}

// `cloud` without the points that `drop` selects, in order.
template <typename P, typename Pred>
std::vector<P> without(const std::vector<P>& cloud, Pred drop) {
  std::vector<P> out;
  for (const P& p : cloud)
    if (!drop(p)) out.push_back(p);
  return out;
}

template <typename P>
void expectSameCloud(const std::vector<P>& a, const std::vector<P>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_TRUE(samePoint(a[i], b[i])) << what << " point " << i << " (trial " << a[i].trial
                                       << ", array " << a[i].array << ")";
}

template <typename P>
std::size_t countOf(const std::vector<P>& cloud, int trial, int array = -1) {
  return static_cast<std::size_t>(std::count_if(cloud.begin(), cloud.end(), [&](const P& p) {
    return p.trial == trial && (array < 0 || p.array == array);
  }));
}

TrialAnnotation annotation(int trial) {
  TrialAnnotation a;
  a.trial = trial;
  return a;
}

Annotations only(const TrialAnnotation& a) {
  Annotations all;
  setAnnotation(all, a);
  return all;
}

// ---------------------------------------------------------------------------------------------
// Built in code: the exact session's one array f3 (localization and actuation), moving on a
// line, two trials. Trial 0 (localization [3, 5), actuation [5, 6.5)): cells 0-7 press from
// 3.8 s to 4.3 s (the detector's touch); from 4.3 s cell 13 reads +200, cell 14 +100 and cell 15
// +20 for two samples, then +400, until 6.5 s (three cells: fewer than k = 8, so no detected
// touch). Trial 1 (localization [9, 11)): nothing touches. The background is a constant 500, so
// its std is floored to 1 and a cell's deviation is its rise in raw units.

Eigen::Vector3d f3Position(double t) { return {0.5 + 0.013 * t, 0.1 - 0.007 * t, 0.2 + 0.002 * t}; }

Session builtSession() {
  Session s = testing::exactSession(16.0, {{0, 3.0, 5.0, 5.0, 6.5}, {1, 9.0, 11.0, 11.0, 12.5}});
  for (std::size_t k = 0; k < s.tactile.times.size(); ++k) {
    const double t = s.tactile.times[k];
    float* row = s.tactile.values.data() + k * 24;
    if (t > 3.795 && t < 4.295)
      for (int c = 0; c < 8; ++c) row[c] = 700.0f;
    if (t > 4.295 && t < 6.5) {
      row[13] = 700.0f;
      row[14] = 600.0f;
      row[15] = t < 4.315 ? 520.0f : 900.0f;
    }
  }
  const Pose fixed = s.poses.at("f3").at(0.0);
  s.poses["f3"] = PoseTrack{};
  for (int i = 0; i <= 1600; ++i) {
    Pose p = fixed;
    p.position = f3Position(i * 0.01);
    s.poses["f3"].append(i * 0.01, p);
  }
  return s;
}

TEST(Annotations, AManualTouchTakesTheWeightedDeviatingCellsUnderThePoseAtItsTime) {
  const Session s = builtSession();
  const TactileArrayLayout& layout = s.arrays[0];
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult before = detector.detect(params);
  ASSERT_TRUE(before.trials[0].touches[0].touched);
  EXPECT_NEAR(before.trials[0].touches[0].time, 3.8, 1e-9);
  ASSERT_FALSE(before.trials[1].touches[0].touched);
  ASSERT_EQ(before.clouds.tactile.size(), 1u);

  // At 4.305 s: the five samples 4.31 .. 4.35 hold cells 13 (200), 14 (100) and 15 (20, then
  // 400: its largest counts).
  const double t = 4.305;
  TrialAnnotation a0 = annotation(0);
  a0.touches["f3"] = t;
  TrialAnnotation a1 = annotation(1);
  a1.touches["f3"] = 10.2;  // nothing deviates: the array's centre
  Annotations all;
  setAnnotation(all, a0);
  setAnnotation(all, a1);
  const DetectionResult r = detector.detect(params, all);

  const Eigen::Vector3d centroid =
      (200 * layout.cellCentre(13) + 100 * layout.cellCentre(14) + 400 * layout.cellCentre(15)) /
      700.0;
  Pose at = s.poses.at("f3").at(t);
  ASSERT_LT((at.position - f3Position(t)).norm(), 1e-12);  // the track interpolates the line
  const Eigen::Vector3d expected0 = at.apply(centroid);
  const Eigen::Vector3d expected1 = f3Position(10.2);

  const ArrayTouch& touch0 = r.trials[0].touches[0];
  EXPECT_TRUE(touch0.touched);
  EXPECT_EQ(touch0.time, t);
  EXPECT_EQ(touch0.cells, (std::vector<int>{13, 14, 15}));
  EXPECT_EQ(touch0.cellWeights, (std::vector<float>{200, 100, 400}));
  EXPECT_LT((touch0.centroidLocal - centroid).norm(), 1e-12);
  EXPECT_LT((touch0.pointRobot - expected0).norm(), 1e-9);
  EXPECT_TRUE(r.trials[1].touches[0].touched);
  EXPECT_TRUE(r.trials[1].touches[0].cells.empty());
  EXPECT_EQ(r.trials[1].touches[0].centroidLocal, Eigen::Vector3d::Zero());

  ASSERT_EQ(r.clouds.tactile.size(), 2u);
  EXPECT_EQ(r.clouds.tactile[0].trial, 0);
  EXPECT_EQ(r.clouds.tactile[0].time, t);
  EXPECT_LT((r.clouds.tactile[0].position - expected0).norm(), 1e-9);
  EXPECT_EQ(r.clouds.tactile[1].trial, 1);
  EXPECT_LT((r.clouds.tactile[1].position - expected1).norm(), 1e-9);
  // Trial 1 now touched the actuation array: it gives an A- point (no sound), at the array's
  // centre under its pose at actuate_start (nothing deviates then either).
  ASSERT_EQ(r.clouds.negative.size(), 2u);
  EXPECT_EQ(r.clouds.negative[1].trial, 1);
  EXPECT_LT((r.clouds.negative[1].position - f3Position(11.0)).norm(), 1e-9);
  // Trial 0's A point is read at actuate_start (cells 13, 14, 15 then), the same either way.
  EXPECT_TRUE(samePoint(r.clouds.negative[0], before.clouds.negative[0]));

  // The detector's own touch stays beside the manual one.
  const TrialDetection& td = r.trials[0];
  ASSERT_EQ(td.touchManual.size(), 1u);
  EXPECT_TRUE(td.touchManual[0]);
  EXPECT_TRUE(td.detected.touched[0]);
  EXPECT_EQ(td.detected.touchTimes[0], before.trials[0].touches[0].time);
  EXPECT_FALSE(td.touchDisagrees(0));             // both say touched
  EXPECT_TRUE(r.trials[1].touchDisagrees(0));     // manual yes, detector no
  EXPECT_TRUE(std::isnan(r.trials[1].detected.touchTimes[0]));

  // Free space: trial 0's path now ends at the manual touch. The array moves at a constant
  // speed, so the last point kept is the last pose sample at least the margin (travelled in
  // margin / speed) before the manual touch; before, it was that before the detected one.
  const double speed = (f3Position(1.0) - f3Position(0.0)).norm();
  const double lead = params.freeSpace.margin / speed;
  const auto latestOf = [](const DetectionResult& d, int trial) {
    double latest = -1;
    for (const FreeSpacePoint& f : d.clouds.freeSpace)
      if (f.trial == trial) latest = std::max(latest, f.time);
    return latest;
  };
  for (const FreeSpacePoint& f : r.clouds.freeSpace)
    if (f.trial == 0) {
      EXPECT_GE((f.position - at.position).norm(), params.freeSpace.margin);
    }
  EXPECT_NEAR(latestOf(r, 0), t - lead, 0.0101);
  EXPECT_NEAR(latestOf(before, 0), 3.8 - lead, 0.0101);
  EXPECT_NEAR(latestOf(r, 1), 10.2 - lead, 0.0101);
}

TEST(Annotations, NoTouchRemovesTheTrialsTouchAndItsActuationPoint) {
  const Session s = builtSession();
  EventDetector detector(s);
  TrialAnnotation a = annotation(0);
  a.touches["f3"] = std::nullopt;
  const DetectionResult r = detector.detect(DetectionParams{}, only(a));
  EXPECT_FALSE(r.trials[0].touches[0].touched);
  EXPECT_TRUE(std::isnan(r.trials[0].touches[0].time));
  EXPECT_TRUE(r.clouds.tactile.empty());
  EXPECT_TRUE(r.clouds.negative.empty());  // f3 touched nothing: no A point
  EXPECT_TRUE(r.trials[0].touchDisagrees(0));
  EXPECT_TRUE(r.trials[0].disagrees());
  EXPECT_EQ(r.annotationCounts.touches, 1);
  EXPECT_EQ(r.annotationCounts.disagreements, 1);
}

// ---------------------------------------------------------------------------------------------
// Simulated: a drill session (four arrays, all localizing; f3 actuates).

const Session& drillSession() {
  static const Session s = [] {
    SimulatorParams sim;
    sim.trials = 16;
    sim.seed = 5;
    return simulateSession(builtinToolModel("drill"), sim);
  }();
  return s;
}

int arrayOf(const Session& s, const char* name) {
  const int a = s.arrayIndex(name);
  EXPECT_GE(a, 0) << name;
  return a;
}

// The first trial whose A point is in `cloud`.
int firstTrialIn(const std::vector<CloudPoint>& cloud) {
  EXPECT_FALSE(cloud.empty());
  return cloud.empty() ? -1 : cloud.front().trial;
}

std::size_t positionOf(const Session& s, int trial) {
  for (std::size_t i = 0; i < s.trials.size(); ++i)
    if (s.trials[i].index == trial) return i;
  ADD_FAILURE() << "no trial " << trial;
  return 0;
}

TEST(Annotations, AnActuationVerdictMovesExactlyThatTrialsPointBetweenAPlusAndAMinus) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  ASSERT_FALSE(base.clouds.positive.empty());
  ASSERT_FALSE(base.clouds.negative.empty());
  const int yes = firstTrialIn(base.clouds.positive), no = firstTrialIn(base.clouds.negative);

  for (const auto& [trial, verdict] : {std::pair<int, bool>{yes, false}, {no, true}}) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    TrialAnnotation a = annotation(trial);
    a.actuated = verdict;
    const DetectionResult r = detector.detect(params, only(a));
    const auto& from = verdict ? base.clouds.negative : base.clouds.positive;
    const auto& to = verdict ? base.clouds.positive : base.clouds.negative;
    const auto& newFrom = verdict ? r.clouds.negative : r.clouds.positive;
    const auto& newTo = verdict ? r.clouds.positive : r.clouds.negative;
    EXPECT_EQ(newFrom.size() + 1, from.size());
    EXPECT_EQ(newTo.size(), to.size() + 1);
    const auto isTrial = [&](const CloudPoint& p) { return p.trial == trial; };
    expectSameCloud(newFrom, without(from, isTrial), "the cloud it left");
    expectSameCloud(without(newTo, isTrial), to, "the cloud it joined, less the trial");
    const auto moved = std::find_if(newTo.begin(), newTo.end(), isTrial);
    const auto old = std::find_if(from.begin(), from.end(), isTrial);
    ASSERT_NE(moved, newTo.end());
    ASSERT_NE(old, from.end());
    EXPECT_TRUE(samePoint(*moved, *old));  // same position, normal and time
    expectSameCloud(r.clouds.tactile, base.clouds.tactile, "T");
    expectSameCloud(r.clouds.freeSpace, base.clouds.freeSpace, "free space");

    const TrialDetection& td = r.trials[positionOf(s, trial)];
    EXPECT_EQ(td.actuated, verdict);
    EXPECT_TRUE(td.actuatedManual);
    EXPECT_EQ(td.detected.actuated, !verdict);
    EXPECT_TRUE(td.actuationDisagrees());
    EXPECT_TRUE(td.disagrees());
    EXPECT_TRUE(td.anyManual());
    // "No" has no onset; "yes" keeps the detector's, and it found none.
    EXPECT_TRUE(std::isnan(td.actuationTime));
    EXPECT_FALSE(r.trials[positionOf(s, trial == yes ? no : yes)].anyManual());
  }
}

TEST(Annotations, ActuationOnsetsByHand) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const int yes = firstTrialIn(base.clouds.positive), no = firstTrialIn(base.clouds.negative);
  const TrialDetection& detectedYes = base.trials[positionOf(s, yes)];
  ASSERT_TRUE(std::isfinite(detectedYes.actuationTime));

  // actuated: true alone keeps the detector's onset and its window.
  TrialAnnotation keep = annotation(yes);
  keep.actuated = true;
  // actuation_time alone means actuated, at that time; the detector's window no longer applies.
  TrialAnnotation onset = annotation(no);
  const double t = s.trials[positionOf(s, no)].actuateStart + 0.25;
  onset.actuationTime = t;
  Annotations all;
  setAnnotation(all, keep);
  setAnnotation(all, onset);
  const DetectionResult r = detector.detect(params, all);
  const TrialDetection& k = r.trials[positionOf(s, yes)];
  EXPECT_TRUE(k.actuated);
  EXPECT_TRUE(k.actuatedManual);
  EXPECT_EQ(k.actuationTime, detectedYes.actuationTime);
  EXPECT_EQ(k.actuationEndTime, detectedYes.actuationEndTime);
  EXPECT_FALSE(k.actuationDisagrees());
  const TrialDetection& o = r.trials[positionOf(s, no)];
  EXPECT_TRUE(o.actuated);
  EXPECT_EQ(o.actuationTime, t);
  EXPECT_TRUE(std::isnan(o.actuationEndTime));
  EXPECT_FALSE(o.detected.actuated);
  EXPECT_TRUE(std::isnan(o.detected.actuationTime));
  EXPECT_TRUE(o.actuationDisagrees());
  EXPECT_EQ(r.clouds.positive.size(), base.clouds.positive.size() + 1);
  EXPECT_EQ(r.annotationCounts.actuated, 2);
  EXPECT_EQ(r.annotationCounts.disagreements, 1);
}

TEST(Annotations, AnExcludedTrialLeavesEveryCloudAndNothingElseChanges) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const int trial = firstTrialIn(base.clouds.positive);
  ASSERT_GT(countOf(base.clouds.tactile, trial), 0u);
  ASSERT_GT(countOf(base.clouds.freeSpace, trial), 0u);
  TrialAnnotation a = annotation(trial);
  a.exclude = true;
  a.note = "the arm slipped";
  const DetectionResult r = detector.detect(params, only(a));

  const auto isTrial = [&](const auto& p) { return p.trial == trial; };
  expectSameCloud(r.clouds.tactile, without(base.clouds.tactile, isTrial), "T");
  expectSameCloud(r.clouds.positive, without(base.clouds.positive, isTrial), "A+");
  expectSameCloud(r.clouds.negative, without(base.clouds.negative, isTrial), "A-");
  expectSameCloud(r.clouds.freeSpace, without(base.clouds.freeSpace, isTrial), "free space");
  EXPECT_EQ(r.clouds.positive.size() + 1, base.clouds.positive.size());

  const TrialDetection& td = r.trials[positionOf(s, trial)];
  EXPECT_TRUE(td.excluded);
  EXPECT_EQ(td.note, "the arm slipped");
  EXPECT_TRUE(td.anyManual());
  EXPECT_FALSE(td.disagrees());
  // Its detected events are still there to be shown.
  EXPECT_TRUE(td.actuated);
  EXPECT_TRUE(td.detected.actuated);
  EXPECT_EQ(r.annotationCounts.excluded, 1);
  EXPECT_EQ(r.annotationCounts.notes, 1);
  EXPECT_EQ(r.annotationCounts.trials, 1);
  for (const TrialDetection& other : r.trials)
    if (other.trial != trial) {
      EXPECT_FALSE(other.excluded);
    }
}

// What the detector does, written out again from the session: the trial's tactile background
// (checked against the window's samples), each cell's largest two-sided deviation >= sigma over
// the n samples from the first at or after `t`, their weighted centroid under the pose at `t`.
Eigen::Vector3d expectedManualPoint(const Session& s, const TrialDetection& td, std::size_t a,
                                    double t, const ChannelDetectorParams& p) {
  const TactileArrayLayout& layout = s.arrays[a];
  const ChannelBackground& bg = td.tactileBackgrounds[a];
  const int offset = s.columnOffset(static_cast<int>(a));
  const TactileData& D = s.tactile;
  EXPECT_EQ(bg.mean.size(), static_cast<std::size_t>(layout.cellCount()));
  // The background is the mean of the window's samples (1 s before localize_start).
  const Trial& trial = s.trials[positionOf(s, td.trial)];
  for (int c = 0; c < layout.cellCount(); ++c) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < D.times.size(); ++i)
      if (D.times[i] >= trial.localizeStart - p.backgroundSeconds && D.times[i] < trial.localizeStart) {
        sum += D.value(i, offset + c);
        ++n;
      }
    EXPECT_GT(n, 50);
    EXPECT_NEAR(bg.mean[static_cast<std::size_t>(c)], sum / n, 1e-3 * std::abs(sum / n));
  }
  std::size_t first = 0;
  while (D.times[first] < t) ++first;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0;
  for (int c = 0; c < layout.cellCount(); ++c) {
    float w = 0;
    for (std::size_t i = first; i < first + static_cast<std::size_t>(p.n); ++i) {
      const float z = (D.value(i, offset + c) - bg.mean[static_cast<std::size_t>(c)]) /
                      bg.std[static_cast<std::size_t>(c)];
      if (std::abs(z) >= static_cast<float>(p.sigma)) w = std::max(w, std::abs(z));
    }
    sum += double(w) * layout.cellCentre(c);
    total += w;
  }
  EXPECT_GT(total, 0);
  return s.poses.at(layout.name).at(t).apply(sum / total);
}

TEST(Annotations, AManualTouchOnASimulatedSessionIsTheRawDataCentroidUnderThePose) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const int f1 = arrayOf(s, "f1");
  // A trial where f1 touched: a manual touch 60 ms after the detected one (the pad is pressed
  // then, further in than at the detected onset).
  std::size_t ti = 0;
  while (ti < base.trials.size() && !base.trials[ti].touches[static_cast<std::size_t>(f1)].touched) ++ti;
  ASSERT_LT(ti, base.trials.size());
  const int trial = base.trials[ti].trial;
  const double t = base.trials[ti].touches[static_cast<std::size_t>(f1)].time + 0.06;
  TrialAnnotation a = annotation(trial);
  a.touches["f1"] = t;
  const DetectionResult r = detector.detect(params, only(a));

  const Eigen::Vector3d expected =
      expectedManualPoint(s, r.trials[ti], static_cast<std::size_t>(f1), t, params.tactile);
  const auto isIt = [&](const CloudPoint& p) { return p.trial == trial && p.array == f1; };
  ASSERT_EQ(countOf(r.clouds.tactile, trial, f1), 1u);
  const CloudPoint& p = *std::find_if(r.clouds.tactile.begin(), r.clouds.tactile.end(), isIt);
  EXPECT_LT((p.position - expected).norm(), 1e-9);
  EXPECT_EQ(p.time, t);
  // It moved: the detected touch's point is elsewhere.
  const CloudPoint& old =
      *std::find_if(base.clouds.tactile.begin(), base.clouds.tactile.end(), isIt);
  EXPECT_NE(p.time, old.time);
  EXPECT_NE(p.position, old.position);
  // Every other T point is as detected.
  expectSameCloud(without(r.clouds.tactile, isIt), without(base.clouds.tactile, isIt), "other T");
  EXPECT_EQ(r.annotationCounts.touches, 1);
  EXPECT_EQ(r.annotationCounts.disagreements, 0);
}

TEST(Annotations, NoTouchRemovesOnlyThatTPoint) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const int f2 = arrayOf(s, "f2");
  const CloudPoint& victim = *std::find_if(base.clouds.tactile.begin(), base.clouds.tactile.end(),
                                           [&](const CloudPoint& p) { return p.array == f2; });
  const int trial = victim.trial;
  TrialAnnotation a = annotation(trial);
  a.touches["f2"] = std::nullopt;
  const DetectionResult r = detector.detect(params, only(a));
  const auto isIt = [&](const CloudPoint& p) { return p.trial == trial && p.array == f2; };
  expectSameCloud(r.clouds.tactile, without(base.clouds.tactile, isIt), "T");
  expectSameCloud(r.clouds.positive, base.clouds.positive, "A+");
  expectSameCloud(r.clouds.negative, base.clouds.negative, "A-");
  const TrialDetection& td = r.trials[positionOf(s, trial)];
  EXPECT_FALSE(td.touches[static_cast<std::size_t>(f2)].touched);
  EXPECT_TRUE(td.detected.touched[static_cast<std::size_t>(f2)]);
  EXPECT_EQ(td.detected.touchTimes[static_cast<std::size_t>(f2)], victim.time);
  EXPECT_TRUE(td.touchDisagrees(static_cast<std::size_t>(f2)));
  EXPECT_FALSE(td.actuationDisagrees());
  EXPECT_TRUE(td.disagrees());
}

TEST(Annotations, CountsAndFlags) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const int f2 = arrayOf(s, "f2");
  ASSERT_EQ(s.arrayIndex("f1"), 0);
  // Positions: the contradicted trial is one where f2 touched (its manual "no touch" for f2
  // disagrees), the others the next five.
  std::size_t ci = 0;
  while (ci < base.trials.size() && !base.trials[ci].touches[static_cast<std::size_t>(f2)].touched) ++ci;
  ASSERT_LT(ci, base.trials.size());
  std::vector<std::size_t> pos;
  for (std::size_t i = 0; i < base.trials.size() && pos.size() < 5; ++i)
    if (i != ci) pos.push_back(i);
  ASSERT_EQ(pos.size(), 5u);
  const TrialDetection& d0 = base.trials[pos[0]];
  const TrialDetection& d1 = base.trials[ci];
  Annotations all;
  TrialAnnotation agree = annotation(d0.trial);  // the detector's own verdict, by hand
  agree.actuated = d0.actuated;
  setAnnotation(all, agree);
  TrialAnnotation contradict = annotation(d1.trial);
  contradict.actuated = !d1.actuated;
  contradict.touches["f2"] = std::nullopt;  // two manual touches, one of them agreeing
  contradict.touches["f1"] = d1.touches[0].touched ? std::optional<double>(d1.touches[0].time)
                                                   : std::nullopt;
  setAnnotation(all, contradict);
  TrialAnnotation excluded = annotation(base.trials[pos[1]].trial);
  excluded.exclude = true;
  excluded.note = "cable";
  setAnnotation(all, excluded);
  TrialAnnotation noted = annotation(base.trials[pos[2]].trial);
  noted.note = "listen again";
  setAnnotation(all, noted);
  TrialAnnotation notExcluded = annotation(base.trials[pos[3]].trial);
  notExcluded.exclude = false;  // kept as given, excludes nothing
  setAnnotation(all, notExcluded);
  TrialAnnotation elsewhere = annotation(100000);  // not in the session: ignored here
  elsewhere.exclude = true;
  setAnnotation(all, elsewhere);

  const DetectionResult r = detector.detect(params, all);
  const AnnotationCounts& c = r.annotationCounts;
  EXPECT_EQ(c.trials, 5);
  EXPECT_EQ(c.actuated, 2);
  EXPECT_EQ(c.touches, 2);
  EXPECT_EQ(c.excluded, 1);
  EXPECT_EQ(c.notes, 2);
  EXPECT_EQ(c.disagreements, 1);

  EXPECT_FALSE(r.trials[pos[0]].actuationDisagrees());
  EXPECT_TRUE(r.trials[pos[0]].actuatedManual);
  EXPECT_FALSE(r.trials[pos[0]].disagrees());
  EXPECT_TRUE(r.trials[ci].actuationDisagrees());
  EXPECT_FALSE(r.trials[ci].touchDisagrees(0));
  EXPECT_TRUE(r.trials[ci].touchDisagrees(static_cast<std::size_t>(f2)));
  EXPECT_TRUE(r.trials[pos[1]].excluded);
  EXPECT_EQ(r.trials[pos[1]].note, "cable");
  EXPECT_TRUE(r.trials[pos[2]].anyManual());  // a note
  EXPECT_FALSE(r.trials[pos[3]].anyManual());
  EXPECT_FALSE(r.trials[pos[3]].excluded);
  EXPECT_FALSE(r.trials[pos[4]].anyManual());

  // Without annotations every count is zero.
  const AnnotationCounts none = base.annotationCounts;
  EXPECT_EQ(none.trials + none.actuated + none.touches + none.excluded + none.notes +
                none.disagreements,
            0);
}

TEST(Annotations, ARedetectionKeepsTheManualValuesAndUpdatesTheAutomaticOnes) {
  const Session& s = drillSession();
  EventDetector detector(s);
  DetectionParams low;
  DetectionParams high = low;
  high.tactile.sigma = 6.0;
  high.audio.sigma = 4.0;
  const DetectionResult base = detector.detect(low);
  const int f1 = arrayOf(s, "f1");
  const int trial = firstTrialIn(base.clouds.positive);
  const std::size_t ti = positionOf(s, trial);
  const double t = s.trials[ti].localizeStart + 0.5;
  TrialAnnotation a = annotation(trial);
  a.actuated = false;
  a.touches["f1"] = t;
  const Annotations all = only(a);

  const DetectionResult rLow = detector.detect(low, all);
  const DetectionResult rHigh = detector.detect(high, all);
  const DetectionResult plainHigh = detector.detect(high);
  for (const DetectionResult* r : {&rLow, &rHigh}) {
    const TrialDetection& td = r->trials[ti];
    EXPECT_FALSE(td.actuated);
    EXPECT_TRUE(td.actuatedManual);
    EXPECT_TRUE(td.touches[static_cast<std::size_t>(f1)].touched);
    EXPECT_EQ(td.touches[static_cast<std::size_t>(f1)].time, t);
  }
  // The automatic values are the new detection's, the annotated trial's detected ones too.
  bool changed = false;
  for (std::size_t i = 0; i < s.trials.size(); ++i) {
    const TrialDetection& td = rHigh.trials[i];
    const TrialDetection& plain = plainHigh.trials[i];
    EXPECT_EQ(td.detected.actuated, plain.actuated);
    for (std::size_t arr = 0; arr < s.arrays.size(); ++arr) {
      EXPECT_EQ(td.detected.touched[arr] != 0, plain.touches[arr].touched);
      if (plain.touches[arr].touched) {
        EXPECT_EQ(td.detected.touchTimes[arr], plain.touches[arr].time);
      }
      if (i == ti && arr == static_cast<std::size_t>(f1)) continue;
      EXPECT_EQ(td.touches[arr].touched, plain.touches[arr].touched);
      if (plain.touches[arr].touched) {
        EXPECT_EQ(td.touches[arr].time, plain.touches[arr].time);
      }
      changed = changed || td.touches[arr].touched != rLow.trials[i].touches[arr].touched ||
                (td.touches[arr].touched && td.touches[arr].time != rLow.trials[i].touches[arr].time);
    }
    if (i != ti) {
      EXPECT_EQ(td.actuated, plain.actuated);
    }
  }
  EXPECT_TRUE(changed) << "sigma 6 changed no automatic touch: the check above says little";
}

TEST(Annotations, ApplyingAnnotationsRecomputesNoTable) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const EventDetector::Counters c0 = detector.counters();
  EXPECT_EQ(c0.spectrograms, 1);
  TrialAnnotation a = annotation(base.trials[2].trial);
  a.exclude = true;
  a.touches["palm"] = s.trials[2].localizeStart + 0.3;
  detector.detect(params, only(a));
  a.actuated = true;
  detector.detect(params, only(a));
  detector.detect(params);
  const EventDetector::Counters c1 = detector.counters();
  EXPECT_EQ(c1.spectrograms, c0.spectrograms);
  EXPECT_EQ(c1.audioTables, c0.audioTables);
  EXPECT_EQ(c1.tactileTables, c0.tactileTables);
}

TEST(Annotations, StoringAndLookingUp) {
  Annotations all;
  TrialAnnotation a = annotation(7);
  a.note = "x";
  setAnnotation(all, a);
  EXPECT_EQ(all.size(), 1u);
  EXPECT_EQ(annotationFor(all, 7), a);
  EXPECT_TRUE(annotationFor(all, 8).empty());
  EXPECT_EQ(annotationFor(all, 8).trial, 8);
  a.note.clear();
  setAnnotation(all, a);  // empty: removed
  EXPECT_TRUE(all.empty());
}

std::string refusal(const Session& s, const Annotations& all, const std::string& source = {}) {
  try {
    validateAnnotations(s, all, source);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Annotations, ValidationNamesTheTrialAndTheKey) {
  const Session& s = drillSession();
  TrialAnnotation a = annotation(7);
  a.touches["f9"] = 1.0;
  EXPECT_EQ(refusal(s, only(a)),
            "annotation of trial 7: touches.f9: the session has no array f9 (it has f1, f2, f3, palm)");
  EXPECT_EQ(refusal(s, only(a), "labels.json"),
            "labels.json: annotation of trial 7: touches.f9: the session has no array f9 (it has "
            "f1, f2, f3, palm)");
  TrialAnnotation b = annotation(99);
  b.exclude = true;
  EXPECT_EQ(refusal(s, only(b)),
            "annotation of trial 99: trial: the session has no trial 99 (it has 16 trials, ids " +
                std::to_string(s.trials.front().index) + " to " +
                std::to_string(s.trials.back().index) + ")");
  TrialAnnotation c = annotation(3);
  c.actuated = false;
  c.actuationTime = 12.0;
  EXPECT_EQ(refusal(s, only(c)),
            "annotation of trial 3: actuation_time: given with actuated false (an onset means "
            "actuated)");
  TrialAnnotation d = annotation(3);
  d.touches["f2"] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal(s, only(d)), "annotation of trial 3: touches.f2: not a finite time (inf)");
  TrialAnnotation e = annotation(4);
  e.actuationTime = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(s, only(e)), "annotation of trial 4: actuation_time: not a finite time (nan)");
  TrialAnnotation ok = annotation(4);
  ok.actuated = true;
  ok.actuationTime = 20.0;
  ok.touches["palm"] = std::nullopt;
  EXPECT_EQ(refusal(s, only(ok)), "(accepted)");
}

TEST(Annotations, ThePipelineRefusesAnnotationsThatDoNotFitAndAppliesThoseThatDo) {
  const Session& s = drillSession();
  Pipeline pipeline(s, PointCloud{});
  const DetectionParams params;
  const DetectionResult base = pipeline.detect(params);
  TrialAnnotation bad = annotation(7);
  bad.touches["f9"] = 1.0;
  try {
    pipeline.setAnnotations(only(bad));
    FAIL() << "accepted an unknown array";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "annotation of trial 7: touches.f9: the session has no array f9 (it has f1, f2, f3, "
              "palm)");
  }
  TrialAnnotation unknown = annotation(4242);
  unknown.actuated = true;
  try {
    pipeline.setAnnotations(only(unknown));
    FAIL() << "accepted an unknown trial";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "annotation of trial 4242: trial: the session has no trial 4242 (it has 16 trials"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(pipeline.annotations().empty());
  ASSERT_NE(pipeline.detection(), nullptr);  // a refusal keeps the detection

  TrialAnnotation good = annotation(base.trials[1].trial);
  good.exclude = true;
  pipeline.setAnnotations(only(good));
  EXPECT_EQ(pipeline.annotations().size(), 1u);
  EXPECT_EQ(pipeline.detection(), nullptr);  // to be redone with the labels
  const DetectionResult& r = pipeline.detect(params);
  EXPECT_TRUE(r.trials[1].excluded);
  EXPECT_EQ(countOf(r.clouds.tactile, base.trials[1].trial), 0u);
  EXPECT_EQ(r.annotationCounts.excluded, 1);
  const DetectionResult direct = pipeline.detector().detect(params, only(good));
  expectSameCloud(r.clouds.tactile, direct.clouds.tactile, "T");
}

TEST(Annotations, TheTimelineShowsTheManualAndTheDetectedValues) {
  const Session& s = drillSession();
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult base = detector.detect(params);
  const int trial = firstTrialIn(base.clouds.positive);
  const std::size_t ti = positionOf(s, trial);
  const int f1 = arrayOf(s, "f1");
  const int f2 = arrayOf(s, "f2");
  ASSERT_TRUE(base.trials[ti].touches[static_cast<std::size_t>(f2)].touched);
  const double onset = s.trials[ti].actuateStart + 0.05;
  const double touchAt = s.trials[ti].localizeStart + 0.4;
  TrialAnnotation a = annotation(trial);
  a.actuationTime = onset;
  a.exclude = true;
  a.touches["f1"] = touchAt;
  a.touches["f2"] = std::nullopt;
  const DetectionResult r = detector.detect(params, only(a));
  const TrialTimeline tl = buildTrialTimeline(s, detector, params, r, ti);
  const TimelineTrial& m = tl.current();
  EXPECT_TRUE(m.actuationManual);
  EXPECT_TRUE(m.actuated);
  EXPECT_EQ(m.actuationTime, onset);
  EXPECT_TRUE(m.detectedActuated);
  EXPECT_EQ(m.detectedActuationTime, base.trials[ti].actuationTime);
  EXPECT_TRUE(m.excluded);
  const TimelineTouch& t1 = m.touches[static_cast<std::size_t>(f1)];
  EXPECT_TRUE(t1.manual);
  EXPECT_TRUE(t1.touched);
  EXPECT_EQ(t1.time, touchAt);
  EXPECT_EQ(t1.detectedTouched, base.trials[ti].touches[static_cast<std::size_t>(f1)].touched);
  const TimelineTouch& t2 = m.touches[static_cast<std::size_t>(f2)];
  EXPECT_TRUE(t2.manual);
  EXPECT_FALSE(t2.touched);
  EXPECT_TRUE(t2.detectedTouched);
  EXPECT_EQ(t2.detectedTime, base.trials[ti].touches[static_cast<std::size_t>(f2)].time);
  const TimelineTouch& t3 = m.touches[static_cast<std::size_t>(arrayOf(s, "f3"))];
  EXPECT_FALSE(t3.manual);
  EXPECT_EQ(t3.detectedTouched, t3.touched);

  // An unannotated trial of the whole-session timeline: nothing manual, detected = in use.
  const TrialTimeline whole = buildTrialTimeline(s, detector, params, r, ti, true);
  const TimelineTrial& other = whole.trials[ti == 0 ? 1 : 0];
  EXPECT_FALSE(other.actuationManual);
  EXPECT_FALSE(other.excluded);
  EXPECT_EQ(other.detectedActuated, other.actuated);
  for (const TimelineTouch& t : other.touches) {
    EXPECT_FALSE(t.manual);
    EXPECT_EQ(t.detectedTouched, t.touched);
  }
}

}  // namespace
}  // namespace actuate
