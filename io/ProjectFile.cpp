#include "io/ProjectFile.h"

#include <algorithm>

#include "io/AnnotationsJson.h"
#include "io/JsonDetail.h"
#include "io/ResultWriter.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using detail::Json;

namespace {

constexpr int kVersion = 2;  // written; read: 1 to kVersion

// Absolute and normalised, without the trailing separator "dir/." normalises to.
fs::path absoluteNormal(const fs::path& p) {
  fs::path out = fs::absolute(p).lexically_normal();
  if (out.has_relative_path() && out.filename().empty()) out = out.parent_path();
  return out;
}

// A path from the file, resolved against the project's folder.
fs::path pathFromJson(const Json& doc, const char* key, const fs::path& folder,
                      const std::string& source, bool required) {
  const auto it = doc.find(key);
  if (it == doc.end() || it->is_null()) {
    if (required) throw FileError(source, 0, key, "missing: a path");
    return {};
  }
  if (!it->is_string()) throw FileError(source, 0, key, "expected a path (a string)");
  const fs::path p = it->get<std::string>();
  if (p.empty()) throw FileError(source, 0, key, "is empty");
  return p.is_absolute() ? p.lexically_normal() : absoluteNormal(folder / p);
}

// Relative to `folder` when inside it, else absolute.
Json pathToJson(const fs::path& p, const fs::path& folder) {
  if (p.empty()) return nullptr;
  const fs::path abs = absoluteNormal(p);
  const fs::path rel = abs.lexically_relative(folder);
  const bool inside = !rel.empty() && *rel.begin() != "..";
  return (inside ? rel : abs).generic_string();
}

std::vector<PointPair> pairsFromJson(const Json& value, const std::string& source) {
  if (!value.is_array()) throw FileError(source, 0, "seed.pairs", "expected an array of pairs");
  std::vector<PointPair> pairs;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const Json& row = value[i];
    const std::string field = "seed.pairs[" + std::to_string(i) + "]";
    if (!row.is_array() || row.size() != 6)
      throw FileError(source, 0, field, "expected six numbers [sx, sy, sz, tx, ty, tz]");
    PointPair p;
    for (std::size_t k = 0; k < 6; ++k) {
      const std::string at = field + "[" + std::to_string(k) + "]";
      if (!row[k].is_number()) throw FileError(source, 0, at, "expected a number");
      const double v = row[k].get<double>();
      (k < 3 ? p.source : p.target)[static_cast<Eigen::Index>(k % 3)] = v;
    }
    pairs.push_back(p);
  }
  if (!pairs.empty()) {
    try {
      fitRigidFromPairs(pairs);
    } catch (const Error& e) {
      throw FileError(source, 0, "seed.pairs", e.what());
    }
  }
  return pairs;
}

StoredTransform storedTransformFromJson(const Json& value, const std::string& source) {
  detail::checkKeys(value, {"matrix", "made_by"}, "transform.", source, "unknown key");
  StoredTransform t;
  const auto matrix = value.find("matrix");
  if (matrix == value.end())
    throw FileError(source, 0, "transform.matrix", "missing: the 4x4 transform, row-major");
  t.matrix = detail::rigidTransformFromJson(*matrix, "transform.matrix", source);
  if (!value.contains("made_by"))
    throw FileError(source, 0, "transform.made_by", "missing: how the transform was made");
  detail::take(value, "made_by", "transform.", source, t.madeBy);
  const auto& origins = transformOrigins();
  if (std::find(origins.begin(), origins.end(), t.madeBy) == origins.end()) {
    std::string names;
    for (const auto& o : origins) names += (names.empty() ? "" : ", ") + o;
    throw FileError(source, 0, "transform.made_by", "is '" + t.madeBy + "', not one of " + names);
  }
  return t;
}

}  // namespace

const std::vector<std::string>& transformOrigins() {
  static const std::vector<std::string> origins = {
      "registration", "refinement", "pairs", "pairs+icp", "seed+icp", "hypothesis", "manual", "none"};
  return origins;
}

