#include "BagImport.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <system_error>

#include "AudioFile.h"
#include "JsonDetail.h"
#include "SessionIoDetail.h"
#include "SessionJson.h"
#include "SessionReaderDetail.h"
#include "SessionWriter.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using detail::Json;
using detail::JsonReader;

namespace {

constexpr const char* kStages[] = {"localize_start", "localize_end", "actuate_start",
                                   "actuate_end"};
// Chunk times and their place in the stream may drift apart this much before a warning.
constexpr double kAudioDriftWarning = 0.1;

// ---------------------------------------------------------------------------------------------
// The map

std::string strictString(const JsonReader& json, const Json& obj, const std::string& prefix,
                         const char* key, bool required) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) {
    if (required) json.fail(prefix + key, "missing (required)");
    return {};
  }
  std::string text = json.string(*it, prefix + key);
  if (text.empty()) json.fail(prefix + key, "empty");
  return text;
}

std::vector<int> parseCells(const JsonReader& json, const Json& value, const std::string& key,
                            int cellCount) {
  json.expectArray(value, key);
  if (static_cast<int>(value.size()) != cellCount)
    json.fail(key, std::to_string(value.size()) + " indices for " + std::to_string(cellCount) +
                       " cells (one per cell, in cell order)");
  std::vector<int> cells;
  std::set<long long> seen;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const long long c = json.integer(value[i], k);
    if (c < 0 || c > 1 << 24) json.fail(k, std::to_string(c) + " is not an element index");
    if (!seen.insert(c).second) json.fail(k, "element " + std::to_string(c) + " is used twice");
    cells.push_back(static_cast<int>(c));
  }
  return cells;
}

std::string arrayNames(const Session& s) {
  std::string names;
  for (const auto& a : s.arrays) names += (names.empty() ? "" : ", ") + a.name;
  return names;
}

BagMap parseRos(const JsonReader& json, const Json& ros, const Session& manifest,
                const std::string& source) {
  BagMap map;
  detail::checkKeys(ros, {"audio", "tactile", "poses", "trials", "stamp", "time_zero"}, "ros.",
                    source, "unknown key");
  const auto section = [&](const char* key) -> const Json& {
    const Json& v = json.require(ros, "ros", key);
    json.expectObject(v, std::string("ros.") + key);
    return v;
  };
  if (const auto it = ros.find("stamp"); it != ros.end()) {
    const std::string s = json.string(*it, "ros.stamp");
    if (s == "header")
      map.stamp = BagMap::Stamp::Header;
    else if (s == "record")
      map.stamp = BagMap::Stamp::Record;
    else
      json.fail("ros.stamp", "'" + s + "' is neither \"header\" nor \"record\"");
  }
  if (const auto it = ros.find("time_zero"); it != ros.end()) {
    const std::string s = json.string(*it, "ros.time_zero");
    if (s == "first_message")
      map.timeZero = BagMap::TimeZero::FirstMessage;
    else if (s == "bag_start")
      map.timeZero = BagMap::TimeZero::BagStart;
    else
      json.fail("ros.time_zero", "'" + s + "' is neither \"first_message\" nor \"bag_start\"");
  }

  {  // audio
    const Json& a = section("audio");
    detail::checkKeys(a, {"topic", "info_topic", "field", "sample_rate", "channels", "width",
                          "format"},
                      "ros.audio.", source, "unknown key");
    map.audio.topic = strictString(json, a, "ros.audio.", "topic", true);
    map.audio.infoTopic = strictString(json, a, "ros.audio.", "info_topic", false);
    // Empty: "data", or "audio.data" for AudioDataStamped, decided by the first message.
    map.audio.field = strictString(json, a, "ros.audio.", "field", false);
    if (const auto it = a.find("sample_rate"); it != a.end()) {
      const double r = json.number(*it, "ros.audio.sample_rate");
      if (!(r >= 1 && r < 1e7)) json.fail("ros.audio.sample_rate", "not a sample rate in Hz");
      map.audio.sampleRate = r;
    }
    if (const auto it = a.find("channels"); it != a.end()) {
      const long long c = json.integer(*it, "ros.audio.channels");
      if (c < 1 || c > 1024) json.fail("ros.audio.channels", "not a channel count from 1 to 1024");
      map.audio.channels = static_cast<int>(c);
    }
    if (const auto it = a.find("width"); it != a.end()) {
      const long long w = json.integer(*it, "ros.audio.width");
      if (w < 2 || w > 4) json.fail("ros.audio.width", "not 2, 3 or 4 bytes per sample");
      map.audio.width = static_cast<int>(w);
    }
    map.audio.format = strictString(json, a, "ros.audio.", "format", false);
    static const std::set<std::string> formats = {"S16LE", "S24LE", "S32LE", "F32LE", "wave",
                                                  "mp3"};
    if (!map.audio.format.empty() && !formats.count(map.audio.format))
      json.fail("ros.audio.format", "'" + map.audio.format +
                                        "' is none of S16LE, S24LE, S32LE, F32LE, wave, mp3");
  }

  {  // tactile
    const Json& t = section("tactile");
    if (t.contains("topic")) {  // one topic for all arrays
      detail::checkKeys(t, {"topic", "field", "name_field", "cells"}, "ros.tactile.", source,
                        "unknown key");
      BagMap::Tactile entry;
      entry.topic = strictString(json, t, "ros.tactile.", "topic", true);
      entry.field = strictString(json, t, "ros.tactile.", "field", true);
      entry.nameField = strictString(json, t, "ros.tactile.", "name_field", true);
      if (const auto it = t.find("cells"); it != t.end()) {
        const int n = manifest.arrays.front().cellCount();
        for (const auto& a : manifest.arrays)
          if (a.cellCount() != n)
            json.fail("ros.tactile.cells", "one cell order for arrays of different sizes (" +
                                               a.name + " has " + std::to_string(a.cellCount()) +
                                               " cells, " + manifest.arrays.front().name + " " +
                                               std::to_string(n) + ")");
        entry.cells = parseCells(json, *it, "ros.tactile.cells", n);
      }
      map.tactile.push_back(entry);
    } else {
      for (const auto& item : t.items())
        if (manifest.arrayIndex(item.key()) < 0)
          json.fail("ros.tactile." + item.key(),
                    "unknown key: no array of that name (tactile.arrays has " +
                        arrayNames(manifest) + ")");
      for (const auto& array : manifest.arrays) {
        const std::string key = "ros.tactile." + array.name;
        const auto it = t.find(array.name);
        if (it == t.end()) json.fail(key, "missing: every array needs its topic");
        json.expectObject(*it, key);
        detail::checkKeys(*it, {"topic", "field", "cells"}, key + ".", source, "unknown key");
        BagMap::Tactile entry;
        entry.array = array.name;
        entry.topic = strictString(json, *it, key + ".", "topic", true);
        entry.field = strictString(json, *it, key + ".", "field", true);
        if (const auto c = it->find("cells"); c != it->end())
          entry.cells = parseCells(json, *c, key + ".cells", array.cellCount());
        map.tactile.push_back(entry);
      }
    }
  }

  {  // poses
    const Json& p = section("poses");
    if (p.contains("frames")) {
      detail::checkKeys(p, {"topic", "static_topic", "base_frame", "frames"}, "ros.poses.", source,
                        "unknown key");
      if (p.contains("topic")) map.poses.topic = strictString(json, p, "ros.poses.", "topic", true);
      if (p.contains("static_topic"))
        map.poses.staticTopic = strictString(json, p, "ros.poses.", "static_topic", true);
      map.poses.baseFrame = strictString(json, p, "ros.poses.", "base_frame", true);
      const Json& frames = p["frames"];
      json.expectObject(frames, "ros.poses.frames");
      for (const auto& item : frames.items())
        if (manifest.arrayIndex(item.key()) < 0)
          json.fail("ros.poses.frames." + item.key(),
                    "unknown key: no array of that name (tactile.arrays has " +
                        arrayNames(manifest) + ")");
      for (const auto& array : manifest.arrays) {
        if (!frames.contains(array.name))
          json.fail("ros.poses.frames." + array.name, "missing: every array needs its frame");
        map.poses.frames.emplace_back(
            array.name, strictString(json, frames, "ros.poses.frames.", array.name.c_str(), true));
      }
    } else {
      if (p.contains("topic") || p.contains("static_topic"))
        json.fail("ros.poses.frames",
                  "missing: poses from TF need the array frames (or give a PoseStamped topic per "
                  "array: {\"f1\": {\"topic\": ...}})");
      if (p.contains("base_frame"))
        map.poses.baseFrame = strictString(json, p, "ros.poses.", "base_frame", true);
      for (const auto& item : p.items())
        if (item.key() != "base_frame" && manifest.arrayIndex(item.key()) < 0)
          json.fail("ros.poses." + item.key(),
                    "unknown key: neither frames, topic, static_topic, base_frame nor an array (" +
                        arrayNames(manifest) + ")");
      for (const auto& array : manifest.arrays) {
        const std::string key = "ros.poses." + array.name;
        const auto it = p.find(array.name);
        if (it == p.end()) json.fail(key, "missing: every array needs its PoseStamped topic");
        json.expectObject(*it, key);
        detail::checkKeys(*it, {"topic"}, key + ".", source, "unknown key");
        map.poses.poseTopics.emplace_back(array.name,
                                          strictString(json, *it, key + ".", "topic", true));
      }
      map.poses.topic.clear();
      map.poses.staticTopic.clear();
    }
  }

  {  // trials
    const Json& t = section("trials");
    detail::checkKeys(t, {"topic", "field", "csv"}, "ros.trials.", source, "unknown key");
    map.trials.topic = strictString(json, t, "ros.trials.", "topic", false);
    map.trials.csv = strictString(json, t, "ros.trials.", "csv", false);
    if (t.contains("field")) map.trials.field = strictString(json, t, "ros.trials.", "field", true);
    if (map.trials.topic.empty() == map.trials.csv.empty())
      json.fail("ros.trials", "give exactly one of topic (stage markers) and csv (a trials.csv)");
    if (!map.trials.csv.empty() && t.contains("field"))
      json.fail("ros.trials.field", "only with topic");
  }
  return map;
}

