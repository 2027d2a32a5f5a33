// Contact normals and free-space points of the event clouds (EventDetector::detect) and what
// Pipeline hands registration (registrationInput): on sessions built in code with known poses,
// and on simulated sessions against the simulator's ground truth (the true model_from_robot
// and the tool's mesh).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <ostream>

#include "SyntheticSession.h"
#include "model/EventDetector.h"
#include "model/Pipeline.h"
#include "model/Registration.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;
using actuate::testing::exactSession;

namespace {

// ---------------------------------------------------------------------------------------------
// Sessions built in code: two arrays, "f3" (localization and actuation) and "palm", each moving
// on a straight line with a fixed rotation; f3's cells all rise at `touchAt` (no touch when
// negative). Trial: localization [1, 2), actuation [2, 4).

const Eigen::Quaterniond kF3Rotation(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
// f3 turns to this by actuate_start (2.0 s), from 1.8 s on: A points take the pose there.
const Eigen::Quaterniond kF3ActuationRotation(Eigen::AngleAxisd(1.1, Eigen::Vector3d(-2, 1, 0.5).normalized()));
const Eigen::Quaterniond kPalmRotation(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()));
const Eigen::Vector3d kF3Start(0.5, 0.1, 0.2), kF3Direction = Eigen::Vector3d(1, -1, 0.5).normalized();
const Eigen::Vector3d kPalmStart(0.4, 0.2, 0.3), kPalmDirection = Eigen::Vector3d(0, 0.6, -0.8);
// Speeds chosen so that no pose sample (every 10 ms) lies at exactly a margin or a spacing.
constexpr double kF3Speed = 0.083;    // m/s from 1.0 s until 1.5 s, then still
constexpr double kPalmSpeed = 0.061;  // m/s from 1.0 s until 1.8 s, then still

Eigen::Vector3d f3Position(double t) {
  return kF3Start + kF3Speed * std::clamp(t - 1.0, 0.0, 0.5) * kF3Direction;
}
Eigen::Vector3d palmPosition(double t) {
  return kPalmStart + kPalmSpeed * std::clamp(t - 1.0, 0.0, 0.8) * kPalmDirection;
}

Session movingSession(double touchAt) {
  Session s = exactSession(4.0, {{0, 1.0, 2.0, 2.0, 4.0}});
  TactileArrayLayout palm;
  palm.name = "palm";
  s.arrays.push_back(palm);
  const std::size_t samples = s.tactile.times.size();
  s.tactile.totalCells = 48;
  s.tactile.values.assign(samples * 48, 500.0f);
  if (touchAt >= 0)
    for (std::size_t i = 0; i < samples; ++i)
      if (s.tactile.times[i] >= touchAt - 1e-9)
        for (int c = 0; c < 24; ++c) s.tactile.values[i * 48 + static_cast<std::size_t>(c)] = 700.0f;
  s.poses.clear();
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    Pose f3;
    f3.position = f3Position(t);
    f3.rotation = t < 1.8 ? kF3Rotation
                          : kF3Rotation.slerp(std::min(1.0, (t - 1.8) / 0.2), kF3ActuationRotation);
    s.poses["f3"].append(t, f3);
    Pose p;
    p.position = palmPosition(t);
    p.rotation = kPalmRotation;
    s.poses["palm"].append(t, p);
  }
  return s;
}

std::vector<FreeSpacePoint> ofArray(const std::vector<FreeSpacePoint>& all, int array) {
  std::vector<FreeSpacePoint> out;
  for (const auto& f : all)
    if (f.array == array) out.push_back(f);
  return out;
}

// What every array's kept free space must satisfy: time order inside [begin, end), each point
// at least `margin` from the array's position at `end`, consecutive points `spacing` apart.
void expectFreeSpaceRules(const std::vector<FreeSpacePoint>& points, double begin, double end,
                          const Eigen::Vector3d& endPosition, const FreeSpaceParams& p) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_GE(points[i].time, begin - 1e-12);
    EXPECT_LT(points[i].time, end);
    EXPECT_GE((points[i].position - endPosition).norm(), p.margin - 1e-12) << "point " << i;
    if (i > 0) {
      EXPECT_GT(points[i].time, points[i - 1].time);
      EXPECT_GE((points[i].position - points[i - 1].position).norm(), p.spacing - 1e-12);
    }
  }
}

