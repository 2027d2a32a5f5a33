// Where to touch next (model/NextTouches.h) on constructed tools with known answers: which faces
// a plane patch or a barrel leave open, which touch tells two discrete hypotheses apart (checked
// by casting the approach line on the exact boxes), and the reachability rules (table, from
// below, blocked approach, already touched, spacing).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "model/DistanceField.h"
#include "model/Error.h"
#include "model/NextTouches.h"
#include "model/PoseAnalysis.h"
#include "model/Random.h"
#include "model/Registration.h"
#include "tests/registration/TestPoses.h"

using namespace actuate;
using actuate::test::apply;
using actuate::test::pose;

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Box {
  Eigen::Vector3d lo, hi;
  bool strictlyInside(const Eigen::Vector3d& p, double eps = 1e-6) const {
    return (p.array() > lo.array() + eps).all() && (p.array() < hi.array() - eps).all();
  }
  bool onFace(const Eigen::Vector3d& p, int axis, bool high, double tol = 1e-4) const {
    if (std::abs(p(axis) - (high ? hi(axis) : lo(axis))) > tol) return false;
    for (int a = 0; a < 3; ++a)
      if (a != axis && (p(a) < lo(a) - tol || p(a) > hi(a) + tol)) return false;
    return true;
  }
};

// An axis-aligned box mesh, faces counter-clockwise seen from outside.
Mesh boxMesh(const Box& b) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? b.hi.x() : b.lo.x(), i & 2 ? b.hi.y() : b.lo.y(), i & 4 ? b.hi.z() : b.lo.z());
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

// A closed cylinder along x, radius r, length len, centred at the origin.
Mesh cylinderAlongX(double r, double len, int segments = 96) {
  Mesh m;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    m.vertices.emplace_back(-len / 2, r * std::cos(a), r * std::sin(a));
    m.vertices.emplace_back(len / 2, r * std::cos(a), r * std::sin(a));
  }
  const int cap = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(-len / 2, 0, 0);
  m.vertices.emplace_back(len / 2, 0, 0);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    m.triangles.emplace_back(2 * i, 2 * j, 2 * j + 1);
    m.triangles.emplace_back(2 * i, 2 * j + 1, 2 * i + 1);
    m.triangles.emplace_back(cap, 2 * j, 2 * i);
    m.triangles.emplace_back(cap + 1, 2 * i + 1, 2 * j + 1);
  }
  return m;
}

PointCloud sample(const Mesh& mesh, double spacing) {
  SamplingOptions o;
  o.spacing = spacing;
  return sampleSurface(mesh, o);
}

// The surface of a union of boxes: each box's samples that lie strictly inside no other box.
PointCloud unionOfBoxes(const std::vector<Box>& boxes, double spacing = 0.0015) {
  PointCloud out;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const PointCloud c = sample(boxMesh(boxes[i]), spacing);
    for (std::size_t k = 0; k < c.size(); ++k) {
      bool inside = false;
      for (std::size_t j = 0; j < boxes.size(); ++j) inside = inside || (j != i && boxes[j].strictlyInside(c.points[k]));
      if (inside) continue;
      out.points.push_back(c.points[k]);
      out.normals.push_back(c.normals[k]);
    }
  }
  return out;
}

// Distance along the ray to the first of the boxes (slab method), infinity when it misses.
double rayToBoxes(const std::vector<Box>& boxes, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (std::abs(d(a)) < 1e-12) {
        if (o(a) < b.lo(a) || o(a) > b.hi(a)) miss = true;
        continue;
      }
      double u = (b.lo(a) - o(a)) / d(a), v = (b.hi(a) - o(a)) / d(a);
      if (u > v) std::swap(u, v);
      t0 = std::max(t0, u);
      t1 = std::min(t1, v);
      if (t0 > t1) miss = true;
    }
    if (!miss) best = std::min(best, t0);
  }
  return best;
}

