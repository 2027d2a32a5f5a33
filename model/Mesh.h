#pragma once
// Triangle meshes and the oriented point clouds sampled from them. Units are metres.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace actuate {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
  double surfaceArea() const;
  Eigen::AlignedBox3d bounds() const;
  // Appends another mesh (e.g. one part of a procedural model).
  void append(const Mesh& other);
  // Applies p -> scale * p to every vertex.
  void scale(double factor);
};

// A point cloud with optional per-point normals (normals.size() is 0 or points.size()).
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool hasNormals() const { return !points.empty() && normals.size() == points.size(); }
  Eigen::AlignedBox3d bounds() const;
};

struct SamplingOptions {
  // Either a point count or a spacing: a spacing > 0 wins and sets count = area / spacing^2.
  std::size_t count = 20000;
  double spacing = 0.0;
  std::uint64_t seed = 1;
};

// Area-weighted uniform sampling of the surface; each point takes its face's normal.
// Deterministic for a given seed. Throws actuate::Error on an empty or zero-area mesh.
PointCloud sampleSurface(const Mesh& mesh, const SamplingOptions& options);

// Distance from p to the closest point of the mesh surface (brute force over triangles; meant
// for checks and tests on meshes of a few thousand faces).
double distanceToSurface(const Mesh& mesh, const Eigen::Vector3d& p);

// Closest point on triangle (a, b, c) to p.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// A ray-mesh hit: distance along the (unit) direction and the face normal there.
struct RayHit {
  double distance = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int triangle = -1;
};
// All hits of the ray origin + s * direction, s > minDistance, sorted by distance.
std::vector<RayHit> intersectRay(const Mesh& mesh, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& direction, double minDistance = 0.0);

// Heuristic units check: a bounding-box diagonal over 5 m is almost surely millimetres.
bool looksLikeMillimetres(const Eigen::AlignedBox3d& bounds);

}  // namespace actuate
