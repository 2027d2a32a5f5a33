#pragma once
// A session folder from a ROS 1 bag and a map (issue 18; the schema is docs/rosbag.md).
//
// The map is a session manifest (session.json of ../shared/session-format.md) whose file entries
// the import writes, plus a "ros" section naming where each stream comes from. The import reads
// the bag through RosBag, builds a Session and writes it with writeSession, so what it writes
// loads exactly as a session written directly.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/RosBag.h"
#include "model/Session.h"

namespace actuate {

// The "ros" section, parsed. Every name is checked against the manifest's arrays.
struct BagMap {
  enum class Stamp { Header, Record };
  enum class TimeZero { FirstMessage, BagStart };  // "first_message" (of the mapped topics), "bag_start"
  struct Audio {
    std::string topic, infoTopic, field = "data";
    // Raw PCM layout when no info topic gives it; "encoding": "S16LE" and the like, or "mp3".
    std::optional<double> sampleRate;
    std::optional<int> channels, width;  // width in bytes
    std::string format;                  // "", "wave", "mp3", "S16LE", "S24LE", "F32LE"
  };
  struct Tactile {  // one topic per array, or one for all (nameField set, array empty)
    std::string array, topic, field, nameField;
    std::vector<int> cells;  // the message's element for cell i is cells[i]; empty: 0..n-1
  };
  struct Poses {  // /tf (and /tf_static) composed to each array's frame, or PoseStamped per array
    std::string topic = "/tf", staticTopic = "/tf_static", baseFrame;
    std::vector<std::pair<std::string, std::string>> frames;  // array -> frame id
    std::vector<std::pair<std::string, std::string>> poseTopics;  // array -> PoseStamped topic
  };
  struct Trials {  // stage markers, or a trials.csv beside the bag
    std::string topic, field = "data", csv;
  };
  Audio audio;
  std::vector<Tactile> tactile;
  Poses poses;
  Trials trials;
  Stamp stamp = Stamp::Header;
  TimeZero timeZero = TimeZero::FirstMessage;
};

struct BagImportMap {
  Session manifest;  // metadata and file names only (no streams)
  BagMap ros;
  std::string manifestJson;  // the map's manifest part, for session.json (unknown keys kept)
};

// Reads a map file; FileError naming the file and the key ("ros.tactile.f1.field") on any
// problem, unknown "ros" keys included.
BagImportMap readBagMap(const std::filesystem::path& file);
BagImportMap parseBagMap(const std::string& json, const std::string& source);

// A map to start from, for `import-bag --list` and the workbench's form: the topics guessed by
// type (AudioData, TFMessage, PoseStamped, String markers, numeric arrays for tactile), the
// paper's four arrays, placeholders where nothing fits. JSON text, indented.
std::string bagMapTemplate(const RosBag& bag);

// The session the bag holds under the map. Throws FileError naming the bag, the topic, the
// message index and time, and the field (a missing topic, a field that is not numeric, time going
// backwards, a frame with no path to the base frame, ...).
Session importBag(const RosBag& bag, const BagImportMap& map, const BagProgress& progress = {});

// importBag then writeSession into `out` (created; atomic per file as writeSession is).
void importBagToFolder(const std::filesystem::path& bag, const std::filesystem::path& mapFile,
                       const std::filesystem::path& out, const BagProgress& progress = {});

}  // namespace actuate
