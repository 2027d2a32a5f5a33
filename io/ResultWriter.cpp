#include "io/ResultWriter.h"

#include <cmath>
#include <limits>

#include "io/EventsWriter.h"
#include "io/FieldCloud.h"
#include "io/JsonDetail.h"
#include "io/SessionIoDetail.h"
#include "model/Error.h"

namespace actuate {

void writeDensityCloud(const PointCloud& model, const DensityResult& density,
                       const ColorMap& colors, const std::filesystem::path& file) {
  const std::size_t n = model.size();
  if (density.F.size() != n || density.nPlus.size() != n || density.nMinus.size() != n)
    throw FileError(file.string(), 0, "",
                    "the density has " + std::to_string(density.F.size()) + " values for " +
                        std::to_string(n) + " model points");
  if (!density.spread.empty() && density.spread.size() != n)
    throw FileError(file.string(), 0, "",
                    "the density's spread has " + std::to_string(density.spread.size()) +
                        " values for " + std::to_string(n) + " model points");
  using Type = CloudField::Type;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<CloudField> fields = {
      {"normal_x", Type::Float32, {}}, {"normal_y", Type::Float32, {}},
      {"normal_z", Type::Float32, {}}, {"F", Type::Float32, {}},
      {"n_plus", Type::Int32, {}},     {"n_minus", Type::Int32, {}},
      {"red", Type::UInt8, {}},        {"green", Type::UInt8, {}},
      {"blue", Type::UInt8, {}},       {"evidence", Type::Int32, {}},
      {"F_spread", Type::Float32, {}}};
  for (auto& f : fields) f.values.reserve(n);
  const bool normals = model.hasNormals();
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k)
      fields[static_cast<std::size_t>(k)].values.push_back(normals ? model.normals[i][k] : nan);
    const double f = density.F[i];
    fields[3].values.push_back(f);
    fields[4].values.push_back(density.nPlus[i]);
    fields[5].values.push_back(density.nMinus[i]);
    const Rgb rgb = std::isnan(f) ? ColorMap::kNoEvidence : colors.at(f);
    for (int k = 0; k < 3; ++k)
      fields[static_cast<std::size_t>(6 + k)].values.push_back(rgb[static_cast<std::size_t>(k)]);
    // After the colours, so that readers of the earlier layout find its fields where they were.
    fields[9].values.push_back(double(density.nPlus[i]) + double(density.nMinus[i]));
    fields[10].values.push_back(density.spread.empty() ? nan : double(density.spread[i]));
  }
  writeFieldCloud(model.points, fields, file);
}

void writeTransformedEventCloud(const std::vector<CloudPoint>& points,
                                const Eigen::Matrix4d& transform, const Session& session,
                                const std::filesystem::path& file) {
  std::vector<CloudPoint> mapped = points;
  for (auto& p : mapped) p.position = (transform * p.position.homogeneous()).head<3>();
  writeEventCloudPly(mapped, session, file);
}

void writeTextFile(const std::string& text, const std::filesystem::path& file) {
  detail::writeFileAtomically(file, [&](const std::filesystem::path& tmp) {
    detail::OutputFile out(tmp);
    out.write(text);
    out.close();
  });
}

void writeJsonFile(const std::string& json, const std::filesystem::path& file) {
  writeTextFile(detail::prettyJson(detail::parseJson(json, file.string())), file);
}

}  // namespace actuate
