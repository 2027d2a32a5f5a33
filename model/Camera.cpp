#include "Camera.h"

#include <algorithm>
#include <cmath>

#include "Error.h"

namespace actuate {

namespace {

struct ViewDirection {
  const char* name;
  Eigen::Vector3d fromFocalToCamera;
  Eigen::Vector3d up;
};

const std::vector<ViewDirection>& directions() {
  static const std::vector<ViewDirection> d = {
      {"front", {0, -1, 0}, {0, 0, 1}},  {"back", {0, 1, 0}, {0, 0, 1}},
      {"left", {-1, 0, 0}, {0, 0, 1}},   {"right", {1, 0, 0}, {0, 0, 1}},
      {"top", {0, 0, 1}, {0, 1, 0}},     {"bottom", {0, 0, -1}, {0, 1, 0}},
      // Front-right and above, lower than the cube diagonal: a tool on a table is seen so.
      {"iso", Eigen::Vector3d(1, -1.3, 0.9).normalized(), {0, 0, 1}},
  };
  return d;
}

}  // namespace

void CameraSpec::validate() const {
  if (!position.allFinite() || !focalPoint.allFinite() || !viewUp.allFinite() ||
      !std::isfinite(viewAngle))
    throw Error("camera: a value is not a finite number");
  const Eigen::Vector3d dir = focalPoint - position;
  if (dir.norm() < 1e-12) throw Error("camera: the position is on the focal point");
  if (viewUp.norm() < 1e-12) throw Error("camera: view_up is zero");
  if (dir.normalized().cross(viewUp.normalized()).norm() < 1e-6)
    throw Error("camera: view_up is parallel to the view direction");
  if (!(viewAngle > 0 && viewAngle < 180))
    throw Error("camera: view_angle must be between 0 and 180 degrees");
}

const std::vector<std::string>& viewNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& d : directions()) n.emplace_back(d.name);
    return n;
  }();
  return names;
}

CameraSpec namedView(const std::string& name, const Eigen::AlignedBox3d& box, double aspect,
                     double viewAngle, double margin) {
  const auto& dirs = directions();
  const auto it = std::find_if(dirs.begin(), dirs.end(),
                               [&](const ViewDirection& d) { return name == d.name; });
  if (it == dirs.end()) {
    std::string known;
    for (const auto& n : viewNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown view '" + name + "' (known: " + known + ")");
  }
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite())
    throw Error("view '" + name + "': nothing to frame (empty bounds)");
  if (!(aspect > 0) || !(viewAngle > 0 && viewAngle < 180) || !(margin > 0))
    throw Error("view '" + name + "': aspect, angle and margin must be positive");
  constexpr double kPi = 3.14159265358979323846;
  // The sphere around the box fits the narrower of the two angles of the viewport.
  const double radius = std::max(0.5 * box.diagonal().norm(), 1e-9);
  const double halfV = 0.5 * viewAngle * kPi / 180.0;
  const double halfH = std::atan(std::tan(halfV) * aspect);
  const double distance = margin * radius / std::sin(std::min(halfV, halfH));
  CameraSpec c;
  c.focalPoint = box.center();
  c.position = c.focalPoint + distance * it->fromFocalToCamera;
  c.viewUp = it->up;
  c.viewAngle = viewAngle;
  return c;
}

}  // namespace actuate
