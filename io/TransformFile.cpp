#include "io/TransformFile.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "io/CsvReader.h"
#include "io/JsonDetail.h"
#include "io/ResultWriter.h"
#include "io/SessionIoDetail.h"
#include "io/TouchesFile.h"
#include "model/Error.h"

namespace actuate {

using detail::Json;

namespace {

constexpr std::array<const char*, 6> kPairColumns = {"source_x", "source_y", "source_z",
                                                     "target_x", "target_y", "target_z"};

}  // namespace

std::string methodRan(const TransformRecord& record) {
  const std::string& from = record.initialFrom;
  if (from == "sac-ia") return "sac-ia+icp";
  if (from == "global search") return "global";
  if (from == "fpcs") return "fpcs+icp";
  if (from == "project") return "stored";
  return "icp";
}

namespace {

Json finiteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json vectorJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json hypothesesJson(const std::vector<PoseHypothesis>& hypotheses) {
  Json list = Json::array();
  for (const PoseHypothesis& h : hypotheses) {
    Json e;
    e["matrix"] = detail::rigidTransformToJson(h.transform);
    e["cost"] = finiteOrNull(h.cost);
    e["inlier_fraction"] = finiteOrNull(h.inlierFraction);
    e["objective"] = finiteOrNull(h.objective);
    e["normal_cost"] = finiteOrNull(h.normalCost);
    e["free_space_cost"] = finiteOrNull(h.freeSpaceCost);
    list.push_back(e);
  }
  return list;
}

Json unconstrainedJson(const std::vector<UnconstrainedDirection>& directions) {
  Json list = Json::array();
  for (const UnconstrainedDirection& u : directions) {
    const bool rotation = u.type == UnconstrainedDirection::Type::Rotation;
    Json e;
    e["type"] = rotation ? "rotation" : "translation";
    e["axis"] = vectorJson(u.axis.normalized());
    if (rotation) e["point"] = vectorJson(u.point);
    e["range"] = u.range && std::isfinite(*u.range) ? Json(*u.range) : Json(nullptr);
    list.push_back(e);
  }
  return list;
}

// A number (or null, when `nullable`) at obj[key], at least `min`; nullopt when absent or null.
std::optional<double> optionalNumber(const Json& obj, const char* key, const std::string& prefix,
                                     const std::string& source, double min) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  const std::string field = prefix + key;
  if (!it->is_number()) throw FileError(source, 0, field, "expected a number or null");
  const double v = it->get<double>();
  if (!(v >= min))
    throw FileError(source, 0, field, min == 0 ? "must not be negative" : "is out of range");
  return v;
}

Eigen::Vector3d vectorFromJson(const Json& value, const std::string& field,
                               const std::string& source) {
  if (!value.is_array() || value.size() != 3)
    throw FileError(source, 0, field, "expected [x, y, z]");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    const Json& x = value[static_cast<std::size_t>(k)];
    if (!x.is_number())
      throw FileError(source, 0, field + "[" + std::to_string(k) + "]", "expected a number");
    v[k] = x.get<double>();
  }
  return v;
}

std::vector<PoseHypothesis> hypothesesFromJson(const Json& value, const std::string& source) {
  if (!value.is_array())
    throw FileError(source, 0, "hypotheses", "expected a list of {\"matrix\", \"cost\", ...}");
  std::vector<PoseHypothesis> list;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string at = "hypotheses[" + std::to_string(i) + "]";
    const Json& e = value[i];
    if (!e.is_object()) throw FileError(source, 0, at, "expected an object");
    detail::checkKeys(e,
                      {"matrix", "cost", "inlier_fraction", "objective", "normal_cost",
                       "free_space_cost"},
                      at + ".", source, "unknown key");
    PoseHypothesis h;
    const auto m = e.find("matrix");
    if (m == e.end()) throw FileError(source, 0, at + ".matrix", "missing");
    h.transform = detail::rigidTransformFromJson(*m, at + ".matrix", source);
    if (!e.contains("cost")) throw FileError(source, 0, at + ".cost", "missing (m^2)");
    h.cost = optionalNumber(e, "cost", at + ".", source, 0).value_or(std::nan(""));
    h.inlierFraction =
        optionalNumber(e, "inlier_fraction", at + ".", source, 0).value_or(std::nan(""));
    if (h.inlierFraction > 1)
      throw FileError(source, 0, at + ".inlier_fraction", "must be 0 to 1");
    h.objective = optionalNumber(e, "objective", at + ".", source, 0).value_or(0);
    h.normalCost = optionalNumber(e, "normal_cost", at + ".", source, 0).value_or(0);
    h.freeSpaceCost = optionalNumber(e, "free_space_cost", at + ".", source, 0).value_or(0);
    list.push_back(h);
  }
  return list;
}

