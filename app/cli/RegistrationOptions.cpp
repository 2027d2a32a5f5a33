#include "app/cli/RegistrationOptions.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "io/ParamsJson.h"
#include "io/TransformFile.h"
#include "model/Error.h"

namespace actuate {

namespace {

std::string scheduleText(const std::vector<double>& schedule) {
  if (schedule.empty()) return "none";
  std::ostringstream s;
  for (std::size_t i = 0; i < schedule.size(); ++i) s << (i ? "," : "") << schedule[i];
  return s.str();
}

// "0.05,0.02" or "none" (no wide stages); the values are checked with the JSON's.
nlohmann::json parseSchedule(const std::string& text) {
  nlohmann::json list = nlohmann::json::array();
  if (text == "none") return list;
  std::istringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw Error("--icp-schedule: '" + item + "' is not a distance (give e.g. 0.05,0.02 or none)");
    list.push_back(v);
  }
  return list;
}

}  // namespace

void RegistrationOptions::add(CLI::App& cmd, bool withDensity) {
  params_ = cmd.get_option_no_throw("--params");
  if (!params_)
    params_ =
        cmd.add_option("--params", paramsFile_, "Parameters file (JSON)")->check(CLI::ExistingFile);
  auto* transform = cmd.add_option("--seed-transform", seedTransform_,
                                   "Seed: a transform file (JSON \"matrix\"); ICP starts from it")
                        ->check(CLI::ExistingFile);
  auto* pairs = cmd.add_option("--seed-pairs", seedPairs_,
                               "Seed: a point-pairs CSV, fitted rigidly; ICP starts from the fit")
                    ->check(CLI::ExistingFile);
  transform->excludes(pairs);
  const RegistrationParams d;
  auto dflt = [](auto v) {
    std::ostringstream s;
    s << " (" << v << ")";
    return s.str();
  };
  cmd.add_option("--method", method_,
                 "Registration without a seed: global, sac-ia+icp, fpcs+icp or icp (from "
                 "identity) (" + toString(d.method) + ")")
      ->check(CLI::IsMember({"global", "sac-ia+icp", "fpcs+icp", "icp"}));
  cmd.add_flag_callback(
      "--no-normals", [this] { useNormals_ = false; },
      "Global search: leave the contact normals out of the score");
  cmd.add_flag_callback(
      "--no-free-space", [this] { useFreeSpace_ = false; },
      "Global search: leave the free space (approach poses) out of the score");
  cmd.add_option("--global-rotations", globalRotations_,
                 "Global search: rotations of the coarse SO(3) set" + dflt(d.globalRotations));
  cmd.add_option("--global-translation-step", globalTranslationStep_,
                 "Global search: translation grid step, m" + dflt(d.globalTranslationStep));
  cmd.add_option("--global-candidates", globalCandidates_,
                 "Global search: best distinct poses refined by ICP" + dflt(d.globalCandidates));
  cmd.add_option("--field-voxel", fieldVoxel_,
                 "The model's distance field voxel, m" + dflt(d.fieldVoxel));
  cmd.add_option("--normal-weight", normalWeight_,
                 "Global search: weight of the contact-normal term" + dflt(d.normalWeight));
  cmd.add_option("--free-space-weight", freeSpaceWeight_,
                 "Global search: weight of the free-space term" + dflt(d.freeSpaceWeight));
  cmd.add_option("--unconstrained-rotation", unconstrainedRotation_,
                 "Report a rotation as unconstrained when it moves more than this within the "
                 "noise, degrees" + dflt(d.unconstrainedRotationDeg));
  cmd.add_option("--unconstrained-translation", unconstrainedTranslation_,
                 "Report a translation as unconstrained when it moves more than this within the "
                 "noise, m" + dflt(d.unconstrainedTranslation));
  cmd.add_option("--max-hypotheses", maxHypotheses_,
                 "Hypotheses within the noise reported, at most" + dflt(d.maxHypotheses));
  cmd.add_option("--normal-radius", normalRadius_,
                 "Source normals radius, m" + dflt(d.normalRadius));
  cmd.add_option("--feature-radius", featureRadius_, "FPFH radius, m" + dflt(d.featureRadius));
  cmd.add_option(
      "--model-voxel", modelVoxel_,
      "Target thinned to this voxel for features, m; 0: not thinned" + dflt(d.modelVoxel));
  cmd.add_option("--min-sample-distance", minSampleDistance_,
                 "SAC-IA: distance between drawn samples, m" + dflt(d.minSampleDistance));
  cmd.add_option("--sac-max-correspondence", sacMaxCorrespondence_,
                 "SAC-IA: error threshold, m" + dflt(d.sacMaxCorrespondence));
  cmd.add_option("--sac-iterations", sacIterations_, "SAC-IA iterations" + dflt(d.sacIterations));
  cmd.add_option("--sac-samples", sacSamples_, "SAC-IA samples per draw" + dflt(d.sacSamples));
  cmd.add_option(
      "--correspondence-randomness", correspondenceRandomness_,
      "SAC-IA: nearest features a correspondence is drawn from" + dflt(d.correspondenceRandomness));
  cmd.add_option("--sac-candidates", sacCandidates_,
                 "SAC-IA: best distinct hypotheses refined by ICP" + dflt(d.sacCandidates));
  cmd.add_option("--sac-prerejection", sacPrerejection_,
                 std::string("SAC-IA: skip draws no rigid motion fits, true/false (") +
                     (d.sacPrerejection ? "true" : "false") + ")");
  cmd.add_option(
      "--max-tilt", maxTiltDeg_,
      "SAC-IA: skip hypotheses tilting z by more than this, degrees; 0: off" + dflt(d.maxTiltDeg));
  cmd.add_option("--sac-seed", sacSeed_,
                 "SAC-IA random seed: same seed, same result" + dflt(d.seed));
  cmd.add_option("--icp-max-correspondence", icpMaxCorrespondence_,
                 "ICP: max correspondence distance, m" + dflt(d.icpMaxCorrespondence));
  cmd.add_option("--icp-iterations", icpIterations_,
                 "ICP iterations per stage" + dflt(d.icpIterations));
  cmd.add_option("--icp-schedule", icpSchedule_,
                 "ICP: wider stages first, distances in m, e.g. 0.05,0.02; none: one stage (" +
                     scheduleText(d.icpSchedule) + ")");
  cmd.add_option("--icp-point-to-plane", icpPointToPlane_,
                 std::string("ICP: point-to-plane along the target's normals, true/false (") +
                     (d.icpPointToPlane ? "true" : "false") + ")");
  cmd.add_option(
      "--seed-spread", seedSpreadDeg_,
      "ICP also starts from the seed turned by +- this about each axis, degrees; 0: off" +
          dflt(d.seedSpreadDeg));
  cmd.add_option("--icp-transformation-epsilon", icpTransformationEpsilon_,
                 "ICP: convergence on the transform change" + dflt(d.icpTransformationEpsilon));
  cmd.add_option("--icp-fitness-epsilon", icpFitnessEpsilon_,
                 "ICP: convergence on the fitness change" + dflt(d.icpFitnessEpsilon));
  cmd.add_option("--max-correction-translation", maxCorrectionTranslation_,
                 "With a seed: refuse ICP corrections beyond this, m; 0: no limit" +
                     dflt(d.maxCorrectionTranslation));
  cmd.add_option("--max-correction-rotation", maxCorrectionRotation_,
                 "With a seed: refuse ICP corrections beyond this, degrees; 0: no limit" +
                     dflt(d.maxCorrectionRotationDeg));
  cmd.add_option("--pair-sigma", pairSigma_,
                 "With a seed and point pairs: each pair counts as (residual / this)^2 in the "
                 "refinement, m" + dflt(d.pairSigma));
  cmd.add_option("--pair-tolerance", pairTolerance_,
                 "With a seed and point pairs: refuse a refinement leaving a pair farther off than "
                 "this (or twice its residual at the seed), m" + dflt(d.pairTolerance));
  cmd.add_option(
      "--inlier-distance", inlierDistance_,
      "Report: source points within this of the target are inliers, m" + dflt(d.inlierDistance));
  if (withDensity) {
    const DensityParams dd;
    cmd.add_option("--density-radius", densityRadius_, "Density: radius d, m" + dflt(dd.radius));
    cmd.add_option(
        "--min-evidence", minEvidence_,
        "Density: F is undefined below this many A+ and A- points within d" + dflt(dd.minEvidence));
    cmd.add_option(
        "--peak-min-evidence", peakMinEvidence_,
        "Density peak: A+ points vote only where n+ + n- reaches this" + dflt(dd.peakMinEvidence));
    cmd.add_option("--threads", threads_, "Density: threads; 0: all" + dflt(dd.threads));
    const SuggestParams ds;
    cmd.add_option("--next-touches", nextTouches_,
                   "Where to touch next: at most this many suggestions for a registration that is "
                   "not confident; 0: none" + dflt(ds.count));
  }
}

