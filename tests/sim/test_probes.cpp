// Probe trials (issue 15): SimulatorParams::probes appended after the random trials.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <string>
#include <vector>

#include "model/Error.h"
#include "model/EventDetector.h"
#include "model/Mesh.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

namespace actuate {
namespace {

constexpr int kTrials = 5;
constexpr std::uint64_t kSeed = 11;

SimulatorParams baseParams() {
  SimulatorParams p;
  p.trials = kTrials;
  p.seed = kSeed;
  return p;
}

// Without forward-kinematics errors, so that recorded poses are the true ones.
SimulatorParams exactParams() {
  SimulatorParams p = baseParams();
  p.fkPositionSigma = p.fkRotationSigmaDeg = p.fkFingerSigma = 0;
  p.fkJitterSigma = p.fkJitterRotationDeg = 0;
  return p;
}

Eigen::Isometry3d robotFromModel(const Session& s) {
  return Eigen::Isometry3d(Eigen::Matrix4d(s.groundTruth->modelFromRobot)).inverse();
}

// Where a vertical line (robot frame) through the model's explore centre, shifted by `shift`,
// first meets the tool, coming down from well above it: robot frame.
Eigen::Vector3d topOfTool(const ToolModel& tool, const Eigen::Isometry3d& robotFromModel,
                          const Eigen::Vector3d& shift) {
  const Eigen::Vector3d from = robotFromModel * tool.exploreCentre + shift + Eigen::Vector3d(0, 0, 0.5);
  const Eigen::Isometry3d modelFromRobot = robotFromModel.inverse();
  const auto hits = intersectRay(tool.mesh, modelFromRobot * from,
                                 modelFromRobot.linear() * -Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(hits.empty());
  return hits.empty() ? from : Eigen::Vector3d(robotFromModel * hits.front().point);
}

TEST(Probes, ATouchingProbeContactsWhereItsLineMeetsTheObject) {
  const ToolModel drill = builtinToolModel("drill");
  const Session plain = simulateSession(drill, exactParams());
  const Eigen::Isometry3d placed = robotFromModel(plain);
  SimulatorParams params = exactParams();
  // Two probes from above, by two arrays; the point is given 1 cm above the surface, so the
  // array must go on past it to the surface.
  const Eigen::Vector3d hitA = topOfTool(drill, placed, Eigen::Vector3d(0.01, 0.0, 0));
  const Eigen::Vector3d hitB = topOfTool(drill, placed, Eigen::Vector3d(-0.02, 0.005, 0));
  params.probes.push_back({hitA + Eigen::Vector3d(0, 0, 0.01), -Eigen::Vector3d::UnitZ(), "f3"});
  params.probes.push_back({hitB - Eigen::Vector3d(0, 0, 0.004), -Eigen::Vector3d::UnitZ(), "f1"});
  const Session s = simulateSession(drill, params);
  ASSERT_EQ(s.trials.size(), static_cast<std::size_t>(kTrials + 2));
  ASSERT_EQ(s.groundTruth->trials.size(), static_cast<std::size_t>(kTrials + 2));
  EXPECT_TRUE(robotFromModel(s).isApprox(placed, 1e-12));
  const std::vector<std::pair<std::string, Eigen::Vector3d>> expected{{"f3", hitA}, {"f1", hitB}};
  for (std::size_t j = 0; j < expected.size(); ++j) {
    const GroundTruthTrial& g = s.groundTruth->trials[static_cast<std::size_t>(kTrials) + j];
    const auto& [array, hit] = expected[j];
    EXPECT_EQ(g.trial, kTrials + static_cast<int>(j));
    ASSERT_EQ(g.touched, std::vector<std::string>{array});
    ASSERT_EQ(g.contacts.count(array), 1u);
    EXPECT_LT((placed * g.contacts.at(array) - hit).norm(), 0.002) << "probe " << j;
    // The recorded pose at the touch: at the contact, +z along the approach.
    ASSERT_TRUE(g.touchTime.has_value());
    const Pose pose = s.poses.at(array).at(*g.touchTime);
    EXPECT_LT((pose.position - hit).norm(), 0.002) << "probe " << j;
    EXPECT_GT((pose.rotation * Eigen::Vector3d::UnitZ()).dot(-Eigen::Vector3d::UnitZ()), 0.9999);
  }
  // The detector sees the probe's touch there, with the contact normal against the approach.
  EventDetector detector(s);
  const DetectionResult r = detector.detect(DetectionParams{});
  for (std::size_t j = 0; j < expected.size(); ++j) {
    const TrialDetection& td = r.trials[static_cast<std::size_t>(kTrials) + j];
    const int a = s.arrayIndex(expected[j].first);
    for (std::size_t other = 0; other < td.touches.size(); ++other)
      EXPECT_EQ(td.touches[other].touched, static_cast<int>(other) == a)
          << "probe " << j << " array " << other;
    EXPECT_LT((td.touches[static_cast<std::size_t>(a)].pointRobot - expected[j].second).norm(),
              0.002);
  }
}

TEST(Probes, AProbeAimedPastTheObjectTouchesNothingAndLeavesFreeSpaceAlongItsLine) {
  const ToolModel drill = builtinToolModel("drill");
  const Session plain = simulateSession(drill, exactParams());
  const Eigen::Isometry3d placed = robotFromModel(plain);
  SimulatorParams params = exactParams();
  // 40 cm to the side of the tool, 15 cm above the table, horizontally: nothing there.
  const Eigen::Vector3d point = placed.translation() + Eigen::Vector3d(0, 0.4, 0.15);
  const Eigen::Vector3d approach = Eigen::Vector3d(1, 1, 0).normalized();
  params.probes.push_back({point, approach, "f3"});
  const Session s = simulateSession(drill, params);
  ASSERT_EQ(s.groundTruth->trials.size(), static_cast<std::size_t>(kTrials + 1));
  const GroundTruthTrial& g = s.groundTruth->trials.back();
  EXPECT_TRUE(g.touched.empty());
  EXPECT_TRUE(g.contacts.empty());
  EXPECT_FALSE(g.actuated);
  // The array goes 3 cm past the point along the line and back.
  const Trial& trial = s.trials.back();
  const Pose deepest = s.poses.at("f3").at(0.5 * (trial.localizeEnd + trial.actuateEnd));
  EXPECT_LT((deepest.position - (point + 0.03 * approach)).norm(), 1e-6);

  EventDetector detector(s);
  const DetectionResult r = detector.detect(DetectionParams{});
  const TrialDetection& td = r.trials.back();
  for (const ArrayTouch& touch : td.touches) EXPECT_FALSE(touch.touched) << touch.array;
  // No A+/A- point for it (the actuation array touched nothing).
  for (const auto* cloud : {&r.clouds.positive, &r.clouds.negative})
    for (const CloudPoint& p : *cloud) EXPECT_NE(p.trial, trial.index);
  // Free space along the probe's line, before the point's overshoot.
  int onLine = 0;
  const int f3 = s.arrayIndex("f3");
  for (const FreeSpacePoint& f : r.clouds.freeSpace) {
    if (f.trial != trial.index || f.array != f3) continue;
    const Eigen::Vector3d d = f.position - point;
    EXPECT_LT((d - d.dot(approach) * approach).norm(), 1e-6);
    EXPECT_LT(d.dot(approach), 0.03 + 1e-6);
    ++onLine;
  }
  EXPECT_GE(onLine, 3);
}

// Every pose, tactile and audio sample before `until` is the same in both sessions.
void expectSameSamplesBefore(const Session& plain, const Session& s, double until) {
  ASSERT_LT(until, plain.audio.duration());
  for (const auto& [name, track] : plain.poses) {
    const PoseTrack& other = s.poses.at(name);
    std::size_t compared = 0;
    for (std::size_t k = 0; k < track.size() && track.times()[k] < until; ++k, ++compared) {
      ASSERT_LT(k, other.size());
      ASSERT_EQ(other.times()[k], track.times()[k]);
      ASSERT_EQ(other.poses()[k].position, track.poses()[k].position) << name << " " << k;
      ASSERT_EQ(other.poses()[k].rotation.coeffs(), track.poses()[k].rotation.coeffs());
    }
    EXPECT_GT(compared, 100u);
  }
  const TactileData &ta = plain.tactile, &tb = s.tactile;
  ASSERT_EQ(ta.totalCells, tb.totalCells);
  std::size_t rows = 0;
  for (; rows < ta.times.size() && ta.times[rows] < until; ++rows) {
    ASSERT_LT(rows, tb.times.size());
    ASSERT_EQ(ta.times[rows], tb.times[rows]);
  }
  const std::size_t cells = rows * static_cast<std::size_t>(ta.totalCells);
  ASSERT_TRUE(std::equal(ta.values.begin(), ta.values.begin() + static_cast<std::ptrdiff_t>(cells),
                         tb.values.begin()))
      << "tactile differs";
  const std::size_t samples = static_cast<std::size_t>(until * plain.audio.sampleRate);
  ASSERT_LE(samples, s.audio.samples.size());
  const auto mismatch =
      std::mismatch(plain.audio.samples.begin(),
                    plain.audio.samples.begin() + static_cast<std::ptrdiff_t>(samples),
                    s.audio.samples.begin());
  EXPECT_EQ(mismatch.first - plain.audio.samples.begin(), static_cast<std::ptrdiff_t>(samples))
      << "audio differs from sample " << (mismatch.first - plain.audio.samples.begin());
}

// The first trials and their ground truth are the same in both sessions.
void expectSameTrials(const Session& plain, const Session& s, std::size_t count) {
  ASSERT_LE(count, plain.trials.size());
  ASSERT_LE(count, s.trials.size());
  for (std::size_t i = 0; i < count; ++i) {
    EXPECT_EQ(s.trials[i].index, plain.trials[i].index);
    EXPECT_EQ(s.trials[i].localizeStart, plain.trials[i].localizeStart);
    EXPECT_EQ(s.trials[i].localizeEnd, plain.trials[i].localizeEnd);
    EXPECT_EQ(s.trials[i].actuateStart, plain.trials[i].actuateStart);
    EXPECT_EQ(s.trials[i].actuateEnd, plain.trials[i].actuateEnd);
    const GroundTruthTrial &a = s.groundTruth->trials[i], &b = plain.groundTruth->trials[i];
    EXPECT_EQ(a.actuated, b.actuated);
    EXPECT_EQ(a.touched, b.touched);
    EXPECT_EQ(a.contacts, b.contacts);
    EXPECT_EQ(a.actuationTime, b.actuationTime);
    EXPECT_EQ(a.touchTime, b.touchTime);
  }
}

// The earlier part of a session does not change when probes are appended: the object's pose,
// the random trials' stages and ground truth, and every pose, tactile and audio sample up to the
// last random trial's retraction (its actuate_end plus the shortest retraction). The same holds
// for a probe trial when another probe follows it (simulate --extend).
TEST(Probes, AppendingProbesKeepsTheEarlierPartOfTheSession) {
  for (const std::string tool : {"drill", "stapler"}) {
    SCOPED_TRACE(tool);
    const ToolModel model = builtinToolModel(tool);
    // A seed whose last random trial actuates: its tool sound is the last draw of the audio
    // scene before the probes' part, the one an extra draw would shift.
    SimulatorParams plainParams = baseParams();
    Session plain = simulateSession(model, plainParams);
    while (!plain.groundTruth->trials.back().actuated && plainParams.seed < kSeed + 60) {
      ++plainParams.seed;
      plain = simulateSession(model, plainParams);
    }
    ASSERT_TRUE(plain.groundTruth->trials.back().actuated);
    const Eigen::Isometry3d placed = robotFromModel(plain);
    // The first probe touches where the tool actuates, so that it does too: its tool sound is
    // drawn after the arm's move to the second probe.
    const std::string array = tool == "drill" ? "f3" : "palm";
    Eigen::Vector3d along = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& d :
         {Eigen::Vector3d(-Eigen::Vector3d::UnitZ()), Eigen::Vector3d(Eigen::Vector3d::UnitX()),
          Eigen::Vector3d(-Eigen::Vector3d::UnitX()), Eigen::Vector3d(Eigen::Vector3d::UnitY()),
          Eigen::Vector3d(-Eigen::Vector3d::UnitY())}) {
      const auto hits = intersectRay(model.mesh, model.functionalPoint - 0.05 * d, d);
      if (!hits.empty() && (hits.front().point - model.functionalPoint).norm() < 0.002) {
        along = d;
        break;
      }
    }
    ASSERT_GT(along.norm(), 0) << "no axis reaches the functional point first";
    SimulatorParams oneProbe = plainParams;
    oneProbe.probes.push_back({placed * model.functionalPoint, placed.linear() * along, array});
    SimulatorParams twoProbes = oneProbe;
    twoProbes.probes.push_back({placed.translation() + Eigen::Vector3d(0, 0.4, 0.2),
                                -Eigen::Vector3d::UnitZ(), "f2"});
    const Session one = simulateSession(model, oneProbe);
    const Session two = simulateSession(model, twoProbes);

    for (const Session* s : {&one, &two}) {
      ASSERT_TRUE(s->groundTruth);
      EXPECT_EQ(s->groundTruth->modelFromRobot, plain.groundTruth->modelFromRobot);
      ASSERT_EQ(s->trials.size(), plain.trials.size() + s->groundTruth->trials.size() -
                                      plain.groundTruth->trials.size());
      expectSameTrials(plain, *s, plain.trials.size());
      expectSameSamplesBefore(plain, *s, plain.trials.back().actuateEnd + plainParams.retractMin);
    }
    ASSERT_TRUE(one.groundTruth->trials.back().actuated);
    ASSERT_EQ(two.trials.size(), plain.trials.size() + 2);
    expectSameTrials(one, two, one.trials.size());
    expectSameSamplesBefore(one, two, one.trials.back().actuateEnd + plainParams.retractMin);
    std::printf("[ figures  ] %s seed %llu: first probe touched %zu arrays, actuated %d\n",
                tool.c_str(), static_cast<unsigned long long>(plainParams.seed),
                one.groundTruth->trials.back().touched.size(),
                one.groundTruth->trials.back().actuated ? 1 : 0);
  }
}

TEST(Probes, AnUnknownArrayOrAZeroApproachIsAnError) {
  SimulatorParams params = baseParams();
  params.probes.push_back({Eigen::Vector3d(0.5, 0, 0.2), -Eigen::Vector3d::UnitZ(), "f9"});
  try {
    simulateSession(makeDrill(), params);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("probe 0: unknown array 'f9'"), std::string::npos) << e.what();
  }
  params.probes.back().array = "f1";
  params.probes.back().approach = Eigen::Vector3d::Zero();
  EXPECT_THROW(simulateSession(makeDrill(), params), Error);
}

}  // namespace
}  // namespace actuate