TEST(ContactNormals, AreEachArraysMinusZAtThePointsTime) {
  const Session s = movingSession(1.5);
  EventDetector detector(s);
  const DetectionResult r = detector.detect(DetectionParams{});
  ASSERT_EQ(r.clouds.tactile.size(), 1u);
  const CloudPoint& t = r.clouds.tactile[0];
  EXPECT_NEAR(t.time, 1.5, 1e-9);
  // Independent of the code: the third column of the rotation, negated.
  const Eigen::Vector3d expectT = -kF3Rotation.toRotationMatrix().col(2);
  EXPECT_LT((t.normal - expectT).norm(), 1e-9) << t.normal.transpose();
  // A+/A-: the actuation array's pose at actuate_start (turned by then).
  ASSERT_EQ(r.clouds.positive.size() + r.clouds.negative.size(), 1u);
  const CloudPoint& a = r.clouds.positive.empty() ? r.clouds.negative[0] : r.clouds.positive[0];
  const Eigen::Vector3d expectA = -kF3ActuationRotation.toRotationMatrix().col(2);
  EXPECT_LT((a.normal - expectA).norm(), 1e-9) << a.normal.transpose();
  EXPECT_GT((expectA - expectT).norm(), 0.5);  // the two poses differ: the time matters

  // Dense per cell: every cell's point takes the array's normal.
  DetectionParams dense;
  dense.densePerCell = true;
  const DetectionResult d = detector.detect(dense);
  ASSERT_EQ(d.clouds.tactile.size(), 24u);
  for (const auto& p : d.clouds.tactile) EXPECT_LT((p.normal - expectT).norm(), 1e-9);

  // Registration's input: C with one normal per point, the same ones, and the free space.
  const RegistrationInput in = registrationInput(r.clouds);
  ASSERT_EQ(in.contacts.points.size(), 2u);
  ASSERT_TRUE(in.contacts.hasNormals());
  EXPECT_LT((in.contacts.normals[0] - expectT).norm(), 1e-12);
  EXPECT_LT((in.contacts.normals[1] - expectA).norm(), 1e-12);
  ASSERT_EQ(in.freeSpace.size(), r.clouds.freeSpace.size());
  for (std::size_t i = 0; i < in.freeSpace.size(); ++i)
    EXPECT_EQ(in.freeSpace[i], r.clouds.freeSpace[i].position);
}

TEST(ContactNormals, CombinedCloudHasNoNormalsWhenNoneIsKnown) {
  EventClouds clouds;
  clouds.tactile.push_back({Eigen::Vector3d(0, 0, 0), 0, 0, 0.0, Eigen::Vector3d::Zero()});
  clouds.positive.push_back({Eigen::Vector3d(1, 0, 0), 0, 0, 0.0, Eigen::Vector3d::Zero()});
  EXPECT_TRUE(combinedEventCloud(clouds).normals.empty());
  // One known: every point gets a normal, zero where unknown (RegistrationInput's contract).
  clouds.negative.push_back({Eigen::Vector3d(0, 1, 0), 1, 0, 0.0, Eigen::Vector3d(0, 0, 1)});
  const PointCloud c = combinedEventCloud(clouds);
  ASSERT_EQ(c.normals.size(), 3u);
  EXPECT_EQ(c.normals[0], Eigen::Vector3d::Zero());
  EXPECT_EQ(c.normals[2], Eigen::Vector3d(0, 0, 1));
}

