#include "Mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "Error.h"
#include "Random.h"

namespace actuate {

namespace {
Eigen::Vector3d faceCross(const Mesh& m, const Eigen::Vector3i& t) {
  const auto& a = m.vertices[static_cast<std::size_t>(t[0])];
  const auto& b = m.vertices[static_cast<std::size_t>(t[1])];
  const auto& c = m.vertices[static_cast<std::size_t>(t[2])];
  return (b - a).cross(c - a);
}
}  // namespace

double Mesh::surfaceArea() const {
  double area = 0;
  for (const auto& t : triangles) area += 0.5 * faceCross(*this, t).norm();
  return area;
}

Eigen::AlignedBox3d Mesh::bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(v);
  return box;
}

void Mesh::append(const Mesh& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

void Mesh::scale(double factor) {
  for (auto& v : vertices) v *= factor;
}

Eigen::AlignedBox3d PointCloud::bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  return box;
}

PointCloud sampleSurface(const Mesh& mesh, const SamplingOptions& options) {
  if (mesh.triangles.empty()) throw Error("cannot sample a mesh with no triangles");
  // Cumulative areas make the face choice area-weighted; degenerate faces get zero weight.
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= mesh.vertices.size())
        throw Error("triangle " + std::to_string(i) + " refers to a missing vertex");
    const double a = 0.5 * faceCross(mesh, t).norm();
    total += std::isfinite(a) ? a : 0.0;
    cumulative[i] = total;
  }
  if (!(total > 0)) throw Error("cannot sample a mesh whose surface area is zero");

  std::size_t count = options.count;
  if (options.spacing > 0) {
    const double n = std::ceil(total / (options.spacing * options.spacing));
    if (n > 5e7) throw Error("sampling spacing " + std::to_string(options.spacing) +
                             " m would give over 50 million points");
    count = static_cast<std::size_t>(n);
  }
  if (count == 0) throw Error("sample count must be positive");

  Random rng(options.seed);
  PointCloud cloud;
  cloud.points.reserve(count);
  cloud.normals.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double r = rng.uniform() * total;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), r);
    if (it == cumulative.end()) --it;
    const auto& t = mesh.triangles[static_cast<std::size_t>(it - cumulative.begin())];
    const auto& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const auto& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const auto& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    // Uniform barycentric sample (square-root trick).
    const double s = std::sqrt(rng.uniform());
    const double u = rng.uniform();
    cloud.points.push_back((1 - s) * a + s * (1 - u) * b + s * u * c);
    cloud.normals.push_back((b - a).cross(c - a).normalized());
  }
  return cloud;
}

Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5: walk the Voronoi regions of the triangle.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double distanceToSurface(const Mesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d q =
        closestPointOnTriangle(p, mesh.vertices[static_cast<std::size_t>(t[0])],
                               mesh.vertices[static_cast<std::size_t>(t[1])],
                               mesh.vertices[static_cast<std::size_t>(t[2])]);
    best = std::min(best, (q - p).squaredNorm());
  }
  return std::sqrt(best);
}

std::vector<RayHit> intersectRay(const Mesh& mesh, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& direction, double minDistance) {
  // Moller-Trumbore, two-sided.
  std::vector<RayHit> hits;
  const Eigen::Vector3d d = direction.normalized();
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const auto& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const auto& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const auto& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const Eigen::Vector3d pv = d.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-18) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d tv = origin - a;
    const double u = tv.dot(pv) * inv;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double v = d.dot(qv) * inv;
    if (v < 0 || u + v > 1) continue;
    const double s = e2.dot(qv) * inv;
    if (s <= minDistance) continue;
    RayHit h;
    h.distance = s;
    h.point = origin + s * d;
    h.normal = e1.cross(e2).normalized();
    h.triangle = static_cast<int>(i);
    hits.push_back(h);
  }
  std::sort(hits.begin(), hits.end(),
            [](const RayHit& x, const RayHit& y) { return x.distance < y.distance; });
  return hits;
}

bool looksLikeMillimetres(const Eigen::AlignedBox3d& bounds) {
  if (bounds.isEmpty()) return false;
  return bounds.sizes().maxCoeff() > 5.0;
}

}  // namespace actuate
