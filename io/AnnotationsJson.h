#pragma once
// The annotations array in JSON, shared by the annotations file (io/AnnotationsFile.cpp) and the
// project file's "annotations" key (io/ProjectFile.cpp), so that both read and write the same
// objects with the same messages. Internal to io/: it exposes nlohmann.
#include <string>

#include "io/SessionJson.h"
#include "model/Annotations.h"

namespace actuate::detail {

// `value` is the array found under `key` ("annotations"). Strict (io/JsonDetail.h's rule): an
// unknown key, a wrong type, a non-finite time, a trial given twice or an actuation_time with
// "actuated": false is a FileError naming `source` and the key path
// ("annotations[2].touches.f1"). An entry with nothing but its trial is dropped, as the model
// drops empty annotations.
Annotations annotationsFromJson(const Json& value, const std::string& source,
                                const std::string& key);
// Trials in id order, each with only the keys that are set. Refuses (FileError naming `source`
// and the key path) what annotationsFromJson would refuse, so that a file written is one that
// reads back.
Json annotationsToJson(const Annotations& annotations, const std::string& source,
                       const std::string& key);

}  // namespace actuate::detail
