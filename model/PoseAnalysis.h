#pragma once
// One scorer for every registration method, on the model's distance field: the contacts'
// truncated squared distances, their normals against the model's and the free-space points'
// depth inside the model. From it: which candidate poses are hypotheses (distinct, and within
// the noise of the best), a Gauss-Newton refinement on the field, and the directions the
// contacts leave unconstrained (the information matrix of the point-to-plane cost, Gelfand et
// al. 2003; Zhang, Kaess and Singh 2016), each profiled on the score for its range.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "DistanceField.h"
#include "Registration.h"

namespace actuate {

// The data a pose is scored on, robot frame.
struct ScoreTerms {
  std::vector<Eigen::Vector3d> contacts;
  std::vector<Eigen::Vector3d> normals;  // outward surface normals; empty, or one per contact (zero: unknown)
  std::vector<Eigen::Vector3d> freeSpace;
  // How many free-space points `freeSpace` stands for (it may be a thinned sample; 0: itself).
  // Each weighs in the objective as much as a contact.
  double freeSpaceTotal = 0;
};

// The free-space term's factor: the points it stands for per contact.
double freeSpaceFactor(const ScoreTerms& terms);

struct ScoreSettings {
  double truncation = 0.01;  // m: a contact farther than this costs truncation^2
  bool useNormals = false;
  bool useFreeSpace = false;
  double normalWeight = 0.3;
  double freeSpaceWeight = 1.0;
  double freeSpaceMargin = 0.002;  // m of depth forgiven (a pad's thickness, FK error)
  double inlierDistance = 0.01;
  // The smallest objective rise that counts (m^2): the field's own resolution, so that a
  // noiseless contact set does not make every interpolation ripple significant.
  double floor = 0;
};

// Settings from the parameters, with each term on only where the data allow it: normals need
// contact normals; free space needs free-space points and a signed field.
ScoreSettings scoreSettings(const RegistrationParams& params, const DistanceField& field,
                            const ScoreTerms& terms);

struct PoseScore {
  double cost = 0;            // mean truncated squared distance of the contacts, m^2
  double normalCost = 0;      // mean (1 - cos) over the inlier contacts with a normal
  double freeSpaceCost = 0;   // mean truncated squared depth of the free-space points, m^2
  // cost + the normal term + freeSpaceWeight * freeSpaceFactor * freeSpaceCost, m^2
  double objective = 0;
  double freeSpaceTerm = 0;   // the last of those
  double inlierFraction = 0;  // contacts within inlierDistance
  std::vector<double> perContact;  // each contact's share of the objective (point + normal term)
};

PoseScore scorePose(const DistanceField& field, const ScoreTerms& terms, const Eigen::Matrix4d& t,
                    const ScoreSettings& s);

// Twice the standard error of the mean per-contact objective (at least s.floor): an objective
// rise smaller than this is within the noise of the contacts' residuals.
double noiseOf(const PoseScore& best, const ScoreSettings& s);
// Whether `other` is within the noise of `best`: the paired per-contact difference of their
// objectives (plus the free-space difference) is below twice its standard error.
bool withinNoise(const PoseScore& best, const PoseScore& other, const ScoreSettings& s);

// RMS displacement of the contacts between two poses.
double displacement(const std::vector<Eigen::Vector3d>& points, const Eigen::Matrix4d& a,
                    const Eigen::Matrix4d& b);

// Ranks the candidates by objective and keeps the distinct ones (moving the contacts apart by
// more than inlierDistance RMS) within the noise of the best, best first, at most `max`.
// With `firstIsChosen` the first candidate is the method's own choice: it stays first, and the
// others are kept when within the noise of it (or better).
std::vector<PoseHypothesis> selectHypotheses(const DistanceField& field, const ScoreTerms& terms,
                                             const std::vector<Eigen::Matrix4d>& candidates,
                                             const ScoreSettings& s, int max, bool firstIsChosen = false);

// Point pairs the user placed (source: robot frame, target: model frame) as a term of the
// objective: each pair adds truncation^2 (|T source - target| / sigma)^2 / (contacts), i.e. a pair
// off by sigma weighs as much as one contact at the truncation distance (the units the normal
// term uses too). Not part of scorePose: hypotheses, noise and unconstrained directions stay
// the contacts' own.
struct PairTerm {
  std::vector<PointPair> pairs;
  double sigma = 0.003;  // m
};

// The pairs' term of `t` (m^2, added to PoseScore::objective); 0 without pairs.
double pairObjective(const PairTerm& pairs, const Eigen::Matrix4d& t, const ScoreSettings& s,
                     std::size_t contacts);

// Gauss-Newton on the field's point-to-plane residuals (and free-space depths), about the
// contacts' centroid, through truncations from `startTruncation` down to s.truncation. With
// `pairs`, their point-to-point residuals enter as rows weighted truncation / sigma.
Eigen::Matrix4d refineOnField(const DistanceField& field, const ScoreTerms& terms, Eigen::Matrix4d t,
                              const ScoreSettings& s, double startTruncation, int iterationsPerStage = 8,
                              const PairTerm* pairs = nullptr);

// A pattern search on the objective itself (turns about the contacts' centroid and slides
// along the axes, halving from 4 deg / 4 mm to 0.05 deg / 0.05 mm): Gauss-Newton minimises
// the plane distances of the inliers, which is not quite the truncated, normal- and
// free-space-weighted objective that ranks the poses. With `pairs`, on the objective plus
// pairObjective.
Eigen::Matrix4d polishOnScore(const DistanceField& field, const ScoreTerms& terms, Eigen::Matrix4d t,
                              const ScoreSettings& s, const PairTerm* pairs = nullptr);

// One touch's row of the information matrix: [scale (p - c) x n; n] for a point p with unit
// normal n about the centre c (model frame). informationMatrix sums its outer products with
// scale = the contacts' RMS radius.
Eigen::Matrix<double, 6, 1> informationRow(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                           const Eigen::Vector3d& c, double scale);

// The 6x6 information matrix of the point-to-plane cost at `t` over the inlier contacts, in the
// model frame about the moved contacts' centroid (rotation rows scaled by their RMS radius, so
// both blocks are in metres). `centroid` and `radius` receive those.
Eigen::Matrix<double, 6, 6> informationMatrix(const DistanceField& field, const ScoreTerms& terms,
                                              const Eigen::Matrix4d& t, const ScoreSettings& s,
                                              Eigen::Vector3d* centroid = nullptr, double* radius = nullptr);

// The directions the pose can move along by more than the tolerances (degrees, metres) before
// the objective rises above the noise, each profiled on the score out to a half turn or the
// model's extent (range empty beyond that).
std::vector<UnconstrainedDirection> unconstrainedDirections(const DistanceField& field,
                                                            const ScoreTerms& terms,
                                                            const Eigen::Matrix4d& t,
                                                            const ScoreSettings& s,
                                                            double rotationToleranceDeg,
                                                            double translationTolerance);

// The rotation about `axis` through `point` by `radians`, then the translation `along`, as a
// 4x4 applied after a pose (model frame).
Eigen::Matrix4d screwMotion(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double radians,
                            const Eigen::Vector3d& along = Eigen::Vector3d::Zero());

}  // namespace actuate
