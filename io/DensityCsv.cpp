#include "io/DensityCsv.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "io/ResultWriter.h"
#include "model/Error.h"

namespace actuate {

void writeDensityCsv(const PointCloud& model, const DensityResult& density,
                     const std::filesystem::path& file) {
  const auto& pts = model.points;
  if (density.F.size() != pts.size() || density.nPlus.size() != pts.size() ||
      density.nMinus.size() != pts.size())
    throw FileError(file.string(), 0, "", "the density has " + std::to_string(density.F.size()) +
                                              " values for a model of " + std::to_string(pts.size()) +
                                              " points");
  std::string csv = "x,y,z,F,n_plus,n_minus\n";
  csv.reserve(csv.size() + pts.size() * 48);
  char line[200];
  for (std::size_t i = 0; i < pts.size(); ++i) {
    char f[32] = "";
    if (!std::isnan(density.F[i])) std::snprintf(f, sizeof f, "%.9g", static_cast<double>(density.F[i]));
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%s,%u,%u\n", pts[i].x(), pts[i].y(), pts[i].z(), f,
                  static_cast<unsigned>(density.nPlus[i]), static_cast<unsigned>(density.nMinus[i]));
    csv += line;
  }
  writeTextFile(csv, file);
}

}  // namespace actuate