// Model-frame contacts (with outward normals) seen in the robot frame of the pose `truth`
// (robot -> model), with `sigma` m of noise.
ScoreTerms robotTerms(const std::vector<Eigen::Vector3d>& pts, const std::vector<Eigen::Vector3d>& normals,
                      const Eigen::Matrix4d& truth, double sigma = 0.0003, std::uint64_t seed = 4) {
  const Eigen::Matrix4d inv = truth.inverse();
  Random rng(seed);
  ScoreTerms t;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d noise(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma));
    t.contacts.push_back(apply(inv, pts[i] + noise));
    t.normals.push_back(inv.topLeftCorner<3, 3>() * normals[i]);
  }
  return t;
}

ScoreSettings settingsFor(const DistanceField& field, const ScoreTerms& terms) {
  RegistrationParams p;
  return scoreSettings(p, field, terms);
}

RegistrationResult resultAt(const std::vector<Eigen::Matrix4d>& poses) {
  RegistrationResult r;
  r.transform = poses.front();
  for (const auto& t : poses) {
    PoseHypothesis h;
    h.transform = t;
    r.hypotheses.push_back(h);
  }
  return r;
}

// The information matrix of exact model-frame touches (point, outward normal) about c, with the
// rotation rows (x - c) x n / l: the ground truth the suggestions are measured against.
Matrix6d exactInformation(const std::vector<Eigen::Vector3d>& pts, const std::vector<Eigen::Vector3d>& normals,
                          const Eigen::Vector3d& c, double l) {
  Matrix6d h = Matrix6d::Zero();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Matrix<double, 6, 1> a;
    a << (pts[i] - c).cross(normals[i]) / l, normals[i];
    h += a * a.transpose();
  }
  return h;
}

double lambdaMin(const Matrix6d& h) {
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(h, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

void checkFrames(const std::vector<NextTouch>& touches, const Eigen::Matrix4d& t0) {
  const Eigen::Matrix4d inv = t0.inverse();
  for (const auto& t : touches) {
    EXPECT_LT((t.robotPoint - apply(inv, t.modelPoint)).norm(), 1e-9);
    EXPECT_LT((t.robotApproach + t0.topLeftCorner<3, 3>().transpose() * t.modelNormal).norm(), 1e-9);
    EXPECT_NEAR(t.robotApproach.norm(), 1.0, 1e-9);
    EXPECT_EQ(t.array, "palm");
  }
}

// A 20 x 15 x 10 cm box standing on the table (model z up), and contacts on an 8 cm patch of its
// top: two slides and the turn about the vertical are free.
struct TopPatchCase {
  Box box{{-0.1, -0.075, -0.05}, {0.1, 0.075, 0.05}};
  DistanceField field;
  std::vector<Eigen::Vector3d> pts, normals;
  Eigen::Matrix4d truth;
  ScoreTerms terms;
  TopPatchCase(const Eigen::Matrix4d& t) : truth(t) {
    field = DistanceField::build(unionOfBoxes({box}, 0.002));
    Random rng(3);
    for (int i = 0; i < 150; ++i) {
      pts.emplace_back(rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04), 0.05);
      normals.emplace_back(0, 0, 1);
    }
    terms = robotTerms(pts, normals, truth);
  }
};

const std::vector<std::string> kArrays = {"palm", "finger"};

TEST(NextTouches, APlanePatchOnTopIsCompletedFromTheSidesNeverTheTopOrBottom) {
  // The robot sees the box turned about the vertical: up stays +z in both frames.
  const TopPatchCase c(pose({0, 0, 1}, 30, {0.4, -0.2, 0.1}));
  const ScoreSettings s = settingsFor(c.field, c.terms);
  const RegistrationResult r = resultAt({c.truth});
  SuggestParams p;
  p.count = 5;
  const auto touches = suggestTouches(c.field, c.terms, s, r, kArrays, p);
  ASSERT_FALSE(touches.empty());
  checkFrames(touches, c.truth);
  for (const auto& t : touches) {
    EXPECT_EQ(t.gainKind, "min_eigenvalue");
    EXPECT_GT(t.gain, 0);
    // On a side face (the samples carry their face's normal; a side point may lie at the edge).
    bool side = false;
    for (int axis : {0, 1})
      for (bool high : {false, true}) side = side || c.box.onFace(t.modelPoint, axis, high, 1e-6);
    EXPECT_TRUE(side) << "not on a side: " << t.modelPoint.transpose();
    EXPECT_LT(std::abs(t.modelNormal.z()), 0.2) << "the top's or the bottom's normal: " << t.modelNormal.transpose();
    EXPECT_GT(t.modelPoint.z(), -0.05 + p.tableClearance - 1e-9);
  }
  // Ground truth: the exact contacts' matrix has three (near) zero eigenvalues; the touches the
  // suggestions describe (exact points and face normals) raise its smallest eigenvalue, with
  // the first three well above the noise of the contacts.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& q : c.pts) centre += q;
  centre /= static_cast<double>(c.pts.size());
  double r2 = 0;
  for (const auto& q : c.pts) r2 += (q - centre).squaredNorm();
  const double l = std::sqrt(r2 / static_cast<double>(c.pts.size()));
  Matrix6d h = exactInformation(c.pts, c.normals, centre, l);
  EXPECT_LT(lambdaMin(h), 1e-9);
  std::vector<Eigen::Vector3d> tp, tn;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, touches.size()); ++i) {
    tp.push_back(touches[i].modelPoint);
    tn.push_back(touches[i].modelNormal);
  }
  ASSERT_EQ(tp.size(), 3u);
  const double after = lambdaMin(h + exactInformation(tp, tn, centre, l));
  std::printf("lambda_min: %.3g before, %.3g after the first three suggestions\n", lambdaMin(h), after);
  EXPECT_GT(after, 0.05);
}

