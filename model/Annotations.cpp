#include "Annotations.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "Error.h"

namespace actuate {

void setAnnotation(Annotations& all, const TrialAnnotation& a) {
  if (a.empty())
    all.erase(a.trial);
  else
    all[a.trial] = a;
}

TrialAnnotation annotationFor(const Annotations& all, int trial) {
  const auto it = all.find(trial);
  if (it != all.end()) return it->second;
  TrialAnnotation a;
  a.trial = trial;
  return a;
}

namespace {

std::string timeText(double t) {
  std::ostringstream s;
  s << t;
  return s.str();
}

// "0 to 119" for contiguous ids, else "ids 3, 5, 9" (at most a few named).
std::string trialIdsText(const Session& session) {
  std::vector<int> ids;
  ids.reserve(session.trials.size());
  for (const Trial& t : session.trials) ids.push_back(t.index);
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) return "it has no trials";
  const bool contiguous = ids.back() - ids.front() + 1 == static_cast<int>(ids.size());
  std::string s = "it has " + std::to_string(ids.size()) + " trials, ";
  if (contiguous) return s + "ids " + std::to_string(ids.front()) + " to " + std::to_string(ids.back());
  s += "ids ";
  const std::size_t shown = std::min<std::size_t>(ids.size(), 8);
  for (std::size_t i = 0; i < shown; ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
  if (shown < ids.size()) s += ", ... " + std::to_string(ids.back());
  return s;
}

std::string arrayNamesText(const Session& session) {
  if (session.arrays.empty()) return "it has no arrays";
  std::string s = "it has ";
  for (std::size_t i = 0; i < session.arrays.size(); ++i)
    s += (i ? ", " : "") + session.arrays[i].name;
  return s;
}

}  // namespace

void validateAnnotations(const Session& session, const Annotations& all, const std::string& source) {
  std::set<int> ids;
  for (const Trial& t : session.trials) ids.insert(t.index);
  const std::string prefix = source.empty() ? std::string() : source + ": ";
  for (const auto& [key, a] : all) {
    const std::string where = prefix + "annotation of trial " + std::to_string(a.trial) + ": ";
    // The map's key and the annotation's id can only differ when built by hand; both must name
    // the same trial, or setAnnotation and the detector would disagree on which it is.
    if (key != a.trial)
      throw Error(where + "trial: stored under trial " + std::to_string(key));
    if (!ids.count(a.trial))
      throw Error(where + "trial: the session has no trial " + std::to_string(a.trial) + " (" +
                  trialIdsText(session) + ")");
    if (a.actuationTime) {
      if (!std::isfinite(*a.actuationTime))
        throw Error(where + "actuation_time: not a finite time (" + timeText(*a.actuationTime) + ")");
      if (a.actuated && !*a.actuated)
        throw Error(where + "actuation_time: given with actuated false (an onset means actuated)");
    }
    for (const auto& [name, time] : a.touches) {
      if (session.arrayIndex(name) < 0)
        throw Error(where + "touches." + name + ": the session has no array " + name + " (" +
                    arrayNamesText(session) + ")");
      if (time && !std::isfinite(*time))
        throw Error(where + "touches." + name + ": not a finite time (" + timeText(*time) + ")");
    }
  }
}

}  // namespace actuate
