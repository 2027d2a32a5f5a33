#pragma once
// Parameters as JSON, shared by --params files, project files and reports. Reading is strict:
// unknown keys and wrong types are errors naming the key, so a typo never silently falls back
// to a default.
#include <filesystem>
#include <string>

#include "model/EventDetector.h"

namespace actuate {

// The JSON text of the parameters (an object with "spectrogram", "audio", "tactile", ...).
std::string detectionParamsToJson(const DetectionParams& params);
// Overlays the keys present in `json` onto `params`. `source` names the file in errors.
void detectionParamsFromJson(const std::string& json, const std::string& source,
                             DetectionParams& params);
// Reads a params file ({"detection": {...}} or the detection object itself).
DetectionParams readDetectionParams(const std::filesystem::path& file,
                                    const DetectionParams& defaults = {});

}  // namespace actuate
