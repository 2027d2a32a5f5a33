#include "io/ParamsJson.h"

#include <algorithm>
#include <cmath>

#include "io/JsonDetail.h"
#include "model/Error.h"

namespace actuate {

using detail::checkKeys;
using detail::Json;
using detail::take;

namespace {

Json channelToJson(const ChannelDetectorParams& p) {
  return {{"sigma", p.sigma},
          {"k", p.k},
          {"n", p.n},
          {"two_sided", p.twoSided},
          {"background_s", p.backgroundSeconds},
          {"std_floor", p.stdFloor}};
}

void channelFromJson(const Json& obj, const std::string& path, const std::string& source,
                     ChannelDetectorParams& p) {
  checkKeys(obj, {"sigma", "k", "n", "two_sided", "background_s", "std_floor"}, path, source);
  take(obj, "sigma", path, source, p.sigma);
  take(obj, "k", path, source, p.k);
  take(obj, "n", path, source, p.n);
  take(obj, "two_sided", path, source, p.twoSided);
  take(obj, "background_s", path, source, p.backgroundSeconds);
  take(obj, "std_floor", path, source, p.stdFloor);
  if (!(p.sigma > 0)) throw FileError(source, 0, path + "sigma", "must be positive");
  if (p.k == 0 || p.k < -1)
    throw FileError(source, 0, path + "k", "must be positive (or -1 for a third)");
  if (p.n < 1) throw FileError(source, 0, path + "n", "must be at least 1");
  if (!(p.backgroundSeconds > 0))
    throw FileError(source, 0, path + "background_s", "must be positive");
  if (!(p.stdFloor > 0)) throw FileError(source, 0, path + "std_floor", "must be positive");
}

// The detection object itself (path: its key prefix, "" or "detection.").
void detectionFromJson(const Json& j, const std::string& path, const std::string& source,
                       DetectionParams& p) {
  checkKeys(j, {"spectrogram", "audio", "tactile", "dense_tactile_cloud", "audio_rule", "transient",
             "actuation_point_without_touch"},
            path, source);
  if (j.contains("spectrogram")) {
    const Json& s = j["spectrogram"];
    const std::string sp = path + "spectrogram.";
    checkKeys(s, {"frame_s", "hop_s", "bins", "window"}, sp, source);
    take(s, "frame_s", sp, source, p.spectrogram.frameSeconds);
    take(s, "hop_s", sp, source, p.spectrogram.hopSeconds);
    take(s, "bins", sp, source, p.spectrogram.bins);
    std::string window = toString(p.spectrogram.window);
    take(s, "window", sp, source, window);
    try {
      p.spectrogram.window = windowFromString(window);
    } catch (const Error& e) {
      throw FileError(source, 0, sp + "window", e.what());
    }
    if (!(p.spectrogram.frameSeconds > 0))
      throw FileError(source, 0, sp + "frame_s", "must be positive");
    if (!(p.spectrogram.hopSeconds > 0))
      throw FileError(source, 0, sp + "hop_s", "must be positive");
    if (p.spectrogram.bins < 1 || p.spectrogram.bins > 65536)
      throw FileError(source, 0, sp + "bins", "must be 1 to 65536");
  }
  if (j.contains("audio")) channelFromJson(j["audio"], path + "audio.", source, p.audio);
  if (j.contains("tactile")) channelFromJson(j["tactile"], path + "tactile.", source, p.tactile);
  take(j, "dense_tactile_cloud", path, source, p.densePerCell);
  take(j, "actuation_point_without_touch", path, source, p.actuationPointWithoutTouch);
  // The audio rule (docs/detection.md, "Short sounds"): "paper" (the default) or "transient".
  std::string rule = toString(p.audioRule);
  take(j, "audio_rule", path, source, rule);
  try {
    p.audioRule = audioRuleFromString(rule);
  } catch (const Error& e) {
    throw FileError(source, 0, path + "audio_rule", e.what());
  }
  if (j.contains("transient")) {
    const Json& t = j["transient"];
    const std::string tp = path + "transient.";
    checkKeys(t, {"n", "m"}, tp, source);
    take(t, "n", tp, source, p.transient.n);
    take(t, "m", tp, source, p.transient.m);
    if (p.transient.n < 1) throw FileError(source, 0, tp + "n", "must be at least 1");
    if (p.transient.m < p.transient.n)
      throw FileError(source, 0, tp + "m", "must be at least n (" + std::to_string(p.transient.n) + ")");
  }
}

void registrationFromJson(const Json& j, const std::string& path, const std::string& source,
                          RegistrationParams& p) {
  checkKeys(j,
            {"method",
             "global_rotations",
             "global_translation_step",
             "global_candidates",
             "field_voxel",
             "use_normals",
             "use_free_space",
             "normal_weight",
             "free_space_weight",
             "unconstrained_rotation_deg",
             "unconstrained_translation",
             "max_hypotheses",
             "normal_radius",
             "feature_radius",
             "model_voxel",
             "min_sample_distance",
             "sac_max_correspondence",
             "sac_iterations",
             "sac_samples",
             "correspondence_randomness",
             "sac_candidates",
             "sac_prerejection",
             "max_tilt_deg",
             "icp_schedule",
             "icp_max_correspondence",
             "icp_iterations",
             "icp_point_to_plane",
             "icp_transformation_epsilon",
             "icp_fitness_epsilon",
             "seed_spread_deg",
             "max_correction_translation",
             "max_correction_rotation_deg",
             "pair_sigma",
             "pair_tolerance",
             "inlier_distance",
             "seed"},
            path, source);
  std::string method = toString(p.method);
  take(j, "method", path, source, method);
  try {
    p.method = methodFromString(method);
  } catch (const Error& e) {
    throw FileError(source, 0, path + "method", e.what());
  }
  take(j, "global_rotations", path, source, p.globalRotations);
  take(j, "global_translation_step", path, source, p.globalTranslationStep);
  take(j, "global_candidates", path, source, p.globalCandidates);
  take(j, "field_voxel", path, source, p.fieldVoxel);
  take(j, "use_normals", path, source, p.useNormals);
  take(j, "use_free_space", path, source, p.useFreeSpace);
  take(j, "normal_weight", path, source, p.normalWeight);
  take(j, "free_space_weight", path, source, p.freeSpaceWeight);
  take(j, "unconstrained_rotation_deg", path, source, p.unconstrainedRotationDeg);
  take(j, "unconstrained_translation", path, source, p.unconstrainedTranslation);
  take(j, "max_hypotheses", path, source, p.maxHypotheses);
  take(j, "normal_radius", path, source, p.normalRadius);
  take(j, "feature_radius", path, source, p.featureRadius);
  take(j, "model_voxel", path, source, p.modelVoxel);
  take(j, "min_sample_distance", path, source, p.minSampleDistance);
  take(j, "sac_max_correspondence", path, source, p.sacMaxCorrespondence);
  take(j, "sac_iterations", path, source, p.sacIterations);
  take(j, "sac_samples", path, source, p.sacSamples);
  take(j, "correspondence_randomness", path, source, p.correspondenceRandomness);
  take(j, "sac_candidates", path, source, p.sacCandidates);
  take(j, "sac_prerejection", path, source, p.sacPrerejection);
  take(j, "max_tilt_deg", path, source, p.maxTiltDeg);
  if (const auto it = j.find("icp_schedule"); it != j.end()) {
    if (!it->is_array())
      throw FileError(source, 0, path + "icp_schedule", "expected an array of distances (m)");
    std::vector<double> schedule;
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string at = path + "icp_schedule[" + std::to_string(i) + "]";
      if (!(*it)[i].is_number()) throw FileError(source, 0, at, "expected a number");
      schedule.push_back((*it)[i].get<double>());
      if (!(schedule.back() > 0)) throw FileError(source, 0, at, "must be positive");
    }
    p.icpSchedule = schedule;
  }
  take(j, "icp_max_correspondence", path, source, p.icpMaxCorrespondence);
  take(j, "icp_iterations", path, source, p.icpIterations);
  take(j, "icp_point_to_plane", path, source, p.icpPointToPlane);
  take(j, "icp_transformation_epsilon", path, source, p.icpTransformationEpsilon);
  take(j, "icp_fitness_epsilon", path, source, p.icpFitnessEpsilon);
  take(j, "seed_spread_deg", path, source, p.seedSpreadDeg);
  take(j, "max_correction_translation", path, source, p.maxCorrectionTranslation);
  take(j, "max_correction_rotation_deg", path, source, p.maxCorrectionRotationDeg);
  take(j, "pair_sigma", path, source, p.pairSigma);
  take(j, "pair_tolerance", path, source, p.pairTolerance);
  take(j, "inlier_distance", path, source, p.inlierDistance);
  take(j, "seed", path, source, p.seed);
  auto positive = [&](double v, const char* key) {
    if (!(v > 0)) throw FileError(source, 0, path + key, "must be positive");
  };
  auto nonNegative = [&](double v, const char* key) {
    if (!(v >= 0)) throw FileError(source, 0, path + key, "must not be negative");
  };
  if (p.globalRotations < 1)
    throw FileError(source, 0, path + "global_rotations", "must be at least 1");
  positive(p.globalTranslationStep, "global_translation_step");
  if (p.globalCandidates < 1)
    throw FileError(source, 0, path + "global_candidates", "must be at least 1");
  positive(p.fieldVoxel, "field_voxel");
  nonNegative(p.normalWeight, "normal_weight");
  nonNegative(p.freeSpaceWeight, "free_space_weight");
  positive(p.unconstrainedRotationDeg, "unconstrained_rotation_deg");
  positive(p.unconstrainedTranslation, "unconstrained_translation");
  if (p.maxHypotheses < 1)
    throw FileError(source, 0, path + "max_hypotheses", "must be at least 1");
  // The feature radius must exceed the normal radius only for SAC-IA, which checks it itself:
  // an ICP-only run may leave the feature radii as they are.
  positive(p.normalRadius, "normal_radius");
  positive(p.featureRadius, "feature_radius");
  nonNegative(p.modelVoxel, "model_voxel");
  nonNegative(p.minSampleDistance, "min_sample_distance");
  positive(p.sacMaxCorrespondence, "sac_max_correspondence");
  if (p.sacIterations < 1)
    throw FileError(source, 0, path + "sac_iterations", "must be at least 1");
  if (p.sacSamples < 3) throw FileError(source, 0, path + "sac_samples", "must be at least 3");
  if (p.correspondenceRandomness < 1)
    throw FileError(source, 0, path + "correspondence_randomness", "must be at least 1");
  if (p.sacCandidates < 1)
    throw FileError(source, 0, path + "sac_candidates", "must be at least 1");
  positive(p.icpMaxCorrespondence, "icp_max_correspondence");
  if (p.icpIterations < 1)
    throw FileError(source, 0, path + "icp_iterations", "must be at least 1");
  nonNegative(p.icpTransformationEpsilon, "icp_transformation_epsilon");
  nonNegative(p.icpFitnessEpsilon, "icp_fitness_epsilon");
  // <= 0 means "off" or "no limit" (RegistrationParams) for max_tilt_deg, seed_spread_deg and
  // the two correction limits, so only their type is checked.
  positive(p.pairSigma, "pair_sigma");
  positive(p.pairTolerance, "pair_tolerance");
  positive(p.inlierDistance, "inlier_distance");
}

void densityFromJson(const Json& j, const std::string& path, const std::string& source,
                     DensityParams& p) {
  checkKeys(j, {"radius", "min_evidence", "peak_min_evidence", "threads"}, path, source);
  take(j, "radius", path, source, p.radius);
  take(j, "min_evidence", path, source, p.minEvidence);
  take(j, "peak_min_evidence", path, source, p.peakMinEvidence);
  take(j, "threads", path, source, p.threads);
  if (!(p.radius > 0)) throw FileError(source, 0, path + "radius", "must be positive");
  if (p.minEvidence < 1) throw FileError(source, 0, path + "min_evidence", "must be at least 1");
  if (p.peakMinEvidence < 1)
    throw FileError(source, 0, path + "peak_min_evidence", "must be at least 1");
  if (p.threads < 0) throw FileError(source, 0, path + "threads", "must not be negative (0: all)");
}

void suggestFromJson(const Json& j, const std::string& path, const std::string& source,
                     SuggestParams& p) {
  checkKeys(j, {"count", "standoff", "clearance", "table_clearance", "touched_radius", "spacing",
                "candidates", "miss_distance", "max_below_horizontal_deg", "evidence"},
            path, source);
  take(j, "count", path, source, p.count);
  take(j, "standoff", path, source, p.standoff);
  take(j, "clearance", path, source, p.clearance);
  take(j, "table_clearance", path, source, p.tableClearance);
  take(j, "touched_radius", path, source, p.touchedRadius);
  take(j, "spacing", path, source, p.spacing);
  take(j, "candidates", path, source, p.candidates);
  take(j, "miss_distance", path, source, p.missDistance);
  take(j, "max_below_horizontal_deg", path, source, p.maxBelowHorizontalDeg);
  take(j, "evidence", path, source, p.evidence);
  if (p.count < 0) throw FileError(source, 0, path + "count", "must not be negative (0: none)");
  if (p.candidates < 1) throw FileError(source, 0, path + "candidates", "must be at least 1");
  for (const auto& [value, key] : {std::pair<double, const char*>{p.standoff, "standoff"},
                                   {p.missDistance, "miss_distance"},
                                   {p.evidence, "evidence"}})
    if (!(value > 0)) throw FileError(source, 0, path + key, "must be positive");
  for (const auto& [value, key] : {std::pair<double, const char*>{p.clearance, "clearance"},
                                   {p.tableClearance, "table_clearance"},
                                   {p.touchedRadius, "touched_radius"},
                                   {p.spacing, "spacing"}})
    if (!(value >= 0)) throw FileError(source, 0, path + key, "must not be negative");
  if (!(p.maxBelowHorizontalDeg >= 0 && p.maxBelowHorizontalDeg <= 90))
    throw FileError(source, 0, path + "max_below_horizontal_deg", "must be between 0 and 90");
}

bool isGrouped(const Json& j) {
  return j.is_object() && (j.contains("detection") || j.contains("registration") ||
                           j.contains("density") || j.contains("suggest"));
}

}  // namespace

