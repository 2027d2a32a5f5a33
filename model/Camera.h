#pragma once
// A camera as the renderer needs it (position, focal point, view-up, vertical view angle), and
// the named views a researcher asks for. Plain geometry: the widgets layer turns it into a
// vtkCamera; io/CameraFile reads and writes it as JSON.
//
// Named views are fixed in the model frame, which is z up for every tool model of the project:
// "front" looks along +y (the camera on the -y side, +x to the right: the drill's profile with
// its chuck on the right), "back" along -y, "left" along +x, "right" along -x, "top" down -z
// (+y up in the image), "bottom" up +z, and "iso" from the front-right-above diagonal.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace actuate {

struct CameraSpec {
  Eigen::Vector3d position{0, -1, 0};
  Eigen::Vector3d focalPoint{0, 0, 0};
  Eigen::Vector3d viewUp{0, 0, 1};
  double viewAngle = 30.0;  // vertical, degrees

  // Throws Error when the camera cannot render: non-finite values, position on the focal
  // point, view-up zero or parallel to the view direction, angle outside (0, 180).
  void validate() const;
  bool operator==(const CameraSpec& o) const {
    return position == o.position && focalPoint == o.focalPoint && viewUp == o.viewUp &&
           viewAngle == o.viewAngle;
  }
};

// "front", "back", "left", "right", "top", "bottom", "iso".
const std::vector<std::string>& viewNames();

// The named view framing `box`: the focal point at the box centre, the camera back along the
// view's direction far enough that the box's bounding sphere fits the vertical and horizontal
// angles of a viewport of `aspect` (width / height), with `margin` (1.0: touching) to spare.
// Throws Error for an unknown name (listing the known ones) or an empty box.
CameraSpec namedView(const std::string& name, const Eigen::AlignedBox3d& box, double aspect = 4.0 / 3.0,
                     double viewAngle = 30.0, double margin = 1.08);

}  // namespace actuate
