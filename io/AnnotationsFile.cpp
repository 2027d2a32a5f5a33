#include "io/AnnotationsFile.h"

#include <cmath>

#include "io/AnnotationsJson.h"
#include "io/JsonDetail.h"
#include "io/ResultWriter.h"
#include "model/Error.h"

namespace actuate {

namespace detail {

namespace {

constexpr const char* kTouchValue = "expected a time in seconds or false";

// A time in seconds: a finite number.
double timeFromJson(const Json& v, const std::string& field, const std::string& source,
                    const char* expected) {
  if (!v.is_number()) throw FileError(source, 0, field, expected);
  const double t = v.get<double>();
  if (!std::isfinite(t)) throw FileError(source, 0, field, "is not finite");
  return t;
}

TrialAnnotation annotationFromJson(const Json& entry, const std::string& at,
                                   const std::string& source) {
  if (!entry.is_object()) throw FileError(source, 0, at, "expected an object");
  const std::string prefix = at + ".";
  checkKeys(entry, {"trial", "actuated", "actuation_time", "exclude", "touches", "note"}, prefix,
            source, "unknown key");
  TrialAnnotation a;
  if (!entry.contains("trial"))
    throw FileError(source, 0, prefix + "trial", "missing: the trial's id in trials.csv");
  take(entry, "trial", prefix, source, a.trial);
  if (const auto it = entry.find("actuated"); it != entry.end()) {
    bool actuated = false;
    take(entry, "actuated", prefix, source, actuated);
    a.actuated = actuated;
  }
  if (const auto it = entry.find("actuation_time"); it != entry.end()) {
    a.actuationTime = timeFromJson(*it, prefix + "actuation_time", source,
                                   "expected a time in seconds (a number)");
    if (a.actuated == false)
      throw FileError(source, 0, prefix + "actuation_time",
                      "given with \"actuated\": false (a trial that did not actuate has no onset)");
  }
  if (const auto it = entry.find("exclude"); it != entry.end()) {
    bool exclude = false;
    take(entry, "exclude", prefix, source, exclude);
    a.exclude = exclude;
  }
  if (const auto it = entry.find("touches"); it != entry.end()) {
    if (!it->is_object())
      throw FileError(source, 0, prefix + "touches",
                      "expected an object: array name -> a time in seconds or false");
    for (auto t = it->begin(); t != it->end(); ++t) {
      const std::string field = prefix + "touches." + t.key();
      if (t.key().empty()) throw FileError(source, 0, field, "an array name must not be empty");
      if (t->is_boolean()) {
        // false: "no touch". true says nothing about when, so it is not a value.
        if (t->get<bool>()) throw FileError(source, 0, field, kTouchValue);
        a.touches[t.key()] = std::nullopt;
      } else {
        a.touches[t.key()] = timeFromJson(*t, field, source, kTouchValue);
      }
    }
  }
  take(entry, "note", prefix, source, a.note);
  return a;
}

}  // namespace

Annotations annotationsFromJson(const Json& value, const std::string& source,
                                const std::string& key) {
  if (!value.is_array())
    throw FileError(source, 0, key, "expected an array of annotations ({\"trial\": N, ...})");
  Annotations all;
  std::map<int, std::size_t> seen;  // trial -> index of the entry that gave it
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string at = key + "[" + std::to_string(i) + "]";
    TrialAnnotation a = annotationFromJson(value[i], at, source);
    const auto [it, inserted] = seen.emplace(a.trial, i);
    if (!inserted)
      throw FileError(source, 0, at + ".trial",
                      "trial " + std::to_string(a.trial) + " is annotated twice (also " + key +
                          "[" + std::to_string(it->second) + "])");
    if (!a.empty()) all.emplace(a.trial, std::move(a));
  }
  return all;
}

Json annotationsToJson(const Annotations& annotations, const std::string& source,
                       const std::string& key) {
  Json out = Json::array();
  std::size_t i = 0;
  for (const auto& [trial, a] : annotations) {
    if (a.empty()) continue;
    const std::string prefix = key + "[" + std::to_string(i++) + "].";
    if (a.trial != trial)
      throw FileError(source, 0, prefix + "trial",
                      "is " + std::to_string(a.trial) + " but kept under trial " +
                          std::to_string(trial));
    Json entry;
    entry["trial"] = a.trial;
    if (a.actuated) entry["actuated"] = *a.actuated;
    if (a.actuationTime) {
      if (!std::isfinite(*a.actuationTime))
        throw FileError(source, 0, prefix + "actuation_time", "is not finite");
      if (a.actuated == false)
        throw FileError(source, 0, prefix + "actuation_time",
                        "given with \"actuated\": false (a trial that did not actuate has no "
                        "onset)");
      entry["actuation_time"] = *a.actuationTime;
    }
    if (a.exclude) entry["exclude"] = *a.exclude;
    if (!a.touches.empty()) {
      Json touches = Json::object();
      for (const auto& [name, time] : a.touches) {
        if (name.empty())
          throw FileError(source, 0, prefix + "touches.", "an array name must not be empty");
        if (time && !std::isfinite(*time))
          throw FileError(source, 0, prefix + "touches." + name, "is not finite");
        touches[name] = time ? Json(*time) : Json(false);
      }
      entry["touches"] = touches;
    }
    if (!a.note.empty()) entry["note"] = a.note;
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace detail

namespace {
constexpr int kVersion = 1;
constexpr const char* kFormat = "actuate-annotations";
}  // namespace

Annotations readAnnotationsFile(const std::filesystem::path& file) {
  const std::string source = file.string();
  const detail::Json doc = detail::readJsonFile(file, source);
  detail::checkKeys(doc, {"format", "version", "annotations"}, "", source, "unknown key");
  detail::formatVersion(doc, kFormat, kVersion, source);
  const auto it = doc.find("annotations");
  if (it == doc.end())
    throw FileError(source, 0, "annotations", "missing: the array of annotations");
  return detail::annotationsFromJson(*it, source, "annotations");
}

void writeAnnotationsFile(const Annotations& annotations, const std::filesystem::path& file) {
  detail::Json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  doc["annotations"] = detail::annotationsToJson(annotations, file.string(), "annotations");
  writeTextFile(detail::prettyJson(doc), file);
}

}  // namespace actuate