TEST(FreeSpace, FollowsEachArraysPathUpToItsTouchOrTheTrialsLatestTouch) {
  const Session s = movingSession(1.5);
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult r = detector.detect(params);
  ASSERT_TRUE(r.trials[0].touches[0].touched);
  ASSERT_FALSE(r.trials[0].touches[1].touched);
  ASSERT_NEAR(r.trials[0].touches[0].time, 1.5, 1e-9);
  const auto f3 = ofArray(r.clouds.freeSpace, 0), palm = ofArray(r.clouds.freeSpace, 1);
  ASSERT_EQ(f3.size() + palm.size(), r.clouds.freeSpace.size());
  // f3 touched at 1.5 s: its path 1.0..1.5 s is 4.15 cm, sampled every 0.83 mm. Walking back
  // from the touch, the first sample at least 1 cm away (1.37 s, 10.8 mm), then each first one
  // 5 mm on: 1.30, 1.23, 1.16, 1.09, 1.02 s (worked out by hand).
  expectFreeSpaceRules(f3, 1.0, 1.5, f3Position(1.5), params.freeSpace);
  ASSERT_EQ(f3.size(), 6u);
  EXPECT_NEAR(f3.back().time, 1.37, 1e-9);
  EXPECT_NEAR(f3.front().time, 1.02, 1e-9);
  EXPECT_LT((f3.back().position - f3Position(1.5)).norm(), params.freeSpace.margin + 0.0009);
  // Nothing left out at the far end: the start is within one spacing of the first point.
  EXPECT_LT((f3.front().position - f3Position(1.0)).norm(), params.freeSpace.spacing);
  for (const auto& f : f3) EXPECT_LT((f.position - f3Position(f.time)).norm(), 1e-12);
  // The palm never touched: its path ends at the trial's latest touch (1.5 s), not at
  // localize_end, though it went on moving to 1.8 s.
  expectFreeSpaceRules(palm, 1.0, 1.5, palmPosition(1.5), params.freeSpace);
  ASSERT_EQ(palm.size(), 4u);  // 3.05 cm of path: 1.33, 1.24, 1.15, 1.06 s
  EXPECT_NEAR(palm.front().time, 1.06, 1e-9);
  EXPECT_NEAR(palm.back().time, 1.33, 1e-9);
  for (const auto& f : palm) EXPECT_EQ(f.trial, 0);
}

TEST(FreeSpace, WithoutAnyTouchEndsAtLocalizeEnd) {
  const Session s = movingSession(-1);
  EventDetector detector(s);
  const DetectionParams params;
  const DetectionResult r = detector.detect(params);
  ASSERT_FALSE(r.trials[0].touches[0].touched);
  const auto palm = ofArray(r.clouds.freeSpace, 1);
  // The palm's whole path (4.88 cm, still from 1.8 s) less the 1 cm margin: 1.63, 1.54, ...,
  // 1.00 s, 8 points.
  expectFreeSpaceRules(palm, 1.0, 2.0, palmPosition(2.0), params.freeSpace);
  ASSERT_EQ(palm.size(), 8u);
  EXPECT_NEAR(palm.back().time, 1.63, 1e-9);
  // f3 moved 4.15 cm, still from 1.5 s: the same 6 points as when it touched at 1.5 s.
  const auto f3 = ofArray(r.clouds.freeSpace, 0);
  expectFreeSpaceRules(f3, 1.0, 2.0, f3Position(2.0), params.freeSpace);
  EXPECT_EQ(f3.size(), 6u);
}

TEST(FreeSpace, MarginSpacingAndCapAreTheParameters) {
  const Session s = movingSession(1.5);
  EventDetector detector(s);
  DetectionParams params;
  params.freeSpace.margin = 0.0;
  params.freeSpace.spacing = 0.0;
  DetectionResult r = detector.detect(params);
  // Every sample in [1.0, 1.5): 50 of them.
  EXPECT_EQ(ofArray(r.clouds.freeSpace, 0).size(), 20u);  // the default cap
  params.freeSpace.maxPerArrayTrial = 100;
  r = detector.detect(params);
  EXPECT_EQ(ofArray(r.clouds.freeSpace, 0).size(), 50u);
  params.freeSpace.maxPerArrayTrial = 3;
  params.freeSpace.margin = 0.02;
  params.freeSpace.spacing = 0.002;
  r = detector.detect(params);
  const auto f3 = ofArray(r.clouds.freeSpace, 0);
  ASSERT_EQ(f3.size(), 3u);
  expectFreeSpaceRules(f3, 1.0, 1.5, f3Position(1.5), params.freeSpace);
  // The cap keeps the points nearest the touch (the most telling ones).
  EXPECT_LT((f3.back().position - f3Position(1.5)).norm(), 0.02 + 0.0009);
  params.freeSpace.maxPerArrayTrial = 0;
  EXPECT_TRUE(detector.detect(params).clouds.freeSpace.empty());
}

