#pragma once
// Candidate poses from PCL's 4-points congruent sets (Aiger, Mitra and Cohen-Or 2008,
// pcl::registration::FPCSInitialAlignment) for method fpcs+icp: the event cloud C (robot frame)
// against the model cloud P (model frame). Each run draws coplanar 4-point bases and looks up the
// congruent sets in the other cloud; its best match is one candidate, and several runs with
// different seeds give several. Registration refines them with ICP and ranks them with the
// common scorer. PCL stays inside Fpcs.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "Mesh.h"

namespace actuate {

struct FpcsParams {
  // m: PCL's delta, not normalised by the point density. Pairs whose lengths differ by less than
  // 2 delta match, and a C point within 2 delta of P is an inlier. Suits touches with a few mm
  // of noise on a densely sampled model.
  double delta = 0.004;
  // Where the bases are drawn. true: on C, whose points all lie on the model (its overlap is 1),
  // the congruent sets are looked up among P's pairs (P thinned to modelPoints). false: PCL's
  // usual way, bases on P within the overlap, sets looked up among C's pairs.
  bool basesOnContacts = true;
  // PCL's approximate overlap (bases on P only): bases span up to 2 overlap times P's diameter.
  // <= 0: half C's bounding-box diagonal over P's (clamped to [0.05, 1]), so that bases span no
  // more than C does (wider ones find no congruent set in C).
  double approxOverlap = 0;
  // A run stops early when a match's cost falls below this (0.1: an RMS distance of about
  // 0.3 of 2 delta; a base costs up to a second, so this saves most of a run on clean data).
  double scoreThreshold = 0.1;
  // The clouds are thinned (a uniform voxel grid) to about this many points for the search
  // (the number of pairs and matches grows with their square: 1500 model points took 20 s a
  // base); the score uses all of C and P.
  int modelPoints = 400;
  int contactPoints = 100;
  int iterations = 100;    // bases drawn per run (PCL's heuristic when <= 0)
  int runs = 2;            // independent runs, seeds seed, seed + 1, ...
  int maxCandidates = 8;   // the best distinct matches of all runs
  double timeLimit = 10;   // s over all runs (<= 0: none); the runs left are skipped
  std::uint64_t seed = 1;  // PCL draws with std::rand: seeded with this per run
};

struct FpcsCandidate {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // C (robot) -> P (model)
  double inlierFraction = 0;  // share of C within 2 delta of P at `transform`
  double cost = 0;            // mean of min(d^2, (2 delta)^2) / (2 delta)^2 over C (d: distance to P)
  int run = 0;                // which run found it (0-based)
};

// Distinct candidates among every match the runs validated (two closer than 2 delta in mean
// C-point displacement are one), best first by cost; PCL's own pick of each run is
// the best of that run. Empty when no run found a congruent set. Throws Error for fewer than
// 4 points in either cloud or a non-finite point, and Error("cancelled") when progress returns
// false. Deterministic for a given seed (std::rand is seeded per run; not thread-safe against
// other std::rand users running at the same time).
std::vector<FpcsCandidate> fpcsCandidates(const PointCloud& source, const PointCloud& target,
                                          const FpcsParams& params,
                                          const std::function<bool(double)>& progress = {});

}  // namespace actuate
