#include "model/RegistrationEvaluation.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace actuate {

namespace {

using Twist = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

// A static k-d tree over the model points, for nearest-point queries (ADD-S).
class NearestPoint {
 public:
  explicit NearestPoint(const std::vector<Eigen::Vector3d>& points) : points_(points) {
    index_.resize(points.size());
    std::iota(index_.begin(), index_.end(), std::size_t{0});
    nodes_.reserve(points.size());
    if (!points.empty()) build(0, points.size());
  }

  double distance(const Eigen::Vector3d& q) const {
    double best = std::numeric_limits<double>::infinity();
    if (!nodes_.empty()) search(0, q, best);
    return std::sqrt(best);
  }

 private:
  struct Node {
    std::size_t point;  // index into points_
    int axis;
    int left = -1, right = -1;
  };

  int build(std::size_t begin, std::size_t end) {
    if (begin >= end) return -1;
    Eigen::Vector3d lo = points_[index_[begin]], hi = lo;
    for (std::size_t i = begin; i < end; ++i) {
      lo = lo.cwiseMin(points_[index_[i]]);
      hi = hi.cwiseMax(points_[index_[i]]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(index_.begin() + static_cast<std::ptrdiff_t>(begin),
                     index_.begin() + static_cast<std::ptrdiff_t>(mid),
                     index_.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](std::size_t a, std::size_t b) { return points_[a][axis] < points_[b][axis]; });
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({index_[mid], axis});
    const int left = build(begin, mid);
    const int right = build(mid + 1, end);
    nodes_[static_cast<std::size_t>(id)].left = left;
    nodes_[static_cast<std::size_t>(id)].right = right;
    return id;
  }

  void search(int id, const Eigen::Vector3d& q, double& best) const {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    const Eigen::Vector3d& p = points_[n.point];
    best = std::min(best, (p - q).squaredNorm());
    const double d = q[n.axis] - p[n.axis];
    const int nearSide = d < 0 ? n.left : n.right;
    const int farSide = d < 0 ? n.right : n.left;
    if (nearSide >= 0) search(nearSide, q, best);
    if (farSide >= 0 && d * d < best) search(farSide, q, best);
  }

  const std::vector<Eigen::Vector3d>& points_;
  std::vector<std::size_t> index_;
  std::vector<Node> nodes_;
};

}  // namespace

Eigen::Matrix4d registrationError(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth) {
  Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d Rt = truth.topLeftCorner<3, 3>().transpose();
  inverse.topLeftCorner<3, 3>() = Rt;
  inverse.topRightCorner<3, 1>() = -Rt * truth.topRightCorner<3, 1>();
  return estimate * inverse;
}

bool withinTolerance(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth,
                     const RegistrationTolerance& tolerance) {
  return rotationErrorDeg(estimate, truth) <= tolerance.rotationDeg &&
         translationError(estimate, truth) <= tolerance.translation;
}

double addS(const Eigen::Matrix4d& error, const PointCloud& model) {
  if (model.empty()) return 0;
  const NearestPoint nearest(model.points);
  const Eigen::Matrix3d R = error.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = error.topRightCorner<3, 1>();
  double sum = 0;
  for (const auto& p : model.points) sum += nearest.distance(R * p + t);
  return sum / static_cast<double>(model.size());
}

double pointDisplacement(const Eigen::Matrix4d& error, const Eigen::Vector3d& point) {
  return ((error.topLeftCorner<3, 3>() * point + error.topRightCorner<3, 1>()) - point).norm();
}

Twist twistLog(const Eigen::Matrix4d& T, const Eigen::Vector3d& origin) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  // T in coordinates centred on origin: x' = x - origin.
  const Eigen::Vector3d t = R * origin + T.topRightCorner<3, 1>() - origin;
  const Eigen::AngleAxisd aa(R);
  const double theta = aa.angle();
  const Eigen::Vector3d omega = theta * aa.axis();
  Twist xi;
  xi.head<3>() = omega;
  if (theta < 1e-9) {
    xi.tail<3>() = t;
    return xi;
  }
  const Eigen::Matrix3d W = hat(omega);
  // V^-1 of the SE(3) exponential, regular up to (not including) a full turn.
  const double c = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) /
                   (theta * theta);
  const Eigen::Matrix3d Vinv = Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
  xi.tail<3>() = Vinv * t;
  return xi;
}

Eigen::Matrix4d twistExp(const Twist& xi, const Eigen::Vector3d& origin) {
  const Eigen::Vector3d omega = xi.head<3>();
  const Eigen::Vector3d v = xi.tail<3>();
  const double theta = omega.norm();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = v;
  if (theta >= 1e-9) {
    R = Eigen::AngleAxisd(theta, omega / theta).toRotationMatrix();
    const Eigen::Matrix3d W = hat(omega);
    const Eigen::Matrix3d V = Eigen::Matrix3d::Identity() +
                              (1.0 - std::cos(theta)) / (theta * theta) * W +
                              (theta - std::sin(theta)) / (theta * theta * theta) * W * W;
    t = V * v;
  }
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t + origin - R * origin;  // back from origin-centred coordinates
  return T;
}