TEST(NextTouches, RobotFramePointAndApproachMatchTheModelFrameUnderTheBestHypothesis) {
  // A tilted pose: robot up maps onto a tilted model direction, and frames must still agree.
  const TopPatchCase c(pose({1, 2, 3}, 25, {0.3, 0.1, -0.2}));
  const ScoreSettings s = settingsFor(c.field, c.terms);
  // A second hypothesis behind the first: the frames come from hypotheses[0] alone.
  RegistrationResult r = resultAt({c.truth, pose({0, 0, 1}, 180, Eigen::Vector3d::Zero()) * c.truth});
  r.transform = pose({1, 0, 0}, 90, {1, 1, 1});  // not used when there are hypotheses
  const auto touches = suggestTouches(c.field, c.terms, s, r, kArrays);
  ASSERT_FALSE(touches.empty());
  checkFrames(touches, c.truth);
  // Without hypotheses the transform is the best pose.
  RegistrationResult bare;
  bare.transform = c.truth;
  const auto plain = suggestTouches(c.field, c.terms, s, bare, kArrays);
  ASSERT_FALSE(plain.empty());
  checkFrames(plain, c.truth);
}

TEST(NextTouches, NoArraysIsAnError) {
  const TopPatchCase c(Eigen::Matrix4d::Identity());
  const ScoreSettings s = settingsFor(c.field, c.terms);
  EXPECT_THROW(suggestTouches(c.field, c.terms, s, resultAt({c.truth}), {}), Error);
}

// A model without normals: the field is unsigned and its normals unoriented; each suggestion's
// normal must still point out of the box (the side a ray leaves the box from).
TEST(NextTouches, AnUnsignedFieldsNormalsAreTurnedOutward) {
  const Box box{{-0.1, -0.075, -0.05}, {0.1, 0.075, 0.05}};
  PointCloud cloud = unionOfBoxes({box}, 0.002);
  cloud.normals.clear();
  const DistanceField field = DistanceField::build(cloud);
  ASSERT_FALSE(field.isSigned());
  const TopPatchCase c(pose({0, 0, 1}, -40, {0.1, 0.2, 0.0}));
  const ScoreSettings s = settingsFor(field, c.terms);
  SuggestParams p;
  p.count = 8;
  const auto touches = suggestTouches(field, c.terms, s, resultAt({c.truth}), kArrays, p);
  ASSERT_GE(touches.size(), 3u);
  checkFrames(touches, c.truth);
  for (const auto& t : touches) {
    Eigen::Index axis;
    t.modelNormal.cwiseAbs().maxCoeff(&axis);
    EXPECT_GT(std::abs(t.modelNormal(axis)), 0.9) << t.modelNormal.transpose();
    // On the face the normal names, and pointing away from the box's centre.
    EXPECT_NEAR(std::abs(t.modelPoint(axis)), box.hi(axis), 0.002) << t.modelPoint.transpose();
    EXPECT_GT(t.modelNormal(axis) * t.modelPoint(axis), 0) << t.modelPoint.transpose() << " / " << t.modelNormal.transpose();
  }
}

