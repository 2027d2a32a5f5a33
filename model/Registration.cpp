// PCL's registration templates are confined to this file (slow to compile).
#include "Registration.h"

#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation.h>
#include <pcl/registration/transformation_estimation_svd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>

#include "Error.h"
#include "Fpcs.h"
#include "GlobalSearch.h"
#include "NextTouches.h"
#include "PoseAnalysis.h"
#include "Random.h"

namespace actuate {

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;
using SearchTree = pcl::search::KdTree<pcl::PointNormal>;

pcl::PointNormal toPoint(const Eigen::Vector3d& q, const Eigen::Vector3d& n = Eigen::Vector3d::Zero()) {
  pcl::PointNormal p;
  p.x = static_cast<float>(q.x());
  p.y = static_cast<float>(q.y());
  p.z = static_cast<float>(q.z());
  p.normal_x = static_cast<float>(n.x());
  p.normal_y = static_cast<float>(n.y());
  p.normal_z = static_cast<float>(n.z());
  return p;
}

Cloud::Ptr toPcl(const PointCloud& c) {
  Cloud::Ptr out(new Cloud);
  out->resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    (*out)[i] = toPoint(c.points[i], c.hasNormals() ? c.normals[i] : Eigen::Vector3d::Zero());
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

Eigen::Vector3f centroidOf(const Cloud& cloud) {
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  for (const auto& p : cloud) c += p.getVector3fMap();
  return cloud.empty() ? c : Eigen::Vector3f(c / static_cast<float>(cloud.size()));
}

// Normals from the neighbours within `radius`. FPFH depends on their sign, so source and target
// must follow one rule: `outward` (the target's face normals, averaged by the voxel grid) gives
// each normal its sign where known; otherwise it points away from the cloud's centroid, which
// is outward for a patch wrapped around part of a tool (PCL's default, towards the frame's
// origin, differs between the robot frame and the model frame).
// `hasNormal` (if given) says for each point whether it had a normal: with fewer than three
// points (itself included) within `radius` there is no plane, and the normal is set to zero.
void estimateNormals(Cloud::Ptr cloud, double radius, const Cloud* outward = nullptr,
                     std::vector<bool>* hasNormal = nullptr) {
  pcl::NormalEstimation<pcl::PointNormal, pcl::PointNormal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(SearchTree::Ptr(new SearchTree));
  ne.setRadiusSearch(radius);
  Cloud normals;
  ne.compute(normals);
  const Eigen::Vector3f centre = centroidOf(*cloud);
  if (hasNormal) hasNormal->assign(cloud->size(), true);
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    auto& p = (*cloud)[i];
    Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    // Too few neighbours for a plane: a zero normal keeps FPFH finite.
    if (!n.allFinite()) {
      n.setZero();
      if (hasNormal) (*hasNormal)[i] = false;
    }
    const Eigen::Vector3f away =
        outward ? Eigen::Vector3f((*outward)[i].getNormalVector3fMap()) : Eigen::Vector3f(p.getVector3fMap() - centre);
    if (n.dot(away) < 0) n = -n;
    p.getNormalVector3fMap() = n;
  }
}

Features::Ptr computeFpfh(Cloud::Ptr cloud, double radius) {
  pcl::FPFHEstimation<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fe;
  fe.setInputCloud(cloud);
  fe.setInputNormals(cloud);
  fe.setSearchMethod(SearchTree::Ptr(new SearchTree));
  fe.setRadiusSearch(radius);
  Features::Ptr out(new Features);
  fe.compute(*out);
  for (auto& f : *out)
    for (float& v : f.histogram)
      if (!std::isfinite(v)) v = 0.f;  // isolated points
  return out;
}

Eigen::Vector3d transformed(const Eigen::Matrix4d& t, const Eigen::Vector3d& p) {
  return t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
}

// The nearest rigid transform (the rotation by SVD, the last row exactly 0 0 0 1). ICP composes
// its estimate in single precision, off orthonormal by ~1e-7; the result is made rigid here, so
// that what the density and the event clouds use is the matrix transform.json and a project
// store, digit for digit (their writer would project it otherwise, and a rerun from the stored
// matrix would move points by ~1e-7 m).
Eigen::Matrix4d rigid(const Eigen::Matrix4d& t) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(t.topLeftCorner<3, 3>(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = svd.matrixU() * d * svd.matrixV().transpose();
  out.topRightCorner<3, 1>() = t.topRightCorner<3, 1>();
  return out;
}

// How far the model's z axis is tilted from the robot's by a robot -> model transform.
double tiltDeg(const Eigen::Matrix4d& t) {
  const double c = std::clamp(t(2, 2), -1.0, 1.0);  // (R e_z).z, the cosine of the tilt
  return std::acos(c) * 180.0 / M_PI;
}

// PCL's ICP with the iteration count (a protected member) made readable.
class CountingIcp : public pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal> {
 public:
  int iterations() const { return nr_iterations_; }
  // Whether the last iteration's change (transformation_, the last increment) was within the
  // transformation epsilon, as DefaultConvergenceCriteria tests it. PCL tests the iteration cap
  // first, so a run that converges on its last allowed iteration reports the cap only.
  bool lastChangeWithinEpsilon() const {
    const double cosAngle =
        0.5 * (transformation_(0, 0) + transformation_(1, 1) + transformation_(2, 2) - 1);
    const double translation2 = transformation_.topRightCorner<3, 1>().squaredNorm();
    const double rotationThreshold = transformation_rotation_epsilon_ > 0
                                         ? transformation_rotation_epsilon_
                                         : 1.0 - transformation_epsilon_;
    return cosAngle >= rotationThreshold && translation2 <= transformation_epsilon_;
  }
};

// A linearised point-to-plane step, as PCL's TransformationEstimationPointToPlaneLLS takes it,
// except that motions C does not constrain are left alone: PCL inverts A^T A, which is singular
// for a cylinder (its roll about the axis) or a plane (its slides), and then returns NaN. Here
// A^T A is inverted on its eigenvalues above a relative floor only.
class PointToPlaneStep
    : public pcl::registration::TransformationEstimation<pcl::PointNormal, pcl::PointNormal, float> {
 public:
  void estimateRigidTransformation(const Cloud& src, const Cloud& tgt, Matrix4& t) const override {
    pcl::Indices all(src.size());
    std::iota(all.begin(), all.end(), 0);
    solve(src, all, tgt, all, t);
  }
  // As in PCL: the target's points follow the source's indices in order.
  void estimateRigidTransformation(const Cloud& src, const pcl::Indices& is, const Cloud& tgt,
                                   Matrix4& t) const override {
    pcl::Indices in(is.size());
    std::iota(in.begin(), in.end(), 0);
    solve(src, is, tgt, in, t);
  }
  void estimateRigidTransformation(const Cloud& src, const pcl::Indices& is, const Cloud& tgt,
                                   const pcl::Indices& it, Matrix4& t) const override {
    solve(src, is, tgt, it, t);
  }
  void estimateRigidTransformation(const Cloud& src, const Cloud& tgt, const pcl::Correspondences& c,
                                   Matrix4& t) const override {
    pcl::Indices is, it;
    for (const auto& m : c) {
      is.push_back(m.index_query);
      it.push_back(m.index_match);
    }
    solve(src, is, tgt, it, t);
  }

 private:
  static void solve(const Cloud& src, const pcl::Indices& is, const Cloud& tgt, const pcl::Indices& it,
                    Matrix4& t) {
    using Vector6d = Eigen::Matrix<double, 6, 1>;
    using Matrix6d = Eigen::Matrix<double, 6, 6>;
    Matrix6d ata = Matrix6d::Zero();
    Vector6d atb = Vector6d::Zero();
    for (std::size_t k = 0; k < std::min(is.size(), it.size()); ++k) {
      const auto& ps = src[static_cast<std::size_t>(is[k])];
      const auto& pt = tgt[static_cast<std::size_t>(it[k])];
      const Eigen::Vector3d s = ps.getVector3fMap().cast<double>();
      const Eigen::Vector3d d = pt.getVector3fMap().cast<double>();
      const Eigen::Vector3d n = pt.getNormalVector3fMap().cast<double>();
      if (!n.allFinite() || n.squaredNorm() < 1e-12) continue;
      Vector6d a;
      a << s.cross(n), n;
      ata += a * a.transpose();
      atb += a * n.dot(d - s);
    }
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(ata);
    const double floor = 1e-9 * eigen.eigenvalues().maxCoeff();
    Vector6d x = Vector6d::Zero();
    for (int i = 0; i < 6; ++i)
      if (eigen.eigenvalues()(i) > floor)
        x += eigen.eigenvectors().col(i) * (eigen.eigenvectors().col(i).dot(atb) / eigen.eigenvalues()(i));
    const Eigen::Vector3d w = x.head<3>();
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (w.norm() > 0) m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    m.topRightCorner<3, 1>() = x.tail<3>();
    t = m.cast<float>();
  }
};

// Whether `t` corrects `seed` by no more than the limits allow.
bool withinLimits(const Eigen::Matrix4d& t, const Eigen::Matrix4d& seed, const RegistrationParams& p) {
  return !(p.maxCorrectionTranslation > 0 && translationError(t, seed) > p.maxCorrectionTranslation) &&
         !(p.maxCorrectionRotationDeg > 0 && rotationErrorDeg(t, seed) > p.maxCorrectionRotationDeg);
}

struct Hypothesis {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  double error = 0;
};

// What ICP made of one start: the transform after every stage (exactly rigid, so that what is
// ranked is what is returned) and how the final stage stopped.
struct Refined {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  int iterations = 0;
  bool converged = false;
  bool capHit = false;
  bool noCorrespondences = false;
};

// A draw is (nearly) collinear when the second singular value of its centred points is below
// this share of the first: for three points, the third lies within about a tenth of the
// longest side from the line through the others.
constexpr double kCollinearRatio = 0.1;

// A length for a message, in millimetres ("25 mm", "0.001 mm").
std::string millimetres(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g mm", metres * 1000);
  return text;
}

bool nearlyCollinear(const Eigen::Matrix3Xd& m) {
  const Eigen::Matrix3Xd centred = m.colwise() - m.rowwise().mean();
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  return !(s(1) >= kCollinearRatio * s(0)) || !(s(0) > 0);
}

}  // namespace

std::string toString(RegistrationParams::Method m) {
  switch (m) {
    case RegistrationParams::Method::Icp: return "icp";
    case RegistrationParams::Method::Global: return "global";
    case RegistrationParams::Method::FpcsIcp: return "fpcs+icp";
    case RegistrationParams::Method::SacIaIcp: break;
  }
  return "sac-ia+icp";
}

RegistrationParams::Method methodFromString(const std::string& s) {
  if (s == "icp") return RegistrationParams::Method::Icp;
  if (s == "sac-ia+icp" || s == "sac-ia") return RegistrationParams::Method::SacIaIcp;
  if (s == "global") return RegistrationParams::Method::Global;
  if (s == "fpcs+icp" || s == "fpcs") return RegistrationParams::Method::FpcsIcp;
  throw Error("unknown registration method '" + s + "' (global, sac-ia+icp, fpcs+icp, icp)");
}

struct Registration::Internals {
  PointCloud target;
  Cloud::Ptr targetFull;  // every point, face normals (or estimated)
  pcl::KdTreeFLANN<pcl::PointNormal>::Ptr targetTree;  // nearest-point queries for errors
  SearchTree::Ptr icpTree;                             // the same points, for ICP
  bool targetNormals = false;
  // Feature cache, valid for one (normal radius, feature radius, voxel).
  std::optional<std::array<double, 3>> featureKey;
  Cloud::Ptr targetThin;
  Features::Ptr targetFeatures;
  pcl::KdTreeFLANN<pcl::FPFHSignature33>::Ptr featureTree;
  int featureComputations = 0;
  std::function<void(const SacDraw&)> observer;
  // The distance field of the target, for one voxel size.
  std::optional<DistanceField> field;
  double fieldVoxel = 0;