PipelineParams RegistrationOptions::resolve(const PipelineParams& base) const {
  const std::string file = params_ && params_->count() ? params_->as<std::string>() : std::string();
  PipelineParams p = file.empty() ? base : readPipelineParams(file, base);
  // The flags go through the same JSON validation as a file, so the checks live in one place.
  nlohmann::json j = nlohmann::json::object();
  auto set = [&](const char* group, const char* key, const auto& value) {
    if (value) j[group][key] = *value;
  };
  set("registration", "method", method_);
  set("registration", "use_normals", useNormals_);
  set("registration", "use_free_space", useFreeSpace_);
  set("registration", "global_rotations", globalRotations_);
  set("registration", "global_translation_step", globalTranslationStep_);
  set("registration", "global_candidates", globalCandidates_);
  set("registration", "field_voxel", fieldVoxel_);
  set("registration", "normal_weight", normalWeight_);
  set("registration", "free_space_weight", freeSpaceWeight_);
  set("registration", "unconstrained_rotation_deg", unconstrainedRotation_);
  set("registration", "unconstrained_translation", unconstrainedTranslation_);
  set("registration", "max_hypotheses", maxHypotheses_);
  set("registration", "normal_radius", normalRadius_);
  set("registration", "feature_radius", featureRadius_);
  set("registration", "model_voxel", modelVoxel_);
  set("registration", "min_sample_distance", minSampleDistance_);
  set("registration", "sac_max_correspondence", sacMaxCorrespondence_);
  set("registration", "sac_iterations", sacIterations_);
  set("registration", "sac_samples", sacSamples_);
  set("registration", "correspondence_randomness", correspondenceRandomness_);
  set("registration", "sac_candidates", sacCandidates_);
  set("registration", "sac_prerejection", sacPrerejection_);
  set("registration", "max_tilt_deg", maxTiltDeg_);
  if (icpSchedule_) j["registration"]["icp_schedule"] = parseSchedule(*icpSchedule_);
  set("registration", "icp_point_to_plane", icpPointToPlane_);
  set("registration", "seed_spread_deg", seedSpreadDeg_);
  set("registration", "seed", sacSeed_);
  set("registration", "icp_max_correspondence", icpMaxCorrespondence_);
  set("registration", "icp_iterations", icpIterations_);
  set("registration", "icp_transformation_epsilon", icpTransformationEpsilon_);
  set("registration", "icp_fitness_epsilon", icpFitnessEpsilon_);
  set("registration", "max_correction_translation", maxCorrectionTranslation_);
  set("registration", "max_correction_rotation_deg", maxCorrectionRotation_);
  set("registration", "pair_sigma", pairSigma_);
  set("registration", "pair_tolerance", pairTolerance_);
  set("registration", "inlier_distance", inlierDistance_);
  set("density", "radius", densityRadius_);
  set("density", "min_evidence", minEvidence_);
  set("density", "peak_min_evidence", peakMinEvidence_);
  set("density", "threads", threads_);
  set("suggest", "count", nextTouches_);
  // An empty object would read as a (bare) detection group; nothing to overlay then anyway.
  if (!j.empty()) pipelineParamsFromJson(j.dump(), "command line", p);
  return p;
}

