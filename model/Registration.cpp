// PCL's registration templates are confined to this file (slow to compile).
#include "Registration.h"

#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ia_ransac.h>
#include <pcl/registration/icp.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <optional>

#include "Error.h"

namespace actuate {

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

Cloud::Ptr toPcl(const PointCloud& c) {
  Cloud::Ptr out(new Cloud);
  out->resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    auto& p = (*out)[i];
    p.x = static_cast<float>(c.points[i].x());
    p.y = static_cast<float>(c.points[i].y());
    p.z = static_cast<float>(c.points[i].z());
    const Eigen::Vector3d n = c.hasNormals() ? c.normals[i] : Eigen::Vector3d::Zero();
    p.normal_x = static_cast<float>(n.x());
    p.normal_y = static_cast<float>(n.y());
    p.normal_z = static_cast<float>(n.z());
  }
  return out;
}

void checkCloud(const PointCloud& c, const char* what) {
  if (c.size() < 3)
    throw Error(std::string(what) + " has " + std::to_string(c.size()) +
                " point(s): registration needs at least 3");
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!c.points[i].allFinite())
      throw Error(std::string(what) + " point " + std::to_string(i) + " is not finite");
}

void estimateNormals(Cloud::Ptr cloud, double radius) {
  pcl::NormalEstimation<pcl::PointNormal, pcl::PointNormal> ne;
  ne.setInputCloud(cloud);
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(radius);
  Cloud normals;
  ne.compute(normals);
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    auto& p = (*cloud)[i];
    const auto& n = normals[i];
    const bool ok = std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
    // Too few neighbours for a plane: a zero normal keeps FPFH finite; the point still matches.
    p.normal_x = ok ? n.normal_x : 0.f;
    p.normal_y = ok ? n.normal_y : 0.f;
    p.normal_z = ok ? n.normal_z : 0.f;
  }
}

Features::Ptr computeFpfh(Cloud::Ptr cloud, double radius) {
  pcl::FPFHEstimation<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fe;
  fe.setInputCloud(cloud);
  fe.setInputNormals(cloud);
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  fe.setSearchMethod(tree);
  fe.setRadiusSearch(radius);
  Features::Ptr out(new Features);
  fe.compute(*out);
  for (auto& f : *out)
    for (float& v : f.histogram)
      if (!std::isfinite(v)) v = 0.f;  // isolated points
  return out;
}

Eigen::Matrix4d toDouble(const Eigen::Matrix4f& m) { return m.cast<double>(); }

// PCL's ICP with the iteration count (a protected member) made readable.
class CountingIcp : public pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal> {
 public:
  int iterations() const { return nr_iterations_; }
};

std::mutex& randMutex() {
  // SAC-IA draws with std::rand(); seeding it makes runs reproducible, and the lock keeps two
  // registrations in one process from interleaving their draws.
  static std::mutex m;
  return m;
}

}  // namespace

std::string toString(RegistrationParams::Method m) {
  return m == RegistrationParams::Method::Icp ? "icp" : "sac-ia+icp";
}

RegistrationParams::Method methodFromString(const std::string& s) {
  if (s == "icp") return RegistrationParams::Method::Icp;
  if (s == "sac-ia+icp" || s == "sac-ia") return RegistrationParams::Method::SacIaIcp;
  throw Error("unknown registration method '" + s + "' (sac-ia+icp, icp)");
}

struct Registration::Internals {
  PointCloud target;
  Cloud::Ptr targetFull;  // every point, face normals (or estimated)
  pcl::KdTreeFLANN<pcl::PointNormal>::Ptr targetTree;
  // Feature cache, valid for one (normal radius, feature radius, voxel).
  std::optional<std::array<double, 3>> featureKey;
  Cloud::Ptr targetThin;
  Features::Ptr targetFeatures;
  int featureComputations = 0;
};

Registration::Registration() : d_(std::make_unique<Internals>()) {}
Registration::~Registration() = default;

int Registration::targetFeatureComputations() const { return d_->featureComputations; }

void Registration::setTarget(const PointCloud& target) {
  checkCloud(target, "the target cloud");
  d_->target = target;
  d_->targetFull = toPcl(target);
  d_->featureKey.reset();
  d_->targetTree.reset(new pcl::KdTreeFLANN<pcl::PointNormal>);
  d_->targetTree->setInputCloud(d_->targetFull);
}

