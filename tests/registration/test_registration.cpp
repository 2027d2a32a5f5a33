#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>

#include "io/ModelIO.h"
#include "model/Error.h"
#include "model/Random.h"
#include "model/Registration.h"

using namespace actuate;
namespace fs = std::filesystem;

namespace {

Eigen::Matrix4d knownTransform() {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  t.topRightCorner<3, 1>() = Eigen::Vector3d(0.3, -0.2, 0.5);
  return t;
}

Eigen::Vector3d apply(const Eigen::Matrix4d& t, const Eigen::Vector3d& p) {
  return (t * p.homogeneous()).head<3>();
}

fs::path bunny(const char* name) { return fs::path(ACTUATE_SHARED_DATA_DIR) / "pcl_bunny" / name; }

}  // namespace

TEST(PairFit, RecoversAKnownTransform) {
  const Eigen::Matrix4d truth = knownTransform();
  for (int n : {3, 4, 8}) {
    std::vector<PointPair> pairs;
    Random rng(static_cast<std::uint64_t>(n));
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d s(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      pairs.push_back({s, apply(truth, s)});
    }
    const PairFit fit = fitRigidFromPairs(pairs);
    EXPECT_LT((fit.transform - truth).norm(), 1e-9) << n << " pairs";
    ASSERT_EQ(fit.residuals.size(), static_cast<std::size_t>(n));
    for (double r : fit.residuals) EXPECT_LT(r, 1e-9);
  }
}

TEST(PairFit, ResidualsShowAMisplacedPair) {
  const Eigen::Matrix4d truth = knownTransform();
  std::vector<PointPair> pairs;
  for (const Eigen::Vector3d& s : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0),
                                   Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, 0, 0.1),
                                   Eigen::Vector3d(0.1, 0.1, 0.1)})
    pairs.push_back({s, apply(truth, s)});
  pairs[4].target += Eigen::Vector3d(0.02, 0, 0);  // a 2 cm mistake in one pick
  const PairFit fit = fitRigidFromPairs(pairs);
  const auto worst = std::max_element(fit.residuals.begin(), fit.residuals.end()) - fit.residuals.begin();
  EXPECT_EQ(worst, 4);
  EXPECT_GT(fit.rmse, 0.003);
}

TEST(PairFit, RefusesDegeneratePairs) {
  auto message = [](const std::vector<PointPair>& pairs) {
    try {
      fitRigidFromPairs(pairs);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const Eigen::Vector3d a(0, 0, 0), b(0.1, 0, 0), c(0, 0.1, 0), d(0.2, 0, 0);
  EXPECT_NE(message({{a, a}, {b, b}}).find("at least three point pairs (2 given)"), std::string::npos);
  EXPECT_NE(message({{a, a}, {b, b}, {a, c}}).find("pairs 1 and 3 have the same event-cloud point"),
            std::string::npos);
  EXPECT_NE(message({{a, a}, {b, b}, {c, b}}).find("same model point"), std::string::npos);
  EXPECT_NE(message({{a, a}, {b, b}, {d, d}}).find("lie on one line"), std::string::npos);
  EXPECT_EQ(message({{a, a}, {b, b}, {c, c}}), "no error");
}

TEST(Registration, BadInputsAreErrorsNotCrashes) {
  Registration reg;
  PointCloud empty, one, withNan, ok;
  one.points = {Eigen::Vector3d(0, 0, 0)};
  ok.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)};
  withNan = ok;
  withNan.points[2].x() = std::nan("");
  EXPECT_THROW(reg.setTarget(empty), Error);
  EXPECT_THROW(reg.setTarget(one), Error);
  EXPECT_THROW(reg.setTarget(withNan), Error);
  EXPECT_THROW(reg.align(ok, RegistrationParams{}), Error);  // no target yet
  reg.setTarget(ok);
  EXPECT_THROW(reg.align(empty, RegistrationParams{}), Error);
  EXPECT_THROW(reg.align(withNan, RegistrationParams{}), Error);
  RegistrationParams bad;
  bad.featureRadius = bad.normalRadius / 2;
  EXPECT_THROW(reg.align(ok, bad), Error);
}

