// The distance field, the common scorer, hypotheses and unconstrained directions on constructed
// cases with known answers, and the global search on a symmetric model.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "model/DistanceField.h"
#include "model/GlobalSearch.h"
#include "model/PoseAnalysis.h"
#include "model/Random.h"
#include "model/Registration.h"
#include "tests/registration/TestPoses.h"

using namespace actuate;
using actuate::test::boxMesh;
using actuate::test::pose;

namespace {

// A closed cylinder along z, radius r, length len, centred at the origin.
Mesh cylinderMesh(double r, double len, int segments = 96) {
  Mesh m;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), -len / 2);
    m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), len / 2);
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0, 0, -len / 2);
  m.vertices.emplace_back(0, 0, len / 2);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    m.triangles.emplace_back(2 * i, 2 * j, 2 * j + 1);
    m.triangles.emplace_back(2 * i, 2 * j + 1, 2 * i + 1);
    m.triangles.emplace_back(bottom, 2 * j, 2 * i);
    m.triangles.emplace_back(bottom + 1, 2 * i + 1, 2 * j + 1);
  }
  return m;
}

PointCloud sample(const Mesh& mesh, std::size_t n = 20000) {
  SamplingOptions o;
  o.count = n;
  return sampleSurface(mesh, o);
}

// Model-frame contacts (and their outward normals) mapped into a robot frame by truth^-1, with
// Gaussian noise of `sigma` m on the positions.
ScoreTerms robotTerms(const std::vector<Eigen::Vector3d>& pts, const std::vector<Eigen::Vector3d>& normals,
                      const Eigen::Matrix4d& truth, double sigma, std::uint64_t seed) {
  const Eigen::Matrix4d inv = truth.inverse();
  Random rng(seed);
  ScoreTerms t;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d noise(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma));
    t.contacts.push_back(inv.topLeftCorner<3, 3>() * (pts[i] + noise) + inv.topRightCorner<3, 1>());
    if (!normals.empty()) t.normals.push_back(inv.topLeftCorner<3, 3>() * normals[i]);
  }
  return t;
}

ScoreSettings settingsFor(const DistanceField& field, const ScoreTerms& terms, bool normals = true,
                          bool freeSpace = true) {
  RegistrationParams p;
  p.useNormals = normals;
  p.useFreeSpace = freeSpace;
  return scoreSettings(p, field, terms);
}

int count(const std::vector<UnconstrainedDirection>& dirs, UnconstrainedDirection::Type type) {
  int n = 0;
  for (const auto& d : dirs) n += d.type == type;
  return n;
}

const UnconstrainedDirection* find(const std::vector<UnconstrainedDirection>& dirs,
                                   UnconstrainedDirection::Type type, const Eigen::Vector3d& axis,
                                   double cosine = 0.98) {
  for (const auto& d : dirs)
    if (d.type == type && std::abs(d.axis.dot(axis.normalized())) >= cosine) return &d;
  return nullptr;
}

TEST(DistanceField, MatchesTheBruteForceDistanceToTheMeshAndItsSign) {
  const Mesh mesh = cylinderMesh(0.03, 0.16, 64);
  const DistanceField field = DistanceField::build(sample(mesh));
  ASSERT_TRUE(field.isSigned());
  Random rng(7);
  int checked = 0;
  double worst = 0, worstFar = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(rng.uniform(-0.06, 0.06), rng.uniform(-0.06, 0.06), rng.uniform(-0.11, 0.11));
    const double exact = distanceToSurface(mesh, p);
    if (exact > 0.02) continue;  // what registration uses lies within a few truncations
    const bool inside = std::hypot(p.x(), p.y()) < 0.03 && std::abs(p.z()) < 0.08;
    const double d = field.distance(p);
    (exact <= 0.01 ? worst : worstFar) = std::max(exact <= 0.01 ? worst : worstFar, std::abs(std::abs(d) - exact));
    // The sign is only asked of points clearly off the surface (the field's voxel is 3 mm).
    if (exact > 0.003) {
      EXPECT_EQ(d < 0, inside) << p.transpose() << " exact " << exact << " field " << d;
    }
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  // Within the 1 cm that scores use untruncated: 20,000 samples on this cylinder are ~1.4 mm
  // apart and the voxel is 3 mm: within 1 mm. Beyond the 1.5 cm band the values come from a
  // 12 mm grid, and inside the cylinder from across its axis too: within 4 mm.
  EXPECT_LT(worst, 0.001);
  EXPECT_LT(worstFar, 0.004);
  // Beyond the grid it keeps growing with the distance.
  EXPECT_NEAR(field.distance(Eigen::Vector3d(0.5, 0, 0)), 0.47, 0.002);
}

