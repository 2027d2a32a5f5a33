#include "io/TouchesFile.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "io/JsonDetail.h"
#include "io/ResultWriter.h"
#include "model/Error.h"

namespace actuate {

using detail::Json;

namespace {

constexpr int kVersion = 1;

Json vectorJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// entry[key] as three finite numbers; nullopt when absent (and not `required`).
std::optional<Eigen::Vector3d> vectorAt(const Json& entry, const char* key, bool required,
                                        const std::string& where, const std::string& field) {
  const auto it = entry.find(key);
  if (it == entry.end() || it->is_null()) {
    if (required) throw FileError(where, 0, field, std::string("no ") + key);
    return std::nullopt;
  }
  bool ok = it->is_array() && it->size() == 3;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; ok && k < 3; ++k) {
    ok = (*it)[k].is_number();
    if (ok) v[static_cast<Eigen::Index>(k)] = (*it)[k].get<double>();
  }
  if (!ok || !v.allFinite())
    throw FileError(where, 0, field, std::string(key) + " is not three finite numbers");
  return v;
}

Eigen::Vector3d direction(const Eigen::Vector3d& v, const char* key, const std::string& where,
                          const std::string& field) {
  if (!(v.norm() > 1e-12)) throw FileError(where, 0, field, std::string(key) + " is a zero vector");
  return v.normalized();
}

}  // namespace

Json touchesToJson(const std::vector<NextTouch>& touches) {
  Json list = Json::array();
  for (const NextTouch& t : touches) {
    Json e;
    e["model_point"] = vectorJson(t.modelPoint);
    e["model_normal"] = vectorJson(t.modelNormal);
    e["robot_point"] = vectorJson(t.robotPoint);
    e["robot_approach"] = vectorJson(t.robotApproach);
    e["array"] = t.array;
    e["gain"] = std::isfinite(t.gain) ? Json(t.gain) : Json(nullptr);
    e["gain_kind"] = t.gainKind;
    list.push_back(e);
  }
  return list;
}

std::vector<NextTouch> touchesFromJson(const Json& list, const std::string& where,
                                       const std::string& prefix) {
  if (!list.is_array()) throw FileError(where, 0, prefix, "expected a list of touches");
  std::vector<NextTouch> touches;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Json& e = list[i];
    const std::string field = prefix + "[" + std::to_string(i) + "]";
    if (!e.is_object()) throw FileError(where, 0, field, "expected an object");
    detail::checkKeys(e,
                      {"model_point", "model_normal", "robot_point", "robot_approach", "array",
                       "gain", "gain_kind"},
                      field + ".", where, "unknown key");
    NextTouch t;
    t.robotPoint = *vectorAt(e, "robot_point", true, where, field);
    t.robotApproach =
        direction(*vectorAt(e, "robot_approach", true, where, field), "robot_approach", where, field);
    const auto array = e.find("array");
    if (array == e.end() || array->is_null()) throw FileError(where, 0, field, "no array");
    if (!array->is_string() || array->get<std::string>().empty())
      throw FileError(where, 0, field, "array is not an array's name");
    t.array = array->get<std::string>();
    if (const auto p = vectorAt(e, "model_point", false, where, field)) t.modelPoint = *p;
    if (const auto n = vectorAt(e, "model_normal", false, where, field))
      t.modelNormal = direction(*n, "model_normal", where, field);
    if (const auto g = e.find("gain"); g != e.end() && !g->is_null()) {
      if (!g->is_number() || !std::isfinite(g->get<double>()))
        throw FileError(where, 0, field, "gain is not a finite number");
      t.gain = g->get<double>();
    }
    if (const auto k = e.find("gain_kind"); k != e.end() && !k->is_null()) {
      if (!k->is_string()) throw FileError(where, 0, field, "gain_kind is not a string");
      t.gainKind = k->get<std::string>();
    }
    touches.push_back(t);
  }
  return touches;
}

void writeTouchesFile(const std::filesystem::path& file, const std::vector<NextTouch>& touches) {
  Json doc;
  doc["format"] = "actuate-touches";
  doc["version"] = kVersion;
  doc["touches"] = touchesToJson(touches);
  writeTextFile(detail::prettyJson(doc), file);
}

namespace {

std::vector<NextTouch> readTouchesDocument(const std::filesystem::path& file,
                                           const std::vector<std::string>& known,
                                           std::string& prefix);

}  // namespace

std::vector<NextTouch> readTouchesFile(const std::filesystem::path& file,
                                       const std::vector<std::string>& knownArrays) {
  std::string prefix;
  std::vector<NextTouch> touches = readTouchesDocument(file, knownArrays, prefix);
  if (knownArrays.empty()) return touches;
  for (std::size_t i = 0; i < touches.size(); ++i) {
    if (std::find(knownArrays.begin(), knownArrays.end(), touches[i].array) != knownArrays.end())
      continue;
    std::string list;
    for (const std::string& name : knownArrays) list += (list.empty() ? "" : ", ") + name;
    throw FileError(file.string(), 0, prefix + "[" + std::to_string(i) + "]",
                    "unknown array '" + touches[i].array + "' (known: " + list + ")");
  }
  return touches;
}

namespace {

std::vector<NextTouch> readTouchesDocument(const std::filesystem::path& file,
                                           const std::vector<std::string>&, std::string& prefix) {
  const std::string source = file.string();
  const Json doc = detail::readJsonFile(file, source);
  if (!doc.is_object()) throw FileError(source, 0, "(top)", "expected an object");
  if (const auto f = doc.find("format"); f != doc.end()) {
    if (!f->is_string() || f->get<std::string>() != "actuate-touches")
      throw FileError(source, 0, "format",
                      "is " + f->dump() + ", not \"actuate-touches\"");
    detail::checkKeys(doc, {"format", "version", "touches"}, "", source, "unknown key");
    const auto v = doc.find("version");
    if (v == doc.end()) throw FileError(source, 0, "version", "missing");
    if (!v->is_number_integer() || v->get<long long>() != kVersion)
      throw FileError(source, 0, "version",
                      "is " + v->dump() + ": this actuate reads version " + std::to_string(kVersion));
    const auto t = doc.find("touches");
    if (t == doc.end()) throw FileError(source, 0, "touches", "missing");
    prefix = "touches";
    return touchesFromJson(*t, source, prefix);
  }
  // transform.json: next_touches at the top; report.json: under "registration".
  if (const auto t = doc.find("next_touches"); t != doc.end()) {
    prefix = "next_touches";
    return touchesFromJson(*t, source, prefix);
  }
  if (const auto r = doc.find("registration"); r != doc.end() && r->is_object())
    if (const auto t = r->find("next_touches"); t != r->end()) {
      prefix = "registration.next_touches";
      return touchesFromJson(*t, source, prefix);
    }
  throw FileError(source, 0, "format",
                  "missing: neither an actuate-touches file nor a transform.json or report.json "
                  "with next_touches");
}

}  // namespace

}  // namespace actuate
