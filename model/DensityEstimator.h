#pragma once
// The actuation density on the model: for every model point p, n+ and n- count the A+ and A-
// points within d of p, and F(p) = n+ / (n+ + n-). Points with fewer than minEvidence such
// points keep F undefined (NaN): "no evidence" is not "never actuates".
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace actuate {

struct DensityParams {
  double radius = 0.06;  // d, m
  int minEvidence = 1;   // n+ + n- below this leaves F undefined
  int threads = 0;       // 0: all hardware threads
};

struct DensityResult {
  std::vector<float> F;           // NaN where there is no (or too little) evidence
  std::vector<std::uint32_t> nPlus, nMinus;
  std::size_t withEvidence = 0;   // points whose F is defined
};

// Uniform grid of cell size d over the event points; each model point checks its 27 cells.
DensityResult estimateDensity(const std::vector<Eigen::Vector3d>& modelPoints,
                              const std::vector<Eigen::Vector3d>& positives,
                              const std::vector<Eigen::Vector3d>& negatives,
                              const DensityParams& params);

// The reference: every model point against every event point. For tests and benchmarks.
DensityResult estimateDensityBruteForce(const std::vector<Eigen::Vector3d>& modelPoints,
                                        const std::vector<Eigen::Vector3d>& positives,
                                        const std::vector<Eigen::Vector3d>& negatives,
                                        const DensityParams& params);

}  // namespace actuate
