#include "DistanceField.h"

#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "Error.h"

namespace actuate {

namespace {

// The distance from p to the surface near model point q with normal n: along the normal, plus
// what lies beyond `reach` sideways (a sample stands for the surface up to about half the
// spacing around it). Far from the surface this tends to the plain distance.
double surfaceDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& n,
                       double reach) {
  const Eigen::Vector3d v = p - q;
  const double along = n.dot(v);
  const double side = std::max(0.0, (v - along * n).norm() - reach);
  return std::sqrt(along * along + side * side);
}

}  // namespace

DistanceField DistanceField::build(const PointCloud& model, const DistanceFieldParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  if (model.empty()) throw Error("the distance field needs a model with points");
  for (std::size_t i = 0; i < model.size(); ++i)
    if (!model.points[i].allFinite()) throw Error("model point " + std::to_string(i) + " is not finite");
  if (model.size() > 0xffffffffu) throw Error("the model has too many points for a distance field");
  DistanceField f;
  f.points_ = model.points;
  f.signed_ = model.hasNormals();

  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(model.size());
  for (std::size_t i = 0; i < model.size(); ++i)
    (*cloud)[i] = pcl::PointXYZ(static_cast<float>(model.points[i].x()), static_cast<float>(model.points[i].y()),
                                static_cast<float>(model.points[i].z()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);

  f.normals_.assign(model.size(), Eigen::Vector3d::UnitZ());
  if (model.hasNormals()) {
    for (std::size_t i = 0; i < model.size(); ++i) {
      const double len = model.normals[i].norm();
      if (std::isfinite(len) && len > 1e-12) f.normals_[i] = model.normals[i] / len;
    }
  } else if (model.size() >= 3) {
    // Unoriented normals from the 12 nearest neighbours: enough for the information matrix and
    // for distances along the surface; the field stays unsigned.
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setKSearch(static_cast<int>(std::min<std::size_t>(12, model.size())));
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    for (std::size_t i = 0; i < model.size(); ++i) {
      const Eigen::Vector3d n = normals[i].getNormalVector3fMap().cast<double>();
      if (n.allFinite() && n.norm() > 1e-6) f.normals_[i] = n.normalized();
    }
  }

  // The sampling spacing: the median distance to the nearest other model point.
  std::vector<double> gaps;
  {
    std::vector<int> idx(2);
    std::vector<float> d2(2);
    const std::size_t step = std::max<std::size_t>(1, model.size() / 2000);
    for (std::size_t i = 0; i < model.size(); i += step)
      if (tree.nearestKSearch((*cloud)[i], 2, idx, d2) == 2) gaps.push_back(std::sqrt(d2[1]));
  }
  double spacing = 0;
  if (!gaps.empty()) {
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    spacing = gaps[gaps.size() / 2];
  }
  const double reach = 0.5 * spacing;

  Eigen::AlignedBox3d box = model.bounds();
  box.min().array() -= params.margin;
  box.max().array() += params.margin;
  double h = params.voxel > 0 ? params.voxel : 0.003;
  auto count = [&](double v) {
    const Eigen::Vector3d e = box.sizes() / v;
    return (std::ceil(e.x()) + 1) * (std::ceil(e.y()) + 1) * (std::ceil(e.z()) + 1);
  };
  while (count(h) > static_cast<double>(std::max<std::size_t>(params.maxVoxels, 1000))) h *= 1.25;
  f.voxel_ = h;
  f.box_ = box;
  f.origin_ = box.min();
  f.nx_ = static_cast<int>(std::ceil(box.sizes().x() / h)) + 1;
  f.ny_ = static_cast<int>(std::ceil(box.sizes().y() / h)) + 1;
  f.nz_ = static_cast<int>(std::ceil(box.sizes().z() / h)) + 1;
  const std::size_t total = static_cast<std::size_t>(f.nx_) * f.ny_ * f.nz_;
  f.values_.assign(total, 0.0f);
  f.nearest_.assign(total, 0);

  // A coarse grid first, for the voxels far from the surface.
  std::optional<DistanceField> coarse;
  if (params.exactBand > 0 && total > 20000) {
    DistanceFieldParams cp = params;
    cp.voxel = 4 * h;
    cp.exactBand = 0;
    coarse = build(model, cp);
  }
  const int k = static_cast<int>(std::min<std::size_t>(4, model.size()));
  // Far voxels (all of them on the coarse grid): the 4 nearest model points from the tree.
  auto queried = [&](int z0, int z1) {
    std::vector<int> idx(static_cast<std::size_t>(k));
    std::vector<float> d2(static_cast<std::size_t>(k));
    for (int z = z0; z < z1; ++z)
      for (int y = 0; y < f.ny_; ++y)
        for (int x = 0; x < f.nx_; ++x) {
          const Eigen::Vector3d p = f.origin_ + h * Eigen::Vector3d(x, y, z);
          if (coarse) {
            f.values_[f.at(x, y, z)] = static_cast<float>(coarse->distance(p));
            f.nearest_[f.at(x, y, z)] = coarse->nearestIndex(p);
            continue;
          }
          const pcl::PointXYZ q(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
          const int found = tree.nearestKSearch(q, k, idx, d2);
          double best = std::numeric_limits<double>::infinity();
          std::uint32_t nearest = found > 0 ? static_cast<std::uint32_t>(idx[0]) : 0;
          for (int j = 0; j < found; ++j) {
            const auto i = static_cast<std::size_t>(idx[static_cast<std::size_t>(j)]);
            best = std::min(best, surfaceDistance(p, f.points_[i], f.normals_[i], reach));
          }
          if (!std::isfinite(best)) best = 0;
          // The sign: which side of the nearest point's tangent plane p lies on.
          if (f.signed_ && found > 0 && f.normals_[nearest].dot(p - f.points_[nearest]) < 0) best = -best;
          f.values_[f.at(x, y, z)] = static_cast<float>(best);
          f.nearest_[f.at(x, y, z)] = nearest;
        }
  };
  // Near voxels (within exactBand of a model point): every model point writes its distance into
  // the voxels around it, the smallest wins; much cheaper than a tree query per voxel.
  auto scattered = [&](int z0, int z1) {
    const double band2 = params.exactBand * params.exactBand;
    const int r = static_cast<int>(std::ceil(params.exactBand / h));
    std::vector<float> euclid(static_cast<std::size_t>(f.nx_) * f.ny_ * static_cast<std::size_t>(std::max(0, z1 - z0)),
                              std::numeric_limits<float>::infinity());
    std::vector<float> surface(euclid.size(), std::numeric_limits<float>::infinity());
    std::vector<std::uint32_t> nearest(euclid.size(), 0);
    auto local = [&](int x, int y, int z) { return (static_cast<std::size_t>(z - z0) * f.ny_ + y) * f.nx_ + x; };
    for (std::size_t i = 0; i < f.points_.size(); ++i) {
      const Eigen::Vector3d g = (f.points_[i] - f.origin_) / h;
      const int cx = static_cast<int>(std::lround(g.x())), cy = static_cast<int>(std::lround(g.y())),
                cz = static_cast<int>(std::lround(g.z()));
      const int za = std::max(z0, cz - r), zb = std::min(z1 - 1, cz + r);
      if (za > zb) continue;
      for (int z = za; z <= zb; ++z)
        for (int y = std::max(0, cy - r); y <= std::min(f.ny_ - 1, cy + r); ++y)
          for (int x = std::max(0, cx - r); x <= std::min(f.nx_ - 1, cx + r); ++x) {
            const Eigen::Vector3d p = f.origin_ + h * Eigen::Vector3d(x, y, z);
            const double e2 = (p - f.points_[i]).squaredNorm();
            if (e2 > band2) continue;
            const std::size_t v = local(x, y, z);
            const double sd = surfaceDistance(p, f.points_[i], f.normals_[i], reach);
            if (sd < surface[v]) surface[v] = static_cast<float>(sd);
            if (e2 < euclid[v]) {
              euclid[v] = static_cast<float>(e2);
              nearest[v] = static_cast<std::uint32_t>(i);
            }
          }
    }
    for (int z = z0; z < z1; ++z)
      for (int y = 0; y < f.ny_; ++y)
        for (int x = 0; x < f.nx_; ++x) {
          const std::size_t v = local(x, y, z);
          if (!std::isfinite(euclid[v])) continue;  // beyond the band: the queried value stays
          const Eigen::Vector3d p = f.origin_ + h * Eigen::Vector3d(x, y, z);
          const std::uint32_t n = nearest[v];
          double d = surface[v];
          if (f.signed_ && f.normals_[n].dot(p - f.points_[n]) < 0) d = -d;
          f.values_[f.at(x, y, z)] = static_cast<float>(d);
          f.nearest_[f.at(x, y, z)] = n;
        }
  };
  auto slab = [&](int z0, int z1) {
    queried(z0, z1);
    if (params.exactBand > 0) scattered(z0, z1);
  };
  const int threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back(slab, f.nz_ * t / threads, f.nz_ * (t + 1) / threads);
  for (auto& t : pool) t.join();
  f.buildSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

double DistanceField::distance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d g = (p - origin_) / voxel_;
  const Eigen::Vector3d hi(nx_ - 1, ny_ - 1, nz_ - 1);
  const Eigen::Vector3d c = g.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(hi);
  const double outside = (g - c).norm() * voxel_;  // beyond the grid
  const int x0 = std::min(static_cast<int>(c.x()), nx_ - 2 < 0 ? 0 : nx_ - 2);
  const int y0 = std::min(static_cast<int>(c.y()), ny_ - 2 < 0 ? 0 : ny_ - 2);
  const int z0 = std::min(static_cast<int>(c.z()), nz_ - 2 < 0 ? 0 : nz_ - 2);
  const double fx = c.x() - x0, fy = c.y() - y0, fz = c.z() - z0;
  const int x1 = std::min(x0 + 1, nx_ - 1), y1 = std::min(y0 + 1, ny_ - 1), z1 = std::min(z0 + 1, nz_ - 1);
  auto v = [&](int x, int y, int z) { return static_cast<double>(values_[at(x, y, z)]); };
  const double c00 = v(x0, y0, z0) * (1 - fx) + v(x1, y0, z0) * fx;
  const double c10 = v(x0, y1, z0) * (1 - fx) + v(x1, y1, z0) * fx;
  const double c01 = v(x0, y0, z1) * (1 - fx) + v(x1, y0, z1) * fx;
  const double c11 = v(x0, y1, z1) * (1 - fx) + v(x1, y1, z1) * fx;
  const double value = (c00 * (1 - fy) + c10 * fy) * (1 - fz) + (c01 * (1 - fy) + c11 * fy) * fz;
  // Beyond the grid every point is outside the object (the grid has a margin around it).
  return outside > 0 ? std::abs(value) + outside : value;
}

std::uint32_t DistanceField::nearestIndex(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d g = ((p - origin_) / voxel_).array().round();
  const int x = std::clamp(static_cast<int>(g.x()), 0, nx_ - 1);
  const int y = std::clamp(static_cast<int>(g.y()), 0, ny_ - 1);
  const int z = std::clamp(static_cast<int>(g.z()), 0, nz_ - 1);
  return nearest_[at(x, y, z)];
}

}  // namespace actuate

namespace actuate {

Eigen::Vector3d DistanceField::surfaceNormal(const Eigen::Vector3d& p) const { return normals_[nearestIndex(p)]; }

}  // namespace actuate