std::vector<UnconstrainedDirection> unconstrainedFromJson(const Json& value,
                                                          const std::string& source) {
  if (!value.is_array())
    throw FileError(source, 0, "unconstrained",
                    "expected a list of {\"type\", \"axis\", \"point\", \"range\"}");
  std::vector<UnconstrainedDirection> list;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string at = "unconstrained[" + std::to_string(i) + "]";
    const Json& e = value[i];
    if (!e.is_object()) throw FileError(source, 0, at, "expected an object");
    detail::checkKeys(e, {"type", "axis", "point", "range"}, at + ".", source, "unknown key");
    UnconstrainedDirection u;
    const auto type = e.find("type");
    if (type == e.end()) throw FileError(source, 0, at + ".type", "missing");
    if (*type == "rotation")
      u.type = UnconstrainedDirection::Type::Rotation;
    else if (*type == "translation")
      u.type = UnconstrainedDirection::Type::Translation;
    else
      throw FileError(source, 0, at + ".type", "expected \"rotation\" or \"translation\"");
    const auto axis = e.find("axis");
    if (axis == e.end()) throw FileError(source, 0, at + ".axis", "missing");
    u.axis = vectorFromJson(*axis, at + ".axis", source);
    if (!(std::abs(u.axis.norm() - 1) <= 1e-3))
      throw FileError(source, 0, at + ".axis", "must be a unit vector");
    const auto point = e.find("point");
    const bool rotation = u.type == UnconstrainedDirection::Type::Rotation;
    if (rotation && (point == e.end() || point->is_null()))
      throw FileError(source, 0, at + ".point", "missing: a point on the rotation axis");
    if (point != e.end() && !point->is_null()) {
      if (!rotation)
        throw FileError(source, 0, at + ".point", "only a rotation has a point on its axis");
      u.point = vectorFromJson(*point, at + ".point", source);
    }
    u.range = optionalNumber(e, "range", at + ".", source, 0);
    list.push_back(u);
  }
  return list;
}

}  // namespace

std::string transformRecordToJson(const TransformRecord& record) {
  const RegistrationResult& r = record.result;
  Json j;
  j["matrix"] = detail::rigidTransformToJson(r.transform);
  j["fitness"] = r.fitness;
  j["inlier_rmse"] = r.inlierRmse;
  j["inlier_fraction"] = r.inlierFraction;
  // Figures of what ran only: null for a step that did not (an ICP-only run from a seed has no
  // SAC-IA; a stored transform neither SAC-IA nor ICP).
  const bool sacRan = record.initialFrom == "sac-ia";
  const bool icpRan = record.initialFrom != "project";
  auto ifRan = [](bool ran, auto value) { return ran ? Json(value) : Json(nullptr); };
  j["sac_iterations"] = ifRan(sacRan, r.sacIterations);
  j["sac_hypotheses"] = ifRan(sacRan, r.sacHypotheses);
  j["sac_candidates"] = ifRan(sacRan, r.candidates);
  j["sac_error"] = ifRan(sacRan, r.sacError);
  j["icp_starts"] = ifRan(icpRan, r.candidates);
  j["icp_iterations"] = ifRan(icpRan, r.icpIterations);
  j["converged"] = ifRan(icpRan, r.converged);
  j["iteration_cap_hit"] = ifRan(icpRan, r.iterationCapHit);
  j["icp_no_correspondences"] = ifRan(icpRan, r.icpNoCorrespondences);
  j["correction_refused"] = ifRan(icpRan, r.correctionRefused);
  j["seconds"] = r.seconds;
  // What ran, which differs from params.method when a seed skips the search.
  j["method"] = methodRan(record);
  if (!record.madeBy.empty()) j["made_by"] = record.madeBy;
  j["initial_from"] = record.initialFrom;
  j["initial"] = detail::rigidTransformToJson(r.initial);
  j["message"] = r.message;
  // What the registration knows it does not know (every method; docs/registration.md).
  j["confident"] = r.confident;
  j["cost"] = finiteOrNull(r.cost);
  j["noise"] = finiteOrNull(r.noise);
  j["hypotheses"] = hypothesesJson(r.hypotheses);
  j["unconstrained"] = unconstrainedJson(r.unconstrained);
  j["used_normals"] = r.usedNormals;
  j["used_free_space"] = r.usedFreeSpace;
  j["free_space_points"] = r.freeSpacePoints;
  j["field_seconds"] = finiteOrNull(r.fieldSeconds);
  j["next_touches"] = touchesToJson(record.nextTouches);
  j["next_touches_count"] = record.suggestCount >= 0 ? Json(record.suggestCount) : Json(nullptr);
  j["params"] = detail::registrationParamsToJsonValue(record.params);
  if (!record.inputs.empty()) j["inputs"] = record.inputs;
  return detail::prettyJson(j);
}

void writeTransformFile(const TransformRecord& record, const std::filesystem::path& file) {
  writeTextFile(transformRecordToJson(record), file);
}