// The table and the limit on approaches from below, with up tilted 30 degrees about x (the box
// rests on an edge): the -y face points 30 degrees below horizontal and is never suggested. With
// a 14 cm table clearance (of the box's 16 cm height along up) only a band along the +y top edge
// qualifies: the middle of the ends, which the gain prefers once the slides are fixed, does not.
// Twenty suggestions 1 cm apart obey both, and keep their spacing.
TEST(NextTouches, NothingFromBelowNorNearTheTableAndSuggestionsKeepTheirSpacing) {
  const TopPatchCase c(Eigen::Matrix4d::Identity());
  const ScoreSettings s = settingsFor(c.field, c.terms);
  for (double clearance : {0.01, 0.14}) {
    SuggestParams p;
    p.count = 20;
    p.spacing = 0.01;
    p.tableClearance = clearance;
    p.up = Eigen::Vector3d(0, std::sin(M_PI / 6), std::cos(M_PI / 6));
    const auto touches = suggestTouches(c.field, c.terms, s, resultAt({c.truth}), kArrays, p);
    ASSERT_GE(touches.size(), 5u);
    double table = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner(i & 1 ? 0.1 : -0.1, i & 2 ? 0.075 : -0.075, i & 4 ? 0.05 : -0.05);
      table = std::min(table, p.up.dot(corner));
    }
    const double below = std::sin(p.maxBelowHorizontalDeg * M_PI / 180);
    int sides = 0;
    for (std::size_t i = 0; i < touches.size(); ++i) {
      const auto& t = touches[i];
      std::printf("clearance %.2f: %.4f %.4f %.4f normal %.2f %.2f %.2f height %.4f gain %.3g\n", clearance,
                  t.modelPoint.x(), t.modelPoint.y(), t.modelPoint.z(), t.modelNormal.x(), t.modelNormal.y(),
                  t.modelNormal.z(), p.up.dot(t.modelPoint) - table, t.gain);
      EXPECT_GE(p.up.dot(t.modelPoint) - table, p.tableClearance - 0.002) << t.modelPoint.transpose();
      EXPECT_GE(p.up.dot(t.modelNormal), -below - 1e-9) << t.modelNormal.transpose();
      sides += std::abs(t.modelNormal.z()) < 0.2;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE((t.modelPoint - touches[j].modelPoint).norm(), p.spacing - 1e-12) << i << " and " << j;
    }
    EXPECT_GT(sides, 0);
  }
}