  // Builds the field if the voxel changed; returns the seconds it took (0 when cached).
  double prepareField(const RegistrationParams& params) {
    const double voxel = params.fieldVoxel > 0 ? params.fieldVoxel : 0.003;
    if (field && fieldVoxel == voxel) return 0;
    DistanceFieldParams fp;
    fp.voxel = voxel;
    field = DistanceField::build(target, fp);
    fieldVoxel = voxel;
    return field->buildSeconds();
  }
  // Hypotheses, cost, noise, unconstrained directions and confidence of `result`, the first
  // candidate being the method's choice.
  void analyse(const ScoreTerms& terms, const ScoreSettings& s, std::vector<Eigen::Matrix4d> candidates,
               const RegistrationParams& params, RegistrationResult& result) const;

  void prepareFeatures(const RegistrationParams& params);
  // SAC-IA's error of `t`: sum over C of min(d^2 / threshold^2, 1), d the distance to the
  // nearest target point. Stops early (returning a value >= bound) once it reaches `bound`.
  double error(const std::vector<Eigen::Vector3d>& source, const std::vector<std::size_t>& order,
               const Eigen::Matrix4d& t, double threshold, double bound) const;
  std::vector<Hypothesis> sampleConsensus(const PointCloud& source, Cloud::Ptr src,
                                          const RegistrationParams& params,
                                          RegistrationResult& result,
                                          const std::function<void(double)>& report) const;
  // ICP from `start` through the stages of the schedule.
  Refined refine(Cloud::Ptr src, const Eigen::Matrix4d& start, const RegistrationParams& params) const;
  // The report's figures of `t` into `result`: fitness, inlier RMSE and inlier fraction, from the
  // distance of every transformed source point to its nearest target point.
  void measure(const PointCloud& source, const Eigen::Matrix4d& t, double inlierDistance,
               RegistrationResult& result) const;
};

namespace {

ScoreTerms termsOf(const RegistrationInput& input) {
  ScoreTerms t;
  t.contacts = input.contacts.points;
  if (input.contacts.hasNormals()) {
    t.normals = input.contacts.normals;
    for (auto& n : t.normals) {
      const double len = n.norm();
      n = std::isfinite(len) && len > 1e-9 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    }
  }
  // Free space thinned to at most 512 points by an even stride: every pose scored pays for each
  // point. (Not the points farthest apart: those are the transits far from the tool, and the
  // informative ones are the last centimetres before a touch.)
  std::vector<Eigen::Vector3d> free;
  for (const auto& q : input.freeSpace)
    if (q.allFinite()) free.push_back(q);
  const std::size_t keep = 512;
  t.freeSpaceTotal = static_cast<double>(free.size());
  for (std::size_t i = 0; i < std::min(keep, free.size()); ++i)
    t.freeSpace.push_back(free[i * free.size() / std::min(keep, free.size())]);
  return t;
}

}  // namespace

void Registration::Internals::analyse(const ScoreTerms& terms, const ScoreSettings& s,
                                      std::vector<Eigen::Matrix4d> candidates,
                                      const RegistrationParams& params, RegistrationResult& result) const {
  if (candidates.empty() || candidates.front() != result.transform)
    candidates.insert(candidates.begin(), result.transform);
  result.hypotheses = selectHypotheses(*field, terms, candidates, s, params.maxHypotheses, true);
  const PoseScore best = scorePose(*field, terms, result.transform, s);
  result.cost = best.cost;
  result.noise = noiseOf(best, s);
  result.usedNormals = s.useNormals;
  result.usedFreeSpace = s.useFreeSpace;
  result.freeSpacePoints = s.useFreeSpace ? static_cast<int>(terms.freeSpace.size()) : 0;
  result.unconstrained = unconstrainedDirections(*field, terms, result.transform, s,
                                                 params.unconstrainedRotationDeg,
                                                 params.unconstrainedTranslation);
  result.confident = result.hypotheses.size() == 1 && result.unconstrained.empty();
  if (result.hypotheses.size() > 1 || !result.unconstrained.empty())
    result.message += "; not confident: " + std::to_string(result.hypotheses.size()) +
                      " hypothesis(es) within the noise, " + std::to_string(result.unconstrained.size()) +
                      " unconstrained direction(s)";
}

std::vector<NextTouch> Registration::suggestTouches(const RegistrationInput& input,
                                                    const RegistrationResult& result,
                                                    const RegistrationParams& params,
                                                    const std::vector<std::string>& arrays,
                                                    const SuggestParams& suggest) {
  if (d_->target.points.empty()) throw Error("suggestTouches: no target (setTarget first)");
  d_->prepareField(params);
  const ScoreTerms terms = termsOf(input);
  return ::actuate::suggestTouches(*d_->field, terms, scoreSettings(params, *d_->field, terms), result,
                                   arrays, suggest);
}

Registration::Registration() : d_(std::make_unique<Internals>()) {}
Registration::~Registration() = default;

int Registration::targetFeatureComputations() const { return d_->featureComputations; }

void Registration::setSampleObserver(std::function<void(const SacDraw&)> observer) {
  d_->observer = std::move(observer);
}

void Registration::setTarget(const PointCloud& target) {
  checkCloud(target, "the target cloud");
  d_->target = target;
  d_->targetFull = toPcl(target);
  d_->targetNormals = target.hasNormals();
  d_->featureKey.reset();
  d_->field.reset();
  d_->targetTree.reset(new pcl::KdTreeFLANN<pcl::PointNormal>);
  d_->targetTree->setInputCloud(d_->targetFull);
  d_->icpTree.reset(new SearchTree);
  d_->icpTree->setInputCloud(d_->targetFull);
}

void Registration::Internals::prepareFeatures(const RegistrationParams& params) {
  const std::array<double, 3> key{params.normalRadius, params.featureRadius, params.modelVoxel};
  if (featureKey && *featureKey == key) return;
  Cloud::Ptr thin(new Cloud);
  if (params.modelVoxel > 0) {
    pcl::VoxelGrid<pcl::PointNormal> grid;
    grid.setInputCloud(targetFull);
    const float v = static_cast<float>(params.modelVoxel);
    grid.setLeafSize(v, v, v);
    grid.filter(*thin);
  } else {
    *thin = *targetFull;
  }
  // Averaged face normals lose length in the voxel grid and blur across edges; re-estimate them
  // on the thin cloud at the radius C's normals use, keeping the faces' sign.
  if (!target.hasNormals() || params.modelVoxel > 0) {
    const Cloud faces = *thin;
    estimateNormals(thin, params.normalRadius, target.hasNormals() ? &faces : nullptr);
  }
  targetThin = thin;
  targetFeatures = computeFpfh(thin, params.featureRadius);
  featureTree.reset(new pcl::KdTreeFLANN<pcl::FPFHSignature33>);
  featureTree->setInputCloud(targetFeatures);
  featureKey = key;
  ++featureComputations;
}

double Registration::Internals::error(const std::vector<Eigen::Vector3d>& source,
                                      const std::vector<std::size_t>& order,
                                      const Eigen::Matrix4d& t, double threshold,
                                      double bound) const {
  const double inv = 1.0 / (threshold * threshold);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  double sum = 0;
  for (std::size_t i : order) {
    if (targetTree->nearestKSearch(toPoint(transformed(t, source[i])), 1, idx, d2) < 1) {
      sum += 1.0;
    } else {
      sum += std::min(1.0, d2[0] * inv);
    }
    if (sum >= bound) break;
  }
  return sum;
}

// SAC-IA (Rusu et al. 2009) as PCL's SampleConsensusInitialAlignment does it: draw sacSamples
// C points at least minSampleDistance apart, match each to one of its correspondenceRandomness
// nearest model features at random, fit the rigid motion, keep it if its error is lower. What
// differs, and why: each C point's nearest model features are looked up once, not once per draw
// (a 33-dimensional search); scoring a hypothesis stops once it cannot be kept (errors only
// grow as points are added); the several best distinct hypotheses are kept, not one (for ICP to
// choose from); the draws come from our seeded generator, not from the process-wide
// std::rand(); and draws may be pre-rejected (sacPrerejection) or skipped by the upright prior
// (maxTiltDeg).
std::vector<Hypothesis> Registration::Internals::sampleConsensus(
    const PointCloud& source, Cloud::Ptr src, const RegistrationParams& params,
    RegistrationResult& result, const std::function<void(double)>& report) const {
  const std::size_t n = source.size();
  std::vector<bool> hasNormal;
  estimateNormals(src, params.normalRadius, nullptr, &hasNormal);
  // Points without a normal (too few neighbours for a plane) have no FPFH: they are never drawn,
  // and they are left out of their neighbours' features too (a zero normal is no direction).
  // They still count in the error that ranks hypotheses, and in ICP.
  std::vector<std::size_t> drawable;
  Cloud::Ptr withNormals(new Cloud);
  for (std::size_t i = 0; i < n; ++i)
    if (hasNormal[i]) {
      drawable.push_back(i);
      withNormals->push_back((*src)[i]);
    }
  result.sacPointsWithoutNormal = static_cast<int>(n - drawable.size());
  if (drawable.size() < 3)
    throw Error("SAC-IA: only " + std::to_string(drawable.size()) + " of the " + std::to_string(n) +
                " source points have a normal (at least 3 points within the normal radius, " +
                millimetres(params.normalRadius) +
                "), and 3 are needed to draw from: the event cloud is too sparse for its features");
  const int samples = std::clamp(params.sacSamples, 3, static_cast<int>(drawable.size()));
  Features::Ptr srcFeatures = computeFpfh(withNormals, params.featureRadius);
  const int k = std::max(1, std::min<int>(params.correspondenceRandomness,
                                          static_cast<int>(targetThin->size())));
  std::vector<std::vector<int>> similar(n);
  std::vector<float> featureDistances;
  for (std::size_t j = 0; j < drawable.size(); ++j)
    featureTree->nearestKSearch((*srcFeatures)[j], k, similar[drawable[j]], featureDistances);
  report(0.2);

  Random rng(params.seed);
  // Points are scored in a shuffled order, so that an early stop has seen a fair sample of C.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.index(i)]);
  // Distinctness of two hypotheses: the mean displacement of (up to 64 of) C's points.
  std::vector<Eigen::Vector3d> probe;
  for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 64)) probe.push_back(source.points[i]);
  auto displacement = [&](const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
    double sum = 0;
    for (const auto& p : probe) sum += (transformed(a, p) - transformed(b, p)).norm();
    return sum / static_cast<double>(probe.size());
  };

  const double threshold = params.sacMaxCorrespondence;
  const std::size_t keep = static_cast<std::size_t>(std::max(1, params.sacCandidates));
  std::vector<Hypothesis> kept;
  std::vector<std::size_t> drawn;
  Eigen::Matrix3Xd from(3, samples), to(3, samples);
  const std::size_t m = drawable.size();
  for (int iteration = 0; iteration < params.sacIterations; ++iteration) {
    if (iteration % 200 == 0) report(0.2 + 0.5 * iteration / params.sacIterations);
    // Samples at least minDistance apart; as in PCL, the distance halves when 3 m draws in a
    // row find no valid sample (a small C), for this draw only.
    double minDistance = params.minSampleDistance;
    drawn.clear();
    std::size_t misses = 0;
    while (static_cast<int>(drawn.size()) < samples) {
      const std::size_t c = drawable[rng.index(m)];
      bool ok = true;
      for (std::size_t j : drawn)
        if (j == c || (source.points[j] - source.points[c]).norm() < minDistance) ok = false;
      if (ok) {
        drawn.push_back(c);
        misses = 0;
      } else if (++misses >= 3 * m) {
        minDistance *= 0.5;
        misses = 0;
      }
    }
    for (int j = 0; j < samples; ++j) {
      const std::size_t c = drawn[static_cast<std::size_t>(j)];
      const std::vector<int>& options = similar[c];
      const auto& q = (*targetThin)[static_cast<std::size_t>(options[rng.index(options.size())])];
      from.col(j) = source.points[c];
      to.col(j) = q.getVector3fMap().cast<double>();
    }
    // Tells the observer (if any) how the draw ended.
    auto observed = [&](bool scored) {
      if (observer) observer(SacDraw{drawn, from, to, scored});
    };
    // Samples on a line (or matched onto one) leave the rotation about it to rounding.
    if (nearlyCollinear(from) || nearlyCollinear(to)) {
      ++result.sacCollinear;
      observed(false);
      continue;
    }
    if (params.sacPrerejection) {
      bool consistent = true;
      for (int a = 0; a < samples && consistent; ++a)
        for (int b = a + 1; b < samples && consistent; ++b)
          consistent = std::abs((from.col(a) - from.col(b)).norm() - (to.col(a) - to.col(b)).norm()) <=
                       2.0 * threshold;
      if (!consistent) {
        observed(false);
        continue;
      }
    }
    Hypothesis h;
    h.transform = Eigen::umeyama(from, to, false);
    if (!h.transform.allFinite() ||
        (params.maxTiltDeg > 0 && tiltDeg(h.transform) > params.maxTiltDeg)) {
      observed(false);
      continue;
    }
    ++result.sacHypotheses;
    observed(true);
    const double bound = kept.size() < keep ? std::numeric_limits<double>::infinity() : kept.back().error;
    h.error = error(source.points, order, h.transform, threshold, bound);
    if (h.error >= bound) continue;
    // A kept hypothesis in the same place that is at least as good wins; the ones this one
    // beats in its place go.
    const double separation = threshold;
    bool dominated = false;
    for (const auto& other : kept)
      if (other.error <= h.error && displacement(other.transform, h.transform) < separation) dominated = true;
    if (dominated) continue;
    kept.erase(std::remove_if(kept.begin(), kept.end(),
                              [&](const Hypothesis& other) {
                                return displacement(other.transform, h.transform) < separation;
                              }),
               kept.end());
    kept.insert(std::upper_bound(kept.begin(), kept.end(), h,
                                 [](const Hypothesis& a, const Hypothesis& b) { return a.error < b.error; }),
                h);
    if (kept.size() > keep) kept.pop_back();
  }
  result.sacIterations = params.sacIterations;
  report(0.7);
  return kept;
}

