#pragma once
#include <Eigen/Geometry>
#include <vector>

namespace actuate {

// A rigid pose: maps points of a local frame into the parent frame (p_parent = R p + t).
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  Eigen::Isometry3d isometry() const;
  Eigen::Vector3d apply(const Eigen::Vector3d& local) const { return rotation * local + position; }
  static Pose fromIsometry(const Eigen::Isometry3d& iso);
};

// Poses of one frame over time, in strictly increasing time. Between two samples the pose is
// interpolated (linear position, slerp rotation); outside the recorded range the nearest is held.
class PoseTrack {
 public:
  void reserve(std::size_t n);
  // Appends a sample; the caller guarantees increasing time (the reader checks it).
  void append(double t, const Pose& pose);
  Pose at(double t) const;

  std::size_t size() const { return times_.size(); }
  bool empty() const { return times_.empty(); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<Pose>& poses() const { return poses_; }

 private:
  std::vector<double> times_;
  std::vector<Pose> poses_;
};

}  // namespace actuate
