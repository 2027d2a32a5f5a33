#pragma once
// The researcher's annotations (model/Annotations.h) in JSON: a project's "annotations" array
// (io/ProjectFile.h) and, for batch use without a project, an annotations file:
//
// {"format": "actuate-annotations", "version": 1,
//  "annotations": [{"trial": 7, "actuated": true, "actuation_time": 12.25, "exclude": true,
//                   "touches": {"f1": 3.5, "palm": false}, "note": "cable"}, ...]}
//
// Reading is strict, as every reader of io/: an unknown key, a wrong type, a non-finite time,
// a trial given twice or an actuation_time with "actuated": false is a FileError naming the file
// and the key ("annotations[2].touches.f1"). Whether trials and arrays exist in a session is
// checked later, against it (validateAnnotations).
#include <filesystem>
#include <string>

#include "model/Annotations.h"

namespace actuate {

Annotations readAnnotationsFile(const std::filesystem::path& file);
// Written through a temporary file renamed over `file` (atomic), trials in id order.
void writeAnnotationsFile(const Annotations& annotations, const std::filesystem::path& file);

}  // namespace actuate