Refined Registration::Internals::refine(Cloud::Ptr src, const Eigen::Matrix4d& start,
                                        const RegistrationParams& params) const {
  std::vector<double> stages;
  for (double distance : params.icpSchedule)
    if (distance > params.icpMaxCorrespondence) stages.push_back(distance);
  std::sort(stages.rbegin(), stages.rend());
  stages.push_back(params.icpMaxCorrespondence);

  CountingIcp icp;
  icp.setInputSource(src);
  icp.setInputTarget(targetFull);
  icp.setSearchMethodTarget(icpTree, true);  // built once in setTarget()
  // PCL's ICP default (point to point, by SVD) for the final stage.
  const auto pointToPoint = std::make_shared<
      pcl::registration::TransformationEstimationSVD<pcl::PointNormal, pcl::PointNormal, float>>();
  icp.setMaximumIterations(params.icpIterations);
  icp.setTransformationEpsilon(params.icpTransformationEpsilon);
  icp.setEuclideanFitnessEpsilon(params.icpFitnessEpsilon);
  Refined r;
  r.transform = start;
  Cloud aligned;
  using Criteria = pcl::registration::DefaultConvergenceCriteria<float>;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const double distance = stages[i];
    const bool last = i + 1 == stages.size();
    if (params.icpPointToPlane && targetNormals && !last)
      icp.setTransformationEstimation(std::make_shared<PointToPlaneStep>());
    else
      icp.setTransformationEstimation(pointToPoint);
    icp.setMaxCorrespondenceDistance(distance);
    icp.align(aligned, r.transform.cast<float>());
    r.iterations += icp.iterations();
    // hasConverged() is true at the iteration cap too: the criteria's state tells why it stopped.
    const auto state = icp.getConvergeCriteria()->getConvergenceState();
    r.capHit = state == Criteria::CONVERGENCE_CRITERIA_ITERATIONS;
    r.converged = state == Criteria::CONVERGENCE_CRITERIA_TRANSFORM ||
                  state == Criteria::CONVERGENCE_CRITERIA_ABS_MSE ||
                  state == Criteria::CONVERGENCE_CRITERIA_REL_MSE ||
                  (r.capHit && icp.lastChangeWithinEpsilon());
    // A stage without enough correspondences leaves the estimate as the stages before left it.
    r.noCorrespondences = state == Criteria::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES;
    if (!r.noCorrespondences) r.transform = icp.getFinalTransformation().cast<double>();
  }
  r.transform = rigid(r.transform);
  return r;
}

