#include "io/ParamsJson.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/Error.h"

namespace actuate {

using nlohmann::json;

namespace {

json channelToJson(const ChannelDetectorParams& p) {
  return {{"sigma", p.sigma},
          {"k", p.k},
          {"n", p.n},
          {"two_sided", p.twoSided},
          {"background_s", p.backgroundSeconds},
          {"std_floor", p.stdFloor}};
}

// Reads obj[key] into out when present; a wrong type is an error naming "path.key".
template <typename T>
void take(const json& obj, const char* key, const std::string& path, const std::string& source,
          T& out) {
  auto it = obj.find(key);
  if (it == obj.end()) return;
  try {
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) throw std::runtime_error("expected true or false");
    } else if constexpr (std::is_arithmetic_v<T>) {
      if (!it->is_number()) throw std::runtime_error("expected a number");
      if constexpr (std::is_integral_v<T>)
        if (!it->is_number_integer()) throw std::runtime_error("expected an integer");
    }
    out = it->get<T>();
  } catch (const std::exception& e) {
    throw FileError(source, 0, path + key, e.what());
  }
}

void checkKeys(const json& obj, std::initializer_list<const char*> known, const std::string& path,
               const std::string& source) {
  if (!obj.is_object()) throw FileError(source, 0, path.empty() ? "(top)" : path.substr(0, path.size() - 1), "expected an object");
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw FileError(source, 0, path + it.key(), "unknown parameter");
  }
}

void channelFromJson(const json& obj, const std::string& path, const std::string& source,
                     ChannelDetectorParams& p) {
  checkKeys(obj, {"sigma", "k", "n", "two_sided", "background_s", "std_floor"}, path, source);
  take(obj, "sigma", path, source, p.sigma);
  take(obj, "k", path, source, p.k);
  take(obj, "n", path, source, p.n);
  take(obj, "two_sided", path, source, p.twoSided);
  take(obj, "background_s", path, source, p.backgroundSeconds);
  take(obj, "std_floor", path, source, p.stdFloor);
  if (!(p.sigma > 0)) throw FileError(source, 0, path + "sigma", "must be positive");
  if (p.k == 0 || p.k < -1) throw FileError(source, 0, path + "k", "must be positive (or -1 for a third)");
  if (p.n < 1) throw FileError(source, 0, path + "n", "must be at least 1");
  if (!(p.backgroundSeconds > 0)) throw FileError(source, 0, path + "background_s", "must be positive");
  if (!(p.stdFloor > 0)) throw FileError(source, 0, path + "std_floor", "must be positive");
}

}  // namespace

std::string detectionParamsToJson(const DetectionParams& p) {
  json j;
  j["spectrogram"] = {{"frame_s", p.spectrogram.frameSeconds},
                      {"hop_s", p.spectrogram.hopSeconds},
                      {"bins", p.spectrogram.bins},
                      {"window", toString(p.spectrogram.window)}};
  j["audio"] = channelToJson(p.audio);
  j["tactile"] = channelToJson(p.tactile);
  j["dense_tactile_cloud"] = p.densePerCell;
  return j.dump(2);
}

void detectionParamsFromJson(const std::string& text, const std::string& source,
                             DetectionParams& p) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    // nlohmann reports a byte offset; turn it into a line number.
    const std::size_t upto = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(upto), '\n'));
    throw FileError(source, line, "", std::string("invalid JSON: ") + e.what());
  }
  std::string path;
  if (j.is_object() && j.contains("detection")) {
    j = j["detection"];
    path = "detection.";
  }
  checkKeys(j, {"spectrogram", "audio", "tactile", "dense_tactile_cloud"}, path, source);
  if (j.contains("spectrogram")) {
    const json& s = j["spectrogram"];
    const std::string sp = path + "spectrogram.";
    checkKeys(s, {"frame_s", "hop_s", "bins", "window"}, sp, source);
    take(s, "frame_s", sp, source, p.spectrogram.frameSeconds);
    take(s, "hop_s", sp, source, p.spectrogram.hopSeconds);
    take(s, "bins", sp, source, p.spectrogram.bins);
    std::string window = toString(p.spectrogram.window);
    take(s, "window", sp, source, window);
    try {
      p.spectrogram.window = windowFromString(window);
    } catch (const Error& e) {
      throw FileError(source, 0, sp + "window", e.what());
    }
    if (!(p.spectrogram.frameSeconds > 0)) throw FileError(source, 0, sp + "frame_s", "must be positive");
    if (!(p.spectrogram.hopSeconds > 0)) throw FileError(source, 0, sp + "hop_s", "must be positive");
    if (p.spectrogram.bins < 1 || p.spectrogram.bins > 65536)
      throw FileError(source, 0, sp + "bins", "must be 1 to 65536");
  }
  if (j.contains("audio")) channelFromJson(j["audio"], path + "audio.", source, p.audio);
  if (j.contains("tactile")) channelFromJson(j["tactile"], path + "tactile.", source, p.tactile);
  take(j, "dense_tactile_cloud", path, source, p.densePerCell);
}

DetectionParams readDetectionParams(const std::filesystem::path& file,
                                    const DetectionParams& defaults) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file.string(), 0, "", "cannot open the parameters file");
  std::stringstream ss;
  ss << in.rdbuf();
  DetectionParams p = defaults;
  detectionParamsFromJson(ss.str(), file.string(), p);
  return p;
}

}  // namespace actuate
