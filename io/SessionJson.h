#pragma once
// JSON helpers of the session reader and writer (session.json, ground_truth.json). Internal to
// io/: not part of the library's interface.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "model/Error.h"

namespace actuate::detail {

// Keeps the file's key order, so that unknown keys are written back where they were.
using Json = nlohmann::ordered_json;

// Refuses text whose arrays and objects nest deeper than 64 levels (FileError naming `source`
// and the line): no file of the project nests beyond 5, and the parser's recursion must not
// meet a hostile depth.
void checkJsonDepth(const std::string& text, const std::string& source);

// A FileError for a JSON value the parser cannot hold (a number overflowing a double, such as
// 1e999), with the line where the value is.
FileError jsonValueError(const nlohmann::json::exception& e, const std::string& text,
                         const std::string& source);

// Parses a JSON file. Refuses files over 64 MiB before reading them, and too-deep nesting
// (checkJsonDepth). Throws FileError naming the file when it is missing or unreadable, and the
// line when it is not valid JSON.
Json readJsonFile(const std::filesystem::path& file, const std::string& displayName);

// Typed access to a parsed document: every failure throws FileError naming the file and the key
// path ("tactile.arrays[2].pitch").
class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  // The value of a key that must be there; `path` is the key path of `object`.
  const Json& require(const Json& object, const std::string& path, const char* key) const;
  void expectObject(const Json& value, const std::string& key) const;
  void expectArray(const Json& value, const std::string& key) const;
  std::string string(const Json& value, const std::string& key) const;
  double number(const Json& value, const std::string& key) const;      // finite
  long long integer(const Json& value, const std::string& key) const;  // 3 or 3.0
  bool boolean(const Json& value, const std::string& key) const;
  Eigen::Vector3d vector3(const Json& value, const std::string& key) const;

 private:
  [[noreturn]] void wrongType(const Json& value, const std::string& key,
                              const char* expected) const;
  std::string file_;
};

// Indented JSON with a stable layout: objects one key a line in their order, arrays of numbers
// or strings on one line ("pitch": [0.0045, 0.0045]), other arrays one element a line.
std::string prettyJson(const Json& value);

}  // namespace actuate::detail