UnconstrainedCheck checkAlongUnconstrained(const Eigen::Matrix4d& estimate,
                                           const Eigen::Matrix4d& truth,
                                           const std::vector<UnconstrainedDirection>& directions,
                                           const Eigen::Vector3d& origin,
                                           const RegistrationTolerance& tolerance) {
  UnconstrainedCheck check;
  const Eigen::Matrix4d E = registrationError(estimate, truth);
  const Twist xi = twistLog(E, origin);
  Twist residual = xi;
  const auto k = static_cast<Eigen::Index>(directions.size());
  if (k > 0) {
    // Unit twists of the directions, in the origin-centred coordinates of xi.
    Eigen::Matrix<double, 6, Eigen::Dynamic> U(6, k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const UnconstrainedDirection& d = directions[static_cast<std::size_t>(i)];
      const Eigen::Vector3d a = d.axis.normalized();
      if (d.type == UnconstrainedDirection::Type::Rotation) {
        U.col(i).head<3>() = a;
        U.col(i).tail<3>() = (d.point - origin).cross(a);
      } else {
        U.col(i).head<3>() = Eigen::Vector3d::Zero();
        U.col(i).tail<3>() = a;
      }
    }
    Twist w;
    const double rotationScale = tolerance.rotationDeg * kPi / 180.0;
    w << Eigen::Vector3d::Constant(1.0 / rotationScale),
        Eigen::Vector3d::Constant(1.0 / tolerance.translation);
    const Eigen::MatrixXd A = w.asDiagonal() * U;
    const Eigen::VectorXd b = w.asDiagonal() * xi;
    const Eigen::VectorXd alpha = A.completeOrthogonalDecomposition().solve(b);
    residual = xi - U * alpha;
    for (Eigen::Index i = 0; i < k; ++i) {
      const UnconstrainedDirection& d = directions[static_cast<std::size_t>(i)];
      const bool rotation = d.type == UnconstrainedDirection::Type::Rotation;
      const double amount = rotation ? alpha[i] * 180.0 / kPi : alpha[i];
      const double slack = rotation ? tolerance.rotationDeg : tolerance.translation;
      check.amounts.push_back(amount);
      check.withinRange.push_back(!d.range || std::abs(amount) <= *d.range + slack);
    }
  }
  check.residual = twistExp(residual, origin);
  const Eigen::Matrix4d moved = check.residual * truth;
  check.residualRotationDeg = rotationErrorDeg(moved, truth);
  check.residualTranslation = translationError(moved, truth);
  const bool residualWithin = check.residualRotationDeg <= tolerance.rotationDeg &&
                              check.residualTranslation <= tolerance.translation;
  const bool ranges =
      std::all_of(check.withinRange.begin(), check.withinRange.end(), [](bool b) { return b; });
  check.along = withinTolerance(estimate, truth, tolerance) || (residualWithin && ranges);
  return check;
}

RegistrationEvaluation evaluateRegistration(const RegistrationResult& result,
                                            const Eigen::Matrix4d& truth, const PointCloud& model,
                                            const Eigen::Vector3d& functionalPoint,
                                            const RegistrationTolerance& tolerance,
                                            double addSRight) {
  RegistrationEvaluation ev;
  const Eigen::Matrix4d& T = result.transform;
  ev.rotationErrorDeg = rotationErrorDeg(T, truth);
  ev.translationError = translationError(T, truth);
  ev.within = withinTolerance(T, truth, tolerance);
  const Eigen::Matrix4d E = registrationError(T, truth);
  ev.addS = addS(E, model);
  ev.functionalPointMoved = pointDisplacement(E, functionalPoint);
  ev.right = ev.within ||
             (ev.addS < addSRight && ev.functionalPointMoved < tolerance.translation);
  ev.hypotheses = static_cast<int>(result.hypotheses.size());
  if (result.hypotheses.empty())
    ev.truthAmongHypotheses = ev.within;
  for (const auto& h : result.hypotheses)
    ev.truthAmongHypotheses = ev.truthAmongHypotheses || withinTolerance(h.transform, truth, tolerance);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : model.points) centroid += p;
  if (!model.empty()) centroid /= static_cast<double>(model.size());
  ev.unconstrained = checkAlongUnconstrained(T, truth, result.unconstrained, centroid, tolerance);
  ev.confident = result.confident;
  ev.confidentWrong = ev.confident && !ev.right;
  return ev;
}

}  // namespace actuate
