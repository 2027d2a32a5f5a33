#pragma once
// The researcher's labels, which win over the detectors (issue 17). One TrialAnnotation per
// trial that has any; only what is set overrides, everything else stays the detector's.
//
// In files (a project's "annotations", or an actuate-annotations file; io/AnnotationsFile.h):
//   {"trial": N, "actuated": true|false, "actuation_time": s, "exclude": true,
//    "touches": {"f1": s | false}, "note": "..."}
// `trial` is the id in trials.csv's `trial` column; every other key is optional.
#include <map>
#include <optional>
#include <string>

#include "Session.h"

namespace actuate {

struct TrialAnnotation {
  int trial = 0;  // trials.csv's id (Trial::index)
  // Overrides the audio detector's verdict. An actuation_time without `actuated` means actuated.
  std::optional<bool> actuated;
  // Overrides the audio detector's onset (seconds, session time). Only with actuated != false.
  std::optional<double> actuationTime;
  // True: the trial contributes nothing to T, A+, A- or the free space. False is kept as given
  // (a file may say "exclude": false) and excludes nothing.
  std::optional<bool> exclude;
  // Per array name: a touch time (seconds, session time), or nullopt for "no touch".
  std::map<std::string, std::optional<double>> touches;
  std::string note;  // free text; empty: none

  // Nothing set: such an annotation is dropped when stored.
  bool empty() const {
    return !actuated && !actuationTime && !exclude && touches.empty() && note.empty();
  }
  bool excluded() const { return exclude.value_or(false); }
  bool operator==(const TrialAnnotation& o) const {
    return trial == o.trial && actuated == o.actuated && actuationTime == o.actuationTime &&
           exclude == o.exclude && touches == o.touches && note == o.note;
  }
  bool operator!=(const TrialAnnotation& o) const { return !(*this == o); }
};

// Every annotation of a session, by trial id. Empty annotations are not kept (setAnnotation).
using Annotations = std::map<int, TrialAnnotation>;

// Stores `a` (replacing the trial's previous one), or removes the trial's entry when `a` is empty.
void setAnnotation(Annotations& all, const TrialAnnotation& a);
// The trial's annotation, or an empty one with `trial` set.
TrialAnnotation annotationFor(const Annotations& all, int trial);

// Checks annotations against a session: every trial id is in trials.csv, every touch names one of
// the session's arrays, times are finite, an actuation_time does not come with actuated == false.
// Throws Error naming the trial and the key ("annotation of trial 7: touches.f9: the session has
// no array f9 (it has f1, f2, f3, palm)"); `source` (a file name, or "") is put in front.
void validateAnnotations(const Session& session, const Annotations& all,
                         const std::string& source = {});

// How many values of a detection came from annotations (report.json's "annotations").
struct AnnotationCounts {
  int trials = 0;            // trials with any annotation
  int actuated = 0;          // actuation verdicts or onsets set by hand
  int touches = 0;           // (trial, array) touches set or removed by hand
  int excluded = 0;          // trials left out
  int notes = 0;             // trials with a note
  int disagreements = 0;     // trials whose manual label the detector now contradicts
};

}  // namespace actuate