// Pipeline registers and scores what registrationInput gives (the GUI's Document too): the
// normals and the free space reach Registration, and the result is Registration's own on that
// input.
TEST(PipelineInput, RegistrationGetsTheNormalsAndTheFreeSpace) {
  const ToolModel tool = builtinToolModel("drill");
  SimulatorParams sim;
  sim.trials = 20;
  sim.seed = 1;
  const Session session = simulateSession(tool, sim);
  SamplingOptions sampling;
  sampling.count = 5000;
  const PointCloud model = sampleSurface(tool.mesh, sampling);
  Pipeline pipeline(session, model);
  const DetectionResult& detection = pipeline.detect(DetectionParams{});
  ASSERT_FALSE(detection.clouds.freeSpace.empty());
  const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
  RegistrationParams params;
  params.method = RegistrationParams::Method::Icp;
  params.seedSpreadDeg = 0;
  ManualSeed seed;
  seed.transform = truth;
  const RegistrationResult r = pipeline.registerEvents(params, seed);
  EXPECT_TRUE(r.usedNormals);
  EXPECT_TRUE(r.usedFreeSpace);
  // Registration may thin the free space for its score; it must have some, none invented.
  const int freeSpace = static_cast<int>(detection.clouds.freeSpace.size());
  EXPECT_GT(r.freeSpacePoints, 0);
  EXPECT_LE(r.freeSpacePoints, freeSpace);
  Registration direct;
  direct.setTarget(model);
  const RegistrationInput input = registrationInput(detection.clouds);
  const RegistrationResult d = direct.align(input, params, &truth);
  EXPECT_EQ(r.transform, d.transform);
  EXPECT_EQ(r.cost, d.cost);
  EXPECT_EQ(r.hypotheses.size(), d.hypotheses.size());

  const RegistrationResult scored = pipeline.useTransform(truth, params);
  EXPECT_TRUE(scored.usedNormals);
  EXPECT_TRUE(scored.usedFreeSpace);
  EXPECT_GT(scored.freeSpacePoints, 0);
  EXPECT_EQ(scored.freeSpacePoints, r.freeSpacePoints);
  ASSERT_FALSE(scored.hypotheses.empty());
  const PoseHypothesis& atTruth = scored.hypotheses.front();
  std::printf("[ figures  ] drill seed 1, 20 trials, scored at the true pose: cost %.2f mm^2, normal "
              "cost %.5f, free-space cost %.3g mm^2 over %d points\n",
              atTruth.cost * 1e6, atTruth.normalCost, atTruth.freeSpaceCost * 1e6,
              scored.freeSpacePoints);
  // The signs agree with the scorer's: at the truth the contact normals match the model's and
  // the free space is (nearly) free.
  EXPECT_LT(atTruth.normalCost, 0.05);
  EXPECT_LT(atTruth.freeSpaceCost, 1e-6);
  // The terms switched off: the same input, unused.
  params.useNormals = params.useFreeSpace = false;
  const RegistrationResult off = pipeline.useTransform(truth, params);
  EXPECT_FALSE(off.usedNormals);
  EXPECT_EQ(off.freeSpacePoints, 0);
}

// ---------------------------------------------------------------------------------------------
// Simulated sessions against the ground truth.

// Generalised winding number of a closed (or a union of closed) mesh at p: about 1 inside,
// 0 outside (Van Oosterom and Strackee's solid angle per triangle).
double windingNumber(const Mesh& mesh, const Eigen::Vector3d& p) {
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])] - p,
                          b = mesh.vertices[static_cast<std::size_t>(t[1])] - p,
                          c = mesh.vertices[static_cast<std::size_t>(t[2])] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * M_PI);
}

// The mesh's face normal nearest p (brute force).
Eigen::Vector3d nearestFaceNormal(const Mesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() == 0) continue;
    const double d = (closestPointOnTriangle(p, a, b, c) - p).norm();
    if (d < best) {
      best = d;
      normal = n.normalized();
    }
  }
  return normal;
}

struct SimCase {
  const char* tool;
  std::uint64_t seed;
  int trials;
};

void PrintTo(const SimCase& c, std::ostream* os) {
  *os << c.tool << " seed " << c.seed << ", " << c.trials << " trials";
}

class SimulatedContactGeometry : public ::testing::TestWithParam<SimCase> {};