namespace detail {

Json detectionParamsToJsonValue(const DetectionParams& p) {
  Json j;
  j["spectrogram"] = {{"frame_s", p.spectrogram.frameSeconds},
                      {"hop_s", p.spectrogram.hopSeconds},
                      {"bins", p.spectrogram.bins},
                      {"window", toString(p.spectrogram.window)}};
  j["audio"] = channelToJson(p.audio);
  j["tactile"] = channelToJson(p.tactile);
  j["dense_tactile_cloud"] = p.densePerCell;
  j["actuation_point_without_touch"] = p.actuationPointWithoutTouch;
  j["audio_rule"] = toString(p.audioRule);
  // The detector counts an m below n as n (the panel's spin boxes can hold that): written so,
  // every file written reads back.
  j["transient"] = {{"n", p.transient.n}, {"m", std::max(p.transient.m, p.transient.n)}};
  return j;
}

Json registrationParamsToJsonValue(const RegistrationParams& p) {
  return {{"method", toString(p.method)},
          {"global_rotations", p.globalRotations},
          {"global_translation_step", p.globalTranslationStep},
          {"global_candidates", p.globalCandidates},
          {"field_voxel", p.fieldVoxel},
          {"use_normals", p.useNormals},
          {"use_free_space", p.useFreeSpace},
          {"normal_weight", p.normalWeight},
          {"free_space_weight", p.freeSpaceWeight},
          {"unconstrained_rotation_deg", p.unconstrainedRotationDeg},
          {"unconstrained_translation", p.unconstrainedTranslation},
          {"max_hypotheses", p.maxHypotheses},
          {"normal_radius", p.normalRadius},
          {"feature_radius", p.featureRadius},
          {"model_voxel", p.modelVoxel},
          {"min_sample_distance", p.minSampleDistance},
          {"sac_max_correspondence", p.sacMaxCorrespondence},
          {"sac_iterations", p.sacIterations},
          {"sac_samples", p.sacSamples},
          {"correspondence_randomness", p.correspondenceRandomness},
          {"sac_candidates", p.sacCandidates},
          {"sac_prerejection", p.sacPrerejection},
          {"max_tilt_deg", p.maxTiltDeg},
          {"icp_schedule", p.icpSchedule},
          {"icp_max_correspondence", p.icpMaxCorrespondence},
          {"icp_iterations", p.icpIterations},
          {"icp_point_to_plane", p.icpPointToPlane},
          {"icp_transformation_epsilon", p.icpTransformationEpsilon},
          {"icp_fitness_epsilon", p.icpFitnessEpsilon},
          {"seed_spread_deg", p.seedSpreadDeg},
          {"max_correction_translation", p.maxCorrectionTranslation},
          {"max_correction_rotation_deg", p.maxCorrectionRotationDeg},
          {"pair_sigma", p.pairSigma},
          {"pair_tolerance", p.pairTolerance},
          {"inlier_distance", p.inlierDistance},
          {"seed", p.seed}};
}

Json densityParamsToJsonValue(const DensityParams& p) {
  return {{"radius", p.radius},
          {"min_evidence", p.minEvidence},
          {"peak_min_evidence", p.peakMinEvidence},
          {"threads", p.threads}};
}

Json suggestParamsToJsonValue(const SuggestParams& p) {
  return {{"count", p.count},
          {"standoff", p.standoff},
          {"clearance", p.clearance},
          {"table_clearance", p.tableClearance},
          {"touched_radius", p.touchedRadius},
          {"spacing", p.spacing},
          {"candidates", p.candidates},
          {"miss_distance", p.missDistance},
          {"max_below_horizontal_deg", p.maxBelowHorizontalDeg},
          {"evidence", p.evidence}};
}

Json pipelineParamsToJsonValue(const PipelineParams& p) {
  return {{"detection", detectionParamsToJsonValue(p.detection)},
          {"registration", registrationParamsToJsonValue(p.registration)},
          {"density", densityParamsToJsonValue(p.density)},
          {"suggest", suggestParamsToJsonValue(p.suggest)}};
}

void pipelineParamsFromJson(const Json& j, const std::string& prefix, const std::string& source,
                            PipelineParams& p) {
  if (!isGrouped(j)) {
    detectionFromJson(j, prefix, source, p.detection);
    return;
  }
  checkKeys(j, {"detection", "registration", "density", "suggest"}, prefix, source);
  if (j.contains("detection"))
    detectionFromJson(j["detection"], prefix + "detection.", source, p.detection);
  if (j.contains("registration"))
    registrationFromJson(j["registration"], prefix + "registration.", source, p.registration);
  if (j.contains("density")) densityFromJson(j["density"], prefix + "density.", source, p.density);
  if (j.contains("suggest")) suggestFromJson(j["suggest"], prefix + "suggest.", source, p.suggest);
}

}  // namespace detail