TEST(Registration, PclBunnyIcpGivesPclsExpectedTransform) {
  if (!fs::exists(bunny("bun0.pcd"))) GTEST_SKIP() << "../shared/data is absent";
  // PCL's test_registration.cpp: ICP bun0 -> bun4, 50 iterations, max correspondence 0.05.
  const PointCloud source = readPointCloud(bunny("bun0.pcd"));
  const PointCloud target = readPointCloud(bunny("bun4.pcd"));
  Registration reg;
  reg.setTarget(target);
  RegistrationParams p;
  p.method = RegistrationParams::Method::Icp;
  p.icpIterations = 50;
  p.icpMaxCorrespondence = 0.05;
  p.icpTransformationEpsilon = 0;  // PCL's test runs all 50 iterations
  p.icpFitnessEpsilon = 0;
  p.icpPointToPlane = false;  // PCL's ICP as its test runs it: point to point, from one start
  p.seedSpreadDeg = 0;
  const RegistrationResult r = reg.align(source, p);
  Eigen::Matrix4d expected;
  expected << 0.8806, 0.0365, -0.4724, 0.03453, -0.02354, 0.9992, 0.03326, -0.001519, 0.4732,
      -0.01817, 0.8808, 0.04116, 0, 0, 0, 1;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(r.transform(i, j), expected(i, j), 1e-3) << i << "," << j;
}

TEST(Registration, PclBunnySacIaReachesPclsFitness) {
  if (!fs::exists(bunny("bun0.pcd"))) GTEST_SKIP() << "../shared/data is absent";
  // PCL's test_sac_ia.cpp: bun0 moved by +100 m in x and 90 degrees about z, aligned back onto
  // bun0 with normal/FPFH radius 0.05, min sample distance 0.05, max correspondence 0.1,
  // 1000 iterations; expects a fitness below 5e-4.
  const PointCloud target = readPointCloud(bunny("bun0.pcd"));
  Eigen::Matrix4d move = Eigen::Matrix4d::Identity();
  move.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  move(0, 3) = 100;
  PointCloud source;
  for (const auto& q : target.points) source.points.push_back(apply(move, q));
  PointCloud targetNoNormals;
  targetNoNormals.points = target.points;  // normals estimated, as in PCL's test
  Registration reg;
  reg.setTarget(targetNoNormals);
  RegistrationParams p;
  p.normalRadius = 0.05;
  p.featureRadius = 0.05 + 1e-9;
  p.modelVoxel = 0;
  p.minSampleDistance = 0.05;
  p.sacMaxCorrespondence = 0.1;
  p.sacIterations = 1000;
  p.correspondenceRandomness = 10;
  p.icpMaxCorrespondence = 0.05;
  const RegistrationResult r = reg.align(source, p);
  EXPECT_LT(r.fitness, 5e-4);
  EXPECT_LT(rotationErrorDeg(r.transform, move.inverse()), 2.0);
  // Reproducible: the same seed gives the same transform.
  const RegistrationResult again = reg.align(source, p);
  EXPECT_EQ(again.transform, r.transform);
  EXPECT_EQ(reg.targetFeatureComputations(), 1);  // the target's features were reused
}

TEST(Registration, SeedRecoversKnownTransformAndLimitsCorrections) {
  // A box surface as the target; the source is a known transform of part of it.
  PointCloud target;
  Random rng(4);
  for (int i = 0; i < 4000; ++i) {
    const int face = i % 3;
    Eigen::Vector3d p(rng.uniform(0, 0.1), rng.uniform(0, 0.06), rng.uniform(0, 0.04));
    p[face] = face == 0 ? 0.1 * (i % 2) : face == 1 ? 0.06 * (i % 2) : 0.04 * (i % 2);
    target.points.push_back(p);
  }
  const Eigen::Matrix4d truth = knownTransform();  // target -> source
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 10) source.points.push_back(apply(truth, target.points[i]));
  Registration reg;
  reg.setTarget(target);
  RegistrationParams p;
  Eigen::Matrix4d seed = truth.inverse();
  Eigen::Matrix4d nudge = Eigen::Matrix4d::Identity();
  nudge.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  nudge(0, 3) = 0.004;
  seed = nudge * seed;
  const RegistrationResult r = reg.align(source, p, &seed);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(rotationErrorDeg(r.transform, truth.inverse()), 0.1);
  EXPECT_LT(translationError(r.transform, truth.inverse()), 0.0005);
  EXPECT_LT(r.inlierRmse, 1e-4);
  EXPECT_GT(r.inlierFraction, 0.99);
  EXPECT_GT(r.icpIterations, 0);
  // Limited to 1 mm corrections, the 4 mm correction is refused and the seed kept.
  p.maxCorrectionTranslation = 0.001;
  const RegistrationResult limited = reg.align(source, p, &seed);
  EXPECT_TRUE(limited.correctionRefused);
  EXPECT_EQ(limited.transform, seed);
  // Stop: a progress callback that says no cancels the run.
  EXPECT_THROW(reg.align(source, RegistrationParams{}, &seed, [](double) { return false; }), Error);
}

