#pragma once
// The files `actuate-cli process` writes besides events.csv and transform.json: the model cloud
// annotated with the actuation density, the event clouds mapped into the model frame, and JSON
// reports. Every file is written atomically (a temporary file renamed over the target).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "model/ColorMap.h"
#include "model/DensityEstimator.h"
#include "model/EventDetector.h"
#include "model/Mesh.h"
#include "model/Session.h"

namespace actuate {

// Binary PLY or PCD (by extension) with, per model point: x y z (float64, model frame),
// normal_x normal_y normal_z (float32; NaN when the model cloud has no normals), F (float32, NaN
// where there is too little evidence), n_plus n_minus (int32), red green blue (uint8: F through
// `colors`, ColorMap::kNoEvidence where F is NaN), evidence (int32, n_plus + n_minus) and F_spread
// (float32, density.spread: F's range over the hypotheses; NaN where undefined, and everywhere
// when the spread was not computed). Throws FileError when a per-point vector has the wrong size.
void writeDensityCloud(const PointCloud& model, const DensityResult& density,
                       const ColorMap& colors, const std::filesystem::path& file);

// An event cloud (T, A+ or A-) with every position mapped by `transform` (robot -> model frame),
// in writeEventCloudPly's layout (x y z, trial, array, time).
void writeTransformedEventCloud(const std::vector<CloudPoint>& points,
                                const Eigen::Matrix4d& transform, const Session& session,
                                const std::filesystem::path& file);

// Any text file, written atomically.
void writeTextFile(const std::string& text, const std::filesystem::path& file);
// JSON text laid out as every JSON file of the project (one key a line, arrays of numbers on one
// line: a matrix reads as four rows), written atomically. Throws FileError on invalid JSON.
void writeJsonFile(const std::string& json, const std::filesystem::path& file);

}  // namespace actuate
