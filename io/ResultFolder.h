#pragma once
// Everything `actuate-cli process` wrote into one output folder, read back for rendering and for
// the workbench: the density cloud, the registered event clouds, and from report.json where the
// inputs were (model file, session folder), the colour map, the registration's transform and
// the manual pairs. The session's ground_truth.json, when the session is simulated, gives the
// functional point.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/ResultReader.h"
#include "model/Registration.h"

namespace actuate {

struct ResultFolder {
  std::filesystem::path folder;
  DensityCloud density;                 // density.ply
  EventCloud T, aPlus, aMinus;          // T.ply, A_plus.ply, A_minus.ply (model frame)
  std::filesystem::path modelFile;      // report.json inputs.model.path; empty when unknown
  double modelScale = 1.0;              // inputs.model.applied_scale: file units to metres
  std::filesystem::path sessionFolder;  // report.json inputs.session.path; empty when unknown
  std::string colorMap;                 // report.json color_map; empty when unknown
  Eigen::Matrix4d modelFromRobot = Eigen::Matrix4d::Identity();  // registration.matrix
  std::vector<PointPair> pairs;         // the seed pairs, both ends in the model frame
  std::optional<Eigen::Vector3d> functionalPoint;  // ground truth of a simulated session
  double functionalRadius = 0;
  std::optional<Eigen::Vector3d> peak;  // report.json density.peak.point (the pipeline's estimate)
  std::vector<std::string> warnings;    // what was missing but not needed
};

// density.ply is required (FileError naming the folder when it is missing); the event clouds and
// report.json are read when present and a warning says what was not.
ResultFolder readResultFolder(const std::filesystem::path& folder);

}  // namespace actuate