std::string detectionParamsToJson(const DetectionParams& p) {
  return detail::detectionParamsToJsonValue(p).dump(2);
}

std::string registrationParamsToJson(const RegistrationParams& p) {
  return detail::registrationParamsToJsonValue(p).dump(2);
}

std::string densityParamsToJson(const DensityParams& p) {
  return detail::densityParamsToJsonValue(p).dump(2);
}

std::string pipelineParamsToJson(const PipelineParams& p) {
  return detail::pipelineParamsToJsonValue(p).dump(2);
}

void detectionParamsFromJson(const std::string& text, const std::string& source,
                             DetectionParams& params) {
  // Through the whole-file reader, so that the other groups are checked too: a typo in
  // "registraton" is an error even for a command that only detects.
  PipelineParams all;
  all.detection = params;
  detail::pipelineParamsFromJson(detail::parseJson(text, source), "", source, all);
  params = all.detection;
}

void pipelineParamsFromJson(const std::string& text, const std::string& source,
                            PipelineParams& params) {
  detail::pipelineParamsFromJson(detail::parseJson(text, source), "", source, params);
}

DetectionParams readDetectionParams(const std::filesystem::path& file,
                                    const DetectionParams& defaults) {
  PipelineParams all;
  all.detection = defaults;
  detail::pipelineParamsFromJson(detail::readJsonFile(file, file.string()), "", file.string(), all);
  return all.detection;
}

PipelineParams readPipelineParams(const std::filesystem::path& file,
                                  const PipelineParams& defaults) {
  PipelineParams p = defaults;
  detail::pipelineParamsFromJson(detail::readJsonFile(file, file.string()), "", file.string(), p);
  return p;
}

}  // namespace actuate