// A cylinder lying along x with a key (a 1 x 4 cm ridge, 8 mm high) on top; contacts on the
// barrel away from the key leave the roll about the axis (and the slide along it) free. Only
// the key's side faces, whose normals are tangential to the barrel, stop the roll.
TEST(NextTouches, ACylindersRollIsSettledOnItsKeysSideFaces) {
  const double r = 0.025, len = 0.2;
  const Box key{{0.03, -0.005, r - 0.004}, {0.07, 0.005, r + 0.008}};
  PointCloud cloud;
  const PointCloud barrel = sample(cylinderAlongX(r, len, 128), 0.0015);
  for (std::size_t i = 0; i < barrel.size(); ++i)
    if (!key.strictlyInside(barrel.points[i])) {
      cloud.points.push_back(barrel.points[i]);
      cloud.normals.push_back(barrel.normals[i]);
    }
  const PointCloud k = sample(boxMesh(key), 0.001);
  for (std::size_t i = 0; i < k.size(); ++i)
    if (std::hypot(k.points[i].y(), k.points[i].z()) > r + 1e-6) {
      cloud.points.push_back(k.points[i]);
      cloud.normals.push_back(k.normals[i]);
    }
  const DistanceField field = DistanceField::build(cloud);
  std::vector<Eigen::Vector3d> pts, normals;
  Random rng(5);
  for (int i = 0; i < 200; ++i) {
    const double a = rng.uniform(-1.0, 1.0);  // around +y
    pts.emplace_back(rng.uniform(-0.08, -0.01), r * std::cos(a), r * std::sin(a));
    normals.emplace_back(0, std::cos(a), std::sin(a));
  }
  const Eigen::Matrix4d truth = pose({0, 0, 1}, -50, {0.5, 0.2, 0.0});
  const ScoreTerms terms = robotTerms(pts, normals, truth);
  const ScoreSettings s = settingsFor(field, terms);
  SuggestParams p;
  p.count = 3;
  const auto touches = suggestTouches(field, terms, s, resultAt({truth}), kArrays, p);
  ASSERT_FALSE(touches.empty());
  checkFrames(touches, truth);
  int onKeySide = 0;
  for (const auto& t : touches) {
    std::printf("suggested %.4f %.4f %.4f normal %.2f %.2f %.2f gain %.3g\n", t.modelPoint.x(), t.modelPoint.y(),
                t.modelPoint.z(), t.modelNormal.x(), t.modelNormal.y(), t.modelNormal.z(), t.gain);
    const bool side = (key.onFace(t.modelPoint, 1, true, 0.0015) || key.onFace(t.modelPoint, 1, false, 0.0015)) &&
                      t.modelPoint.z() > r && std::abs(t.modelNormal.y()) > 0.95;
    onKeySide += side;
  }
  EXPECT_GE(onKeySide, 1);
}

// An asymmetric bar (a block on one end of its top) and the same bar turned 180 degrees about the
// vertical both fit contacts on the middle of the top. The first suggestion is where the two
// predict the contact more than 1 cm apart: checked by casting its approach line, under each
// hypothesis, on the exact boxes. The pair needs `evidence` decisive touches; once it has them,
// the next suggestions return to the information matrix.
TEST(NextTouches, TwoDiscreteHypothesesAreToldApartFirst) {
  const std::vector<Box> boxes = {{{-0.1, -0.03, 0.0}, {0.1, 0.03, 0.04}}, {{0.05, -0.03, 0.03}, {0.1, 0.03, 0.06}}};
  const DistanceField field = DistanceField::build(unionOfBoxes(boxes));
  std::vector<Eigen::Vector3d> pts, normals;
  Random rng(9);
  for (int i = 0; i < 150; ++i) {
    pts.emplace_back(rng.uniform(-0.04, 0.04), rng.uniform(-0.025, 0.025), 0.04);
    normals.emplace_back(0, 0, 1);
  }
  const Eigen::Matrix4d t0 = pose({0, 0, 1}, 20, {0.3, 0.2, 0.05});
  const Eigen::Matrix4d t1 = pose({0, 0, 1}, 180, Eigen::Vector3d::Zero()) * t0;
  const ScoreTerms terms = robotTerms(pts, normals, t0);
  const ScoreSettings s = settingsFor(field, terms);
  SuggestParams p;
  p.count = 3;
  const auto touches = suggestTouches(field, terms, s, resultAt({t0, t1}), kArrays, p);
  ASSERT_FALSE(touches.empty());
  checkFrames(touches, t0);
  const NextTouch& first = touches.front();
  EXPECT_EQ(first.gainKind, "hypothesis_separation_m");
  // The approach line in the robot frame, into the model frame by each hypothesis.
  const Eigen::Vector3d start = first.robotPoint - p.standoff * first.robotApproach;
  const double miss = p.standoff + p.missDistance;
  double predicted[2];
  const Eigen::Matrix4d ts[2] = {t0, t1};
  for (int k = 0; k < 2; ++k) {
    const double d = rayToBoxes(boxes, apply(ts[k], start), ts[k].topLeftCorner<3, 3>() * first.robotApproach);
    predicted[k] = std::min(d, miss);
  }
  std::printf("first: %.4f %.4f %.4f normal %.2f %.2f %.2f gain %.4f m; exact contacts %.4f / %.4f m\n",
              first.modelPoint.x(), first.modelPoint.y(), first.modelPoint.z(), first.modelNormal.x(),
              first.modelNormal.y(), first.modelNormal.z(), first.gain, predicted[0], predicted[1]);
  EXPECT_NEAR(predicted[0], p.standoff, 0.003);  // the best hypothesis touches the suggested point
  EXPECT_GT(std::abs(predicted[1] - predicted[0]), 0.01);
  // The reported separation is the exact one, within the field's resolution.
  EXPECT_NEAR(first.gain, std::abs(predicted[1] - predicted[0]), 0.004);
  // The pair needs p.evidence (5) decisive touches: the three asked for all tell it apart.
  ASSERT_EQ(touches.size(), 3u);
  for (std::size_t i = 1; i < touches.size(); ++i) {
    EXPECT_EQ(touches[i].gainKind, "hypothesis_separation_m") << i;
    EXPECT_GT(touches[i].gain, 0.01) << i;
  }
  // Settled by one decisive touch, the next ones return to the information matrix.
  p.evidence = 1.0;
  const auto once = suggestTouches(field, terms, s, resultAt({t0, t1}), kArrays, p);
  ASSERT_EQ(once.size(), 3u);
  EXPECT_EQ(once.front().gainKind, "hypothesis_separation_m");
  for (std::size_t i = 1; i < once.size(); ++i) EXPECT_EQ(once[i].gainKind, "min_eigenvalue") << i;
}

