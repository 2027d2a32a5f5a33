#pragma once
// Camera files: the explicit camera of a render, as JSON, so that a snapshot can be taken again
// from exactly where it was taken.
//   {"format": "actuate-camera", "version": 1,
//    "position": [x, y, z], "focal_point": [x, y, z], "view_up": [x, y, z], "view_angle": 30}
// Model-frame metres; view_angle is the vertical angle in degrees. "format" and "version" are
// optional on reading; every other key is required, and an unknown key is an error.
#include <filesystem>
#include <string>

#include "model/Camera.h"

namespace actuate {

// Throws FileError naming the file and the key (missing, not three finite numbers, a camera
// that cannot render: CameraSpec::validate's problems).
CameraSpec readCameraFile(const std::filesystem::path& file);
// Written atomically.
void writeCameraFile(const CameraSpec& camera, const std::filesystem::path& file);
std::string cameraToJson(const CameraSpec& camera);

}  // namespace actuate