TEST(DistanceField, AModelWithoutNormalsGivesAnUnsignedFieldWithNormalsForTheAnalysis) {
  PointCloud cloud = sample(boxMesh({0.2, 0.1, 0.05}));
  cloud.normals.clear();
  const DistanceField field = DistanceField::build(cloud);
  EXPECT_FALSE(field.isSigned());
  // The centre, 2.5 cm from the faces (on the coarse grid, whose node there sees both faces).
  EXPECT_GT(field.distance(Eigen::Vector3d(0, 0, 0)), 0.015);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(0.03, 0.01, 0.03)), 0.005, 0.001);
  const Eigen::Vector3d& n = field.normal(field.nearestIndex(Eigen::Vector3d(0.02, 0.01, 0.025)));
  EXPECT_GT(std::abs(n.z()), 0.95);
}

// Contacts on a 10 cm patch in the middle of a 40 cm face: two slides and the turn about the
// face's normal are free; the patch can slide 15 cm before it leaves the face.
TEST(Unconstrained, APlanePatchLeavesTwoSlidesAndOneTurn) {
  const Mesh mesh = boxMesh({0.4, 0.4, 0.1});
  const DistanceField field = DistanceField::build(sample(mesh, 40000));
  std::printf("field: %zu voxels of %.1f mm in %.2f s\n", field.voxels(), field.voxel() * 1000, field.buildSeconds());
  std::vector<Eigen::Vector3d> pts, normals;
  Random rng(3);
  for (int i = 0; i < 200; ++i) {
    pts.emplace_back(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.05);
    normals.emplace_back(0, 0, 1);
  }
  const Eigen::Matrix4d truth = pose({1, 2, 3}, 40, {0.3, -0.1, 0.2});
  const ScoreTerms terms = robotTerms(pts, normals, truth, 0.0005, 4);
  const auto dirs = unconstrainedDirections(field, terms, truth, settingsFor(field, terms), 5.0, 0.01);
  EXPECT_EQ(dirs.size(), 3u);
  EXPECT_EQ(count(dirs, UnconstrainedDirection::Type::Translation), 2);
  const auto* turn = find(dirs, UnconstrainedDirection::Type::Rotation, Eigen::Vector3d::UnitZ());
  ASSERT_NE(turn, nullptr);
  EXPECT_FALSE(turn->range.has_value());  // every turn keeps the patch on the face
  for (const auto& d : dirs)
    if (d.type == UnconstrainedDirection::Type::Translation) {
      EXPECT_LT(std::abs(d.axis.z()), 0.1) << d.axis.transpose();
      ASSERT_TRUE(d.range.has_value());
      // 15 cm to the face's edge along x or y (up to 21 cm along a diagonal), give or take the
      // profile's step (the model's extent / 90, 8 mm).
      EXPECT_GT(*d.range, 0.13);
      EXPECT_LT(*d.range, 0.23);
    }
}

// 200 contacts on a third of the side of a 2.5 cm barrel (2 rad around, 8 cm along), with their
// outward normals.
void barrelPatch(std::vector<Eigen::Vector3d>& pts, std::vector<Eigen::Vector3d>& normals) {
  Random rng(5);
  for (int i = 0; i < 200; ++i) {
    const double a = rng.uniform(-1.0, 1.0);
    pts.emplace_back(0.025 * std::cos(a), 0.025 * std::sin(a), rng.uniform(-0.04, 0.04));
    normals.emplace_back(std::cos(a), std::sin(a), 0);
  }
}

