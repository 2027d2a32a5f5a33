#pragma once
// Where to touch next (issue 15): for a registration that is not confident, a few touches that
// would settle it. Greedy over candidate model surface points that are reachable (approach from
// above the table plane, nothing of the tool in the way, not where the session touched):
// for a continuous ambiguity by how much each raises the smallest eigenvalue of the
// point-to-plane information matrix (Gelfand et al. 2003, stable sampling); for discrete
// hypotheses by how far apart the hypotheses predict the contact along the approach.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "DistanceField.h"
#include "PoseAnalysis.h"
#include "Registration.h"

namespace actuate {

struct NextTouch {
  Eigen::Vector3d modelPoint = Eigen::Vector3d::Zero();      // m, model frame, on the surface
  Eigen::Vector3d modelNormal = Eigen::Vector3d::UnitZ();    // unit, out of the surface
  // The model point in the robot frame under the best hypothesis (inverse of its transform).
  Eigen::Vector3d robotPoint = Eigen::Vector3d::Zero();
  Eigen::Vector3d robotApproach = -Eigen::Vector3d::UnitZ();  // unit, from the hand towards the surface
  std::string array;  // which tactile array touches (one of the behaviour's localization arrays)
  double gain = 0;
  // What `gain` measures: "min_eigenvalue" (the rise of the information matrix's smallest
  // eigenvalue, m^2, the matrix as PoseAnalysis scales it) or "hypothesis_separation_m" (the
  // largest difference, m, between where the hypotheses predict the contact along the approach).
  std::string gainKind;
};

struct SuggestParams {
  int count = 5;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // robot frame: away from the table
  double standoff = 0.06;        // m: the approach starts this far out along the normal
  double clearance = 0.005;      // m: the approach path stays this far from other parts of the tool
  double tableClearance = 0.01;  // m: a suggested point lies at least this far above the table
  double touchedRadius = 0.01;   // m: not within this of a recorded contact
  double spacing = 0.02;         // m: suggestions at least this far apart
  int candidates = 3000;         // model surface points considered (farthest-point sample)
  // Decisive touches each pair (the best hypothesis and another) needs before it counts as told
  // apart; a touch whose predicted contacts differ by s counts (s / 3 residuals)^2, at most 1.
  double evidence = 5.0;
  // A line that misses the tool under a hypothesis predicts its contact this far along (m).
  double missDistance = 0.05;
  // Approaches no more than this far below horizontal (deg): sides and ends, never from below.
  double maxBelowHorizontalDeg = 10.0;
  // The closed loop's baseline (bench, tests): reachable candidates drawn at random, not by
  // gain (the gain is still reported). Deterministic for randomSeed.
  bool random = false;
  std::uint64_t randomSeed = 1;
};

// Suggestions, best first, at most params.count; empty when nothing reachable gains anything.
// `field` is the model's (model frame); `terms` the scored contacts (robot frame) the result was
// registered from; `settings` the scorer's (inliers for the information matrix); `arrays` the
// behaviour's localization arrays (the first is used unless another suits better); the result's
// hypotheses (best first) and unconstrained directions decide which gain applies.
std::vector<NextTouch> suggestTouches(const DistanceField& field, const ScoreTerms& terms,
                                      const ScoreSettings& settings, const RegistrationResult& result,
                                      const std::vector<std::string>& arrays,
                                      const SuggestParams& params = {});

}  // namespace actuate
