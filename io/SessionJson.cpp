#include "SessionJson.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "model/Error.h"

namespace actuate::detail {

namespace fs = std::filesystem;

namespace {

// Every JSON file of the project is a manifest or a settings file of kilobytes (a ground truth of
// thousands of trials is about a megabyte); beyond these a file is broken or hostile, and
// reading it whole, or nesting without end, would take the machine's memory or stack.
constexpr std::uintmax_t kMaxJsonBytes = std::uintmax_t{64} << 20;
constexpr int kMaxJsonDepth = 64;

// Offset of the bracket that opens level kMaxJsonDepth + 1, or npos. Skips strings (and the
// brackets inside them); the parser reports any other syntax problem.
std::size_t tooDeep(const std::string& text) {
  int depth = 0;
  bool inString = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string::npos;
}

long lineAt(const std::string& text, std::size_t offset) {
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n'));
}

}  // namespace

FileError jsonValueError(const nlohmann::json::exception& e, const std::string& text,
                         const std::string& source) {
  // "[json.exception.out_of_range.406] number overflow parsing '1e610'": keep the words, and
  // find the quoted text in the file for its line.
  std::string what = e.what();
  const std::size_t close = what.find("] ");
  if (what.rfind("[json.exception", 0) == 0 && close != std::string::npos) what.erase(0, close + 2);
  long line = 0;
  const std::size_t open = what.find('\''), end = what.rfind('\'');
  if (open != std::string::npos && end > open + 1) {
    const std::size_t at = text.find(what.substr(open + 1, end - open - 1));
    if (at != std::string::npos) line = lineAt(text, at);
  }
  return FileError(source, line, "", "invalid JSON (" + what + ")");
}

void checkJsonDepth(const std::string& text, const std::string& source) {
  if (const std::size_t at = tooDeep(text); at != std::string::npos)
    throw FileError(source, lineAt(text, at), "",
                    "arrays and objects nested deeper than " + std::to_string(kMaxJsonDepth) +
                        " levels: not a file of this format");
}

Json readJsonFile(const fs::path& file, const std::string& displayName) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw FileError(displayName, 0, "", "file not found");
  if (fs::is_directory(file, ec)) throw FileError(displayName, 0, "", "is a folder, not a file");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (!ec && size > kMaxJsonBytes)
    throw FileError(displayName, 0, "",
                    "the file is " + std::to_string(size >> 20) + " MiB, more than the " +
                        std::to_string(kMaxJsonBytes >> 20) +
                        " MiB a JSON file of this format can need: not such a file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf())) {
    // An empty file makes operator<< fail too; let the parser name that one.
    if (!in.is_open() || in.bad()) throw FileError(displayName, 0, "", "cannot read the file");
  }
  const std::string content = text.str();
  checkJsonDepth(content, displayName);
  try {
    return Json::parse(content);
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based and points at the offending character.
    const std::size_t end = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, content.size());
    const long line = 1 + static_cast<long>(std::count(
                              content.begin(), content.begin() + static_cast<long>(end), '\n'));
    // The library's text reads "[json.exception.parse_error.101] parse error at line 3, column 5:
    // syntax error while parsing ..."; the line is in the FileError already, keep the rest.
    std::string what = e.what();
    const std::size_t column = what.find("column ");
    const std::size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
    std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    if (column != std::string::npos && colon != std::string::npos)
      detail = what.substr(column, colon - column) + ": " + detail;
    throw FileError(displayName, line, "", "invalid JSON (" + detail + ")");
  } catch (const Json::exception& e) {
    throw jsonValueError(e, content, displayName);
  }
}

void JsonReader::fail(const std::string& key, const std::string& problem) const {
  throw FileError(file_, 0, key, problem);
}

void JsonReader::wrongType(const Json& value, const std::string& key, const char* expected) const {
  std::string found = value.type_name();
  if (value.is_primitive()) {
    std::string text = value.dump();
    if (text.size() > 40) text = text.substr(0, 40) + "...";
    found += " " + text;
  }
  fail(key, std::string("expected ") + expected + ", found " + found);
}

const Json& JsonReader::require(const Json& object, const std::string& path,
                                const char* key) const {
  const auto it = object.find(key);
  const std::string full = path.empty() ? std::string(key) : path + "." + key;
  if (it == object.end()) fail(full, "missing required key");
  if (it->is_null()) fail(full, "required key is null");
  return *it;
}

void JsonReader::expectObject(const Json& value, const std::string& key) const {
  if (!value.is_object()) wrongType(value, key, "an object");
}

void JsonReader::expectArray(const Json& value, const std::string& key) const {
  if (!value.is_array()) wrongType(value, key, "an array");
}

std::string JsonReader::string(const Json& value, const std::string& key) const {
  if (!value.is_string()) wrongType(value, key, "a string");
  return value.get<std::string>();
}

double JsonReader::number(const Json& value, const std::string& key) const {
  if (!value.is_number()) wrongType(value, key, "a number");
  const double v = value.get<double>();
  if (!std::isfinite(v)) fail(key, "number out of range");
  return v;
}

long long JsonReader::integer(const Json& value, const std::string& key) const {
  if (value.is_number_integer()) return value.get<long long>();
  if (value.is_number_unsigned()) {
    const auto u = value.get<unsigned long long>();
    if (u > static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
      fail(key, "integer out of range");
    return static_cast<long long>(u);
  }
  if (!value.is_number()) wrongType(value, key, "an integer");
  const double v = number(value, key);
  // Writers whose numbers are all doubles write 4.0 for 4.
  if (v != std::floor(v) || std::fabs(v) > 9.0e15) wrongType(value, key, "an integer");
  return static_cast<long long>(v);
}

bool JsonReader::boolean(const Json& value, const std::string& key) const {
  if (!value.is_boolean()) wrongType(value, key, "true or false");
  return value.get<bool>();
}

Eigen::Vector3d JsonReader::vector3(const Json& value, const std::string& key) const {
  if (!value.is_array() || value.size() != 3) wrongType(value, key, "an array of 3 numbers");
  return {number(value[0], key + "[0]"), number(value[1], key + "[1]"),
          number(value[2], key + "[2]")};
}

namespace {

// Invalid UTF-8 in a string (free text from a recorder) is replaced rather than refused.
std::string dumpScalar(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

void pretty(const Json& value, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  if (value.is_object() && !value.empty()) {
    out += "{\n";
    std::size_t i = 0;
    for (const auto& [key, child] : value.items()) {
      out += pad + dumpScalar(Json(key)) + ": ";
      pretty(child, indent + 2, out);
      out += ++i < value.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (value.is_array() && !value.empty()) {
    const bool flat =
        std::all_of(value.begin(), value.end(), [](const Json& e) { return e.is_primitive(); });
    if (flat) {
      out += "[";
      for (std::size_t i = 0; i < value.size(); ++i) out += (i ? ", " : "") + dumpScalar(value[i]);
      out += "]";
      return;
    }
    out += "[\n";
    for (std::size_t i = 0; i < value.size(); ++i) {
      out += pad;
      pretty(value[i], indent + 2, out);
      out += i + 1 < value.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    out += dumpScalar(value);
  }
}

}  // namespace

std::string prettyJson(const Json& value) {
  std::string out;
  pretty(value, 0, out);
  out += "\n";
  return out;
}

}  // namespace actuate::detail
