// model/RegistrationEvaluation: the figures `evaluate` reports, on constructed transforms whose
// answers are known in closed form (a half-turn of a cylinder, a roll about a reported axis, a
// planar slide and turn, a translation of a sparse grid).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "model/RegistrationEvaluation.h"

namespace actuate::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix4d rigid(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = R;
  m.topRightCorner<3, 1>() = t;
  return m;
}

// A rotation by `deg` about `axis` through `point`.
Eigen::Matrix4d turnAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double deg) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(deg * kPi / 180, axis.normalized()).toRotationMatrix();
  return rigid(R, point - R * point);
}

Eigen::Matrix4d shift(const Eigen::Vector3d& t) { return rigid(Eigen::Matrix3d::Identity(), t); }

// The robot-to-model transform of the truth: anything rigid and far from the identity.
Eigen::Matrix4d someTruth() {
  return rigid(Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix(),
               Eigen::Vector3d(0.4, -0.25, 0.8));
}

// A cylinder's surface along x (radius r, length 0.2 m) centred on `centre`, sampled at 64
// angles (an even count: a half-turn about the axis maps the samples onto themselves).
const Eigen::Vector3d kCentre(0.05, 0.02, 0.01);
constexpr double kRadius = 0.02;
PointCloud cylinder() {
  PointCloud c;
  for (int i = 0; i <= 40; ++i)
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * kPi * k / 64, x = -0.1 + 0.2 * i / 40;
      c.points.push_back(kCentre + Eigen::Vector3d(x, kRadius * std::cos(a), kRadius * std::sin(a)));
    }
  return c;
}

UnconstrainedDirection rotationAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& point,
                                     std::optional<double> range = std::nullopt) {
  UnconstrainedDirection u;
  u.type = UnconstrainedDirection::Type::Rotation;
  u.axis = axis.normalized();
  u.point = point;
  u.range = range;
  return u;
}

UnconstrainedDirection translationAlong(const Eigen::Vector3d& axis) {
  UnconstrainedDirection u;
  u.type = UnconstrainedDirection::Type::Translation;
  u.axis = axis.normalized();
  return u;
}

}  // namespace

TEST(RegistrationEvaluation, TwistLogAndExpInvertEachOtherUpToAHalfTurn) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d origin(0.3, -0.1, 0.2);
  for (double deg : {0.0, 1e-7, 3.0, 90.0, 179.0, 179.99}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Matrix4d T =
          rigid(Eigen::AngleAxisd(deg * kPi / 180, axis).toRotationMatrix(),
                Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.3);
      const Eigen::Matrix4d back = twistExp(twistLog(T, origin), origin);
      EXPECT_LT((back - T).cwiseAbs().maxCoeff(), 1e-9) << deg << " deg";
    }
  }
  // A pure rotation about an axis through p has, about p, no linear part.
  const Eigen::Vector3d p(0.1, 0.2, 0.3);
  const auto xi = twistLog(turnAbout(Eigen::Vector3d::UnitZ(), p, 40), p);
  EXPECT_NEAR(xi.head<3>().z(), 40 * kPi / 180, 1e-12);
  EXPECT_LT(xi.tail<3>().norm(), 1e-12);
}