BagImportMap parseMapDocument(const Json& doc, const std::string& source) {
  const JsonReader json(source);
  if (!doc.is_object()) json.fail("", "expected a JSON object at the top level");
  BagImportMap out;
  Json manifest = doc;
  const auto ros = manifest.find("ros");
  if (ros == manifest.end()) json.fail("ros", "missing: the map's ros section names the topics");
  const Json rosSection = *ros;
  manifest.erase("ros");
  out.manifest.audio.channel = detail::parseSessionManifest(json, manifest, out.manifest);
  json.expectObject(rosSection, "ros");
  out.ros = parseRos(json, rosSection, out.manifest, source);
  out.manifestJson = detail::prettyJson(manifest);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Reading values out of messages

std::string where(const RosMessage& m) {
  return m.topic + " message " + std::to_string(m.index) + " at " + formatRosTime(m.recordNs);
}

[[noreturn]] void messageFail(const std::string& bag, const RosMessage& m, const std::string& field,
                              const std::string& problem) {
  throw FileError(bag, 0, where(m) + (field.empty() ? "" : ": " + field), problem);
}

const char* kindName(RosValue::Kind k) {
  switch (k) {
    case RosValue::Kind::Number: return "a number";
    case RosValue::Kind::String: return "a string";
    case RosValue::Kind::Time: return "a time";
    case RosValue::Kind::Bytes: return "a byte array";
    case RosValue::Kind::Numbers: return "a numeric array";
    case RosValue::Kind::List: return "a list";
    case RosValue::Kind::Message: return "a message";
  }
  return "a value";
}

std::string fieldNames(const RosValue& v) {
  std::string names;
  for (const auto& n : v.names) names += (names.empty() ? "" : ", ") + n;
  return names;
}

const RosValue& fieldOf(const std::string& bag, const RosMessage& m, const RosValue& value,
                        const std::string& path, const std::string& shownPath) {
  const RosValue* v = value.at(path);
  if (!v) messageFail(bag, m, shownPath, "no such field in " + m.type + " (its fields: " +
                                            fieldNames(value) + ")");
  return *v;
}

double numberOf(const std::string& bag, const RosMessage& m, const RosValue& value,
                const std::string& path, const std::string& shownPath) {
  const RosValue& v = fieldOf(bag, m, value, path, shownPath);
  if (v.kind != RosValue::Kind::Number)
    messageFail(bag, m, shownPath, std::string("not a number (") + kindName(v.kind) + ")");
  if (!std::isfinite(v.number)) messageFail(bag, m, shownPath, "not finite");
  return v.number;
}

std::string stringOf(const std::string& bag, const RosMessage& m, const RosValue& value,
                     const std::string& path, const std::string& shownPath) {
  const RosValue& v = fieldOf(bag, m, value, path, shownPath);
  if (v.kind != RosValue::Kind::String)
    messageFail(bag, m, shownPath, std::string("not a string (") + kindName(v.kind) + ")");
  return v.text;
}

std::int64_t timeOf(const std::string& bag, const RosMessage& m, const RosValue& value,
                    const std::string& path, const std::string& shownPath) {
  const RosValue& v = fieldOf(bag, m, value, path, shownPath);
  if (v.kind != RosValue::Kind::Time)
    messageFail(bag, m, shownPath, std::string("not a time (") + kindName(v.kind) + ")");
  return v.nanoseconds;
}

std::string frameId(std::string id) {
  // tf2 ignores a leading slash ("/base_link" is "base_link").
  while (!id.empty() && id.front() == '/') id.erase(0, 1);
  return id;
}

// ---------------------------------------------------------------------------------------------
// Poses

struct Sample {
  std::int64_t ns;
  Pose pose;
};

// One tree edge: the pose of `child` in `parent` over time (one sample for a static edge).
struct Edge {
  std::string parent;
  bool isStatic = false;
  std::string topic;  // where it came from, for messages
  std::vector<Sample> samples;
};

Pose compose(const Pose& a, const Pose& b) {
  Pose p;
  p.position = a.rotation * b.position + a.position;
  p.rotation = a.rotation * b.rotation;
  return p;
}

Pose inverse(const Pose& a) {
  Pose p;
  p.rotation = a.rotation.conjugate();
  p.position = -(p.rotation * a.position);
  return p;
}

// The edge at time t: the exact sample at a sample time (so that edges published together
// compose without interpolation error), interpolated between samples, held outside. `cursor`
// advances with t (rows come in increasing time).
Pose edgeAt(const Edge& e, std::int64_t t, std::size_t& cursor) {
  const auto& s = e.samples;
  if (s.size() == 1 || t <= s.front().ns) return s.front().pose;
  if (t >= s.back().ns) return s.back().pose;
  while (cursor + 1 < s.size() && s[cursor + 1].ns <= t) ++cursor;
  if (s[cursor].ns == t) return s[cursor].pose;
  const Sample& a = s[cursor];
  const Sample& b = s[cursor + 1];
  const double f = static_cast<double>(t - a.ns) / static_cast<double>(b.ns - a.ns);
  Pose p;
  p.position = a.pose.position + f * (b.pose.position - a.pose.position);
  p.rotation = a.pose.rotation.slerp(f, b.pose.rotation);
  return p;
}

Pose poseOf(const std::string& bag, const RosMessage& m, const RosValue& v,
            const std::string& positionPath, const std::string& rotationPath,
            const std::string& prefix) {
  const auto num = [&](const std::string& path) {
    return numberOf(bag, m, v, path, prefix + path);
  };
  Pose p;
  p.position = {num(positionPath + ".x"), num(positionPath + ".y"), num(positionPath + ".z")};
  const Eigen::Quaterniond q(num(rotationPath + ".w"), num(rotationPath + ".x"),
                             num(rotationPath + ".y"), num(rotationPath + ".z"));
  if (q.norm() < 1e-12) messageFail(bag, m, prefix + rotationPath, "zero quaternion");
  p.rotation = q.normalized();
  return p;
}

// ---------------------------------------------------------------------------------------------
// Audio

struct AudioLayout {
  double rate = 0;
  int channels = 1;
  std::string format;  // S16LE, S24LE, S32LE, F32LE, mp3
};

int widthOf(const std::string& format) {
  return format == "S16LE" ? 2 : format == "S24LE" ? 3 : 4;
}

// Little-endian samples as floats in [-1, 1], the scaling the WAV reader uses.
float decodeSample(const std::uint8_t* p, const std::string& format) {
  if (format == "S16LE")
    return static_cast<float>(static_cast<std::int16_t>(p[0] | (p[1] << 8)) / 32768.0);
  if (format == "S24LE") {
    std::int32_t v = p[0] | (p[1] << 8) | (p[2] << 16);
    if (v & 0x800000) v -= 0x1000000;
    return static_cast<float>(v / 8388608.0);
  }
  std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                    (static_cast<std::uint32_t>(p[2]) << 16) |
                    (static_cast<std::uint32_t>(p[3]) << 24);
  if (format == "F32LE") {
    float f;
    std::memcpy(&f, &u, sizeof f);
    return f;
  }
  return static_cast<float>(static_cast<std::int32_t>(u) / 2147483648.0);
}

std::string encodingFor(const std::string& format) {
  return format == "S16LE" ? "pcm16" : format == "S24LE" ? "pcm24" : "float32";
}

// ---------------------------------------------------------------------------------------------

std::string topicList(const std::vector<BagTopicInfo>& topics) {
  std::string list;
  for (std::size_t i = 0; i < topics.size() && i < 12; ++i)
    list += (i ? ", " : "") + topics[i].topic;
  if (topics.size() > 12) list += ", ...";
  return list.empty() ? "none" : list;
}

double seconds(std::int64_t ns, std::int64_t zero) {
  return static_cast<double>(ns - zero) / 1e9;
}

struct Marker {
  std::int64_t ns;
  int stage;
  RosMessage where;  // value cleared: for messages only
};

struct TactileStream {
  std::vector<std::int64_t> times;
  std::vector<float> values;  // times.size() x cells
  const RosMessage* last = nullptr;
  std::int64_t lastNs = 0;
  std::size_t lastIndex = 0;
  std::string topic;
};

}  // namespace