RegistrationResult Registration::align(const PointCloud& source, const RegistrationParams& params,
                                       const Eigen::Matrix4d* seed,
                                       const std::function<bool(double)>& progress) {
  return align(RegistrationInput{source, {}, {}}, params, seed, progress);
}

RegistrationResult Registration::align(const RegistrationInput& input, const RegistrationParams& params,
                                       const Eigen::Matrix4d* seed,
                                       const std::function<bool(double)>& progress) {
  const PointCloud& source = input.contacts;
  const auto t0 = std::chrono::steady_clock::now();
  if (!d_->targetFull) throw Error("registration has no target cloud");
  checkCloud(source, "the source cloud");
  if (!(params.icpMaxCorrespondence > 0)) throw Error("ICP max correspondence distance must be positive");
  for (double distance : params.icpSchedule)
    if (!std::isfinite(distance)) throw Error("the ICP schedule has a non-finite distance");
  if (params.icpIterations < 1) throw Error("ICP iterations must be at least 1");
  auto report = [&](double f) {
    if (progress && !progress(f)) throw Error("cancelled");
  };
  RegistrationResult result;
  Cloud::Ptr src = toPcl(source);
  // SAC-IA's error also ranks ICP's results (a distance is needed even when SAC-IA is skipped).
  const double threshold = params.sacMaxCorrespondence > 0 ? params.sacMaxCorrespondence : 0.02;
  std::vector<std::size_t> all(source.size());
  std::iota(all.begin(), all.end(), 0);
  const double unbounded = std::numeric_limits<double>::infinity();

  // One scorer for every method: the target's distance field.
  result.fieldSeconds = d_->prepareField(params);
  const ScoreTerms terms = termsOf(input);
  const ScoreSettings settings = scoreSettings(params, *d_->field, terms);
  std::vector<Eigen::Matrix4d> tried;  // every candidate's result, for the hypotheses

  Refined best;
  // SAC-IA's and 4PCS's candidates each through ICP; the lowest SAC-IA error after ICP wins.
  auto refineCandidates = [&](const std::vector<Eigen::Matrix4d>& starts, double from, double span) {
    double bestError = unbounded;
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const Refined r = d_->refine(src, starts[i], params);
      tried.push_back(r.transform);
      const double e = d_->error(source.points, all, r.transform, threshold, unbounded);
      if (i == 0 || e < bestError) {
        bestError = e;
        best = r;
        result.initial = starts[i];
      }
      report(from + span * double(i + 1) / starts.size());
    }
    result.candidates = static_cast<int>(starts.size());
  };
  if (!seed && params.method == RegistrationParams::Method::Global) {
    GlobalSearchStats stats;
    const auto poses = globalSearch(*d_->field, terms, params, settings, params.globalCandidates, &stats,
                                    [&](double f) { return !progress || progress(0.05 + 0.6 * f); });
    if (poses.empty()) throw Error("the global search found no pose");
    // Each pose as the field refined it and after ICP; the lowest objective wins (ICP ignores
    // normals and free space, so it may slide a right pose into a wrong one).
    double bestObjective = unbounded;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const Refined r = d_->refine(src, poses[i], params);
      for (const Eigen::Matrix4d& t : {r.transform, poses[i]}) {
        const double o = scorePose(*d_->field, terms, t, settings).objective;
        tried.push_back(t);
        if (o < bestObjective) {
          bestObjective = o;
          best = r;
          best.transform = t;
          result.initial = poses[i];
        }
      }
      report(0.65 + 0.3 * double(i + 1) / poses.size());
    }
    result.candidates = static_cast<int>(poses.size());
    result.initialFrom = "global search";
    result.message = "global search (" + std::to_string(stats.rotations) + " rotations x " +
                     std::to_string(stats.translations) + " translations, " +
                     std::to_string(result.candidates) + " candidates through ICP; " +
                     (settings.useNormals ? "normals" : "no normals") + ", " +
                     (settings.useFreeSpace ? "free space" : "no free space") +
                     (input.freeSpace.empty() ? " (none given)" : "") + ")";
  } else if (seed || params.method == RegistrationParams::Method::Icp) {
    if (seed && !seed->allFinite()) throw Error("the seed transform is not finite");
    result.initial = seed ? *seed : Eigen::Matrix4d::Identity();
    result.message = seed ? "ICP from the given seed" : "ICP from the identity";
    report(0.1);
    // Starts: the initial transform, then (seedSpreadDeg > 0) it turned both ways about each
    // axis through C's centroid as the initial transform places it.
    std::vector<Eigen::Matrix4d> starts{result.initial};
    if (params.seedSpreadDeg > 0) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& p : source.points) centre += p;
      centre = transformed(result.initial, centre / static_cast<double>(source.size()));
      for (int axis = 0; axis < 3; ++axis)
        for (double sign : {1.0, -1.0}) {
          Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
          const Eigen::Matrix3d r =
              Eigen::AngleAxisd(sign * params.seedSpreadDeg * M_PI / 180.0, Eigen::Vector3d::Unit(axis))
                  .toRotationMatrix();
          turn.topLeftCorner<3, 3>() = r;
          turn.topRightCorner<3, 1>() = centre - r * centre;
          starts.push_back(turn * result.initial);
        }
    }
    double bestError = unbounded;
    bool anyWithinLimits = false;
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const Refined r = d_->refine(src, starts[i], params);
      tried.push_back(r.transform);
      const bool within = !seed || withinLimits(r.transform, *seed, params);
      const double e = d_->error(source.points, all, r.transform, threshold, unbounded);
      // A result within the correction limits beats any beyond them; then the lower error.
      if (i == 0 || (within && !anyWithinLimits) || (within == anyWithinLimits && e < bestError)) {
        best = r;
        bestError = e;
        anyWithinLimits = anyWithinLimits || within;
      }
      report(0.1 + 0.85 * double(i + 1) / starts.size());
    }
    result.candidates = static_cast<int>(starts.size());
    result.initialFrom = seed ? "seed" : "identity";
  } else if (params.method == RegistrationParams::Method::FpcsIcp) {
    FpcsParams fp;
    fp.seed = params.seed;
    const auto found = fpcsCandidates(source, d_->target, fp,
                                      [&](double f) { return !progress || progress(0.05 + 0.6 * f); });
    if (found.empty()) throw Error("4PCS found no congruent set of 4 points between the event cloud and the model");
    const std::size_t keep = std::min<std::size_t>(found.size(), static_cast<std::size_t>(std::max(1, params.sacCandidates)));
    std::vector<Eigen::Matrix4d> starts;
    for (std::size_t i = 0; i < keep; ++i) starts.push_back(found[i].transform);
    refineCandidates(starts, 0.65, 0.3);
    result.initialFrom = "fpcs";
    result.message = "4PCS then ICP (" + std::to_string(result.candidates) + " candidates)";
  } else {
    if (!(params.featureRadius > params.normalRadius))
      throw Error("the feature radius must exceed the normal radius");
    if (params.sacIterations < 1) throw Error("SAC-IA iterations must be at least 1");
    if (!(params.sacMaxCorrespondence > 0))
      throw Error("the SAC-IA max correspondence distance must be positive");
    d_->prepareFeatures(params);
    report(0.1);
    const std::vector<Hypothesis> hypotheses = d_->sampleConsensus(source, src, params, result, report);
    if (hypotheses.empty())
      throw Error("SAC-IA found no hypothesis in " + std::to_string(params.sacIterations) + " draws (" +
                  std::to_string(result.sacCollinear) +
                  " on a line; the rest failed pre-rejection or the upright prior: is it too strict?)");
    std::vector<Eigen::Matrix4d> starts;
    for (const auto& h : hypotheses) starts.push_back(h.transform);
    refineCandidates(starts, 0.7, 0.25);
    result.initialFrom = "sac-ia";
    result.message = "SAC-IA then ICP (" + std::to_string(result.candidates) + " candidates)";
  }
  // Point pairs as constraints of a seeded refinement. PCL's ICP has no term for them, so they
  // enter a final refinement over the score (the contacts' distances, normals and free space)
  // plus the pairs' term (PairTerm): Gauss-Newton on the field, then the pattern search on that
  // sum. It starts from ICP's result and from the seed, and the lower sum wins: ICP may have
  // slid along a direction the contacts leave free, and the seed is where the pairs put it.
  const bool constrained = seed && !input.pairs.empty();
  if (constrained) {
    if (!(params.pairSigma > 0) || !std::isfinite(params.pairSigma))
      throw Error("the point pairs' sigma must be positive");
    if (!(params.pairTolerance > 0) || !std::isfinite(params.pairTolerance))
      throw Error("the point pairs' tolerance must be positive");
    for (std::size_t i = 0; i < input.pairs.size(); ++i)
      if (!input.pairs[i].source.allFinite() || !input.pairs[i].target.allFinite())
        throw Error("point pair " + std::to_string(i + 1) + " has a non-finite coordinate");
    const PairTerm pairTerm{input.pairs, params.pairSigma};
    double bestTotal = unbounded;
    Eigen::Matrix4d chosen = best.transform;
    for (const Eigen::Matrix4d& start : {best.transform, *seed}) {
      Eigen::Matrix4d t = refineOnField(*d_->field, terms, start, settings, settings.truncation, 20, &pairTerm);
      t = rigid(polishOnScore(*d_->field, terms, t, settings, &pairTerm));
      const double total = scorePose(*d_->field, terms, t, settings).objective +
                           pairObjective(pairTerm, t, settings, terms.contacts.size());
      tried.push_back(t);
      if (total < bestTotal) {
        bestTotal = total;
        chosen = t;
      }
    }
    best.transform = chosen;
    result.message += "; refined with " + std::to_string(input.pairs.size()) +
                      " point pair(s) as constraints (sigma " + millimetres(params.pairSigma) + ")";
  }
  // The transform returned is the one that was ranked: all the stages' work, also when the
  // final stage did not converge or found no correspondences.
  result.icpIterations = best.iterations;
  result.converged = best.converged;
  result.iterationCapHit = best.capHit;
  result.icpNoCorrespondences = best.noCorrespondences;
  result.transform = best.transform;
  if (best.noCorrespondences)
    result.message += "; the final ICP stage found too few correspondences within " +
                      millimetres(params.icpMaxCorrespondence) + ": the earlier stages' transform is kept";
  else if (!best.converged)
    result.message += "; ICP did not converge: the final stage stopped at the iteration cap (" +
                      std::to_string(params.icpIterations) + ")";
  report(0.95);

  if (seed && !withinLimits(result.transform, *seed, params)) {
    const double dt = translationError(result.transform, *seed);
    const double dr = rotationErrorDeg(result.transform, *seed);
    result.correctionRefused = true;
    result.message += "; ICP's correction (" + std::to_string(dt * 1000) + " mm, " +
                      std::to_string(dr) + " deg) exceeds the limits: the seed is kept";
    result.transform = *seed;
  }
  auto residualsOf = [&](const Eigen::Matrix4d& t) {
    std::vector<double> r;
    for (const auto& p : input.pairs) r.push_back((transformed(t, p.source) - p.target).norm());
    return r;
  };
  // A refinement may not leave a pair farther off than the tolerance or twice its residual at
  // the seed, whichever is larger: the pair then disagrees with the contacts, and the user's
  // placement is kept rather than silently overruled.
  if (constrained && !result.correctionRefused) {
    const std::vector<double> atSeed = residualsOf(*seed), after = residualsOf(result.transform);
    std::string moved;
    for (std::size_t i = 0; i < after.size(); ++i)
      if (after[i] > std::max(params.pairTolerance, 2.0 * atSeed[i]))
        moved += std::string(moved.empty() ? "" : ", ") + "pair " + std::to_string(i + 1) + " from " +
                 millimetres(atSeed[i]) + " at the seed to " + millimetres(after[i]);
    if (!moved.empty()) {
      result.pairsRefused = true;
      result.message += "; the refinement moved " + moved + " (more than " +
                        millimetres(params.pairTolerance) +
                        " or twice the residual at the seed): the pairs disagree with the "
                        "contacts, the seed is kept";
      result.transform = *seed;
    }
  }
  if (!input.pairs.empty()) result.pairResiduals = residualsOf(result.transform);

  d_->measure(source, result.transform, params.inlierDistance, result);
  result.sacError = d_->error(source.points, all, result.transform, threshold, unbounded);
  report(0.97);
  d_->analyse(terms, settings, tried, params, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report(1.0);
  return result;
}