TEST(RegistrationEvaluation, ErrorIsEstimateTimesTruthInverse) {
  const Eigen::Matrix4d truth = someTruth();
  const Eigen::Matrix4d E = turnAbout(Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(0.1, 0, 0), 25);
  EXPECT_LT((registrationError(E * truth, truth) - E).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(withinTolerance(truth, truth));
  // 4.9 deg about an axis through the model frame's origin: no translation error
  // (translationError is how far E moves that origin).
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  EXPECT_LT(translationError(turnAbout(Eigen::Vector3d::UnitY(), o, 30) * truth, truth), 1e-12);
  EXPECT_TRUE(withinTolerance(turnAbout(Eigen::Vector3d::UnitX(), o, 4.9) * truth, truth));
  EXPECT_FALSE(withinTolerance(turnAbout(Eigen::Vector3d::UnitX(), o, 5.1) * truth, truth));
  EXPECT_TRUE(withinTolerance(shift(Eigen::Vector3d(0, 0.0099, 0)) * truth, truth));
  EXPECT_FALSE(withinTolerance(shift(Eigen::Vector3d(0, 0.0101, 0)) * truth, truth));
}

TEST(RegistrationEvaluation, AddSOfAHalfTurnOfACylinderIsZeroButTheFunctionalPointMovesTwoRadii) {
  const PointCloud model = cylinder();
  const Eigen::Matrix4d halfTurn = turnAbout(Eigen::Vector3d::UnitX(), kCentre, 180);
  EXPECT_LT(addS(halfTurn, model), 1e-9);
  // A switch on the barrel's surface ends up on the other side.
  const Eigen::Vector3d onSurface = kCentre + Eigen::Vector3d(0.03, kRadius, 0);
  EXPECT_NEAR(pointDisplacement(halfTurn, onSurface), 2 * kRadius, 1e-12);
  // A roll by half the sampling angle is not: each sample lands midway between two on its
  // ring, 2 r sin(pi / 128) from both (the next ring is 5 mm away).
  EXPECT_NEAR(addS(turnAbout(Eigen::Vector3d::UnitX(), kCentre, 360.0 / 128), model),
              2 * kRadius * std::sin(kPi / 128), 1e-12);
}

TEST(RegistrationEvaluation, AddSOfASmallShiftOfASparseGridIsTheShiftAndMatchesBruteForce) {
  // Points 5 cm apart moved by 1 cm: each one's nearest model point is where it came from.
  PointCloud grid;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 4; ++k) grid.points.emplace_back(0.05 * i, 0.05 * j, 0.05 * k);
  const Eigen::Vector3d d = Eigen::Vector3d(1, 2, 2).normalized() * 0.01;
  EXPECT_NEAR(addS(shift(d), grid), 0.01, 1e-12);

  // Random cloud, random error: the k-d tree against brute force.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  PointCloud cloud;
  for (int i = 0; i < 1500; ++i) cloud.points.emplace_back(u(rng), u(rng), 0.3 * u(rng));
  const Eigen::Matrix4d E = turnAbout(Eigen::Vector3d(1, -1, 3), Eigen::Vector3d(0.02, 0, 0), 17) *
                            shift(Eigen::Vector3d(0.01, 0.03, -0.02));
  double brute = 0;
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d q = E.topLeftCorner<3, 3>() * p + E.topRightCorner<3, 1>();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& r : cloud.points) best = std::min(best, (q - r).norm());
    brute += best;
  }
  brute /= static_cast<double>(cloud.size());
  EXPECT_NEAR(addS(E, cloud), brute, 1e-12);
  EXPECT_GT(brute, 1e-3);  // the case is not trivial
}

TEST(RegistrationEvaluation, ARollAboutAReportedAxisLiesAlongTheUnconstrainedDirections) {
  const Eigen::Matrix4d truth = someTruth();
  const Eigen::Vector3d centroid = kCentre;
  for (double deg : {180.0, 40.0, -70.0}) {
    const Eigen::Matrix4d estimate = turnAbout(Eigen::Vector3d::UnitX(), kCentre, deg) * truth;
    ASSERT_FALSE(withinTolerance(estimate, truth));
    // The reported axis: any point on it will do.
    const std::vector<UnconstrainedDirection> roll = {
        rotationAbout(-Eigen::Vector3d::UnitX(), kCentre + Eigen::Vector3d(0.07, 0, 0))};
    const UnconstrainedCheck along = checkAlongUnconstrained(estimate, truth, roll, centroid);
    EXPECT_TRUE(along.along) << deg;
    ASSERT_EQ(along.amounts.size(), 1u);
    EXPECT_NEAR(std::abs(along.amounts[0]), std::abs(deg), 1e-6) << deg;
    EXPECT_LT(along.residualRotationDeg, 1e-6);
    EXPECT_LT(along.residualTranslation, 1e-9);
    // The same roll with no direction reported: not along.
    const UnconstrainedCheck none = checkAlongUnconstrained(estimate, truth, {}, centroid);
    EXPECT_FALSE(none.along) << deg;
    EXPECT_NEAR(none.residualRotationDeg, std::abs(deg), 1e-6);
    // A roll about a parallel axis 3 cm away is another motion: not along.
    const std::vector<UnconstrainedDirection> elsewhere = {
        rotationAbout(Eigen::Vector3d::UnitX(), kCentre + Eigen::Vector3d(0, 0.03, 0))};
    EXPECT_FALSE(checkAlongUnconstrained(estimate, truth, elsewhere, centroid).along) << deg;
    // The right axis with a range the error exceeds (by more than the 5 deg of slack): not along.
    const std::vector<UnconstrainedDirection> bounded = {
        rotationAbout(Eigen::Vector3d::UnitX(), kCentre, std::abs(deg) - 10)};
    const UnconstrainedCheck short_ = checkAlongUnconstrained(estimate, truth, bounded, centroid);
    EXPECT_FALSE(short_.along) << deg;
    ASSERT_EQ(short_.withinRange.size(), 1u);
    EXPECT_FALSE(short_.withinRange[0]);
    const std::vector<UnconstrainedDirection> enough = {
        rotationAbout(Eigen::Vector3d::UnitX(), kCentre, std::abs(deg) - 4)};
    EXPECT_TRUE(checkAlongUnconstrained(estimate, truth, enough, centroid).along) << deg;
  }
}