// A C-shaped tool (a base, a post at x = 0 and an arm over the base, a slot 4 cm high between
// them) with contacts on the arm's sides and on the back and front ends: the vertical slide is
// free, and the untouched upward faces are the slot's floor (under the arm: an approach from 6 cm
// above starts inside it) and the arm's top (within the touched radius of the side contacts).
// Neither may be suggested.
TEST(NextTouches, ABlockedFaceAndTouchedPlacesAreNeverSuggested) {
  const std::vector<Box> boxes = {{{0.0, -0.02, 0.0}, {0.12, 0.02, 0.02}},
                                  {{0.0, -0.02, 0.0}, {0.02, 0.02, 0.08}},
                                  {{0.0, -0.02, 0.06}, {0.12, 0.02, 0.08}}};
  const DistanceField field = DistanceField::build(unionOfBoxes(boxes, 0.001));
  std::vector<Eigen::Vector3d> pts, normals;
  // A grid 3 mm in from the faces' edges (at an edge the field's normal may be the other face's).
  for (double x = 0.003; x <= 0.117 + 1e-9; x += 0.004)
    for (double z = 0.063; z <= 0.077 + 1e-9; z += 0.0035)
      for (double y : {-0.02, 0.02}) {
        pts.emplace_back(x, y, z);
        normals.emplace_back(0, y > 0 ? 1 : -1, 0);
      }
  for (double y = -0.017; y <= 0.017 + 1e-9; y += 0.0034) {
    for (double z = 0.043; z <= 0.077 + 1e-9; z += 0.0034) {
      pts.emplace_back(0.0, y, z);
      normals.emplace_back(-1, 0, 0);
    }
    for (double z = 0.063; z <= 0.077 + 1e-9; z += 0.0035) {
      pts.emplace_back(0.12, y, z);
      normals.emplace_back(1, 0, 0);
    }
  }
  const Eigen::Matrix4d truth = pose({0, 0, 1}, 70, {0.2, -0.3, 0.01});
  const ScoreTerms terms = robotTerms(pts, normals, truth, 0.0002);
  const ScoreSettings s = settingsFor(field, terms);
  SuggestParams p;
  p.count = 10;
  p.touchedRadius = 0.025;
  // By gain: nothing reachable and untouched constrains the vertical slide, so nothing is
  // suggested (the other directions are pinned down already).
  EXPECT_TRUE(suggestTouches(field, terms, s, resultAt({truth}), kArrays, p).empty());
  // At random (the closed loop's baseline) every reachable candidate may come up: ten of them,
  // none blocked or touched, and the same ten for the same seed.
  p.random = true;
  p.randomSeed = 11;
  const auto touches = suggestTouches(field, terms, s, resultAt({truth}), kArrays, p);
  ASSERT_EQ(touches.size(), 10u);
  const auto again = suggestTouches(field, terms, s, resultAt({truth}), kArrays, p);
  ASSERT_EQ(again.size(), touches.size());
  for (std::size_t i = 0; i < touches.size(); ++i) EXPECT_EQ(again[i].modelPoint, touches[i].modelPoint);
  // ... and another ten for another seed.
  SuggestParams other = p;
  other.randomSeed = 12;
  const auto others = suggestTouches(field, terms, s, resultAt({truth}), kArrays, other);
  int same = 0;
  for (std::size_t i = 0; i < std::min(others.size(), touches.size()); ++i) same += others[i].modelPoint == touches[i].modelPoint;
  EXPECT_LT(same, 3);
  checkFrames(touches, truth);
  int upward = 0;
  for (const auto& t : touches) {
    std::printf("suggested %.4f %.4f %.4f normal %.2f %.2f %.2f gain %.3g\n", t.modelPoint.x(), t.modelPoint.y(),
                t.modelPoint.z(), t.modelNormal.x(), t.modelNormal.y(), t.modelNormal.z(), t.gain);
    upward += t.modelNormal.z() > 0.9;
    // The approach, exactly: from the point out along the normal, nothing of the tool within
    // the standoff (past the first 2 clearances).
    const Eigen::Vector3d from = t.modelPoint + 2 * p.clearance * t.modelNormal;
    EXPECT_GT(rayToBoxes(boxes, from, t.modelNormal), p.standoff) << "blocked: " << t.modelPoint.transpose();
    EXPECT_FALSE(boxes[0].onFace(t.modelPoint, 2, true, 0.002) && t.modelPoint.x() > 0.02 && t.modelNormal.z() > 0.9)
        << "on the slot's floor: " << t.modelPoint.transpose();
    for (const auto& q : pts) ASSERT_GE((q - t.modelPoint).norm(), p.touchedRadius - 0.001) << "touched: " << t.modelPoint.transpose();
  }
  // The only upward faces are blocked or touched.
  EXPECT_EQ(upward, 0);
  // Without the clearance from other parts a blocked approach is no longer blocked... the floor
  // under the arm is 4 cm below it: with a 3 cm standoff it is reachable, and comes up by gain.
  p.random = false;
  p.standoff = 0.03;
  const auto open = suggestTouches(field, terms, s, resultAt({truth}), kArrays, p);
  ASSERT_FALSE(open.empty());
  EXPECT_GT(open.front().modelNormal.z(), 0.9);
  EXPECT_TRUE(boxes[0].onFace(open.front().modelPoint, 2, true, 0.002)) << open.front().modelPoint.transpose();
}