Project readProject(const fs::path& file) {
  const std::string source = file.string();
  const Json doc = detail::readJsonFile(file, file.string());
  // The keys of every version; which belong to the file's version is checked below.
  detail::checkKeys(doc,
                    {"format", "version", "session", "model", "model_sampling", "parameters",
                     "seed", "transform", "annotations", "output"},
                    "", source, "unknown key");
  const int version = detail::formatVersion(doc, "actuate-project", kVersion, source);
  if (version == 1 && doc.contains("transform"))
    throw FileError(source, 0, "transform", "not in a version 1 project (added in version 2)");
  if (version == 1 && doc.contains("annotations"))
    throw FileError(source, 0, "annotations", "not in a version 1 project (added in version 2)");

  const fs::path folder = absoluteNormal(file).parent_path();
  Project p;
  p.version = version;
  p.session = pathFromJson(doc, "session", folder, source, true);
  p.model = pathFromJson(doc, "model", folder, source, false);
  p.output = pathFromJson(doc, "output", folder, source, false);
  if (const auto it = doc.find("model_sampling"); it != doc.end() && !it->is_null()) {
    detail::checkKeys(*it, {"points", "seed"}, "model_sampling.", source, "unknown key");
    detail::take(*it, "points", "model_sampling.", source, p.modelSampling.count);
    detail::take(*it, "seed", "model_sampling.", source, p.modelSampling.seed);
    if (p.modelSampling.count < 3)
      throw FileError(source, 0, "model_sampling.points", "must be at least 3");
  }
  if (const auto it = doc.find("parameters"); it != doc.end())
    detail::pipelineParamsFromJson(*it, "parameters.", source, p.parameters);
  if (const auto it = doc.find("seed"); it != doc.end() && !it->is_null()) {
    detail::checkKeys(*it, {"transform", "pairs"}, "seed.", source, "unknown key");
    if (const auto t = it->find("transform"); t != it->end() && !t->is_null())
      p.seed.transform = detail::rigidTransformFromJson(*t, "seed.transform", source);
    if (const auto pairs = it->find("pairs"); pairs != it->end())
      p.seed.pairs = pairsFromJson(*pairs, source);
  }
  if (const auto it = doc.find("transform"); it != doc.end() && !it->is_null())
    p.transform = storedTransformFromJson(*it, source);
  if (const auto it = doc.find("annotations"); it != doc.end())
    p.annotations = detail::annotationsFromJson(*it, source, "annotations");
  return p;
}

void writeProject(const Project& project, const fs::path& file) {
  const fs::path folder = absoluteNormal(file).parent_path();
  Json doc;
  doc["format"] = "actuate-project";
  doc["version"] = kVersion;
  if (project.session.empty()) throw FileError(file.string(), 0, "session", "no session to save");
  doc["session"] = pathToJson(project.session, folder);
  doc["model"] = pathToJson(project.model, folder);
  doc["model_sampling"] = {{"points", project.modelSampling.count},
                           {"seed", project.modelSampling.seed}};
  doc["parameters"] = detail::pipelineParamsToJsonValue(project.parameters);
  Json seed;
  seed["transform"] = project.seed.transform ? detail::rigidTransformToJson(*project.seed.transform)
                                             : Json(nullptr);
  seed["pairs"] = Json::array();
  for (const auto& pair : project.seed.pairs)
    seed["pairs"].push_back({pair.source.x(), pair.source.y(), pair.source.z(), pair.target.x(),
                             pair.target.y(), pair.target.z()});
  doc["seed"] = seed;
  if (project.transform) {
    const auto& origins = transformOrigins();
    if (std::find(origins.begin(), origins.end(), project.transform->madeBy) == origins.end())
      throw FileError(file.string(), 0, "transform.made_by",
                      "'" + project.transform->madeBy + "' is not a transform origin");
    doc["transform"] = {{"matrix", detail::rigidTransformToJson(project.transform->matrix)},
                        {"made_by", project.transform->madeBy}};
  } else {
    doc["transform"] = nullptr;
  }
  // Only when there are any: a project without labels reads as it did before they existed.
  const Json annotations =
      detail::annotationsToJson(project.annotations, file.string(), "annotations");
  if (!annotations.empty()) doc["annotations"] = annotations;
  doc["output"] = pathToJson(project.output, folder);
  writeTextFile(detail::prettyJson(doc), file);
}

}  // namespace actuate
