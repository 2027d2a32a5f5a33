#pragma once
// Reads back what `actuate-cli process` wrote, for `actuate-cli evaluate`: events.csv and the
// density cloud. Errors name the file, and where it applies the line and the column or property.
#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "model/EventDetector.h"
#include "model/Session.h"

namespace actuate {

// events.csv (writeEventsCsv) as a DetectionResult holding what the file has: per trial, whether
// and when it actuated and each array's touch and time. Clouds and cells stay empty. Every array
// of `session` must have its touch_NAME column. The source columns (actuated_source,
// touch_NAME_source, excluded) fill actuatedManual, touchManual and excluded; a file without
// them (written before issue 17) reads as all detected, none excluded. The detector's own values
// behind a manual one are not in the file: `detected` stays empty.
DetectionResult readEventsCsv(const Session& session, const std::filesystem::path& file);

struct DensityCloud {
  std::vector<Eigen::Vector3d> points;  // model frame
  std::vector<double> F;                // NaN where there was too little evidence
  std::vector<int> nPlus, nMinus;
  std::vector<Eigen::Vector3d> normals;  // empty when the file has none
  // evidence (n+ + n-) and F_spread (F's range over the hypotheses, NaN: undefined); empty when
  // the file lacks the property (results written before issue 16).
  std::vector<int> evidence;
  std::vector<double> spread;
};

// An event cloud PLY (T.ply, A_plus.ply, A_minus.ply: x y z, and trial and array when present).
struct EventCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> trial, array;  // empty when the file lacks the property
};

// A density cloud PLY (writeDensityCloud: binary little-endian or ASCII; needs x y z F n_plus
// n_minus among the vertex properties, any numeric types; evidence and F_spread are read when
// present, and a file without them, written before issue 16, still loads).
DensityCloud readDensityCloudPly(const std::filesystem::path& file);
// Any PLY with x y z vertex properties.
EventCloud readEventCloudPly(const std::filesystem::path& file);

}  // namespace actuate
