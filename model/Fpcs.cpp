#include "Fpcs.h"

#include <pcl/common/time.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ia_fpcs.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <tuple>

#include "Error.h"

namespace actuate {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Base = pcl::registration::FPCSInitialAlignment<pcl::PointXYZ, pcl::PointXYZ, pcl::Normal, float>;

Cloud::Ptr toPcl(const std::vector<Eigen::Vector3d>& points) {
  Cloud::Ptr c(new Cloud);
  c->reserve(points.size());
  for (const auto& p : points) c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                                          static_cast<float>(p.z())));
  return c;
}

void check(const PointCloud& cloud, const char* which) {
  if (cloud.size() < 4)
    throw Error(std::string("4PCS: the ") + which + " has " + std::to_string(cloud.size()) +
                " points; it needs at least 4");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.points[i].allFinite())
      throw Error(std::string("4PCS: point ") + std::to_string(i) + " of the " + which + " is not finite");
}

// The first point of each occupied voxel, the voxel grown until about `count` points remain.
std::vector<Eigen::Vector3d> thin(const std::vector<Eigen::Vector3d>& points, int count) {
  if (count <= 0 || points.size() <= static_cast<std::size_t>(count)) return points;
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  double voxel = box.diagonal().norm() / std::sqrt(static_cast<double>(count));
  std::vector<Eigen::Vector3d> kept;
  for (int attempt = 0; attempt < 8; ++attempt) {
    std::map<std::tuple<long, long, long>, std::size_t> cells;
    kept.clear();
    for (const auto& p : points) {
      const Eigen::Vector3d q = (p - box.min()) / voxel;
      const auto key = std::make_tuple(static_cast<long>(std::floor(q.x())), static_cast<long>(std::floor(q.y())),
                                       static_cast<long>(std::floor(q.z())));
      if (cells.emplace(key, kept.size()).second) kept.push_back(p);
    }
    const double ratio = static_cast<double>(kept.size()) / count;
    if (ratio > 0.8 && ratio < 1.25) break;
    voxel *= std::sqrt(ratio);  // a surface: the count goes with 1 / voxel^2
  }
  return kept;
}

// C's mean displacement between two poses.
double meanDisplacement(const std::vector<Eigen::Vector3d>& c, const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix4d d = a - b;
  double sum = 0;
  for (const auto& p : c) sum += (d.topLeftCorner<3, 3>() * p + d.topRightCorner<3, 1>()).norm();
  return sum / static_cast<double>(c.size());
}

// PCL's 4PCS with its random draws seeded (PCL seeds std::rand with the time in initCompute),
// every validated match kept and scored on C's inliers against the whole of P, and the time
// limit and cancelling checked once per base.
class SeededFpcs : public Base {
 public:
  unsigned seed = 1;
  bool basesOnContacts = true;
  const std::vector<Eigen::Vector3d>* contacts = nullptr;  // C, robot frame
  pcl::KdTreeFLANN<pcl::PointXYZ>* modelTree = nullptr;     // the whole of P
  double inlierDistance = 0.01;
  std::function<bool(int)> tick;  // per base drawn; false: stop this run
  std::vector<FpcsCandidate>* found = nullptr;
  int run = 0;
  bool stopped = false;

 protected:
  bool initCompute() override {
    if (!Base::initCompute()) return false;
    std::srand(seed);
    return true;
  }

  int bruteForceCorrespondences(int idx1, int idx2, pcl::Correspondences& pairs) override {
    // Called once or twice (both diagonals) per base drawn: counted as half a base each.
    if (!stopped && ++calls_ % 2 == 1 && tick && !tick(calls_ / 2)) stopped = true;
    if (stopped) {
      max_runtime_ = -1;  // PCL's loop aborts after this base
      return -1;
    }
    return Base::bruteForceCorrespondences(idx1, idx2, pairs);
  }

  int validateMatch(const pcl::Indices& base, const pcl::Indices& match, const pcl::Correspondences& pairs,
                    Eigen::Matrix4f& transformation) override {
    // One base can give many matches: the time limit holds within a base too.
    if (!stopped && ++matches_ % 4096 == 0 && tick && !tick(-1)) stopped = true;
    if (stopped) {
      max_runtime_ = -1;
      return -1;
    }
    return Base::validateMatch(base, match, pairs, transformation);
  }

