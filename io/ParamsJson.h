#pragma once
// Parameters as JSON, shared by --params files, project files and reports. Reading is strict:
// unknown keys and wrong types are errors naming the key, so a typo never silently falls back
// to a default.
//
// A parameters file is {"detection": {...}, "registration": {...}, "density": {...}}, every group
// optional (an absent group or key keeps its value). A bare detection object ({"audio": ...}) is
// read as the detection group, as --params files were written before the other groups existed.
#include <filesystem>
#include <string>

#include "model/EventDetector.h"
#include "model/Pipeline.h"

namespace actuate {

// The JSON text of the parameters (an object with "spectrogram", "audio", "tactile", ...).
std::string detectionParamsToJson(const DetectionParams& params);
// Overlays the detection keys present in `json` onto `params`. `source` names the file in errors.
void detectionParamsFromJson(const std::string& json, const std::string& source,
                             DetectionParams& params);
// Reads the detection group of a params file.
DetectionParams readDetectionParams(const std::filesystem::path& file,
                                    const DetectionParams& defaults = {});

// {"method": "sac-ia+icp", "normal_radius": 0.025, ...}: one key per RegistrationParams field.
std::string registrationParamsToJson(const RegistrationParams& params);
// {"radius": 0.06, "min_evidence": 1, "threads": 0}
std::string densityParamsToJson(const DensityParams& params);
// {"detection": ..., "registration": ..., "density": ...}
std::string pipelineParamsToJson(const PipelineParams& params);
// Overlays every group present in `json` onto `params`; validates the values of each group read.
void pipelineParamsFromJson(const std::string& json, const std::string& source,
                            PipelineParams& params);
PipelineParams readPipelineParams(const std::filesystem::path& file,
                                  const PipelineParams& defaults = {});

}  // namespace actuate