void Registration::Internals::measure(const PointCloud& source, const Eigen::Matrix4d& t,
                                      double inlierDistance, RegistrationResult& result) const {
  double sum = 0, inlierSum = 0;
  int inliers = 0;
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  for (const auto& p : source.points) {
    if (targetTree->nearestKSearch(toPoint(transformed(t, p)), 1, idx, d2) < 1) continue;
    sum += d2[0];
    if (std::sqrt(d2[0]) <= inlierDistance) {
      inlierSum += d2[0];
      ++inliers;
    }
  }
  result.fitness = sum / source.size();
  result.inlierFraction = double(inliers) / source.size();
  result.inlierRmse = inliers ? std::sqrt(inlierSum / inliers) : 0.0;
}

RegistrationResult Registration::score(const PointCloud& source, const Eigen::Matrix4d& transform,
                                       const RegistrationParams& params) {
  return score(RegistrationInput{source, {}, {}}, transform, params);
}

RegistrationResult Registration::score(const RegistrationInput& input, const Eigen::Matrix4d& transform,
                                       const RegistrationParams& params) {
  const PointCloud& source = input.contacts;
  const auto t0 = std::chrono::steady_clock::now();
  if (!d_->targetFull) throw Error("registration has no target cloud");
  checkCloud(source, "the source cloud");
  if (!transform.allFinite()) throw Error("the transform to score is not finite");
  RegistrationResult result;
  result.transform = transform;
  result.initial = transform;
  d_->measure(source, transform, params.inlierDistance, result);
  result.message = "the transform was scored as given (no SAC-IA, no ICP)";
  result.initialFrom = "stored";
  result.fieldSeconds = d_->prepareField(params);
  const ScoreTerms terms = termsOf(input);
  d_->analyse(terms, scoreSettings(params, *d_->field, terms), {}, params, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