TEST(Registration, CoarseToFineIcpRecoversAFarSeedAndPlanesStayFinite) {
  // The box surface again (with face normals, for point-to-plane), and a seed 15 degrees and
  // 3 cm off: the wide stages of the schedule bring it into the fine stage's reach.
  PointCloud target;
  Random rng(5);
  const Eigen::Vector3d size(0.12, 0.08, 0.05);
  for (int i = 0; i < 6000; ++i) {
    const int face = i % 6, axis = face / 2;
    Eigen::Vector3d p(rng.uniform(0, size.x()), rng.uniform(0, size.y()), rng.uniform(0, size.z()));
    p[axis] = (face % 2) * size[axis];
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[axis] = face % 2 ? 1.0 : -1.0;
    target.points.push_back(p);
    target.normals.push_back(n);
  }
  const Eigen::Matrix4d truth = knownTransform();
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 12) source.points.push_back(apply(truth, target.points[i]));
  Eigen::Matrix4d off = Eigen::Matrix4d::Identity();
  off.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(15.0 * M_PI / 180.0, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  off.topRightCorner<3, 1>() = Eigen::Vector3d(0.02, -0.015, 0.015);  // 2.9 cm
  const Eigen::Matrix4d seed = off * truth.inverse();
  Registration reg;
  reg.setTarget(target);
  for (bool pointToPlane : {false, true}) {
    RegistrationParams p;
    p.icpPointToPlane = pointToPlane;
    const RegistrationResult r = reg.align(source, p, &seed);
    EXPECT_TRUE(r.converged) << pointToPlane;
    EXPECT_LT(rotationErrorDeg(r.transform, truth.inverse()), 0.1) << pointToPlane;
    EXPECT_LT(translationError(r.transform, truth.inverse()), 0.0005) << pointToPlane;
    EXPECT_EQ(r.candidates, 7);  // the seed and six turns of it
  }
  // C on one face only: the point-to-plane stages cannot fix the slides along it, and leave
  // them alone rather than return NaN (PCL's own point-to-plane step inverts a singular
  // matrix there).
  PointCloud face;
  for (std::size_t i = 0; i < target.size(); ++i)
    if (target.normals[i].z() > 0.5) face.points.push_back(apply(truth, target.points[i]));
  const Eigen::Matrix4d near = [&] {
    Eigen::Matrix4d t = truth.inverse();
    t(2, 3) += 0.004;
    return t;
  }();
  const RegistrationResult flat = reg.align(face, RegistrationParams{}, &near);
  EXPECT_TRUE(flat.transform.allFinite());
  EXPECT_LT(flat.inlierRmse, 5e-4);  // back on the face
}

TEST(Registration, UprightPriorKeepsHypothesesUpright) {
  // An asymmetric L of two boxes, moved by a known rigid motion that keeps z up; with the prior
  // every hypothesis SAC-IA scores tilts z by at most the limit, so the result does too.
  PointCloud target;
  Random rng(6);
  for (int i = 0; i < 8000; ++i) {
    const bool arm = i % 3 == 0;
    const Eigen::Vector3d lo = arm ? Eigen::Vector3d(0, 0, 0.04) : Eigen::Vector3d(0, 0, 0);
    const Eigen::Vector3d hi = arm ? Eigen::Vector3d(0.03, 0.03, 0.15) : Eigen::Vector3d(0.12, 0.05, 0.04);
    Eigen::Vector3d p(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
    const int axis = static_cast<int>(rng.index(3));
    p[axis] = rng.chance(0.5) ? lo[axis] : hi[axis];
    target.points.push_back(p);
  }
  Eigen::Matrix4d move = Eigen::Matrix4d::Identity();
  move.topLeftCorner<3, 3>() = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  move.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, 0.1, 0.1);
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 10) source.points.push_back(apply(move, target.points[i]));
  Registration reg;
  reg.setTarget(target);
  RegistrationParams p;
  p.maxTiltDeg = 10;
  const RegistrationResult r = reg.align(source, p);
  EXPECT_GT(r.sacHypotheses, 0);
  EXPECT_LT(rotationErrorDeg(r.transform, move.inverse()), 2.0);
  EXPECT_LT(translationError(r.transform, move.inverse()), 0.005);
}