RegistrationResult Registration::align(const PointCloud& source, const RegistrationParams& params,
                                       const Eigen::Matrix4d* seed,
                                       const std::function<bool(double)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!d_->targetFull) throw Error("registration has no target cloud");
  checkCloud(source, "the source cloud");
  if (!(params.icpMaxCorrespondence > 0)) throw Error("ICP max correspondence distance must be positive");
  if (params.icpIterations < 1) throw Error("ICP iterations must be at least 1");
  auto report = [&](double f) {
    if (progress && !progress(f)) throw Error("cancelled");
  };
  RegistrationResult result;
  Cloud::Ptr src = toPcl(source);

  if (seed) {
    if (!seed->allFinite()) throw Error("the seed transform is not finite");
    result.initial = *seed;
    result.message = "ICP from the given seed";
  } else if (params.method == RegistrationParams::Method::SacIaIcp) {
    if (!(params.featureRadius > params.normalRadius))
      throw Error("the feature radius must exceed the normal radius");
    if (params.sacIterations < 1) throw Error("SAC-IA iterations must be at least 1");
    const std::array<double, 3> key{params.normalRadius, params.featureRadius, params.modelVoxel};
    if (!d_->featureKey || *d_->featureKey != key) {
      Cloud::Ptr thin(new Cloud);
      if (params.modelVoxel > 0) {
        pcl::VoxelGrid<pcl::PointNormal> grid;
        grid.setInputCloud(d_->targetFull);
        const float v = static_cast<float>(params.modelVoxel);
        grid.setLeafSize(v, v, v);
        grid.filter(*thin);
      } else {
        *thin = *d_->targetFull;
      }
      // Averaged face normals lose length in the voxel grid; re-estimate them on the thin cloud
      // unless the target had none at all.
      if (!d_->target.hasNormals() || params.modelVoxel > 0) estimateNormals(thin, params.normalRadius);
      d_->targetThin = thin;
      d_->targetFeatures = computeFpfh(thin, params.featureRadius);
      d_->featureKey = key;
      ++d_->featureComputations;
    }
    report(0.1);
    estimateNormals(src, params.normalRadius);
    Features::Ptr srcFeatures = computeFpfh(src, params.featureRadius);
    report(0.2);

    pcl::SampleConsensusInitialAlignment<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> sac;
    sac.setInputSource(src);
    sac.setSourceFeatures(srcFeatures);
    sac.setInputTarget(d_->targetThin);
    sac.setTargetFeatures(d_->targetFeatures);
    sac.setMinSampleDistance(static_cast<float>(params.minSampleDistance));
    sac.setMaxCorrespondenceDistance(params.sacMaxCorrespondence);
    sac.setNumberOfSamples(params.sacSamples);
    sac.setCorrespondenceRandomness(params.correspondenceRandomness);
    // In chunks, so that progress shows and Stop works; each chunk starts from the best so far
    // (SAC-IA keeps a guess unless a draw beats it), so the chunks add up to one long run.
    const int chunk = 100;
    Eigen::Matrix4f best = Eigen::Matrix4f::Identity();
    {
      std::lock_guard<std::mutex> lock(randMutex());
      std::srand(static_cast<unsigned>(params.seed));
      Cloud aligned;
      for (int done = 0; done < params.sacIterations; done += chunk) {
        sac.setMaximumIterations(std::min(chunk, params.sacIterations - done));
        sac.align(aligned, best);
        best = sac.getFinalTransformation();
        result.sacIterations += std::min(chunk, params.sacIterations - done);
        report(0.2 + 0.6 * (done + chunk) / params.sacIterations);
      }
    }
    result.initial = toDouble(best);
    result.message = "SAC-IA then ICP";
  } else {
    result.message = "ICP from the identity";
  }

  // ICP, one iteration at a time from the current estimate, for progress and Stop.
  CountingIcp icp;
  icp.setInputSource(src);
  icp.setInputTarget(d_->targetFull);
  icp.setSearchMethodTarget(pcl::search::KdTree<pcl::PointNormal>::Ptr(
      new pcl::search::KdTree<pcl::PointNormal>));
  icp.setMaxCorrespondenceDistance(params.icpMaxCorrespondence);
  icp.setMaximumIterations(params.icpIterations);
  icp.setTransformationEpsilon(params.icpTransformationEpsilon);
  icp.setEuclideanFitnessEpsilon(params.icpFitnessEpsilon);
  Cloud aligned;
  icp.align(aligned, result.initial.cast<float>());
  result.icpIterations = icp.iterations();
  result.converged = icp.hasConverged();
  result.transform = icp.hasConverged() ? toDouble(icp.getFinalTransformation()) : result.initial;
  if (!icp.hasConverged()) result.message += "; ICP did not converge (too few correspondences?)";
  report(0.95);

  if (seed && (params.maxCorrectionTranslation > 0 || params.maxCorrectionRotationDeg > 0)) {
    const double dt = translationError(result.transform, *seed);
    const double dr = rotationErrorDeg(result.transform, *seed);
    if ((params.maxCorrectionTranslation > 0 && dt > params.maxCorrectionTranslation) ||
        (params.maxCorrectionRotationDeg > 0 && dr > params.maxCorrectionRotationDeg)) {
      result.correctionRefused = true;
      result.message += "; ICP's correction (" + std::to_string(dt * 1000) + " mm, " +
                        std::to_string(dr) + " deg) exceeds the limits: the seed is kept";
      result.transform = *seed;
    }
  }

  // Report: distances of every transformed source point to its nearest target point.
  double sum = 0, inlierSum = 0;
  int inliers = 0;
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  for (const auto& p : source.points) {
    const Eigen::Vector3d q = (result.transform * p.homogeneous()).head<3>();
    pcl::PointNormal pt;
    pt.x = static_cast<float>(q.x());
    pt.y = static_cast<float>(q.y());
    pt.z = static_cast<float>(q.z());
    if (d_->targetTree->nearestKSearch(pt, 1, idx, d2) < 1) continue;
    sum += d2[0];
    if (std::sqrt(d2[0]) <= params.inlierDistance) {
      inlierSum += d2[0];
      ++inliers;
    }
  }
  result.fitness = sum / source.size();
  result.inlierFraction = double(inliers) / source.size();
  result.inlierRmse = inliers ? std::sqrt(inlierSum / inliers) : 0.0;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report(1.0);
  return result;
}

