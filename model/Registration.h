#pragma once
// Registration of the event cloud C (robot frame) onto the model cloud P (model frame): SAC-IA
// with FPFH features, then ICP (the paper's method), or ICP alone from a manual seed. The result
// maps robot-frame points into the model frame. PCL stays inside Registration.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "Mesh.h"

namespace actuate {

struct RegistrationParams {
  enum class Method { SacIaIcp, Icp };
  Method method = Method::SacIaIcp;
  // Features (SAC-IA). Radii suit hand-held tools (10-30 cm) and the sparse event cloud.
  double normalRadius = 0.025;       // m, normals of C (P keeps its face normals)
  double featureRadius = 0.05;       // m, FPFH support; must exceed normalRadius
  double modelVoxel = 0.005;         // m, P is thinned to this for features; 0: not thinned
  double minSampleDistance = 0.02;   // m, between the samples SAC-IA draws from C
  double sacMaxCorrespondence = 0.02;// m, SAC-IA's error threshold
  int sacIterations = 3000;
  int sacSamples = 3;
  int correspondenceRandomness = 5;  // nearest features one correspondence is drawn from
  // ICP
  double icpMaxCorrespondence = 0.02;  // m
  int icpIterations = 100;
  double icpTransformationEpsilon = 1e-9;
  double icpFitnessEpsilon = 1e-10;
  // A manual seed may restrict ICP to small corrections (<= 0: no limit). A larger correction
  // is refused: the result is the seed, flagged.
  double maxCorrectionTranslation = 0.0;  // m
  double maxCorrectionRotationDeg = 0.0;
  // Inliers for the report: C points within this distance of P after alignment.
  double inlierDistance = 0.01;  // m
  std::uint64_t seed = 1;        // SAC-IA's random draws: same seed, same result
};

std::string toString(RegistrationParams::Method m);  // "sac-ia+icp" or "icp"
RegistrationParams::Method methodFromString(const std::string& s);  // throws Error

struct RegistrationResult {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // source -> target frame
  Eigen::Matrix4d initial = Eigen::Matrix4d::Identity();    // SAC-IA's result or the seed
  double fitness = 0;         // mean squared distance of every source point to P (m^2)
  double inlierRmse = 0;      // RMS distance of inliers (m)
  double inlierFraction = 0;  // share of source points within inlierDistance
  int sacIterations = 0;
  int icpIterations = 0;
  bool converged = false;     // ICP converged
  bool correctionRefused = false;
  double seconds = 0;
  std::string message;        // what happened, for the user
};

// Registration against one target, whose normals, thinning, features and search tree are
// computed once per parameter set and reused across align() calls.
class Registration {
 public:
  Registration();
  ~Registration();
  Registration(const Registration&) = delete;
  Registration& operator=(const Registration&) = delete;

  // Throws Error when the target has fewer than 3 points or a non-finite point.
  void setTarget(const PointCloud& target);
  // Aligns `source` onto the target. With `seed` (an initial transform) SAC-IA is skipped and ICP
  // starts from it. progress(fraction) may return false to cancel: Error("cancelled").
  RegistrationResult align(const PointCloud& source, const RegistrationParams& params,
                           const Eigen::Matrix4d* seed = nullptr,
                           const std::function<bool(double)>& progress = {});
  // How often the target's features were computed (to check the cache).
  int targetFeatureComputations() const;

 private:
  struct Internals;
  std::unique_ptr<Internals> d_;
};

// A point of the source cloud and the matching point of the target.
struct PointPair {
  Eigen::Vector3d source, target;
};

struct PairFit {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  std::vector<double> residuals;  // |T * source - target| per pair, m
  double rmse = 0;
};

// Rigid fit (Umeyama, no scale) mapping the sources onto the targets. Throws Error with a clear
// message for fewer than three pairs, coincident points, or collinear points.
PairFit fitRigidFromPairs(const std::vector<PointPair>& pairs);

// Rotation angle (degrees) and translation distance (m) between two rigid transforms.
double rotationErrorDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b);
double translationError(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b);

}  // namespace actuate