// Contacts on a third of a long cylinder's side: its roll about the axis and its slide along it.
TEST(Unconstrained, ACylinderPatchLeavesItsRollAndItsSlide) {
  const Mesh mesh = cylinderMesh(0.025, 0.3);
  const DistanceField field = DistanceField::build(sample(mesh, 30000));
  std::vector<Eigen::Vector3d> pts, normals;
  barrelPatch(pts, normals);
  const Eigen::Matrix4d truth = pose({0, 1, 1}, 70, {0.5, 0.1, 0.0});
  const ScoreTerms terms = robotTerms(pts, normals, truth, 0.0005, 6);
  const auto dirs = unconstrainedDirections(field, terms, truth, settingsFor(field, terms), 5.0, 0.01);
  for (const auto& d : dirs)
    std::printf("%s axis %.3f %.3f %.3f point %.4f %.4f %.4f range %.4f\n",
                d.type == UnconstrainedDirection::Type::Rotation ? "rotation" : "translation", d.axis.x(),
                d.axis.y(), d.axis.z(), d.point.x(), d.point.y(), d.point.z(), d.range ? *d.range : -1.0);
  ASSERT_EQ(dirs.size(), 2u);
  const auto* roll = find(dirs, UnconstrainedDirection::Type::Rotation, Eigen::Vector3d::UnitZ());
  const auto* slide = find(dirs, UnconstrainedDirection::Type::Translation, Eigen::Vector3d::UnitZ());
  ASSERT_NE(roll, nullptr);
  ASSERT_NE(slide, nullptr);
  // The roll's axis is the cylinder's: within 2 mm of the z axis.
  EXPECT_LT(std::hypot(roll->point.x(), roll->point.y()), 0.002) << roll->point.transpose();
  EXPECT_FALSE(roll->range.has_value());
  // The 8 cm patch slides 11 cm either way before it leaves the 30 cm barrel.
  ASSERT_TRUE(slide->range.has_value());
  EXPECT_NEAR(*slide->range, 0.11, 0.015);
}

// On a barrel only 14 cm long the same 8 cm patch slides 3 cm either way: reported against a
// 1 cm tolerance with that range, not against a 5 cm one.
TEST(Unconstrained, ASlideIsReportedOnlyBeyondTheTolerance) {
  const Mesh mesh = cylinderMesh(0.025, 0.14);
  const DistanceField field = DistanceField::build(sample(mesh, 20000));
  std::vector<Eigen::Vector3d> pts, normals;
  barrelPatch(pts, normals);
  const Eigen::Matrix4d truth = pose({1, 0, 1}, 30, {0.4, 0.0, 0.1});
  const ScoreTerms terms = robotTerms(pts, normals, truth, 0.0005, 6);
  const ScoreSettings s = settingsFor(field, terms);
  const auto tight = unconstrainedDirections(field, terms, truth, s, 5.0, 0.01);
  const auto* slide = find(tight, UnconstrainedDirection::Type::Translation, Eigen::Vector3d::UnitZ());
  ASSERT_NE(slide, nullptr);
  ASSERT_TRUE(slide->range.has_value());
  EXPECT_NEAR(*slide->range, 0.03, 0.008);  // the profile's step is the extent / 90, 2.6 mm
  const auto loose = unconstrainedDirections(field, terms, truth, s, 5.0, 0.05);
  EXPECT_EQ(find(loose, UnconstrainedDirection::Type::Translation, Eigen::Vector3d::UnitZ()), nullptr);
  EXPECT_NE(find(loose, UnconstrainedDirection::Type::Rotation, Eigen::Vector3d::UnitZ()), nullptr);  // the roll stays
}

// Contacts on the three faces at a box corner pin every motion down.
TEST(Unconstrained, ABoxCornerLeavesNothing) {
  const Mesh mesh = boxMesh({0.2, 0.15, 0.1});
  const DistanceField field = DistanceField::build(sample(mesh, 30000));
  std::vector<Eigen::Vector3d> pts, normals;
  Random rng(8);
  for (int i = 0; i < 60; ++i) {
    pts.emplace_back(0.1, rng.uniform(0.03, 0.075), rng.uniform(0.0, 0.05));
    normals.emplace_back(1, 0, 0);
    pts.emplace_back(rng.uniform(0.05, 0.1), 0.075, rng.uniform(0.0, 0.05));
    normals.emplace_back(0, 1, 0);
    pts.emplace_back(rng.uniform(0.05, 0.1), rng.uniform(0.03, 0.075), 0.05);
    normals.emplace_back(0, 0, 1);
  }
  const Eigen::Matrix4d truth = pose({1, -1, 0}, 25, {0.2, 0.3, -0.1});
  const ScoreTerms terms = robotTerms(pts, normals, truth, 0.0005, 9);
  const auto dirs = unconstrainedDirections(field, terms, truth, settingsFor(field, terms), 5.0, 0.01);
  EXPECT_TRUE(dirs.empty()) << dirs.size() << " direction(s), the first a "
                            << (dirs.empty() ? "" : dirs[0].type == UnconstrainedDirection::Type::Rotation ? "rotation" : "translation");
}