// Speed: a 60k-point model, 3000 candidates, five suggestions (reported, not asserted).
TEST(NextTouches, SpeedOnASixtyThousandPointModel) {
  SamplingOptions o;
  o.count = 60000;
  const PointCloud cloud = sampleSurface(boxMesh({{-0.1, -0.03, 0.0}, {0.1, 0.03, 0.04}}), o);
  const DistanceField field = DistanceField::build(cloud);
  std::vector<Eigen::Vector3d> pts, normals;
  Random rng(9);
  for (int i = 0; i < 300; ++i) {
    pts.emplace_back(rng.uniform(-0.04, 0.04), rng.uniform(-0.025, 0.025), 0.04);
    normals.emplace_back(0, 0, 1);
  }
  const Eigen::Matrix4d t0 = pose({0, 0, 1}, 20, {0.3, 0.2, 0.05});
  const ScoreTerms terms = robotTerms(pts, normals, t0);
  const ScoreSettings s = settingsFor(field, terms);
  for (int hyps : {1, 4}) {
    std::vector<Eigen::Matrix4d> poses;
    for (int k = 0; k < hyps; ++k) poses.push_back(pose({0, 0, 1}, 90.0 * k, Eigen::Vector3d::Zero()) * t0);
    const auto begin = std::chrono::steady_clock::now();
    const auto touches = suggestTouches(field, terms, s, resultAt(poses), kArrays);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
    std::printf("%zu model points, %d hypotheses: %zu suggestions in %.0f ms\n", field.modelSize(), hyps,
                touches.size(), ms);
    EXPECT_FALSE(touches.empty());
  }
}

}  // namespace