RegistrationParams RegistrationOptions::resolveRegistration(const RegistrationParams& base) const {
  PipelineParams p;
  p.registration = base;
  return resolve(p).registration;
}

DensityParams RegistrationOptions::resolveDensity(const DensityParams& base) const {
  PipelineParams p;
  p.density = base;
  return resolve(p).density;
}

SuggestParams RegistrationOptions::resolveSuggest(const SuggestParams& base) const {
  PipelineParams p;
  p.suggest = base;
  return resolve(p).suggest;
}

std::optional<ManualSeed> RegistrationOptions::seed() const {
  if (!seedTransform_.empty()) {
    ManualSeed s;
    s.transform = readTransformFile(seedTransform_);
    return s;
  }
  if (!seedPairs_.empty()) {
    ManualSeed s;
    s.pairs = readPointPairsCsv(seedPairs_);
    return s;
  }
  return std::nullopt;
}

std::string RegistrationOptions::seedKind() const {
  return !seedTransform_.empty() ? "transform" : !seedPairs_.empty() ? "pairs" : "";
}

std::string initialFrom(const ManualSeed& seed, const RegistrationParams& params) {
  // The same precedence as Pipeline::registerEvents: pairs, then a transform, then the method.
  if (!seed.pairs.empty()) return "seed pairs";
  if (seed.transform) return "seed transform";
  switch (params.method) {
    case RegistrationParams::Method::SacIaIcp: return "sac-ia";
    case RegistrationParams::Method::Global: return "global search";
    case RegistrationParams::Method::FpcsIcp: return "fpcs";
    case RegistrationParams::Method::Icp: break;
  }
  return "identity";
}