  int validateTransformation(Eigen::Matrix4f& transformation, float& fitness_score) override {
    Eigen::Matrix4d t = transformation.cast<double>();
    if (basesOnContacts) t = Eigen::Matrix4d(t.inverse());  // PCL's source is P here
    const auto& c = *contacts;
    const std::size_t n = c.size();
    const double limit = inlierDistance * inlierDistance;
    std::vector<int> ids(1);
    std::vector<float> d2(1);
    // Ranked by the mean truncated squared distance of C (over the inlier distance squared,
    // in [0, 1]): the share of inliers alone ties many wrong poses of a small patch.
    std::size_t inliers = 0;
    double truncated = 0;
    for (const auto& p : c) {
      const Eigen::Vector3d q = t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
      double d = limit;
      if (modelTree->nearestKSearch(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                                  static_cast<float>(q.z())),
                                    1, ids, d2) > 0)
        d = std::min(limit, static_cast<double>(d2[0]));
      inliers += d < limit;
      truncated += d / limit;
    }
    const double share = static_cast<double>(inliers) / static_cast<double>(n);
    const double cost = truncated / static_cast<double>(n);
    if (share >= 0.5) found->push_back({t, share, cost, run});
    const float fitness = static_cast<float>(cost);
    if (fitness > fitness_score) return -1;
    fitness_score = fitness;
    return 0;
  }

 private:
  int calls_ = 0;
  long matches_ = 0;
};

}  // namespace

std::vector<FpcsCandidate> fpcsCandidates(const PointCloud& source, const PointCloud& target,
                                          const FpcsParams& params,
                                          const std::function<bool(double)>& progress) {
  check(source, "event cloud");
  check(target, "model cloud");
  if (!(params.delta > 0)) throw Error("4PCS: delta must be positive (got " + std::to_string(params.delta) + ")");
  const std::vector<Eigen::Vector3d> thinned = thin(target.points, params.modelPoints);
  const Cloud::Ptr c = toPcl(thin(source.points, params.contactPoints)), p = toPcl(thinned),
                   whole = toPcl(target.points);
  pcl::KdTreeFLANN<pcl::PointXYZ> modelTree;
  modelTree.setInputCloud(whole);

  double overlap = params.approxOverlap;
  if (params.basesOnContacts) {
    overlap = 1;  // every point of C lies on the model
  } else if (!(overlap > 0)) {
    Eigen::AlignedBox3d bc, bp;
    for (const auto& q : source.points) bc.extend(q);
    for (const auto& q : target.points) bp.extend(q);
    overlap = std::clamp(0.5 * bc.diagonal().norm() / bp.diagonal().norm(), 0.05, 1.0);
  }

  const auto start = std::chrono::steady_clock::now();
  const int runs = std::max(1, params.runs);
  const int iterations = params.iterations;
  bool cancelled = false, outOfTime = false;
  std::vector<FpcsCandidate> found;
  for (int run = 0; run < runs && !cancelled && !outOfTime; ++run) {
    if (progress && !progress(static_cast<double>(run) / runs)) {
      cancelled = true;
      break;
    }
    SeededFpcs fpcs;
    fpcs.seed = static_cast<unsigned>(params.seed * 7919u + static_cast<unsigned>(run));
    fpcs.basesOnContacts = params.basesOnContacts;
    fpcs.contacts = &source.points;
    fpcs.modelTree = &modelTree;
    fpcs.inlierDistance = 2 * params.delta;
    fpcs.found = &found;
    fpcs.run = run;
    fpcs.tick = [&](int base) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (params.timeLimit > 0 && elapsed > params.timeLimit) {
        outOfTime = true;
        return false;
      }
      if (base < 0) return true;  // within a base: the time limit only
      double fraction = (run + (iterations > 0 ? std::min(1.0, static_cast<double>(base) / iterations) : 0.5)) / runs;
      if (params.timeLimit > 0) fraction = std::max(fraction, elapsed / params.timeLimit);
      if (progress && !progress(std::min(1.0, fraction))) {
        cancelled = true;
        return false;
      }
      return true;
    };
    fpcs.setInputSource(params.basesOnContacts ? p : c);
    fpcs.setInputTarget(params.basesOnContacts ? c : p);
    fpcs.setDelta(static_cast<float>(params.delta), false);
    fpcs.setApproxOverlap(static_cast<float>(overlap));
    fpcs.setScoreThreshold(static_cast<float>(params.scoreThreshold));
    fpcs.setNumberOfSamples(0);
    if (iterations > 0) fpcs.setMaximumIterations(iterations);
    Cloud aligned;
    fpcs.align(aligned);
  }
  if (cancelled) throw Error("cancelled");

  std::stable_sort(found.begin(), found.end(),
                   [](const FpcsCandidate& a, const FpcsCandidate& b) { return a.cost < b.cost; });
  std::vector<FpcsCandidate> distinct;
  for (const auto& f : found) {
    if (static_cast<int>(distinct.size()) >= std::max(1, params.maxCandidates)) break;
    bool same = false;
    for (const auto& d : distinct)
      if (meanDisplacement(source.points, f.transform, d.transform) < 2 * params.delta) {
        same = true;
        break;
      }
    if (!same) distinct.push_back(f);
  }
  return distinct;
}

}  // namespace actuate
