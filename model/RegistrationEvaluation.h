#pragma once
// A registration scored against the truth (a simulated session's model_from_robot): the figures
// `actuate-cli evaluate` reports and bench/eval_registration counts. Pure functions on Eigen
// types and the model cloud; docs/cli.md ("evaluate") states every rule.
//
// The error E = estimate * truth^-1 maps the model frame onto itself: a model point p, where the
// truth puts the event that touched it, is where the estimate puts that event after E p.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "model/Mesh.h"
#include "model/Registration.h"

namespace actuate {

// The accuracy a registration must reach: within both.
struct RegistrationTolerance {
  double rotationDeg = 5.0;
  double translation = 0.01;  // m
};

// estimate * truth^-1 (model frame -> model frame).
Eigen::Matrix4d registrationError(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth);

// rotationErrorDeg and translationError of Registration.h within the tolerance.
bool withinTolerance(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth,
                     const RegistrationTolerance& tolerance = {});

// ADD-S of the error: the mean over the model points p of the distance from E p to the nearest
// model point (m). 0 for an empty model. A symmetric model turned onto itself scores ~0.
double addS(const Eigen::Matrix4d& error, const PointCloud& model);

// How far the error moves a model-frame point (the functional point): |E f - f| (m).
double pointDisplacement(const Eigen::Matrix4d& error, const Eigen::Vector3d& point);

// SE(3) logarithm and exponential about `origin`: the twist (omega, v), omega the rotation
// vector (rad), v the linear part (m), of T in coordinates centred on origin.
Eigen::Matrix<double, 6, 1> twistLog(const Eigen::Matrix4d& T,
                                     const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());
Eigen::Matrix4d twistExp(const Eigen::Matrix<double, 6, 1>& twist,
                         const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

// The error less its components along the reported unconstrained directions.
struct UnconstrainedCheck {
  // The components removed, one per reported direction (degrees for a rotation, metres for a
  // translation; signed), and whether each is within its reported range plus the tolerance.
  std::vector<double> amounts;
  std::vector<bool> withinRange;
  Eigen::Matrix4d residual = Eigen::Matrix4d::Identity();  // the error left (model frame)
  double residualRotationDeg = 0;
  double residualTranslation = 0;  // m, as translationError measures it
  // The residual within the tolerance and every component within its range.
  bool along = false;
};

// The error twist (about `origin`, the model's centroid) less its least-squares projection onto
// the unit twists of `directions` (weighted so that tolerance.rotationDeg and
// tolerance.translation count alike); the residual, exponentiated, is tested as
// withinTolerance(residual * truth, truth). No directions: along == withinTolerance.
UnconstrainedCheck checkAlongUnconstrained(const Eigen::Matrix4d& estimate,
                                           const Eigen::Matrix4d& truth,
                                           const std::vector<UnconstrainedDirection>& directions,
                                           const Eigen::Vector3d& origin,
                                           const RegistrationTolerance& tolerance = {});

struct RegistrationEvaluation {
  double rotationErrorDeg = 0;
  double translationError = 0;  // m
  bool within = false;          // within the tolerance
  double addS = 0;              // m
  double functionalPointMoved = 0;  // m
  // Right: within, or ADD-S under addSRight with the functional point moved under the
  // translation tolerance (a symmetric tool turned onto itself with its functional part in place).
  bool right = false;
  int hypotheses = 0;             // as reported
  bool truthAmongHypotheses = false;  // any hypothesis (the matrix when none) within
  UnconstrainedCheck unconstrained;
  bool confident = false;
  bool confidentWrong = false;  // !right && confident
};

// Every figure above. `result` holds transform, hypotheses, unconstrained and confident as a
// transform file reports them; `model` is the model cloud (model frame) and `functionalPoint`
// the truth's (model frame).
RegistrationEvaluation evaluateRegistration(const RegistrationResult& result,
                                            const Eigen::Matrix4d& truth, const PointCloud& model,
                                            const Eigen::Vector3d& functionalPoint,
                                            const RegistrationTolerance& tolerance = {},
                                            double addSRight = 0.005);

}  // namespace actuate
