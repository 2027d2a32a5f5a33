#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <vector>

#include "io/ModelIO.h"
#include "model/Error.h"
#include "model/Random.h"
#include "model/Registration.h"
#include "sim/ToolModel.h"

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

TEST(Registration, UprightPriorRulesOutTheUpsideDownMatch) {
  // A 12 x 5 x 4 cm box with a bump on top at one end and the same bump underneath at the
  // other: turned upside down about its y axis it is itself, so the upright and the upside-down
  // match fit C exactly as well (the target is made symmetric point for point), and SAC-IA
  // without the prior takes either, by its draws. With the prior, only the upright one is left.
  PointCloud target;
  Random rng(6);
  const Eigen::Vector3d boxLo(-0.06, -0.025, -0.02), boxHi(0.06, 0.025, 0.02);
  const Eigen::Vector3d bumpLo(-0.06, -0.01, 0.02), bumpHi(-0.04, 0.01, 0.035);
  for (int i = 0; i < 3000; ++i) {
    const bool bump = i % 6 == 0;
    const Eigen::Vector3d lo = bump ? bumpLo : boxLo, hi = bump ? bumpHi : boxHi;
    Eigen::Vector3d p(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
    const int axis = static_cast<int>(rng.index(3));
    p[axis] = rng.chance(0.5) || (bump && axis == 2) ? hi[axis] : lo[axis];
    target.points.push_back(p);
    target.points.push_back(Eigen::Vector3d(-p.x(), p.y(), -p.z()));  // turned about y
  }
  Eigen::Matrix4d move = Eigen::Matrix4d::Identity();  // target -> source, z stays up
  move.topLeftCorner<3, 3>() = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  move.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, 0.1, 0.1);
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 15) source.points.push_back(apply(move, target.points[i]));
  Registration reg;
  reg.setTarget(target);
  int upsideDown = 0, uprightWithPrior = 0;
  const std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5, 6};
  for (std::uint64_t seed : seeds) {
    RegistrationParams p;
    p.sacIterations = 500;
    p.seed = seed;
    const RegistrationResult free = reg.align(source, p);
    const Eigen::Matrix4d flipped = [&] {
      Eigen::Matrix4d s = Eigen::Matrix4d::Identity();
      s(0, 0) = s(2, 2) = -1;
      return Eigen::Matrix4d(s * move.inverse());
    }();
    const bool freeUpright = rotationErrorDeg(free.transform, move.inverse()) < 2.0 &&
                             translationError(free.transform, move.inverse()) < 0.005;
    const bool freeFlipped = rotationErrorDeg(free.transform, flipped) < 2.0 &&
                             translationError(free.transform, flipped) < 0.005;
    EXPECT_TRUE(freeUpright || freeFlipped) << "seed " << seed << ": one of the two exact fits";
    upsideDown += freeFlipped ? 1 : 0;
    p.maxTiltDeg = 10;
    const RegistrationResult upright = reg.align(source, p);
    EXPECT_GT(upright.sacHypotheses, 0);
    EXPECT_LT(upright.sacHypotheses, free.sacHypotheses) << "the prior skips tilted hypotheses";
    const double dr = rotationErrorDeg(upright.transform, move.inverse());
    const double dt = translationError(upright.transform, move.inverse());
    std::printf("[ figures  ] upright prior, seed %llu: without it %s, with it %.2f deg %.2f mm\n",
                static_cast<unsigned long long>(seed), freeFlipped ? "upside down" : "upright", dr,
                dt * 1000);
    uprightWithPrior += dr < 2.0 && dt < 0.005 ? 1 : 0;
  }
  EXPECT_GE(upsideDown, 1) << "without the prior some seeds match it upside down";
  EXPECT_EQ(uprightWithPrior, static_cast<int>(seeds.size()));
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

namespace {

// The box surface the seeded tests use: `count` points on the faces of a 10 x 6 x 4 cm box.
PointCloud boxSurface(int count, std::uint64_t seed) {
  PointCloud box;
  Random rng(seed);
  for (int i = 0; i < count; ++i) {
    const int face = i % 3;
    Eigen::Vector3d p(rng.uniform(0, 0.1), rng.uniform(0, 0.06), rng.uniform(0, 0.04));
    p[face] = face == 0 ? 0.1 * (i % 2) : face == 1 ? 0.06 * (i % 2) : 0.04 * (i % 2);
    box.points.push_back(p);
  }
  return box;
}

// Smallest distance between two of a draw's samples.
double smallestSpacing(const Eigen::Matrix3Xd& m) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index a = 0; a < m.cols(); ++a)
    for (Eigen::Index b = a + 1; b < m.cols(); ++b) best = std::min(best, (m.col(a) - m.col(b)).norm());
  return best;
}