TransformRecord readTransformRecord(const std::filesystem::path& file) {
  const std::string source = file.string();
  const Json j = detail::readJsonFile(file, file.string());
  if (!j.is_object()) throw FileError(source, 0, "(top)", "expected an object with a \"matrix\"");
  const auto it = j.find("matrix");
  if (it == j.end()) throw FileError(source, 0, "matrix", "missing: the 4x4 transform, row-major");
  TransformRecord record;
  RegistrationResult& r = record.result;
  r.transform = detail::rigidTransformFromJson(*it, "matrix", source);
  r.fitness = optionalNumber(j, "fitness", "", source, 0).value_or(0);
  r.inlierRmse = optionalNumber(j, "inlier_rmse", "", source, 0).value_or(0);
  r.inlierFraction = optionalNumber(j, "inlier_fraction", "", source, 0).value_or(0);
  if (const auto f = j.find("initial_from"); f != j.end() && !f->is_null())
    detail::take(j, "initial_from", "", source, record.initialFrom);
  if (const auto f = j.find("made_by"); f != j.end() && !f->is_null())
    detail::take(j, "made_by", "", source, record.madeBy);
  if (const auto f = j.find("message"); f != j.end() && !f->is_null())
    detail::take(j, "message", "", source, r.message);
  // The keys of issue 14; a file written before them has none and reads as "not analysed".
  detail::take(j, "confident", "", source, r.confident);
  r.cost = optionalNumber(j, "cost", "", source, 0).value_or(0);
  r.noise = optionalNumber(j, "noise", "", source, 0).value_or(0);
  if (const auto h = j.find("hypotheses"); h != j.end() && !h->is_null())
    r.hypotheses = hypothesesFromJson(*h, source);
  if (const auto u = j.find("unconstrained"); u != j.end() && !u->is_null())
    r.unconstrained = unconstrainedFromJson(*u, source);
  detail::take(j, "used_normals", "", source, r.usedNormals);
  detail::take(j, "used_free_space", "", source, r.usedFreeSpace);
  detail::take(j, "free_space_points", "", source, r.freeSpacePoints);
  if (r.freeSpacePoints < 0)
    throw FileError(source, 0, "free_space_points", "must not be negative");
  r.fieldSeconds = optionalNumber(j, "field_seconds", "", source, 0).value_or(0);
  // Issue 15's keys; absent in older files.
  if (const auto t = j.find("next_touches"); t != j.end() && !t->is_null())
    record.nextTouches = touchesFromJson(*t, source, "next_touches");
  if (const auto c = j.find("next_touches_count"); c != j.end() && !c->is_null()) {
    detail::take(j, "next_touches_count", "", source, record.suggestCount);
    if (record.suggestCount < 0) throw FileError(source, 0, "next_touches_count", "must not be negative");
  }
  return record;
}

Eigen::Matrix4d readTransformFile(const std::filesystem::path& file) {
  return readTransformRecord(file).result.transform;
}

std::vector<PointPair> readPointPairsCsv(const std::filesystem::path& file) {
  CsvReader csv(file);
  std::array<int, 6> col{};
  for (std::size_t i = 0; i < kPairColumns.size(); ++i) {
    col[i] = csv.column(kPairColumns[i]);
    if (col[i] < 0)
      csv.failHeader(
          kPairColumns[i],
          "missing column (header: source_x,source_y,source_z,target_x,target_y,target_z)");
  }
  for (const auto& name : csv.columns())
    if (std::find(kPairColumns.begin(), kPairColumns.end(), name) == kPairColumns.end())
      csv.failHeader(name, "unknown column");
  std::vector<PointPair> pairs;
  while (csv.next()) {
    PointPair p;
    for (int k = 0; k < 3; ++k) {
      p.source[k] = csv.number(col[static_cast<std::size_t>(k)]);
      p.target[k] = csv.number(col[static_cast<std::size_t>(k + 3)]);
    }
    pairs.push_back(p);
  }
  // Checked here rather than when the seed is used, so that the message names the file. The
  // fit numbers pairs from 1 in file order (pair n is on line n + 1 without blank lines).
  try {
    fitRigidFromPairs(pairs);
  } catch (const Error& e) {
    throw FileError(csv.fileName(), 0, "", e.what());
  }
  return pairs;
}

void writePointPairsCsv(const std::vector<PointPair>& pairs, const std::filesystem::path& file) {
  std::string text = "source_x,source_y,source_z,target_x,target_y,target_z\n";
  for (const auto& p : pairs) {
    for (int k = 0; k < 6; ++k) {
      const double v = k < 3 ? p.source[k] : p.target[k - 3];
      if (!std::isfinite(v))
        throw FileError(file.string(), 0, kPairColumns[static_cast<std::size_t>(k)],
                        "is not finite");
      text += detail::shortestNumber(v);
      text += k < 5 ? ',' : '\n';
    }
  }
  writeTextFile(text, file);
}

}  // namespace actuate