// A box with contacts all over it has four poses (its 180-degree turns) that fit equally well:
// the global search returns them as hypotheses, the truth among them.
TEST(GlobalSearch, ASymmetricModelGivesEveryEqualPoseAsAHypothesis) {
  const Mesh mesh = boxMesh({0.16, 0.1, 0.06});
  const PointCloud model = sample(mesh, 20000);
  const DistanceField field = DistanceField::build(model);
  Random rng(11);
  std::vector<Eigen::Vector3d> pts, normals;
  for (int i = 0; i < 150; ++i) {
    const std::size_t k = rng.index(model.size());
    pts.push_back(model.points[k]);
    normals.push_back(model.normals[k]);
  }
  const Eigen::Matrix4d truth = pose({0.3, 1, 0.2}, 130, {0.6, 0.2, 0.1});
  const ScoreTerms terms = robotTerms(pts, normals, truth, 0.0005, 12);
  const ScoreSettings s = settingsFor(field, terms);
  RegistrationParams params;
  const auto poses = globalSearch(field, terms, params, s, 8);
  const auto hyps = selectHypotheses(field, terms, poses, s, 8);
  ASSERT_GE(hyps.size(), 2u);
  int nearTruth = 0;
  for (const auto& h : hyps) {
    // Each hypothesis is the truth or one of its symmetric turns: contacts on the surface.
    EXPECT_LT(h.cost, 2e-6) << "a hypothesis off the surface";
    if (rotationErrorDeg(h.transform, truth) < 5 && translationError(h.transform, truth) < 0.01) ++nearTruth;
  }
  EXPECT_EQ(nearTruth, 1);
  EXPECT_EQ(hyps.size(), 4u);
}

// A 2 cm plate touched on its top only: the pose that puts the contacts on the bottom face
// (moved down by the plate's thickness) fits the points as well as the truth. The contact
// normals (up, the bottom's face points down) or the approach paths (above the contacts, inside
// the plate for the wrong pose) each decide for the truth.
TEST(Scorer, NormalsAndFreeSpaceEachBreakATieOfTheContacts) {
  const Mesh mesh = boxMesh({0.3, 0.3, 0.02});
  const DistanceField field = DistanceField::build(sample(mesh, 40000));
  std::vector<Eigen::Vector3d> pts, normals;
  Random rng(13);
  for (int i = 0; i < 100; ++i) {
    pts.emplace_back(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.01);
    normals.emplace_back(0, 0, 1);
  }
  const Eigen::Matrix4d truth = Eigen::Matrix4d::Identity();
  ScoreTerms terms = robotTerms(pts, normals, truth, 0.0005, 14);
  for (const auto& p : pts)
    for (double up : {0.005, 0.01, 0.015}) terms.freeSpace.push_back(p + Eigen::Vector3d(0, 0, up));
  const Eigen::Matrix4d down = pose({0, 0, 1}, 0, {0, 0, -0.02});
  const std::vector<Eigen::Matrix4d> both{down, truth};
  const auto contactsOnly = selectHypotheses(field, terms, both, settingsFor(field, terms, false, false), 8);
  EXPECT_EQ(contactsOnly.size(), 2u) << "the contacts alone should not tell the two apart";
  for (const auto& [useNormals, useFreeSpace] : {std::pair{true, false}, std::pair{false, true}}) {
    const auto h = selectHypotheses(field, terms, both, settingsFor(field, terms, useNormals, useFreeSpace), 8);
    ASSERT_EQ(h.size(), 1u) << "normals " << useNormals << ", free space " << useFreeSpace;
    EXPECT_LT(translationError(h[0].transform, truth), 1e-9);
  }
}

TEST(GlobalSearch, SuperFibonacciRotationsCoverSO3) {
  const auto q = superFibonacci(4608);
  ASSERT_EQ(q.size(), 4608u);
  // Random rotations all lie within 15 degrees of a sample: 4608 balls of 10 degrees would just
  // fill SO(3), and a real covering needs about a third more.
  Random rng(2);
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    Eigen::Quaterniond r(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    r.normalize();
    double best = 180;
    for (const auto& s : q) best = std::min(best, 2 * std::acos(std::min(1.0, std::abs(s.dot(r)))) * 180 / M_PI);
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 15.0);
}

}  // namespace

