#pragma once
// The actuation density on the model: for every model point p, n+ and n- count the A+ and A-
// points within d of p, and F(p) = n+ / (n+ + n-). Points with fewer than minEvidence such
// points keep F undefined (NaN): "no evidence" is not "never actuates".
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace actuate {

struct DensityParams {
  double radius = 0.06;  // d, m
  int minEvidence = 1;   // n+ + n- below this leaves F undefined
  // The peak (DensityPeak) counts only A+ points whose model point has at least this much
  // evidence: an isolated A+ (a spurious detection) would have F = 1 on its own.
  int peakMinEvidence = 10;
  int threads = 0;       // 0: all hardware threads
};

// Where the functional part most likely is, from F and the A+ points.
//
// F's own maximum is a poor estimate of it. The robot explores around the part, so A- points
// surround the A+ points; at the rim of the explored region a model point's ball still holds
// all of the A+ but only the near half of the A-, and F rises towards the rim: an edge effect
// of the window, not a feature of the tool. On simulated drill sessions (d = 6 cm) the maximum
// lies 2-6 cm from the trigger even where 90 % of all events are required within d. So the peak is sought where the tool did actuate: each A+
// point within d of the model votes for its nearest model point, weighted by F there; the peak
// is the model point nearest the weighted centre of the votes.
struct DensityPeak {
  std::ptrdiff_t index = -1;    // model point nearest the F-weighted centre; -1: no votes
  std::ptrdiff_t highest = -1;  // the voted model point of highest F (ties: more evidence)
  std::size_t votes = 0;        // A+ points that counted
};

struct DensityResult {
  std::vector<float> F;           // NaN where there is no (or too little) evidence
  std::vector<std::uint32_t> nPlus, nMinus;
  std::size_t withEvidence = 0;   // points whose F is defined
  DensityPeak peak;
  // Per model point, how much F changes over the registration's hypotheses (densitySpread);
  // empty when it was not computed (no registration analysed).
  std::vector<float> spread;
};

// Equals estimateDensityBruteForce exactly (counts, F and peak), in time that follows the
// spheres of radius d around the events rather than model x events: the model, in chunks of
// consecutive points, goes into octrees with tight bounding boxes; each event walks down them,
// counting a node whose box lies wholly within d for all its points at once and dropping one
// wholly beyond d, so only the leaves that a sphere cuts test their points one by one (with the
// brute force's own test; box decisions are conservative, see DensityEstimator.cpp). The peak's
// nearest model point of each A+ comes from the same trees, the one of the centre from one pass
// over the model. Chunks go to params.threads threads. Non-finite model points count nothing
// (as in the brute force); a non-finite event point is an error. Throws Error for an empty model
// ("no model points": a session without a model has nothing to estimate F on) and for bad
// parameters.
DensityResult estimateDensity(const std::vector<Eigen::Vector3d>& modelPoints,
                              const std::vector<Eigen::Vector3d>& positives,
                              const std::vector<Eigen::Vector3d>& negatives,
                              const DensityParams& params);

// The reference: every model point against every event point. For tests and benchmarks. Throws
// Error for an empty model and for bad parameters, as estimateDensity does.
DensityResult estimateDensityBruteForce(const std::vector<Eigen::Vector3d>& modelPoints,
                                        const std::vector<Eigen::Vector3d>& positives,
                                        const std::vector<Eigen::Vector3d>& negatives,
                                        const DensityParams& params);

// The range of F over registration hypotheses: per model point, max - min of F among the
// hypotheses under which F is defined there (0 with one such hypothesis; NaN with none). The
// events are in the robot frame; `transforms` (robot -> model, best first) place them. One
// transform gives 0 wherever F is defined. Throws as estimateDensity does, and for no transforms.
std::vector<float> densitySpread(const std::vector<Eigen::Vector3d>& modelPoints,
                                 const std::vector<Eigen::Vector3d>& positivesRobot,
                                 const std::vector<Eigen::Vector3d>& negativesRobot,
                                 const std::vector<Eigen::Matrix4d>& transforms,
                                 const DensityParams& params);

}  // namespace actuate
