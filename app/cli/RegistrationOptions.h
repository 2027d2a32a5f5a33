#pragma once
// Command-line flags for the registration and density parameters and the manual seed, shared by
// `register` and `process`. As with DetectionOptions, a flag overrides the --params file, which
// overrides the base parameters (the defaults, or a project's).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "model/Pipeline.h"

namespace actuate {

class RegistrationOptions {
 public:
  // Adds the flags (the density ones only with `withDensity`). --params is shared: when the
  // command has one already (DetectionOptions adds it), its value is read from there.
  void add(CLI::App& cmd, bool withDensity);
  RegistrationParams resolveRegistration(const RegistrationParams& base = {}) const;
  DensityParams resolveDensity(const DensityParams& base = {}) const;
  // Where to touch next (--next-touches, and the --params file's "suggest" group).
  SuggestParams resolveSuggest(const SuggestParams& base = {}) const;
  // The seed of --seed-transform or --seed-pairs; nullopt when neither was given.
  std::optional<ManualSeed> seed() const;
  // The seed file given (empty when none) and which kind it is ("transform" or "pairs").
  const std::string& seedFile() const {
    return seedTransform_.empty() ? seedPairs_ : seedTransform_;
  }
  std::string seedKind() const;

 private:
  // The --params file and this object's flags over `base`.
  PipelineParams resolve(const PipelineParams& base) const;

  CLI::Option* params_ = nullptr;
  std::string paramsFile_;
  std::string seedTransform_, seedPairs_;
  std::optional<std::string> method_;
  std::optional<double> normalRadius_, featureRadius_, modelVoxel_, minSampleDistance_,
      sacMaxCorrespondence_, icpMaxCorrespondence_, icpTransformationEpsilon_, icpFitnessEpsilon_,
      maxCorrectionTranslation_, maxCorrectionRotation_, pairSigma_, pairTolerance_,
      inlierDistance_;
  std::optional<int> sacIterations_, sacSamples_, correspondenceRandomness_, sacCandidates_,
      icpIterations_;
  std::optional<double> maxTiltDeg_, seedSpreadDeg_;
  std::optional<bool> sacPrerejection_, icpPointToPlane_;
  std::optional<bool> useNormals_, useFreeSpace_;  // --no-normals, --no-free-space
  std::optional<int> globalRotations_, globalCandidates_, maxHypotheses_;
  std::optional<double> globalTranslationStep_, fieldVoxel_, normalWeight_, freeSpaceWeight_,
      unconstrainedRotation_, unconstrainedTranslation_;
  std::optional<std::string> icpSchedule_;  // "0.05,0.02" or "none"
  std::optional<std::uint64_t> sacSeed_;
  std::optional<double> densityRadius_;
  std::optional<int> minEvidence_, peakMinEvidence_, threads_, nextTouches_;
};

// Where ICP starts for this seed and method: "seed pairs", "seed transform", "sac-ia",
// "global search", "fpcs" or "identity" (TransformRecord::initialFrom).
std::string initialFrom(const ManualSeed& seed, const RegistrationParams& params);
// How a registration from this seed made its transform, in a project's transform.made_by
// terms: "pairs+icp" ("pairs" when the correction limits kept the pair fit), "seed+icp", or
// "registration" (no seed).
std::string madeBy(const ManualSeed& seed, const RegistrationResult& result);

struct TransformRecord;
// One suggested touch on one line: array, robot-frame point and approach, gain.
std::string describeTouch(const NextTouch& touch);
// The registration's report for the terminal, a few aligned lines: what ran, and its figures.
void printRegistration(const TransformRecord& record, std::ostream& out);

}  // namespace actuate
