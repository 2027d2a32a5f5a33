#include "io/CameraFile.h"

#include <cmath>

#include "io/JsonDetail.h"
#include "io/ResultWriter.h"
#include "model/Error.h"

namespace actuate {

using detail::Json;

namespace {

Eigen::Vector3d vector3(const Json& j, const char* key, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end()) throw FileError(source, 0, key, "missing (three numbers: x, y, z)");
  if (!it->is_array() || it->size() != 3) throw FileError(source, 0, key, "expected three numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const Json& e = (*it)[static_cast<std::size_t>(i)];
    const std::string field = std::string(key) + "[" + std::to_string(i) + "]";
    if (!e.is_number()) throw FileError(source, 0, field, "expected a number");
    v[i] = e.get<double>();
    if (!std::isfinite(v[i])) throw FileError(source, 0, field, "is not finite");
  }
  return v;
}

}  // namespace

CameraSpec readCameraFile(const std::filesystem::path& file) {
  const std::string source = file.string();
  const Json j = detail::readJsonFile(file, source);
  if (!j.is_object()) throw FileError(source, 0, "(top)", "expected a camera object");
  detail::checkKeys(j, {"format", "version", "position", "focal_point", "view_up", "view_angle"}, "",
                    source, "unknown key");
  if (j.contains("format") && j["format"] != "actuate-camera")
    throw FileError(source, 0, "format", "expected \"actuate-camera\"");
  if (j.contains("version") && j["version"] != 1)
    throw FileError(source, 0, "version", "only version 1 is known");
  CameraSpec c;
  c.position = vector3(j, "position", source);
  c.focalPoint = vector3(j, "focal_point", source);
  c.viewUp = vector3(j, "view_up", source);
  if (!j.contains("view_angle")) throw FileError(source, 0, "view_angle", "missing (degrees)");
  detail::take(j, "view_angle", "", source, c.viewAngle);
  try {
    c.validate();
  } catch (const Error& e) {
    throw FileError(source, 0, "", e.what());
  }
  return c;
}

std::string cameraToJson(const CameraSpec& c) {
  auto arr = [](const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); };
  Json j;
  j["format"] = "actuate-camera";
  j["version"] = 1;
  j["position"] = arr(c.position);
  j["focal_point"] = arr(c.focalPoint);
  j["view_up"] = arr(c.viewUp);
  j["view_angle"] = c.viewAngle;
  return detail::prettyJson(j);
}

void writeCameraFile(const CameraSpec& camera, const std::filesystem::path& file) {
  camera.validate();
  writeTextFile(cameraToJson(camera), file);
}

}  // namespace actuate