PairFit fitRigidFromPairs(const std::vector<PointPair>& pairs) {
  if (pairs.size() < 3)
    throw Error("a rigid fit needs at least three point pairs (" + std::to_string(pairs.size()) +
                " given)");
  const auto n = static_cast<Eigen::Index>(pairs.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = pairs[static_cast<std::size_t>(i)];
    if (!p.source.allFinite() || !p.target.allFinite())
      throw Error("point pair " + std::to_string(i + 1) + " has a non-finite coordinate");
    src.col(i) = p.source;
    dst.col(i) = p.target;
  }
  // Degeneracy on each side: coincident points first (clearer message), then collinearity,
  // from the singular values of the centred points.
  for (int side = 0; side < 2; ++side) {
    const Eigen::Matrix3Xd& m = side ? dst : src;
    const char* name = side ? "model" : "event-cloud";
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j)
        if ((m.col(i) - m.col(j)).norm() < 1e-6)
          throw Error("pairs " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                      " have the same " + name + " point: pick distinct points");
    const Eigen::Matrix3Xd centred = m.colwise() - m.rowwise().mean();
    Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
    const Eigen::Vector3d s = svd.singularValues();
    if (s(1) < 1e-3 * s(0) || s(1) < 1e-5)
      throw Error(std::string("the ") + name +
                  " points of the pairs lie on one line: the rotation about it is undetermined; "
                  "pick a point off that line");
  }
  PairFit fit;
  fit.transform = Eigen::umeyama(src, dst, false);
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (fit.transform * src.col(i).homogeneous()).head<3>();
    fit.residuals.push_back((q - dst.col(i)).norm());
    sum += fit.residuals.back() * fit.residuals.back();
  }
  fit.rmse = std::sqrt(sum / n);
  return fit;
}

double rotationErrorDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d r = a.topLeftCorner<3, 3>() * b.topLeftCorner<3, 3>().transpose();
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

double translationError(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  // Where a and b disagree at the target frame's origin: the translation of a * b^-1.
  const Eigen::Matrix4d e = a * b.inverse();
  return e.topRightCorner<3, 1>().norm();
}

}  // namespace actuate