std::string madeBy(const ManualSeed& seed, const RegistrationResult& result) {
  if (!seed.pairs.empty()) return result.correctionRefused ? "pairs" : "pairs+icp";
  if (seed.transform) return "seed+icp";
  return "registration";
}

std::string describeTouch(const NextTouch& t) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%s at (%.4f, %.4f, %.4f) m (robot), approach (%.2f, %.2f, %.2f), gain %.3g (%s)",
                t.array.c_str(), t.robotPoint.x(), t.robotPoint.y(), t.robotPoint.z(),
                t.robotApproach.x(), t.robotApproach.y(), t.robotApproach.z(), t.gain,
                t.gainKind.c_str());
  return line;
}

void printRegistration(const TransformRecord& record, std::ostream& out) {
  const RegistrationResult& r = record.result;
  const std::string& from = record.initialFrom;
  const bool stored = from == "project";
  const bool search = from == "sac-ia" || from == "global search" || from == "fpcs";
  const std::string method = search   ? methodRan(record)
                             : stored ? "the project's transform (made by " + record.madeBy + ")"
                                      : "icp from the " + from;
  out << "registration " << method << ": " << r.message << "\n";
  char line[320];
  auto printAnalysis = [&] {
    // What the registration knows it does not know (empty until the score analyses it).
    std::snprintf(line, sizeof line,
                  "  cost %.3g mm^2 (noise %.3g mm^2), %zu hypotheses, %zu unconstrained "
                  "directions: %s\n",
                  r.cost * 1e6, r.noise * 1e6, r.hypotheses.size(), r.unconstrained.size(),
                  r.confident ? "confident" : "not confident");
    out << line;
    for (const UnconstrainedDirection& u : r.unconstrained) {
      const bool rotation = u.type == UnconstrainedDirection::Type::Rotation;
      std::string range = "unbounded";
      if (u.range) {
        std::snprintf(line, sizeof line, rotation ? "+- %.1f deg" : "+- %.1f mm",
                      rotation ? *u.range : *u.range * 1000);
        range = line;
      }
      std::snprintf(line, sizeof line, "    %s along (%.3f, %.3f, %.3f)%s: %s\n",
                    rotation ? "rotation" : "translation", u.axis.x(), u.axis.y(), u.axis.z(),
                    rotation ? " through the axis point" : "", range.c_str());
      out << line;
    }
    for (std::size_t i = 0; i < record.nextTouches.size(); ++i)
      out << "  next touch " << i + 1 << ": " << describeTouch(record.nextTouches[i]) << "\n";
  };
  if (stored) {
    std::snprintf(line, sizeof line, "  fitness %.3g m^2, inlier RMSE %.2f mm, inliers %.1f%%\n",
                  r.fitness, r.inlierRmse * 1000, r.inlierFraction * 100);
    out << line;
    printAnalysis();
    return;
  }
  std::snprintf(line, sizeof line,
                "  fitness %.3g m^2, inlier RMSE %.2f mm, inliers %.1f%%, converged %s%s\n",
                r.fitness, r.inlierRmse * 1000, r.inlierFraction * 100, r.converged ? "yes" : "no",
                r.icpNoCorrespondences ? " (final stage: too few correspondences)"
                : r.iterationCapHit    ? " (iteration cap hit)"
                                       : "");
  out << line;
  if (from == "sac-ia")
    std::snprintf(line, sizeof line,
                  "  %d SAC-IA iterations (%d hypotheses scored, %d refined), %d ICP iterations, "
                  "%.2f s%s\n",
                  r.sacIterations, r.sacHypotheses, r.candidates, r.icpIterations, r.seconds,
                  r.correctionRefused ? "; correction refused" : "");
  else if (search)
    std::snprintf(line, sizeof line,
                  "  %d candidates refined by ICP, %d ICP iterations, %.2f s; normals %s, free "
                  "space %s (%d points)\n",
                  r.candidates, r.icpIterations, r.seconds, r.usedNormals ? "used" : "not used",
                  r.usedFreeSpace ? "used" : "not used", r.freeSpacePoints);
  else
    std::snprintf(line, sizeof line, "  ICP from %d starts, %d ICP iterations, %.2f s%s\n",
                  r.candidates, r.icpIterations, r.seconds,
                  r.correctionRefused ? "; correction refused" : "");
  out << line;
  printAnalysis();
}

}  // namespace actuate