TEST(Registration, ScoreMeasuresAGivenTransformAsAlignDoes) {
  // The box surface of SeedRecoversKnownTransform..., and C a known motion of a tenth of it: the
  // true transform scores (about) nothing, a transform 12 mm off scores what brute force says.
  PointCloud target;
  Random rng(7);
  for (int i = 0; i < 3000; ++i) {
    const int face = i % 3;
    Eigen::Vector3d p(rng.uniform(0, 0.1), rng.uniform(0, 0.06), rng.uniform(0, 0.04));
    p[face] = face == 0 ? 0.1 * (i % 2) : face == 1 ? 0.06 * (i % 2) : 0.04 * (i % 2);
    target.points.push_back(p);
  }
  const Eigen::Matrix4d truth = knownTransform().inverse();  // source -> target
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 10)
    source.points.push_back(apply(knownTransform(), target.points[i]));
  Registration reg;
  reg.setTarget(target);
  RegistrationParams p;

  const RegistrationResult right = reg.score(source, truth, p);
  EXPECT_EQ(right.transform, truth) << "scored, not moved";
  EXPECT_EQ(right.initial, truth);
  EXPECT_LT(right.fitness, 1e-12);  // float precision of the search
  EXPECT_LT(right.inlierRmse, 1e-6);
  EXPECT_EQ(right.inlierFraction, 1.0);
  EXPECT_FALSE(right.converged);
  EXPECT_EQ(right.sacIterations, 0);
  EXPECT_EQ(right.sacHypotheses, 0);
  EXPECT_EQ(right.candidates, 0);
  EXPECT_EQ(right.sacError, 0.0);
  EXPECT_EQ(right.icpIterations, 0);
  EXPECT_NE(right.message.find("scored as given"), std::string::npos) << right.message;

  // 12 mm along x and 2 degrees about z: the x faces leave the 1 cm inlier distance, the others
  // slide along themselves and stay.
  Eigen::Matrix4d off = Eigen::Matrix4d::Identity();
  off.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  off(0, 3) = 0.012;
  const Eigen::Matrix4d wrong = off * truth;
  double sum = 0, inlierSum = 0;
  int inliers = 0;
  for (const auto& q : source.points) {
    const Eigen::Vector3d moved = apply(wrong, q);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : target.points) best = std::min(best, (moved - t).squaredNorm());
    sum += best;
    if (std::sqrt(best) <= p.inlierDistance) {
      inlierSum += best;
      ++inliers;
    }
  }
  const double n = static_cast<double>(source.size());
  const RegistrationResult scored = reg.score(source, wrong, p);
  EXPECT_EQ(scored.transform, wrong);
  EXPECT_GT(scored.fitness, 1e-6);
  EXPECT_NEAR(scored.fitness, sum / n, 1e-6 * sum / n);  // PCL searches in single precision
  EXPECT_NEAR(scored.inlierRmse, std::sqrt(inlierSum / inliers), 1e-6);
  EXPECT_EQ(scored.inlierFraction, inliers / n);
  EXPECT_GT(scored.inlierFraction, 0.2);
  EXPECT_LT(scored.inlierFraction, 1.0);

  // The figures of an alignment are the figures of its transform.
  const Eigen::Matrix4d seed = off * truth;
  const RegistrationResult aligned = reg.align(source, p, &seed);
  const RegistrationResult again = reg.score(source, aligned.transform, p);
  EXPECT_EQ(again.fitness, aligned.fitness);
  EXPECT_EQ(again.inlierRmse, aligned.inlierRmse);
  EXPECT_EQ(again.inlierFraction, aligned.inlierFraction);

  Registration empty;
  EXPECT_THROW(empty.score(source, truth, p), Error);  // no target
  Eigen::Matrix4d nan = truth;
  nan(0, 3) = std::nan("");
  EXPECT_THROW(reg.score(source, nan, p), Error);
}
