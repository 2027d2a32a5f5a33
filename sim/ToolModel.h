#pragma once
// The built-in procedural tool models (the project ships no third-party meshes): a drill, a
// flashlight and a stapler at real sizes, each with its functional part known.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/Mesh.h"

namespace actuate {

struct ToolModel {
  std::string name;      // "drill", "flashlight", "stapler"
  std::string behavior;  // "squeeze" or "press"
  Mesh mesh;             // model frame, metres, +z up when the tool stands on a table
  Eigen::Vector3d functionalPoint = Eigen::Vector3d::Zero();  // on the surface
  double functionalRadius = 0.0;
  // Where the simulated robot explores: surface places within exploreRadius of exploreCentre.
  Eigen::Vector3d exploreCentre = Eigen::Vector3d::Zero();
  double exploreRadius = 0.05;
};

ToolModel makeDrill();
ToolModel makeFlashlight();
ToolModel makeStapler();
// By name; throws actuate::Error naming the known ones otherwise.
ToolModel builtinToolModel(const std::string& name);
std::vector<std::string> builtinToolNames();

}  // namespace actuate