// How far the three points of a draw are off a line, as a share of their longest side: the
// triangle's height over that side, divided by its length (0 on a line).
double flatness(const Eigen::Matrix3Xd& m) {
  const Eigen::Vector3d a = m.col(0), b = m.col(1), c = m.col(2);
  const double longest = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
  const double twiceArea = (b - a).cross(c - a).norm();
  return longest > 0 ? twiceArea / longest / longest : 0.0;
}

}  // namespace

TEST(SacIaSampling, EachDrawStartsAgainFromTheMinimumSampleDistance) {
  // 98 points in a 3 mm cluster and two spread points 10 cm from it: a draw 2 cm apart must
  // take both spread points; now and then 3 n tries miss one and the distance halves. That
  // halving is for that draw only: later draws are 2 cm apart again. (It used to stay halved,
  // so that after a few such draws nearly every draw came from the cluster.)
  PointCloud cloud;
  Random rng(11);
  for (int i = 0; i < 98; ++i)
    cloud.points.push_back(Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.001);
  cloud.points.push_back(Eigen::Vector3d(0.1, 0, 0));
  cloud.points.push_back(Eigen::Vector3d(0, 0.1, 0.02));
  Registration reg;
  reg.setTarget(cloud);
  RegistrationParams p;
  p.normalRadius = 0.2;  // every point has a normal (the spread points too)
  p.featureRadius = 0.25;
  p.modelVoxel = 0;
  p.sacIterations = 1000;
  p.sacPrerejection = false;
  int draws = 0, close = 0;
  reg.setSampleObserver([&](const Registration::SacDraw& d) {
    ++draws;
    if (smallestSpacing(d.source) < p.minSampleDistance) ++close;
  });
  reg.align(cloud, p);
  EXPECT_EQ(draws, p.sacIterations);
  // Closer than 2 cm only where a draw halved the distance three times itself (about one draw
  // in 10^4 here). With the halving kept from draw to draw, 923 of the 1000 were.
  std::printf("[ figures  ] %d of %d draws closer than the minimum sample distance\n", close, draws);
  EXPECT_LE(close, 10);
}

TEST(SacIaSampling, DrawsOnALineAreNotHypotheses) {
  // 60 points on a 20 cm line and 6 off it: most draws of three lie on the line, where the
  // rotation about it is undetermined. They are skipped: every scored draw, in the source and
  // in its matched target points, stands off a line.
  PointCloud cloud;
  for (int i = 0; i < 60; ++i) cloud.points.push_back(Eigen::Vector3d(0.2 * i / 59.0, 0, 0));
  for (int i = 0; i < 6; ++i)
    cloud.points.push_back(Eigen::Vector3d(0.03 * i + 0.02, 0.02 + 0.004 * i, 0.01 * (i % 2)));
  const Eigen::Matrix4d truth = knownTransform();
  PointCloud source;
  for (const auto& q : cloud.points) source.points.push_back(apply(truth, q));
  Registration reg;
  reg.setTarget(cloud);
  RegistrationParams p;
  p.normalRadius = 0.05;
  p.featureRadius = 0.08;
  p.modelVoxel = 0;
  p.sacIterations = 500;
  int draws = 0, scored = 0, onLine = 0;
  double flattestScored = std::numeric_limits<double>::infinity();
  reg.setSampleObserver([&](const Registration::SacDraw& d) {
    ++draws;
    bool allOnLine = true;
    for (std::size_t i : d.indices) allOnLine = allOnLine && i < 60;
    onLine += allOnLine ? 1 : 0;
    if (!d.scored) return;
    ++scored;
    flattestScored = std::min({flattestScored, flatness(d.source), flatness(d.target)});
  });
  const RegistrationResult r = reg.align(source, p);
  EXPECT_EQ(scored, r.sacHypotheses);
  EXPECT_GT(onLine, draws / 2) << "the case draws mostly on the line";
  EXPECT_GE(r.sacCollinear, onLine);
  EXPECT_GT(scored, 0);
  // kCollinearRatio 0.1 on the singular values means a height of at least 0.085 of the longest
  // side for three points.
  EXPECT_GE(flattestScored, 0.08);
}

