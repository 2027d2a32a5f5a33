#pragma once
// Shapes and rigid transforms the registration tests build their ground truth from.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "model/Mesh.h"

namespace actuate::test {

// An axis-aligned box mesh centred at the origin, faces counter-clockwise seen from outside.
inline Mesh boxMesh(const Eigen::Vector3d& size) {
  Mesh m;
  const Eigen::Vector3d h = size / 2;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

// A rigid transform from an axis-angle (degrees) and a translation.
inline Eigen::Matrix4d pose(const Eigen::Vector3d& axis, double degrees, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

inline Eigen::Vector3d apply(const Eigen::Matrix4d& t, const Eigen::Vector3d& p) {
  return t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
}

}  // namespace actuate::test
