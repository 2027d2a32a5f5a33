#pragma once
// A global search over every pose of the event cloud on the model, with no features: the
// touch-localization approach (Petrovskaya and Khatib's scaling series, particle filters over the
// object pose) scores a pose by how far each contact lies from the model's surface. Rotations
// come from a uniform SO(3) set (super-Fibonacci, Alexa 2022), translations from a grid over the
// model's extent; the best poses are refined on the distance field (PoseAnalysis.h).
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "PoseAnalysis.h"

namespace actuate {

// Farthest-point subsample: at most m indices, starting from the point farthest from the
// centroid (deterministic), so that a subsample keeps the whole extent.
std::vector<std::size_t> farthestPoints(const std::vector<Eigen::Vector3d>& pts, std::size_t m);

// n unit quaternions spread uniformly over SO(3) (super-Fibonacci spirals), deterministic.
std::vector<Eigen::Quaterniond> superFibonacci(int n);

struct GlobalSearchStats {
  int rotations = 0;      // of the SO(3) set tried (after the upright prior)
  int translations = 0;   // grid translations per rotation
  int refined = 0;        // coarse poses refined on the field (subsample)
  int polished = 0;       // of those, refined on every contact and polished on the objective
  double seconds = 0;
};

// The best distinct poses (robot -> model), best first by objective, at most `keep`. progress
// (0..1) may return false to cancel: Error("cancelled").
std::vector<Eigen::Matrix4d> globalSearch(const DistanceField& field, const ScoreTerms& terms,
                                          const RegistrationParams& params, const ScoreSettings& s,
                                          int keep, GlobalSearchStats* stats = nullptr,
                                          const std::function<bool(double)>& progress = {});

}  // namespace actuate