TEST(SacIaSampling, PointsWithoutANormalAreNeverDrawn) {
  // A box patch, 10 pairs of points (two points within the 2.5 cm normal radius: no plane)
  // and 5 triples (three points: a plane) far from the box and from each other. The pairs'
  // points have no normal and no feature: they are counted and never drawn.
  PointCloud target = boxSurface(3000, 8);
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 10) source.points.push_back(target.points[i]);
  const std::size_t patch = source.size();
  for (int g = 0; g < 15; ++g) {
    const Eigen::Vector3d at(0.3 + 0.1 * (g % 5), 0.1 * (g / 5), 0.2);
    const int members = g < 10 ? 2 : 3;
    for (int m = 0; m < members; ++m)
      source.points.push_back(at + Eigen::Vector3d(0.005 * m, 0.003 * (m == 2), 0));
  }
  Registration reg;
  reg.setTarget(target);
  RegistrationParams p;
  p.sacIterations = 500;
  std::size_t drawnWithoutNormal = 0, drawnFromTriples = 0;
  reg.setSampleObserver([&](const Registration::SacDraw& d) {
    for (std::size_t i : d.indices) {
      if (i >= patch && i < patch + 20) ++drawnWithoutNormal;
      if (i >= patch + 20) ++drawnFromTriples;
    }
  });
  const RegistrationResult r = reg.align(source, p);
  EXPECT_EQ(r.sacPointsWithoutNormal, 20);
  EXPECT_EQ(drawnWithoutNormal, 0u);
  EXPECT_GT(drawnFromTriples, 0u) << "three points make a normal: those are drawn";

  // A cloud of pairs only: nothing to draw from, and SAC-IA says so.
  PointCloud pairs;
  for (int g = 0; g < 5; ++g)
    for (int m = 0; m < 2; ++m) pairs.points.push_back(Eigen::Vector3d(0.1 * g + 0.005 * m, 0, 0.2));
  try {
    reg.align(pairs, p);
    ADD_FAILURE() << "SAC-IA ran on points without normals";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("only 0 of the 10 source points have a normal"), std::string::npos)
        << e.what();
  }
}

TEST(Registration, ConvergedMeansTheLastStageSettledNotThatItRanOut) {
  // The box of SeedRecoversKnownTransform..., 4 mm and 1.7 degrees off: 30 iterations per stage
  // settle (the change falls below the epsilons); one iteration per stage runs out.
  const PointCloud target = boxSurface(4000, 4);
  const Eigen::Matrix4d truth = knownTransform();
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 10) source.points.push_back(apply(truth, target.points[i]));
  Eigen::Matrix4d seed = truth.inverse();
  Eigen::Matrix4d nudge = Eigen::Matrix4d::Identity();
  nudge.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  nudge(0, 3) = 0.004;
  seed = nudge * seed;
  Registration reg;
  reg.setTarget(target);
  RegistrationParams p;
  p.seedSpreadDeg = 0;
  const RegistrationResult settled = reg.align(source, p, &seed);
  EXPECT_TRUE(settled.converged) << settled.message;
  EXPECT_FALSE(settled.iterationCapHit) << settled.icpIterations << " iterations";
  EXPECT_FALSE(settled.icpNoCorrespondences);
  EXPECT_LT(settled.icpIterations, 3 * p.icpIterations);

  p.icpIterations = 1;
  const RegistrationResult capped = reg.align(source, p, &seed);
  EXPECT_FALSE(capped.converged);
  EXPECT_TRUE(capped.iterationCapHit);
  EXPECT_EQ(capped.icpIterations, 3);  // one per stage
  EXPECT_NE(capped.message.find("iteration cap"), std::string::npos) << capped.message;
}

