#pragma once
// JSON helpers shared by the strict readers of io/ (parameters, transform files, project files).
// Internal to io/: not part of the library's interface, which keeps nlohmann out of its headers.
//
// Every reader here follows one rule: a key it does not know, or a value of the wrong type or
// range, is a FileError naming the file and the key path
// ("parameters.registration.icp_iterations"), so that a typo never silently falls back to a
// default.
#include <Eigen/Core>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "io/SessionJson.h"
#include "model/Error.h"
#include "model/Pipeline.h"

namespace actuate::detail {

// Json (insertion-ordered), readJsonFile and prettyJson come from io/SessionJson.h, so that
// every JSON file of the project is read with the same messages and written in the same layout.

// Parses `text` (parameters given on the command line); a syntax error becomes a FileError with
// the line it is on.
Json parseJson(const std::string& text, const std::string& source);

// Throws unless `obj` is an object whose keys are all in `known` ("unknown parameter").
void checkKeys(const Json& obj, std::initializer_list<const char*> known, const std::string& prefix,
               const std::string& source, const char* unknownProblem = "unknown parameter");

// The "format" and "version" keys every versioned file of the project starts with: the format
// must be `format`, the version an integer from 1 to `newest`. Returns the version.
int formatVersion(const Json& doc, const char* format, int newest, const std::string& source);

// Reads obj[key] into `out` when present; a wrong type is an error naming prefix + key.
template <typename T>
void take(const Json& obj, const char* key, const std::string& prefix, const std::string& source,
          T& out) {
  const auto it = obj.find(key);
  if (it == obj.end()) return;
  const std::string field = prefix + key;
  if constexpr (std::is_same_v<T, bool>) {
    if (!it->is_boolean()) throw FileError(source, 0, field, "expected true or false");
  } else if constexpr (std::is_integral_v<T>) {
    if (!it->is_number_integer()) throw FileError(source, 0, field, "expected an integer");
    if constexpr (std::is_unsigned_v<T>) {
      if (!it->is_number_unsigned()) throw FileError(source, 0, field, "must not be negative");
    } else {
      const auto v = it->template get<long long>();
      if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          v > static_cast<long long>(std::numeric_limits<T>::max()))
        throw FileError(source, 0, field, "is out of range");
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!it->is_number()) throw FileError(source, 0, field, "expected a number");
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!it->is_string()) throw FileError(source, 0, field, "expected a string");
  }
  out = it->template get<T>();
}

// A rigid 4x4 transform written as four rows of four numbers. Checks: the shape, every entry a
// finite number, the last row 0 0 0 1, the rotation orthonormal within 1e-6 with determinant +1.
// Errors name `field` ("matrix", "matrix[2][1]").
Eigen::Matrix4d rigidTransformFromJson(const Json& value, const std::string& field,
                                       const std::string& source);
// Rows of the matrix, the rotation made exactly orthonormal first (see TransformFile.h).
Json rigidTransformToJson(const Eigen::Matrix4d& transform);
// The nearest rotation (SVD) in the top-left 3x3, the last row exactly 0 0 0 1.
Eigen::Matrix4d orthonormalized(const Eigen::Matrix4d& transform);

// The grouped parameters object {"detection": ..., "registration": ..., "density": ...}; each
// group is optional and overlays `params`. Also accepted: a bare detection object (the format of
// detection-only --params files before registration had parameters).
void pipelineParamsFromJson(const Json& value, const std::string& prefix, const std::string& source,
                            PipelineParams& params);
Json pipelineParamsToJsonValue(const PipelineParams& params);
Json detectionParamsToJsonValue(const DetectionParams& params);
Json registrationParamsToJsonValue(const RegistrationParams& params);
Json densityParamsToJsonValue(const DensityParams& params);

}  // namespace actuate::detail
