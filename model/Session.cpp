#include "Session.h"

namespace actuate {

Eigen::Vector3d TactileArrayLayout::cellCentre(int index) const {
  const int r = index / cols;
  const int c = index % cols;
  return {(c - (cols - 1) / 2.0) * pitchX, (r - (rows - 1) / 2.0) * pitchY, 0.0};
}

int Session::arrayIndex(const std::string& name) const {
  for (std::size_t i = 0; i < arrays.size(); ++i)
    if (arrays[i].name == name) return static_cast<int>(i);
  return -1;
}

int Session::columnOffset(int index) const {
  int offset = 0;
  for (int i = 0; i < index; ++i) offset += arrays[static_cast<std::size_t>(i)].cellCount();
  return offset;
}

}  // namespace actuate
