#pragma once
// A voxel grid of point-to-surface distances of a model cloud, for scoring many poses fast: the
// global registration search, the common scorer of every method and the unconstrained-direction
// profiles. Each voxel keeps the distance from its centre to the surface (signed, negative
// inside, when the cloud has outward normals) and the nearest model point (for its normal). A
// lookup interpolates the distance trilinearly. PCL stays in DistanceField.cpp.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "Mesh.h"

namespace actuate {

struct DistanceFieldParams {
  double voxel = 0.003;   // m; raised when the grid would exceed maxVoxels
  double margin = 0.04;   // m of grid around the model's bounds
  std::size_t maxVoxels = 6'000'000;
  // Voxels within this distance of a model point get it from the points around them (each
  // point writes into the voxels within reach); the others, from a grid 4 times coarser with a
  // tree query per node (distances that far are truncated by every score). 0: a query per voxel.
  double exactBand = 0.015;  // m
};

class DistanceField {
 public:
  DistanceField() = default;
  // Throws Error for an empty cloud or non-finite points. Without normals the distance is
  // unsigned and normals are estimated (unoriented) from the neighbours, for the information
  // matrix; with normals it is signed.
  static DistanceField build(const PointCloud& model, const DistanceFieldParams& params = {});

  bool empty() const { return values_.empty(); }
  bool isSigned() const { return signed_; }
  double voxel() const { return voxel_; }
  Eigen::AlignedBox3d box() const { return box_; }
  std::size_t voxels() const { return values_.size(); }
  double buildSeconds() const { return buildSeconds_; }
  // Distance from p to the surface (m; negative inside when signed). Outside the grid: the
  // value at the nearest grid point plus the distance to it.
  double distance(const Eigen::Vector3d& p) const;
  // The model point nearest to p's voxel (its index into the cloud), and its normal (outward
  // when the cloud had normals; unit, sign arbitrary otherwise).
  std::uint32_t nearestIndex(const Eigen::Vector3d& p) const;
  // The surface normal seen from p: that of the model point nearest p's voxel. (The field's
  // gradient was tried: it points the wrong way inside thin walls, and matched the arrays'
  // normals worse on the simulated tools.)
  Eigen::Vector3d surfaceNormal(const Eigen::Vector3d& p) const;
  const Eigen::Vector3d& point(std::uint32_t i) const { return points_[i]; }
  const Eigen::Vector3d& normal(std::uint32_t i) const { return normals_[i]; }
  std::size_t modelSize() const { return points_.size(); }

 private:
  Eigen::AlignedBox3d box_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // the first voxel's centre
  double voxel_ = 0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  bool signed_ = false;
  std::vector<float> values_;
  std::vector<std::uint32_t> nearest_;
  std::vector<Eigen::Vector3d> points_, normals_;
  double buildSeconds_ = 0;

  std::size_t at(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * ny_ + y) * nx_ + x;
  }
};

}  // namespace actuate
