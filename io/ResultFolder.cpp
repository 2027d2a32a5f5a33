#include "io/ResultFolder.h"

#include "io/JsonDetail.h"
#include "io/SessionReader.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using detail::Json;

namespace {

// A value at a path of nested keys, or nullptr.
const Json* at(const Json& j, std::initializer_list<const char*> keys) {
  const Json* cur = &j;
  for (const char* k : keys) {
    if (!cur->is_object()) return nullptr;
    const auto it = cur->find(k);
    if (it == cur->end()) return nullptr;
    cur = &*it;
  }
  return cur;
}

}  // namespace

ResultFolder readResultFolder(const fs::path& folder) {
  ResultFolder r;
  r.folder = folder;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw FileError(folder.string(), 0, "", "not a folder (expected the output of actuate-cli process)");
  const fs::path densityFile = folder / "density.ply";
  if (!fs::exists(densityFile, ec))
    throw FileError(folder.string(), 0, "",
                    "has no density.ply: not a result folder of actuate-cli process");
  r.density = readDensityCloudPly(densityFile);
  const std::pair<const char*, EventCloud*> clouds[] = {
      {"T.ply", &r.T}, {"A_plus.ply", &r.aPlus}, {"A_minus.ply", &r.aMinus}};
  for (const auto& [name, cloud] : clouds) {
    if (fs::exists(folder / name, ec))
      *cloud = readEventCloudPly(folder / name);
    else
      r.warnings.push_back((folder / name).string() + " is missing: that layer stays empty");
  }

  const fs::path reportFile = folder / "report.json";
  if (!fs::exists(reportFile, ec)) {
    r.warnings.push_back(reportFile.string() + " is missing: no model surface, pairs or ground truth");
    return r;
  }
  const std::string source = reportFile.string();
  const Json report = detail::readJsonFile(reportFile, source);
  if (const Json* p = at(report, {"inputs", "model", "path"}); p && p->is_string())
    r.modelFile = p->get<std::string>();
  if (const Json* p = at(report, {"inputs", "model", "applied_scale"}); p && p->is_number())
    r.modelScale = p->get<double>();
  if (const Json* p = at(report, {"inputs", "session", "path"}); p && p->is_string())
    r.sessionFolder = p->get<std::string>();
  if (const Json* p = at(report, {"color_map"}); p && p->is_string()) r.colorMap = p->get<std::string>();
  if (const Json* m = at(report, {"registration", "matrix"}))
    r.modelFromRobot = detail::rigidTransformFromJson(*m, "registration.matrix", source);
  if (const Json* p = at(report, {"density", "peak", "point"}); p && p->is_array() && p->size() == 3) {
    Eigen::Vector3d v;
    for (std::size_t k = 0; k < 3; ++k) {
      if (!(*p)[k].is_number()) throw FileError(source, 0, "density.peak.point", "expected three numbers");
      v[static_cast<int>(k)] = (*p)[k].get<double>();
    }
    r.peak = v;
  }
  if (const Json* pairs = at(report, {"inputs", "seed", "pairs"}); pairs && pairs->is_array()) {
    std::size_t i = 0;
    for (const Json& row : *pairs) {
      const std::string field = "inputs.seed.pairs[" + std::to_string(i++) + "]";
      if (!row.is_array() || row.size() != 6)
        throw FileError(source, 0, field, "expected six numbers (source xyz, target xyz)");
      double v[6];
      for (std::size_t k = 0; k < 6; ++k) {
        if (!row[k].is_number()) throw FileError(source, 0, field, "expected six numbers");
        v[k] = row[k].get<double>();
      }
      PointPair pair;
      // The pair's source is a point of C (robot frame); the scene draws it where it landed.
      const Eigen::Vector4d s = r.modelFromRobot * Eigen::Vector4d(v[0], v[1], v[2], 1.0);
      pair.source = s.head<3>();
      pair.target = {v[3], v[4], v[5]};
      r.pairs.push_back(pair);
    }
  }
  if (!r.sessionFolder.empty()) {
    const fs::path truthFile = r.sessionFolder / "ground_truth.json";
    if (fs::exists(truthFile, ec)) {
      const GroundTruth truth = readGroundTruth(truthFile);
      r.functionalPoint = truth.functionalPoint;
      r.functionalRadius = truth.functionalRadius;
    }
  }
  return r;
}

}  // namespace actuate
