#pragma once
// Registration of the event cloud C (robot frame) onto the model cloud P (model frame): SAC-IA
// with FPFH features, then ICP (the paper's method), a global search over every pose scored on
// the model's distance field (contacts, contact normals, free space), or ICP alone from a manual
// seed. Every method returns its distinct hypotheses within the noise and the directions the
// contacts leave unconstrained. The result maps robot-frame points into the model frame. PCL
// stays inside Registration.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "Mesh.h"

namespace actuate {

struct NextTouch;
struct SuggestParams;

struct RegistrationParams {
  enum class Method { SacIaIcp, Icp, Global, FpcsIcp };
  Method method = Method::SacIaIcp;
  // --- Global search (method Global; docs/registration.md) ---
  // Rotations of the coarse SO(3) set (super-Fibonacci); each is tried at translations on a grid
  // of globalTranslationStep over the model's extent, the best poses are refined on the
  // distance field and the globalCandidates best distinct ones go through ICP.
  int globalRotations = 4608;
  double globalTranslationStep = 0.03;  // m
  int globalCandidates = 8;
  double fieldVoxel = 0.003;  // m, the distance field's voxel (cached per model and voxel)
  // Terms of the score beyond the contacts' distances, each separately switchable. Normals:
  // each contact's normal (the array's -z at the touch) against the model's normal there,
  // weight * (1 - cos, capped at 0.3) in units of the truncation distance squared. Free space:
  // the array positions on the way to a touch lie outside the object; a pose that puts one
  // inside pays weight * depth^2 (truncated), each point weighing as much as a contact. Both
  // need a model with normals (free space: oriented ones).
  bool useNormals = true;
  bool useFreeSpace = true;
  double normalWeight = 0.3;
  double freeSpaceWeight = 1.0;
  // --- Hypotheses and unconstrained directions (every method) ---
  // A direction is reported as unconstrained when the pose can move along it by more than
  // this without the score rising above the noise: the accuracy a registration must reach.
  double unconstrainedRotationDeg = 5.0;
  double unconstrainedTranslation = 0.01;  // m
  int maxHypotheses = 8;
  // Features (SAC-IA). Radii suit hand-held tools (10-30 cm) and the sparse event cloud.
  double normalRadius = 0.025;       // m, normals of C (P keeps its face normals)
  double featureRadius = 0.05;       // m, FPFH support; must exceed normalRadius
  double modelVoxel = 0.005;         // m, P is thinned to this for features; 0: not thinned
  // m, between the samples SAC-IA draws from C. As in PCL, a draw that finds no point this far
  // from the samples it has in 3 n tries (n drawable points) halves it; each draw starts again
  // from this distance. Samples (or their matches) that lie (nearly) on a line are skipped (the
  // rotation about that line is undetermined), as are C points with too few neighbours within
  // normalRadius for a normal (docs/registration.md).
  double minSampleDistance = 0.02;
  // m: a C point farther than this from P costs a hypothesis as much as any outlier (the error
  // is the squared distance over its square, truncated at 1, summed over C).
  double sacMaxCorrespondence = 0.02;
  int sacIterations = 1500;  // on the simulated tools 1000 to 3000 give the same results
  int sacSamples = 3;
  int correspondenceRandomness = 5;  // nearest features one correspondence is drawn from
  // The best distinct hypotheses (C points moved by more than sacMaxCorrespondence on average
  // between any two) each go through ICP, and the one with the lowest SAC-IA error after ICP
  // wins: SAC-IA's own best is often a near-miss that another hypothesis's basin beats.
  int sacCandidates = 5;
  // Skip hypotheses whose sample pairs disagree in length by more than 2 sacMaxCorrespondence
  // (no rigid motion brings all samples within sacMaxCorrespondence of their matches), as
  // SampleConsensusPrerejective does; most draws fail this, and scoring them is the slow part.
  bool sacPrerejection = true;
  // Upright prior (<= 0: off): when both frames have +z up and the tool stands as its model
  // does, hypotheses tilting the model's z axis by more than this from the robot's are skipped.
  // Off by default: a user's model may come in any orientation. On, it rules out upside-down
  // matches of tools that look alike both ways up, and SAC-IA scores fewer hypotheses.
  double maxTiltDeg = 0.0;
  // ICP, coarse to fine: one stage per distance of icpSchedule greater than
  // icpMaxCorrespondence, then the final stage at icpMaxCorrespondence. The wide stages pull a
  // seed that is centimetres off into the basin of the fine one (a 2 cm threshold alone leaves
  // a 3 cm offset with too few correspondences).
  std::vector<double> icpSchedule = {0.05, 0.02};  // m
  double icpMaxCorrespondence = 0.01;  // m
  int icpIterations = 30;              // per stage
  // The wide stages minimise distances along P's normals (P needs normals; otherwise all
  // stages are point to point): C's points slide along P's faces instead of catching on P's
  // samples, so ICP comes in from farther. The final stage is always point to point, which
  // settles without bias: point-to-plane with nearest-point pairs stops short near edges (by
  // 0.7 deg on a noiseless box) and lets a cylinder's roll creep.
  bool icpPointToPlane = true;
  double icpTransformationEpsilon = 1e-9;
  double icpFitnessEpsilon = 1e-10;
  // From a seed (or the identity), ICP also starts from it turned by +- this about each axis
  // through C's centroid (7 starts; <= 0: the seed alone), and the lowest SAC-IA error wins.
  // A seed's error is mostly a rotation, and ICP from it alone often stops in the wrong basin.
  double seedSpreadDeg = 10.0;
  // A manual seed may restrict ICP to small corrections (<= 0: no limit). A larger correction
  // is refused: the result is the seed, flagged.
  double maxCorrectionTranslation = 0.0;  // m
  double maxCorrectionRotationDeg = 0.0;
  // Pairs as constraints of a seeded refinement (RegistrationInput::pairs): each pair's residual
  // counts as (residual / pairSigma)^2 against the contacts' cost, in units of the truncation
  // distance (inlierDistance) squared per contact (PairTerm in model/PoseAnalysis.h), and the
  // result may leave no pair more than max(pairTolerance, 2 x its residual at the seed) off.
  double pairSigma = 0.003;      // m
  double pairTolerance = 0.005;  // m
  // Inliers for the report: C points within this distance of P after alignment.
  double inlierDistance = 0.01;  // m
  std::uint64_t seed = 1;        // SAC-IA's random draws: same seed, same result
};

// "sac-ia+icp", "icp", "global" or "fpcs+icp"
std::string toString(RegistrationParams::Method m);
RegistrationParams::Method methodFromString(const std::string& s);  // throws Error

// A distinct pose whose score is within the noise of the best (best first).
struct PoseHypothesis {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  double cost = 0;            // mean truncated squared point-to-surface distance of C (m^2)
  double inlierFraction = 0;  // share of C within inlierDistance of the surface
  double normalCost = 0;      // mean (1 - cos) between contact and model normals (0 if unused)
  double freeSpaceCost = 0;   // mean truncated squared depth of free-space points (m^2)
  double objective = 0;       // what ranks hypotheses: cost plus the weighted terms (m^2)
};

// A motion the contacts do not pin down, in the model frame: a rotation about `axis` through
// `point`, or a translation along `axis`. `range` is how far (degrees or metres) the pose moves
// along it, either way, before the score rises above the noise; empty when it never does
// within the search (a full turn, or the model's extent).
struct UnconstrainedDirection {
  enum class Type { Rotation, Translation };
  Type type = Type::Translation;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::optional<double> range;
};

struct RegistrationResult {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // source -> target frame
  Eigen::Matrix4d initial = Eigen::Matrix4d::Identity();    // SAC-IA's result or the seed
  double fitness = 0;         // mean squared distance of every source point to P (m^2)
  double inlierRmse = 0;      // RMS distance of inliers (m)
  double inlierFraction = 0;  // share of source points within inlierDistance
  int sacIterations = 0;
  int sacHypotheses = 0;      // draws that passed pre-rejection and the upright prior and were scored
  int candidates = 0;         // hypotheses refined by ICP
  double sacError = 0;        // SAC-IA's error of the result (see sacMaxCorrespondence)
  int sacCollinear = 0;       // draws skipped: the samples or their matches (nearly) on a line
  int sacPointsWithoutNormal = 0;  // source points with too few neighbours for a normal: never drawn
  int icpIterations = 0;      // over all stages of the winning candidate
  // How the final ICP stage of the winning candidate stopped. converged: its last iteration
  // changed the transform by less than icpTransformationEpsilon, or the mean squared error by
  // less than icpFitnessEpsilon (relative) or 1e-12 m^2 (absolute). iterationCapHit: it ran all
  // icpIterations (both are true when the last allowed iteration also met the epsilon).
  // Neither: it found fewer than 3 correspondences, and the transform is what the stages before
  // it left (icpNoCorrespondences).
  bool converged = false;
  bool iterationCapHit = false;
  bool icpNoCorrespondences = false;
  bool correctionRefused = false;
  double seconds = 0;
  std::string message;        // what happened, for the user
  // With pairs (RegistrationInput::pairs): |T * source - target| per pair under `transform`, and
  // whether the refinement was refused for moving a pair too far (transform is then the seed).
  std::vector<double> pairResiduals;
  bool pairsRefused = false;
  // --- Every method: one scorer (the distance field), so that results compare ---
  double cost = 0;    // of `transform`: mean truncated squared point-to-surface distance, m^2
  double noise = 0;   // objective rise that counts as significant (2 standard errors), m^2
  std::vector<PoseHypothesis> hypotheses;  // best first; hypotheses[0].transform == transform
  std::vector<UnconstrainedDirection> unconstrained;
  bool confident = false;  // one hypothesis and no unconstrained direction
  std::string initialFrom;  // "global search", "sac-ia", "fpcs", "seed", "identity"
  bool usedNormals = false;    // contact normals entered the score
  bool usedFreeSpace = false;  // free-space points entered the score
  int freeSpacePoints = 0;
  double fieldSeconds = 0;  // building the model's distance field (0 when cached)
};

// A point of the source cloud and the matching point of the target.
struct PointPair {
  Eigen::Vector3d source, target;
};

// What a session offers registration beyond the contact points: `contacts.normals` (robot frame,
// the object's outward surface normal at each contact, i.e. the array's -z; a zero vector where
// unknown; empty when none) and points the arrays passed through before touching.

struct RegistrationInput {
  PointCloud contacts;
  std::vector<Eigen::Vector3d> freeSpace;
  // Point pairs the user placed (source: robot frame, target: model frame). A seeded align()
  // (ICP from the pairs' fit or the current transform) keeps them as constraints: a weighted
  // term of the refinement (RegistrationParams::pairSigma), and a refinement that leaves a pair
  // farther off than RegistrationParams::pairTolerance allows is refused (the seed is returned,
  // with a message naming the pair). Unseeded registration ignores them.
  std::vector<PointPair> pairs;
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
  // The same with contact normals and free space (used by the global search and the scorer).
  RegistrationResult align(const RegistrationInput& input, const RegistrationParams& params,
                           const Eigen::Matrix4d* seed = nullptr,
                           const std::function<bool(double)>& progress = {});
  // The figures of `transform` (source -> target) as it is, without moving it: fitness, inlier
  // RMSE and inlier fraction measured as align() measures them, for a transform made by hand or
  // stored in a project. Needs setTarget(); no SAC-IA or ICP figures (they stay 0).
  RegistrationResult score(const PointCloud& source, const Eigen::Matrix4d& transform,
                           const RegistrationParams& params);
  // The same, with normals and free space in the score and its hypothesis and unconstrained
  // directions analysed (a stored transform says what it leaves open, too).
  RegistrationResult score(const RegistrationInput& input, const Eigen::Matrix4d& transform,
                           const RegistrationParams& params);
  // Where to touch next to settle `result` (made from `input` with `params`), touching with one
  // of `arrays` (model/NextTouches.h). Needs setTarget(); uses the cached distance field.
  std::vector<NextTouch> suggestTouches(const RegistrationInput& input, const RegistrationResult& result,
                                        const RegistrationParams& params,
                                        const std::vector<std::string>& arrays,
                                        const SuggestParams& suggest);
  // How often the target's features were computed (to check the cache).
  int targetFeatureComputations() const;

  // One SAC-IA draw, for tests and diagnostics: the source indices drawn, the samples and the
  // target points they were matched to (columns), and whether the draw passed every check
  // and was scored as a hypothesis (counted in sacHypotheses).
  struct SacDraw {
    std::vector<std::size_t> indices;
    Eigen::Matrix3Xd source, target;
    bool scored = false;
  };
  // Called for every draw of the following align() calls (empty: none).
  void setSampleObserver(std::function<void(const SacDraw&)> observer);

 private:
  struct Internals;
  std::unique_ptr<Internals> d_;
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
