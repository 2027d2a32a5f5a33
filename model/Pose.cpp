#include "Pose.h"

#include <algorithm>

namespace actuate {

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = rotation.normalized().toRotationMatrix();
  iso.translation() = position;
  return iso;
}

Pose Pose::fromIsometry(const Eigen::Isometry3d& iso) {
  Pose p;
  p.position = iso.translation();
  p.rotation = Eigen::Quaterniond(iso.rotation()).normalized();
  return p;
}

void PoseTrack::reserve(std::size_t n) {
  times_.reserve(n);
  poses_.reserve(n);
}

void PoseTrack::append(double t, const Pose& pose) {
  times_.push_back(t);
  poses_.push_back(pose);
}

Pose PoseTrack::at(double t) const {
  if (times_.empty()) return Pose{};
  if (t <= times_.front()) return poses_.front();
  if (t >= times_.back()) return poses_.back();
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i1 = static_cast<std::size_t>(it - times_.begin());
  const std::size_t i0 = i1 - 1;
  const double span = times_[i1] - times_[i0];
  const double a = span > 0 ? (t - times_[i0]) / span : 0.0;
  Pose p;
  p.position = (1.0 - a) * poses_[i0].position + a * poses_[i1].position;
  p.rotation = poses_[i0].rotation.slerp(a, poses_[i1].rotation).normalized();
  return p;
}

}  // namespace actuate