BagImportMap parseBagMap(const std::string& json, const std::string& source) {
  return parseMapDocument(detail::parseJson(json, source), source);
}

BagImportMap readBagMap(const fs::path& file) {
  const std::string name = detail::displayPath(file);
  return parseMapDocument(detail::readJsonFile(file, name), name);
}

Session importBag(const RosBag& bag, const BagImportMap& map, const BagProgress& progress) {
  const std::string bagName = detail::displayPath(bag.path());
  const BagMap& ros = map.ros;
  Session session = map.manifest;
  session.audio = AudioSignal{};
  session.tactile = TactileData{};
  session.poses.clear();
  session.trials.clear();
  session.warnings.clear();
  session.groundTruth.reset();
  const int audioChannel = map.manifest.audio.channel;

  // Every topic named must be in the bag; the key says which part of the map named it.
  const std::vector<BagTopicInfo> infos = bag.topics();
  const auto has = [&](const std::string& topic) {
    return std::any_of(infos.begin(), infos.end(),
                       [&](const BagTopicInfo& i) { return i.topic == topic; });
  };
  std::vector<std::string> topics;
  const auto need = [&](const std::string& topic, const std::string& key) {
    if (!has(topic))
      throw FileError(bagName, 0, key,
                      "topic " + topic + " is not in the bag (it has " + topicList(infos) + ")");
    if (std::find(topics.begin(), topics.end(), topic) == topics.end()) topics.push_back(topic);
  };
  need(ros.audio.topic, "ros.audio.topic");
  if (!ros.audio.infoTopic.empty()) need(ros.audio.infoTopic, "ros.audio.info_topic");
  for (const auto& t : ros.tactile)
    need(t.topic, t.array.empty() ? "ros.tactile.topic" : "ros.tactile." + t.array + ".topic");
  const bool fromTf = !ros.poses.frames.empty();
  if (fromTf) {
    need(ros.poses.topic, "ros.poses.topic");
    if (has(ros.poses.staticTopic)) need(ros.poses.staticTopic, "ros.poses.static_topic");
  }
  for (const auto& [array, topic] : ros.poses.poseTopics) need(topic, "ros.poses." + array + ".topic");
  if (!ros.trials.topic.empty()) need(ros.trials.topic, "ros.trials.topic");

  const bool byHeader = ros.stamp == BagMap::Stamp::Header;
  const auto timeOfMessage = [&](const RosMessage& m) {
    return byHeader && m.headerStampNs ? *m.headerStampNs : m.recordNs;
  };

  // --- What the pass over the bag collects ---
  // Audio
  std::optional<AudioLayout> infoLayout;
  std::vector<float> audioSamples;  // the chosen channel
  std::vector<std::uint8_t> mp3;
  std::vector<double> numericAudio;  // interleaved, for numeric arrays (scaled at the end)
  std::vector<std::pair<std::int64_t, std::size_t>> chunkStarts;  // time, frame offset
  std::size_t audioFrames = 0;
  std::string audioField = ros.audio.field;
  std::optional<AudioLayout> layout;  // fixed by the first audio message
  // Tactile, one stream per array of the manifest
  std::vector<TactileStream> tactile(session.arrays.size());
  std::map<std::string, std::size_t> tactileTopic;  // per-array topics: topic -> array
  // Poses
  std::map<std::string, Edge> edges;  // by child frame
  std::vector<std::vector<Sample>> stamped(session.arrays.size());
  std::map<std::string, std::size_t> poseTopic;
  for (std::size_t a = 0; a < ros.poses.poseTopics.size(); ++a)
    poseTopic[ros.poses.poseTopics[a].second] =
        static_cast<std::size_t>(session.arrayIndex(ros.poses.poseTopics[a].first));
  // Trials
  std::vector<Marker> markers;
  std::vector<std::int64_t> dataTimes;  // the earliest time of each data stream, for time zero

  const bool oneTactileTopic = ros.tactile.size() == 1 && ros.tactile.front().array.empty();
  if (!oneTactileTopic)
    for (const auto& t : ros.tactile)
      tactileTopic[t.topic] = static_cast<std::size_t>(session.arrayIndex(t.array));
  for (const auto& t : ros.tactile)
    for (std::size_t a = 0; a < tactile.size(); ++a)
      if (t.array.empty() || t.array == session.arrays[a].name) tactile[a].topic = t.topic;
  // The map's per-array entries by array name (a map built in code may list them in any order).
  const auto frameOf = [&](const std::string& array) {
    for (const auto& [name, frame] : ros.poses.frames)
      if (name == array) return frame;
    throw FileError(bagName, 0, "ros.poses.frames." + array, "missing: every array needs its frame");
  };
  const auto poseTopicOf = [&](const std::string& array) {
    for (const auto& [name, topic] : ros.poses.poseTopics)
      if (name == array) return topic;
    throw FileError(bagName, 0, "ros.poses." + array, "missing: every array needs its topic");
  };
  if (ros.tactile.empty()) throw FileError(bagName, 0, "ros.tactile", "no tactile topics");
  for (const auto& t : ros.tactile)
    if (!t.array.empty() && session.arrayIndex(t.array) < 0)
      throw FileError(bagName, 0, "ros.tactile." + t.array, "no array of that name in the manifest");
  for (const auto& [name, topic] : ros.poses.poseTopics)
    if (session.arrayIndex(name) < 0)
      throw FileError(bagName, 0, "ros.poses." + name, "no array of that name in the manifest");
  for (const auto& array : session.arrays) {
    if (!oneTactileTopic &&
        std::none_of(ros.tactile.begin(), ros.tactile.end(),
                     [&](const BagMap::Tactile& t) { return t.array == array.name; }))
      throw FileError(bagName, 0, "ros.tactile." + array.name, "missing: every array needs its topic");
    if (fromTf) frameOf(array.name);
    else poseTopicOf(array.name);
  }

  const auto layoutFromMap = [&]() {
    AudioLayout l;
    std::string format = ros.audio.format;
    if (format == "wave" || (format.empty() && ros.audio.width))
      format = ros.audio.width.value_or(2) == 2 ? "S16LE"
               : *ros.audio.width == 3          ? "S24LE"
                                                : "S32LE";
    l.format = format.empty() ? "S16LE" : format;
    l.channels = ros.audio.channels.value_or(1);
    l.rate = ros.audio.sampleRate.value_or(0);
    return l;
  };

  const auto onAudio = [&](const RosMessage& m) {
    if (!layout) {
      AudioLayout l = layoutFromMap();
      if (infoLayout) {  // the info topic's layout; the map's keys must agree with it
        const auto clash = [&](const char* key, const std::string& mapValue,
                               const std::string& infoValue) {
          throw FileError(bagName, 0, std::string("ros.audio.") + key,
                          "the map says " + mapValue + ", " + ros.audio.infoTopic + " says " +
                              infoValue);
        };
        if (ros.audio.sampleRate && *ros.audio.sampleRate != infoLayout->rate)
          clash("sample_rate", detail::messageNumber(*ros.audio.sampleRate),
                detail::messageNumber(infoLayout->rate));
        if (ros.audio.channels && *ros.audio.channels != infoLayout->channels)
          clash("channels", std::to_string(*ros.audio.channels),
                std::to_string(infoLayout->channels));
        if ((!ros.audio.format.empty() || ros.audio.width) && l.format != infoLayout->format)
          clash("format", l.format, infoLayout->format);
        l = *infoLayout;
      } else if (!ros.audio.infoTopic.empty()) {
        messageFail(bagName, m, "",
                    "its info topic " + ros.audio.infoTopic +
                        " (which gives its rate and format) has no messages");
      }
      if (l.format != "mp3" && !(l.rate > 0))
        throw FileError(bagName, 0, "ros.audio.sample_rate",
                        "no sample rate: give it in the map or name an info_topic");
      if (audioChannel >= l.channels)
        throw FileError(bagName, 0, "audio.channel",
                        "channel " + std::to_string(audioChannel) + " does not exist: " +
                            ros.audio.topic + " has " + std::to_string(l.channels) +
                            " channel(s)");
      layout = l;
      // Room for the whole stream at once, from the topic's bytes: grown by doubling, the
      // samples of an hour (638 MB) would be copied, both copies held, at each step.
      if (l.format != "mp3")
        for (const BagTopicInfo& info : infos)
          if (info.topic == ros.audio.topic)
            audioSamples.reserve(static_cast<std::size_t>(
                info.bytes / static_cast<std::uint64_t>(widthOf(l.format) * l.channels) +
                static_cast<std::uint64_t>(l.rate)));  // and a second's lead (see Audio below)
      if (audioField.empty())
        audioField = m.value.field("audio") && m.value.at("audio.data") ? "audio.data" : "data";
    }
    const RosValue& v = fieldOf(bagName, m, m.value, audioField, audioField);
    const std::size_t channels = static_cast<std::size_t>(layout->channels);
    const std::size_t ch = static_cast<std::size_t>(audioChannel);
    const std::int64_t t = timeOfMessage(m);
    if (!chunkStarts.empty() && t < chunkStarts.back().first)
      messageFail(bagName, m, byHeader && m.headerStampNs ? "header.stamp" : "",
                  "time goes backwards (previous message at " +
                      formatRosTime(chunkStarts.back().first) + ")");
    chunkStarts.emplace_back(t, audioFrames);
    if (v.kind == RosValue::Kind::Bytes) {
      if (layout->format == "mp3") {
        mp3.insert(mp3.end(), v.bytes.begin(), v.bytes.end());
        return;
      }
      const std::size_t width = static_cast<std::size_t>(widthOf(layout->format));
      const std::size_t frameBytes = width * channels;
      if (v.bytes.size() % frameBytes != 0)
        messageFail(bagName, m, audioField,
                    std::to_string(v.bytes.size()) + " bytes are not whole frames of " +
                        std::to_string(frameBytes) + " bytes (" + layout->format + ", " +
                        std::to_string(channels) + " channel(s))");
      const std::size_t frames = v.bytes.size() / frameBytes;
      const std::uint8_t* p = v.bytes.data() + ch * width;
      for (std::size_t i = 0; i < frames; ++i, p += frameBytes)
        audioSamples.push_back(decodeSample(p, layout->format));
      audioFrames += frames;
      return;
    }
    const auto numbers = v.asNumbers();
    if (!numbers || v.kind == RosValue::Kind::Number)
      messageFail(bagName, m, audioField,
                  std::string("not a sample array (") + kindName(v.kind) + ")");
    if (layout->format == "mp3")
      messageFail(bagName, m, audioField, "mp3 audio needs a byte array (uint8[])");
    if (numbers->size() % channels != 0)
      messageFail(bagName, m, audioField,
                  std::to_string(numbers->size()) + " samples are not whole frames of " +
                      std::to_string(channels) + " channel(s)");
    for (std::size_t i = ch; i < numbers->size(); i += channels) numericAudio.push_back((*numbers)[i]);
    audioFrames += numbers->size() / channels;
  };

  const auto onInfo = [&](const RosMessage& m) {
    AudioLayout l;
    l.channels = static_cast<int>(numberOf(bagName, m, m.value, "channels", "channels"));
    l.rate = numberOf(bagName, m, m.value, "sample_rate", "sample_rate");
    std::string coding = stringOf(bagName, m, m.value, "coding_format", "coding_format");
    std::transform(coding.begin(), coding.end(), coding.begin(), ::tolower);
    if (coding == "mp3") {
      l.format = "mp3";
    } else {
      if (!coding.empty() && coding != "wave" && coding != "wav" && coding != "raw" &&
          coding != "pcm")
        messageFail(bagName, m, "coding_format",
                    "'" + coding + "' is neither wave nor mp3 (the codings the import reads)");
      l.format = stringOf(bagName, m, m.value, "sample_format", "sample_format");
      if (l.format != "S16LE" && l.format != "S24LE" && l.format != "S32LE" && l.format != "F32LE")
        messageFail(bagName, m, "sample_format",
                    "'" + l.format + "' is none of S16LE, S24LE, S32LE, F32LE");
    }
    if (l.channels < 1) messageFail(bagName, m, "channels", "no channels");
    if (!(l.rate > 0) && l.format != "mp3") messageFail(bagName, m, "sample_rate", "not positive");
    if (!infoLayout) {
      infoLayout = l;
    } else if (infoLayout->rate != l.rate || infoLayout->channels != l.channels ||
               infoLayout->format != l.format) {
      messageFail(bagName, m, "",
                  "the audio's layout changes mid-bag (" + l.format + ", " +
                      std::to_string(l.channels) + " channel(s), " +
                      detail::messageNumber(l.rate) + " Hz after " + infoLayout->format + ", " +
                      std::to_string(infoLayout->channels) + ", " +
                      detail::messageNumber(infoLayout->rate) + " Hz)");
    }
  };

  const auto onTactile = [&](const RosMessage& m, const BagMap::Tactile& entry, std::size_t a) {
    const TactileArrayLayout& array = session.arrays[a];
    const RosValue& v = fieldOf(bagName, m, m.value, entry.field, entry.field);
    const auto numbers = v.asNumbers();
    if (!numbers || v.kind == RosValue::Kind::Number)
      messageFail(bagName, m, entry.field,
                  std::string("not a numeric array (") + kindName(v.kind) + ")");
    const std::size_t n = static_cast<std::size_t>(array.cellCount());
    if (entry.cells.empty()) {
      if (numbers->size() != n)
        messageFail(bagName, m, entry.field,
                    std::to_string(numbers->size()) + " values, array " + array.name + " has " +
                        std::to_string(n) + " cells (give ros.tactile cells to pick them)");
    } else {
      const int highest = *std::max_element(entry.cells.begin(), entry.cells.end());
      if (numbers->size() <= static_cast<std::size_t>(highest))
        messageFail(bagName, m, entry.field,
                    std::to_string(numbers->size()) + " values, the cell order of array " +
                        array.name + " needs element " + std::to_string(highest));
    }
    TactileStream& s = tactile[a];
    const std::int64_t t = timeOfMessage(m);
    if (!s.times.empty() && t <= s.times.back())
      messageFail(bagName, m, byHeader && m.headerStampNs ? "header.stamp" : "",
                  std::string(t == s.times.back() ? "time repeats" : "time goes backwards") +
                      " for array " + array.name + " (its previous message, " +
                      std::to_string(s.lastIndex) + ", at " + formatRosTime(s.times.back()) +
                      "): its times must strictly increase");
    s.times.push_back(t);
    s.lastIndex = m.index;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = (*numbers)[entry.cells.empty() ? i : static_cast<std::size_t>(entry.cells[i])];
      if (!std::isfinite(x))
        messageFail(bagName, m, entry.field + "[" + std::to_string(i) + "]", "not finite");
      s.values.push_back(static_cast<float>(x));
    }
  };

  const auto onTf = [&](const RosMessage& m, bool isStatic) {
    const RosValue& list = fieldOf(bagName, m, m.value, "transforms", "transforms");
    if (list.kind != RosValue::Kind::List)
      messageFail(bagName, m, "transforms", std::string("not a list (") + kindName(list.kind) + ")");
    for (std::size_t i = 0; i < list.items.size(); ++i) {
      const RosValue& tr = list.items[i];
      const std::string prefix = "transforms[" + std::to_string(i) + "].";
      const std::string parent = frameId(stringOf(bagName, m, tr, "header.frame_id", prefix + "header.frame_id"));
      const std::string child = frameId(stringOf(bagName, m, tr, "child_frame_id", prefix + "child_frame_id"));
      if (child.empty() || parent.empty())
        messageFail(bagName, m, prefix + (child.empty() ? "child_frame_id" : "header.frame_id"),
                    "empty frame id");
      if (child == parent) messageFail(bagName, m, prefix + "child_frame_id", "a frame's own parent");
      const std::int64_t t =
          byHeader ? timeOf(bagName, m, tr, "header.stamp", prefix + "header.stamp") : m.recordNs;
      const Pose pose = poseOf(bagName, m, tr, "transform.translation", "transform.rotation", prefix);
      auto [it, fresh] = edges.try_emplace(child);
      Edge& e = it->second;
      if (fresh) {
        e.parent = parent;
        e.isStatic = isStatic;
        e.topic = m.topic;
      } else if (e.parent != parent) {
        messageFail(bagName, m, prefix + "header.frame_id",
                    "frame " + child + " gets a second parent, " + parent + " (it is a child of " +
                        e.parent + "): a frame has one parent in a TF tree");
      } else if (e.isStatic != isStatic) {
        messageFail(bagName, m, prefix + "child_frame_id",
                    "frame " + child + " is published both on " + e.topic + " and on " + m.topic);
      }
      if (isStatic) {  // static transforms are timeless: the latest replaces
        e.samples.assign(1, Sample{t, pose});
        continue;
      }
      if (!e.samples.empty()) {
        const std::int64_t last = e.samples.back().ns;
        if (t == last) continue;  // a repeated stamp: tf2 ignores it too
        if (t < last)
          messageFail(bagName, m, prefix + "header.stamp",
                      "time goes backwards for " + parent + " -> " + child + " (" +
                          formatRosTime(t) + " after " + formatRosTime(last) + ")");
      }
      e.samples.push_back(Sample{t, pose});
    }
  };

  const auto onPoseStamped = [&](const RosMessage& m, std::size_t a) {
    if (!ros.poses.baseFrame.empty()) {
      const std::string frame = frameId(stringOf(bagName, m, m.value, "header.frame_id", "header.frame_id"));
      if (frame != frameId(ros.poses.baseFrame))
        messageFail(bagName, m, "header.frame_id",
                    "pose in frame '" + frame + "', not in the base frame " + ros.poses.baseFrame);
    }
    const std::int64_t t = timeOfMessage(m);
    auto& samples = stamped[a];
    if (!samples.empty() && t <= samples.back().ns)
      messageFail(bagName, m, byHeader && m.headerStampNs ? "header.stamp" : "",
                  std::string(t == samples.back().ns ? "time repeats" : "time goes backwards") +
                      " (previous message at " + formatRosTime(samples.back().ns) + ")");
    samples.push_back(Sample{t, poseOf(bagName, m, m.value, "pose.position", "pose.orientation", "")});
  };

  const auto onMarker = [&](const RosMessage& m) {
    const std::string stage = stringOf(bagName, m, m.value, ros.trials.field, ros.trials.field);
    const auto it = std::find(std::begin(kStages), std::end(kStages), stage);
    if (it == std::end(kStages)) return;  // another state of the behaviour
    Marker marker{timeOfMessage(m), static_cast<int>(it - std::begin(kStages)), RosMessage{}};
    marker.where.topic = m.topic;
    marker.where.index = m.index;
    marker.where.recordNs = m.recordNs;
    if (!markers.empty() && marker.ns < markers.back().ns)
      messageFail(bagName, m, byHeader && m.headerStampNs ? "header.stamp" : "",
                  "time goes backwards (previous marker at " +
                      formatRosTime(markers.back().ns) + ")");
    markers.push_back(std::move(marker));
  };

  // The info topic first, on its own: recorders latch it, and a bag may hold it after the first
  // audio chunk (both at the same record time, or the info published late).
  if (!ros.audio.infoTopic.empty()) {
    bag.read({ros.audio.infoTopic}, onInfo);
    topics.erase(std::remove(topics.begin(), topics.end(), ros.audio.infoTopic), topics.end());
  }
  bag.read(
      topics,
      [&](const RosMessage& m) {
        if (m.topic == ros.audio.topic) onAudio(m);
        if (oneTactileTopic) {
          const BagMap::Tactile& entry = ros.tactile.front();
          if (m.topic == entry.topic) {
            const std::string name =
                stringOf(bagName, m, m.value, entry.nameField, entry.nameField);
            const int a = session.arrayIndex(name);
            if (a >= 0) onTactile(m, entry, static_cast<std::size_t>(a));
          }
        } else if (const auto it = tactileTopic.find(m.topic); it != tactileTopic.end()) {
          for (const auto& entry : ros.tactile)
            if (entry.topic == m.topic)
              onTactile(m, entry, static_cast<std::size_t>(session.arrayIndex(entry.array)));
        }
        if (fromTf && m.topic == ros.poses.topic) onTf(m, false);
        if (fromTf && m.topic == ros.poses.staticTopic) onTf(m, true);
        if (const auto it = poseTopic.find(m.topic); it != poseTopic.end()) onPoseStamped(m, it->second);
        if (m.topic == ros.trials.topic) onMarker(m);
      },
      progress);

  // --- Every stream must have given something ---
  if (chunkStarts.empty())
    throw FileError(bagName, 0, "ros.audio.topic", ros.audio.topic + ": no audio messages");
  for (std::size_t a = 0; a < tactile.size(); ++a)
    if (tactile[a].times.empty())
      throw FileError(bagName, 0,
                      oneTactileTopic ? "ros.tactile.name_field"
                                      : "ros.tactile." + session.arrays[a].name + ".topic",
                      oneTactileTopic ? tactile[a].topic + ": no message named " +
                                            session.arrays[a].name + " in " +
                                            ros.tactile.front().nameField
                                      : tactile[a].topic + ": no messages");

  // The poses' tree paths, before time zero (which looks at the edges the paths use).
  struct PathStep {
    const Edge* edge;
    bool inverted;  // walked from child up to parent on the base's side
  };
  std::vector<std::vector<PathStep>> paths(session.arrays.size());
  if (fromTf) {
    const std::string base = frameId(ros.poses.baseFrame);
    const auto chain = [&](const std::string& frame) {
      std::vector<std::string> c{frame};
      std::set<std::string> seen{frame};
      for (auto it = edges.find(frame); it != edges.end(); it = edges.find(c.back())) {
        if (!seen.insert(it->second.parent).second) break;  // a cycle: stop where it closes
        c.push_back(it->second.parent);
      }
      return c;
    };
    const std::vector<std::string> baseChain = chain(base);
    for (std::size_t a = 0; a < session.arrays.size(); ++a) {
      const std::string frame = frameId(frameOf(session.arrays[a].name));
      const std::vector<std::string> frameChain = chain(frame);
      std::size_t i = 0, j = 0;
      bool found = false;
      for (i = 0; i < frameChain.size() && !found; ++i)
        for (j = 0; j < baseChain.size(); ++j)
          if (frameChain[i] == baseChain[j]) {
            found = true;
            break;
          }
      if (!found)
        throw FileError(bagName, 0, ros.poses.topic + ": ros.poses.frames." + session.arrays[a].name,
                        "frame " + frame + " has no path to the base frame " + base + " (" +
                            frame + "'s chain of parents ends at " + frameChain.back() + ", " +
                            base + "'s at " + baseChain.back() +
                            (edges.count(frame) || frame == base ? ")" : "; no transform names " + frame + ")"));
      --i;  // the common ancestor is frameChain[i] == baseChain[j]
      // base <- ... <- common (inverted edges, from the base up), then common -> ... -> frame.
      for (std::size_t k = 0; k < j; ++k) paths[a].push_back({&edges.at(baseChain[k]), true});
      for (std::size_t k = i; k-- > 0;) paths[a].push_back({&edges.at(frameChain[k]), false});
    }
  }

  // --- Time zero ---
  std::int64_t zero = 0;
  if (ros.timeZero == BagMap::TimeZero::BagStart) {
    zero = bag.beginNs();
  } else {
    std::int64_t first = chunkStarts.front().first;
    for (const auto& s : tactile) first = std::min(first, s.times.front());
    for (const auto& path : paths)
      for (const PathStep& step : path)
        if (!step.edge->isStatic) first = std::min(first, step.edge->samples.front().ns);
    for (const auto& s : stamped)
      if (!s.empty()) first = std::min(first, s.front().ns);
    if (!markers.empty()) first = std::min(first, markers.front().ns);
    zero = first;
  }
  const auto sessionTime = [&](std::int64_t ns, const std::string& topic, const std::string& what) {
    if (ns < zero)
      throw FileError(bagName, 0, topic,
                      what + " at " + formatRosTime(ns) + " is before time zero (" +
                          formatRosTime(zero) + ", the bag's start)");
    return seconds(ns, zero);
  };

  // --- Audio ---
  {
    AudioSignal& audio = session.audio;
    audio.channel = audioChannel;
    audio.channelCount = layout->channels;
    audio.sampleRate = layout->rate;
    audio.encoding = encodingFor(layout->format);
    if (layout->format == "mp3") {
      const DecodedAudio decoded =
          decodeAudioBytes(mp3.data(), mp3.size(), bagName + ": " + ros.audio.topic);
      if (layout->rate > 0 && decoded.sampleRate != layout->rate)
        throw FileError(bagName, 0, ros.audio.topic,
                        "the MP3 stream is at " + detail::messageNumber(decoded.sampleRate) +
                            " Hz, the map or info topic says " + detail::messageNumber(layout->rate));
      if ((ros.audio.channels || infoLayout) && decoded.channels != layout->channels)
        throw FileError(bagName, 0, ros.audio.topic,
                        "the MP3 stream has " + std::to_string(decoded.channels) +
                            " channel(s), the map or info topic says " +
                            std::to_string(layout->channels));
      if (audioChannel >= decoded.channels)
        throw FileError(bagName, 0, "audio.channel",
                        "channel " + std::to_string(audioChannel) + " does not exist: the MP3 stream has " +
                            std::to_string(decoded.channels));
      audio.sampleRate = decoded.sampleRate;
      audio.channelCount = decoded.channels;
      const auto c = static_cast<std::size_t>(decoded.channels);
      for (std::size_t i = static_cast<std::size_t>(audioChannel); i < decoded.interleaved.size(); i += c)
        audioSamples.push_back(decoded.interleaved[i]);
      chunkStarts.resize(1);  // MP3 frames do not follow the messages: no drift check
    } else if (!numericAudio.empty()) {
      // Sample values: floats as they are, integers scaled only where a format says so.
      const bool givenFormat = !ros.audio.format.empty() || ros.audio.width || infoLayout;
      const std::string format = givenFormat ? layout->format : "F32LE";
      const double scale = format == "S16LE"   ? 1.0 / 32768.0
                           : format == "S24LE" ? 1.0 / 8388608.0
                           : format == "S32LE" ? 1.0 / 2147483648.0
                                               : 1.0;
      audio.encoding = encodingFor(format);
      audioSamples.reserve(numericAudio.size());
      for (double x : numericAudio) audioSamples.push_back(static_cast<float>(x * scale));
      std::vector<double>().swap(numericAudio);
    }
    const double start = sessionTime(chunkStarts.front().first, ros.audio.topic, "the first audio message");
    const auto lead = static_cast<std::size_t>(std::llround(start * audio.sampleRate));
    // The lead in front, in place where the reserve left room: one copy of the samples at most.
    audioSamples.insert(audioSamples.begin(), lead, 0.0f);
    audio.samples = std::move(audioSamples);
    double drift = 0;
    std::size_t driftChunk = 0;
    for (std::size_t c = 1; c < chunkStarts.size(); ++c) {
      const double d = std::abs(seconds(chunkStarts[c].first, chunkStarts.front().first) -
                                static_cast<double>(chunkStarts[c].second) / audio.sampleRate);
      if (d > drift) {
        drift = d;
        driftChunk = c;
      }
    }
    if (drift > kAudioDriftWarning)
      session.warnings.push_back(ros.audio.topic + ": message " + std::to_string(driftChunk) +
                                 "'s time and its place in the audio stream differ by " +
                                 detail::messageNumber(drift) +
                                 " s (dropped chunks?): the samples follow on regardless");
    if (audio.samples.empty())
      throw FileError(bagName, 0, ros.audio.topic, "no audio samples in its messages");
  }

  // --- Tactile: rows at the union of the arrays' times, each array holding its latest reading ---
  {
    TactileData& data = session.tactile;
    int total = 0;
    std::vector<int> offset;
    for (const auto& a : session.arrays) {
      offset.push_back(total);
      total += a.cellCount();
    }
    data.totalCells = total;
    for (std::size_t a = 0; a < tactile.size(); ++a)
      sessionTime(tactile[a].times.front(), tactile[a].topic,
                  "the first reading of array " + session.arrays[a].name);
    std::vector<std::size_t> next(tactile.size(), 0);
    std::vector<float> row(static_cast<std::size_t>(total), 0.0f);
    std::size_t reported = 0, dropped = 0;
    std::vector<bool> seen(tactile.size(), false);
    const std::size_t expected = tactile.front().times.size();
    data.times.reserve(expected);
    data.values.reserve(expected * static_cast<std::size_t>(total));
    for (;;) {
      std::int64_t t = std::numeric_limits<std::int64_t>::max();
      for (std::size_t a = 0; a < tactile.size(); ++a)
        if (next[a] < tactile[a].times.size()) t = std::min(t, tactile[a].times[next[a]]);
      if (t == std::numeric_limits<std::int64_t>::max()) break;
      for (std::size_t a = 0; a < tactile.size(); ++a) {
        if (next[a] >= tactile[a].times.size() || tactile[a].times[next[a]] != t) continue;
        const std::size_t n = static_cast<std::size_t>(session.arrays[a].cellCount());
        std::copy_n(tactile[a].values.begin() + static_cast<std::ptrdiff_t>(next[a] * n), n,
                    row.begin() + offset[a]);
        ++next[a];
        if (!seen[a]) {
          seen[a] = true;
          ++reported;
        }
      }
      if (reported < tactile.size()) {
        ++dropped;
        continue;
      }
      data.times.push_back(seconds(t, zero));
      data.values.insert(data.values.end(), row.begin(), row.end());
    }
    if (dropped)
      session.warnings.push_back(std::to_string(dropped) +
                                 " tactile row(s) before every array had reported were left out");
    if (data.times.empty())
      throw FileError(bagName, 0, "ros.tactile", "no time at which every array has a reading");
  }
  // Each stream goes once the session holds it: an hour's tactile streams are 150 MB.
  std::vector<TactileStream>().swap(tactile);

  // --- Poses ---
  for (std::size_t a = 0; a < session.arrays.size(); ++a) {
    const std::string& name = session.arrays[a].name;
    PoseTrack track;
    if (!fromTf) {
      for (const Sample& s : stamped[a])
        track.append(sessionTime(s.ns, poseTopicOf(name), "a pose of " + name), s.pose);
      if (track.empty())
        throw FileError(bagName, 0, "ros.poses." + name + ".topic", poseTopicOf(name) + ": no messages");
    } else {
      const auto& path = paths[a];
      std::vector<std::int64_t> times;
      for (const PathStep& step : path)
        if (!step.edge->isStatic)
          for (const Sample& s : step.edge->samples) times.push_back(s.ns);
      std::sort(times.begin(), times.end());
      times.erase(std::unique(times.begin(), times.end()), times.end());
      const bool allStatic = times.empty();
      if (allStatic) times.push_back(zero);
      track.reserve(times.size());
      std::vector<std::size_t> cursor(path.size(), 0);
      for (const std::int64_t t : times) {
        Pose pose;  // the frame in the base frame
        for (std::size_t k = 0; k < path.size(); ++k) {
          const Pose e = edgeAt(*path[k].edge, t, cursor[k]);
          pose = compose(pose, path[k].inverted ? inverse(e) : e);
        }
        const double st = allStatic ? 0.0
                                    : sessionTime(t, ros.poses.topic, "a transform on the path of " + name);
        track.append(st, pose);
      }
    }
    session.poses.emplace(name, std::move(track));
    std::vector<Sample>().swap(stamped[a]);
  }
  edges.clear();  // an hour of /tf: 130 MB

  // --- Trials ---
  if (!ros.trials.csv.empty()) {
    const fs::path csv = bag.path().parent_path() / ros.trials.csv;
    session.trials = detail::readTrialsCsv(csv, detail::displayPath(csv), session.audio);
  } else {
    const double duration = session.audio.duration();
    const double slack = 1.0 / session.audio.sampleRate;
    int expectedStage = 0;
    Trial trial;
    std::size_t i = 0;
    while (i < markers.size()) {
      // Markers at one time may come in any order: take them in the order the trial needs.
      std::size_t end = i;
      while (end < markers.size() && markers[end].ns == markers[i].ns) ++end;
      std::vector<bool> used(end - i, false);
      for (std::size_t left = end - i; left > 0; --left) {
        std::size_t pick = end;
        for (std::size_t k = i; k < end; ++k)
          if (!used[k - i] && markers[k].stage == expectedStage) {
            pick = k;
            break;
          }
        if (pick == end) {
          std::size_t k = i;
          while (used[k - i]) ++k;
          const Marker& m = markers[k];
          throw FileError(bagName, 0, where(m.where) + ": " + ros.trials.field,
                          std::string(kStages[m.stage]) + " out of order: expected " +
                              kStages[expectedStage] + " of trial " +
                              std::to_string(session.trials.size()));
        }
        used[pick - i] = true;
        const Marker& m = markers[pick];
        const double t = sessionTime(m.ns, ros.trials.topic, "marker " + std::to_string(m.where.index));
        if (t > duration + slack)
          throw FileError(bagName, 0, where(m.where) + ": " + ros.trials.field,
                          std::string(kStages[m.stage]) + " at " + detail::messageNumber(t) +
                              " s is after the audio ends (" + detail::messageNumber(duration) + " s)");
        double* stage[] = {&trial.localizeStart, &trial.localizeEnd, &trial.actuateStart,
                           &trial.actuateEnd};
        *stage[expectedStage] = t;
        if (expectedStage == 3) {
          trial.index = static_cast<int>(session.trials.size());
          if (!(trial.localizeStart < trial.localizeEnd) || !(trial.actuateStart < trial.actuateEnd))
            throw FileError(bagName, 0, where(m.where) + ": " + ros.trials.field,
                            "trial " + std::to_string(trial.index) +
                                " has a stage of no length (its start and end markers at one time)");
          session.trials.push_back(trial);
        }
        expectedStage = (expectedStage + 1) % 4;
      }
      i = end;
    }
    if (expectedStage != 0)
      session.warnings.push_back(ros.trials.topic + ": the last trial stops after " +
                                 kStages[expectedStage - 1] + ": dropped");
    if (session.trials.empty())
      throw FileError(bagName, 0, "ros.trials.topic",
                      ros.trials.topic + ": no complete trial (the four stage markers in order)");
  }
  return session;
}

