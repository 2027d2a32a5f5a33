#pragma once
// The annotated model cloud as CSV, for spreadsheets and scripts: one row per model point,
// `x,y,z,F,n_plus,n_minus` (metres; F empty where it is undefined, as in events.csv). Written
// atomically, like every file the workbench saves.
#include <filesystem>

#include "model/DensityEstimator.h"
#include "model/Mesh.h"

namespace actuate {

// Throws Error when the density is not the model's (another point count) or the file cannot
// be written.
void writeDensityCsv(const PointCloud& model, const DensityResult& density,
                     const std::filesystem::path& file);

}  // namespace actuate