TEST(Registration, AFinalStageWithoutCorrespondencesKeepsTheCoarseStagesWork) {
  // The final stage at 1 micrometre finds no pair in a source with 0.5 mm of noise: the result is
  // what the stages before it made (the same run without that stage), ranked and returned as
  // one, not the start it came from. Both paths: ICP from a seed, and SAC-IA's candidates.
  const PointCloud target = boxSurface(4000, 9);
  const Eigen::Matrix4d truth = knownTransform();
  Random rng(10);
  PointCloud source;
  for (std::size_t i = 0; i < target.size(); i += 10)
    source.points.push_back(apply(truth, target.points[i]) +
                            0.0005 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
  Eigen::Matrix4d seed = truth.inverse();
  seed(0, 3) += 0.006;
  Registration reg;
  reg.setTarget(target);
  RegistrationParams coarse;
  coarse.icpPointToPlane = false;  // so that the 2 cm stage is the same step in both runs
  coarse.icpSchedule = {0.05};
  coarse.icpMaxCorrespondence = 0.02;
  coarse.sacIterations = 300;
  RegistrationParams impossible = coarse;
  impossible.icpSchedule = {0.05, 0.02};
  impossible.icpMaxCorrespondence = 1e-6;
  for (bool seeded : {true, false}) {
    const Eigen::Matrix4d* start = seeded ? &seed : nullptr;
    const RegistrationResult expected = reg.align(source, coarse, start);
    const RegistrationResult r = reg.align(source, impossible, start);
    EXPECT_TRUE(r.icpNoCorrespondences) << seeded;
    EXPECT_FALSE(r.converged) << seeded;
    EXPECT_FALSE(r.iterationCapHit) << seeded;
    EXPECT_NE(r.message.find("too few correspondences"), std::string::npos) << r.message;
    EXPECT_EQ(r.transform, expected.transform) << seeded;
    EXPECT_EQ(r.initial, expected.initial) << seeded;
    EXPECT_EQ(r.sacError, expected.sacError) << seeded;
    if (seeded) {  // (the box has symmetries SAC-IA may land on; the seed is near the truth)
      EXPECT_LT(rotationErrorDeg(r.transform, truth.inverse()), 0.5);
      EXPECT_LT(translationError(r.transform, truth.inverse()), 0.001);
      EXPECT_GT(translationError(r.transform, seed), 0.004) << "ICP moved off the seed";
    }
    // The figures reported are the returned transform's.
    const RegistrationResult scored = reg.score(source, r.transform, impossible);
    EXPECT_EQ(scored.fitness, r.fitness) << seeded;
    EXPECT_EQ(scored.inlierFraction, r.inlierFraction) << seeded;
  }
}

TEST(Registration, SacIaFindsSparseContactsOnTheDenseDrill) {
  // What a session gives SAC-IA: some noisy contacts around the explored part of a tool, not a
  // copy of its model. 100 points of another sampling of the drill's surface within its
  // exploration radius (5 cm), 1 mm of noise, moved by a known rigid motion, against the
  // 20,000-point model cloud; eight contact sets. Measured: 8/8, 0.90-1.97 deg and 0.70-2.75 mm;
  // bounds 2.5 deg and 3.5 mm. Fewer contacts succeed less often (80 points: 2 of sets 1-5; 60
  // points: 3 of sets 1-8), the rest matched elsewhere on the drill or upside down.
  const ToolModel drill = makeDrill();
  SamplingOptions dense;
  dense.count = 20000;
  const PointCloud model = sampleSurface(drill.mesh, dense);
  Registration reg;
  reg.setTarget(model);
  const Eigen::Matrix4d robotFromModel = knownTransform();
  int within = 0;
  const std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5, 6, 7, 8};
  const std::size_t count = 100;
  for (std::uint64_t seed : seeds) {
    SamplingOptions other;
    other.count = 20000;
    other.seed = 100 + seed;
    const PointCloud surface = sampleSurface(drill.mesh, other);
    Random rng(200 + seed);
    PointCloud contacts;
    for (const auto& q : surface.points) {
      if ((q - drill.exploreCentre).norm() > drill.exploreRadius) continue;
      const Eigen::Vector3d noise(rng.normal(), rng.normal(), rng.normal());
      contacts.points.push_back(apply(robotFromModel, q + 0.001 * noise));
      if (contacts.size() == count) break;
    }
    ASSERT_EQ(contacts.size(), count);
    const RegistrationResult r = reg.align(contacts, RegistrationParams{});
    const double dr = rotationErrorDeg(r.transform, robotFromModel.inverse());
    const double dt = translationError(r.transform, robotFromModel.inverse());
    std::printf("[ figures  ] sparse drill contacts, set %llu: %.2f deg %.2f mm, %d without a normal\n",
                static_cast<unsigned long long>(seed), dr, dt * 1000, r.sacPointsWithoutNormal);
    within += dr < 2.5 && dt < 0.0035 ? 1 : 0;
  }
  EXPECT_EQ(within, static_cast<int>(seeds.size()));
}