void importBagToFolder(const fs::path& bagFile, const fs::path& mapFile, const fs::path& out,
                       const BagProgress& progress) {
  const BagImportMap map = readBagMap(mapFile);
  const RosBag bag(bagFile);
  const Session session = importBag(bag, map, progress);
  SessionWriteOptions options;
  options.audioEncoding = session.audio.encoding;
  writeSession(session, out, options);
}

std::string bagMapTemplate(const RosBag& bag) {
  const std::vector<BagTopicInfo> topics = bag.topics();
  const auto typeEnds = [](const BagTopicInfo& t, const char* suffix) {
    const std::string s = suffix;
    return t.type.size() >= s.size() && t.type.compare(t.type.size() - s.size(), s.size(), s) == 0;
  };
  const auto first = [&](std::initializer_list<const char*> types) -> const BagTopicInfo* {
    for (const auto& t : topics)
      for (const char* type : types)
        if (typeEnds(t, type)) return &t;
    return nullptr;
  };
  const char* kPlaceholder = "?";
  Json doc = Json::object();
  doc["format"] = "audio-tactile-session";
  doc["version"] = 1;
  doc["object"] = kPlaceholder;
  doc["behavior"] = "squeeze";
  doc["audio"] = {{"file", "audio.wav"}, {"channel", 0}};
  const std::vector<std::string> names = {"f1", "f2", "f3", "palm"};
  Json arrays = Json::array();
  for (const auto& n : names) {
    const double pitch = n == "palm" ? 0.009 : 0.0045;
    arrays.push_back({{"name", n}, {"rows", 4}, {"cols", 6}, {"pitch", {pitch, pitch}}});
  }
  doc["tactile"] = {{"file", "tactile.csv"},
                    {"arrays", arrays},
                    {"localization_arrays", names},
                    {"actuation_array", "f3"}};
  doc["poses"] = {{"file", "poses.csv"}};
  doc["trials"] = {{"file", "trials.csv"}};

  Json ros = Json::object();
  Json audio = Json::object();
  const BagTopicInfo* audioTopic =
      first({"audio_common_msgs/AudioData", "audio_common_msgs/AudioDataStamped"});
  audio["topic"] = audioTopic ? audioTopic->topic : kPlaceholder;
  if (const BagTopicInfo* info = first({"audio_common_msgs/AudioInfo"}))
    audio["info_topic"] = info->topic;
  else
    audio["sample_rate"] = 44100, audio["channels"] = 1, audio["format"] = "S16LE";
  ros["audio"] = audio;

  // Tactile: topics of other types with a numeric field outside the header; one whose name
  // holds an array's name goes to that array.
  const std::set<std::string> known = {"audio_common_msgs/AudioData", "audio_common_msgs/AudioDataStamped",
                                       "audio_common_msgs/AudioInfo", "tf2_msgs/TFMessage",
                                       "geometry_msgs/PoseStamped", "std_msgs/String"};
  std::vector<std::pair<std::string, std::string>> candidates;  // topic, field
  for (const auto& t : topics) {
    if (known.count(t.type)) continue;
    for (const auto& f : t.numericFields)
      if (f.rfind("header.", 0) != 0) {
        candidates.emplace_back(t.topic, f);
        break;
      }
  }
  Json tactile = Json::object();
  std::vector<bool> taken(candidates.size(), false);
  for (const auto& n : names) {
    std::size_t pick = candidates.size();
    for (std::size_t i = 0; i < candidates.size() && pick == candidates.size(); ++i)
      if (!taken[i] && candidates[i].first.find(n) != std::string::npos) pick = i;
    for (std::size_t i = 0; i < candidates.size() && pick == candidates.size(); ++i)
      if (!taken[i]) pick = i;
    if (pick < candidates.size()) {
      taken[pick] = true;
      tactile[n] = {{"topic", candidates[pick].first}, {"field", candidates[pick].second}};
    } else {
      tactile[n] = {{"topic", kPlaceholder}, {"field", kPlaceholder}};
    }
  }
  ros["tactile"] = tactile;

  Json poses = Json::object();
  const BagTopicInfo* tf = nullptr;
  const BagTopicInfo* tfStatic = nullptr;
  for (const auto& t : topics)
    if (t.type == "tf2_msgs/TFMessage") {
      if (t.topic.find("static") != std::string::npos) {
        if (!tfStatic) tfStatic = &t;
      } else if (!tf) {
        tf = &t;
      }
    }
  std::vector<const BagTopicInfo*> stampedPoses;
  for (const auto& t : topics)
    if (t.type == "geometry_msgs/PoseStamped") stampedPoses.push_back(&t);
  if (!tf && !stampedPoses.empty()) {
    for (std::size_t i = 0; i < names.size(); ++i)
      poses[names[i]] = {{"topic", i < stampedPoses.size() ? stampedPoses[i]->topic : kPlaceholder}};
  } else {
    poses["topic"] = tf ? tf->topic : "/tf";
    poses["static_topic"] = tfStatic ? tfStatic->topic : "/tf_static";
    poses["base_frame"] = kPlaceholder;
    Json frames = Json::object();
    for (const auto& n : names) frames[n] = kPlaceholder;
    poses["frames"] = frames;
  }
  ros["poses"] = poses;
  const BagTopicInfo* stage = first({"std_msgs/String"});
  ros["trials"] = {{"topic", stage ? stage->topic : kPlaceholder}, {"field", "data"}};
  ros["stamp"] = "header";
  ros["time_zero"] = "first_message";
  doc["ros"] = ros;
  return detail::prettyJson(doc);
}

}  // namespace actuate
