// Area-weighted surface sampling (model/Mesh.h) against meshes whose answers are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "model/Error.h"
#include "model/Mesh.h"

namespace actuate {
namespace {

// A tetrahedron with no face aligned to an axis, faces counter-clockwise seen from outside.
Mesh tetrahedron() {
  Mesh m;
  m.vertices = {{0.0, 0.0, 0.0}, {1.0, 0.1, 0.0}, {0.2, 0.9, 0.1}, {0.3, 0.3, 0.8}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  return m;
}

// A square of the given side in the plane z = height, split into 2 * n * n triangles.
Mesh square(double side, double height, int n) {
  Mesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m.vertices.emplace_back(side * i / n, side * j / n, height);
  auto at = [n](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

SamplingOptions withCount(std::size_t count, std::uint64_t seed = 1) {
  SamplingOptions o;
  o.count = count;
  o.seed = seed;
  return o;
}

TEST(SampleSurface, SameSeedGivesIdenticalOutput) {
  const Mesh mesh = tetrahedron();
  const PointCloud a = sampleSurface(mesh, withCount(2000, 7));
  const PointCloud b = sampleSurface(mesh, withCount(2000, 7));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.points[i], b.points[i]) << "point " << i;  // bit-for-bit, not approximately
    ASSERT_EQ(a.normals[i], b.normals[i]) << "normal " << i;
  }
}

TEST(SampleSurface, DifferentSeedsGiveDifferentPoints) {
  const Mesh mesh = tetrahedron();
  const PointCloud a = sampleSurface(mesh, withCount(2000, 7));
  const PointCloud b = sampleSurface(mesh, withCount(2000, 8));
  ASSERT_EQ(a.size(), b.size());
  std::size_t same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a.points[i] == b.points[i];
  EXPECT_EQ(same, 0u);
}

TEST(SampleSurface, HonoursTheCount) {
  for (std::size_t count : {1u, 17u, 5000u}) {
    const PointCloud cloud = sampleSurface(tetrahedron(), withCount(count));
    EXPECT_EQ(cloud.size(), count);
    EXPECT_TRUE(cloud.hasNormals());
  }
}

TEST(SampleSurface, SpacingGivesAreaOverSpacingSquared) {
  const Mesh mesh = square(2.0, 0.0, 3);  // area 4
  SamplingOptions o = withCount(10);      // the spacing wins over the count
  o.spacing = 0.01;
  const PointCloud cloud = sampleSurface(mesh, o);
  EXPECT_NEAR(static_cast<double>(cloud.size()), 4.0 / (0.01 * 0.01), 1.0);
}

TEST(SampleSurface, PointsLieOnTheSurface) {
  const Mesh mesh = tetrahedron();
  const PointCloud cloud = sampleSurface(mesh, withCount(5000));
  for (std::size_t i = 0; i < cloud.size(); ++i)
    ASSERT_LT(distanceToSurface(mesh, cloud.points[i]), 1e-9) << "point " << i;
}

TEST(SampleSurface, WeightsFacesByArea) {
  // Areas 1 and 3; the small square has more (and smaller) triangles than the large one, so
  // weighting by face count instead of area would give the small square most of the points.
  Mesh mesh = square(1.0, 0.0, 4);
  mesh.append(square(std::sqrt(3.0), 5.0, 1));
  ASSERT_NEAR(mesh.surfaceArea(), 4.0, 1e-12);
  const PointCloud cloud = sampleSurface(mesh, withCount(100000, 3));
  std::size_t large = 0;
  for (const auto& p : cloud.points) large += p.z() > 2.5;
  // Binomial standard deviation is sqrt(0.75 * 0.25 / 1e5) = 0.0014: the tolerance is 7 of them.
  EXPECT_NEAR(static_cast<double>(large) / static_cast<double>(cloud.size()), 0.75, 0.01);
}

TEST(SampleSurface, NormalsAreUnitFaceNormals) {
  const Mesh mesh = tetrahedron();
  const Eigen::Vector3d centre = (mesh.vertices[0] + mesh.vertices[1] + mesh.vertices[2] +
                                  mesh.vertices[3]) / 4.0;
  const PointCloud cloud = sampleSurface(mesh, withCount(3000));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    const Eigen::Vector3d& n = cloud.normals[i];
    ASSERT_NEAR(n.norm(), 1.0, 1e-12) << "point " << i;
    // The normal must be the normal of a face the point lies on (on an edge, either face).
    bool matches = false;
    for (const auto& t : mesh.triangles) {
      const auto& a = mesh.vertices[static_cast<std::size_t>(t[0])];
      const auto& b = mesh.vertices[static_cast<std::size_t>(t[1])];
      const auto& c = mesh.vertices[static_cast<std::size_t>(t[2])];
      if ((closestPointOnTriangle(p, a, b, c) - p).norm() > 1e-9) continue;
      matches = matches || ((b - a).cross(c - a).normalized() - n).norm() < 1e-12;
    }
    ASSERT_TRUE(matches) << "point " << i << " normal " << n.transpose();
    // Counter-clockwise faces seen from outside give outward normals.
    ASSERT_GT(n.dot(p - centre), 0.0) << "point " << i;
  }
}

TEST(SampleSurface, RejectsMeshesWithoutArea) {
  EXPECT_THROW(sampleSurface(Mesh{}, withCount(10)), Error);

  Mesh collinear;
  collinear.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  collinear.triangles = {{0, 1, 2}, {2, 1, 0}};
  EXPECT_THROW(sampleSurface(collinear, withCount(10)), Error);

  Mesh missingVertex = tetrahedron();
  missingVertex.triangles.emplace_back(0, 1, 9);
  EXPECT_THROW(sampleSurface(missingVertex, withCount(10)), Error);

  EXPECT_THROW(sampleSurface(tetrahedron(), withCount(0)), Error);
}

}  // namespace
}  // namespace actuate