TEST(RegistrationEvaluation, APlanarSlideAndTurnNeedsAllThreeReportedDirections) {
  const Eigen::Matrix4d truth = someTruth();
  const Eigen::Vector3d centroid(0.02, 0.01, 0.0);
  const Eigen::Vector3d pivot(-0.03, 0.05, 0.0);
  // The stapler on its table: turned 30 deg about the table's normal, slid 5 cm and -3 cm.
  const Eigen::Matrix4d E =
      shift(Eigen::Vector3d(0.05, -0.03, 0)) * turnAbout(Eigen::Vector3d::UnitZ(), pivot, 30);
  const Eigen::Matrix4d estimate = E * truth;
  std::vector<UnconstrainedDirection> plane = {
      rotationAbout(Eigen::Vector3d::UnitZ(), centroid),
      translationAlong(Eigen::Vector3d(1, 1, 0)), translationAlong(Eigen::Vector3d(1, -1, 0))};
  const UnconstrainedCheck all = checkAlongUnconstrained(estimate, truth, plane, centroid);
  EXPECT_TRUE(all.along);
  EXPECT_LT(all.residualTranslation, 1e-9);
  ASSERT_EQ(all.amounts.size(), 3u);
  EXPECT_NEAR(all.amounts[0], 30, 1e-6);
  plane.pop_back();  // one slide not reported
  EXPECT_FALSE(checkAlongUnconstrained(estimate, truth, plane, centroid).along);
  // Plus a tilt nothing reports: not along either.
  plane.push_back(translationAlong(Eigen::Vector3d(1, -1, 0)));
  const Eigen::Matrix4d tilted = turnAbout(Eigen::Vector3d::UnitX(), centroid, 8) * estimate;
  const UnconstrainedCheck tilt = checkAlongUnconstrained(tilted, truth, plane, centroid);
  EXPECT_FALSE(tilt.along);
  EXPECT_NEAR(tilt.residualRotationDeg, 8, 0.5);
}

TEST(RegistrationEvaluation, HypothesesConfidenceAndRightOrWrong) {
  const PointCloud model = cylinder();
  const Eigen::Matrix4d truth = someTruth();
  const Eigen::Matrix4d halfTurn = turnAbout(Eigen::Vector3d::UnitX(), kCentre, 180);
  RegistrationResult r;
  r.transform = halfTurn * truth;
  PoseHypothesis best, second;
  best.transform = r.transform;
  second.transform = shift(Eigen::Vector3d(0.004, 0, 0)) * truth;  // within 1 cm of the truth
  r.hypotheses = {best};
  r.confident = true;
  const Eigen::Vector3d switchPoint = kCentre + Eigen::Vector3d(0.03, kRadius, 0);
  const Eigen::Vector3d onAxis = kCentre + Eigen::Vector3d(0.03, 0, 0);

  // The half-turn puts the switch on the wrong side: ADD-S ~0 does not make it right.
  RegistrationEvaluation ev = evaluateRegistration(r, truth, model, switchPoint);
  EXPECT_FALSE(ev.within);
  EXPECT_LT(ev.addS, 1e-9);
  EXPECT_NEAR(ev.functionalPointMoved, 2 * kRadius, 1e-12);
  EXPECT_FALSE(ev.right);
  EXPECT_EQ(ev.hypotheses, 1);
  EXPECT_FALSE(ev.truthAmongHypotheses);
  EXPECT_FALSE(ev.unconstrained.along);
  EXPECT_TRUE(ev.confidentWrong);

  // A functional point on the axis does not move: ADD-S and it make the answer right.
  ev = evaluateRegistration(r, truth, model, onAxis);
  EXPECT_TRUE(ev.right);
  EXPECT_FALSE(ev.confidentWrong);

  // The truth as the second hypothesis, the roll reported, not confident.
  r.hypotheses = {best, second};
  r.unconstrained = {rotationAbout(Eigen::Vector3d::UnitX(), kCentre)};
  r.confident = false;
  ev = evaluateRegistration(r, truth, model, switchPoint);
  EXPECT_EQ(ev.hypotheses, 2);
  EXPECT_TRUE(ev.truthAmongHypotheses);
  EXPECT_TRUE(ev.unconstrained.along);
  EXPECT_FALSE(ev.confidentWrong);

  // No hypotheses reported (an older file): the matrix alone counts.
  r.hypotheses.clear();
  r.transform = truth;
  ev = evaluateRegistration(r, truth, model, switchPoint);
  EXPECT_TRUE(ev.within);
  EXPECT_TRUE(ev.truthAmongHypotheses);
  r.transform = halfTurn * truth;
  EXPECT_FALSE(evaluateRegistration(r, truth, model, switchPoint).truthAmongHypotheses);
}

}  // namespace actuate::test