TEST_P(SimulatedContactGeometry, FreeSpaceOutsideAndNormalsAgreeAtTheTruePose) {
  const SimCase c = GetParam();
  const ToolModel tool = builtinToolModel(c.tool);
  SimulatorParams sim;
  sim.trials = c.trials;
  sim.seed = c.seed;
  const Session session = simulateSession(tool, sim);
  ASSERT_TRUE(session.groundTruth);
  const GroundTruth& truth = *session.groundTruth;
  const Eigen::Matrix4d T = truth.modelFromRobot;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  EventDetector detector(session);
  const DetectionResult r = detector.detect(DetectionParams{});

  // Free space: every point outside the model at the true pose.
  int inside = 0;
  double nearest = std::numeric_limits<double>::infinity();
  std::map<std::pair<int, int>, int> perArrayTrial;
  for (const auto& f : r.clouds.freeSpace) {
    const Eigen::Vector3d q = (T * f.position.homogeneous()).head<3>();
    if (std::abs(windingNumber(tool.mesh, q)) > 0.5) ++inside;
    nearest = std::min(nearest, distanceToSurface(tool.mesh, q));
    ++perArrayTrial[{f.trial, f.array}];
  }
  for (const auto& [key, n] : perArrayTrial) EXPECT_LE(n, DetectionParams{}.freeSpace.maxPerArrayTrial);

  // Normals: every contact of an array that truly touched, against the model's face normal at
  // the true contact point.
  std::map<int, const GroundTruthTrial*> byTrial;
  for (const auto& g : truth.trials) byTrial[g.trial] = &g;
  double sum = 0, worst = 0;
  int compared = 0, facingAway = 0, underInside = 0;
  auto compare = [&](const CloudPoint& p) {
    const auto it = byTrial.find(p.trial);
    if (it == byTrial.end()) return;
    const auto contact = it->second->contacts.find(session.arrays[static_cast<std::size_t>(p.array)].name);
    if (contact == it->second->contacts.end()) return;  // a false touch or an untouched A point
    const Eigen::Vector3d model = nearestFaceNormal(tool.mesh, contact->second);
    // The inside test itself: 1 mm under the true contact is inside.
    if (std::abs(windingNumber(tool.mesh, contact->second - 0.001 * model)) > 0.5) ++underInside;
    const double oneMinusCos = 1.0 - model.dot((R * p.normal).normalized());
    sum += oneMinusCos;
    worst = std::max(worst, oneMinusCos);
    if (oneMinusCos > 1.0) ++facingAway;
    ++compared;
  };
  for (const auto* part : {&r.clouds.tactile, &r.clouds.positive, &r.clouds.negative})
    for (const auto& p : *part) compare(p);
  const double mean = compared ? sum / compared : 0;
  std::printf("[ figures  ] %s seed %llu, %d trials: %zu free-space points (%zu array-trials), %d "
              "inside the model, nearest %.1f mm from its surface; %d contact normals, 1 - cos "
              "mean %.5f max %.5f (%d of them 1 mm under the surface inside)\n",
              c.tool, static_cast<unsigned long long>(c.seed), c.trials,
              r.clouds.freeSpace.size(), perArrayTrial.size(), inside, nearest * 1000, compared,
              mean, worst, underInside);
  // Every trial has an approach: at least a few points per trial.
  EXPECT_GE(r.clouds.freeSpace.size(), static_cast<std::size_t>(3 * c.trials));
  EXPECT_EQ(inside, 0);
  EXPECT_GE(compared, c.trials);
  EXPECT_GE(underInside, 0.95 * compared);  // the winding number tells inside from outside
  // The arrays' -z is the surface normal up to the forward-kinematics rotation bias (about a
  // degree): measured mean 1 - cos 0.5e-4 to 1e-4 (0.6 to 0.8 deg), max 5e-4 (1.8 deg) over
  // 3 seeds of each tool. Bounds: mean under 1e-3 (2.6 deg), max under 5e-3 (5.7 deg).
  EXPECT_LT(mean, 1e-3);
  EXPECT_LT(worst, 5e-3);
  EXPECT_EQ(facingAway, 0);
}

INSTANTIATE_TEST_SUITE_P(Tools, SimulatedContactGeometry,
                         ::testing::Values(SimCase{"drill", 1, 40}, SimCase{"drill", 2, 40},
                                           SimCase{"drill", 3, 40}, SimCase{"flashlight", 1, 60},
                                           SimCase{"flashlight", 2, 60},
                                           SimCase{"flashlight", 3, 60}, SimCase{"stapler", 1, 60},
                                           SimCase{"stapler", 2, 60}, SimCase{"stapler", 3, 60}),
                         [](const ::testing::TestParamInfo<SimCase>& p) {
                           return std::string(p.param.tool) + "_seed" +
                                  std::to_string(p.param.seed) + "_" +
                                  std::to_string(p.param.trials);
                         });

}  // namespace
