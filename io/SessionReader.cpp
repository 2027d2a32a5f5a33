#include "SessionReader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <system_error>

#include "AudioFile.h"
#include "CsvReader.h"
#include "SessionIoDetail.h"
#include "SessionJson.h"
#include "SessionReaderDetail.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using detail::Json;
using detail::JsonReader;
using detail::messageNumber;

namespace {

constexpr const char* kFormatName = "audio-tactile-session";
constexpr int kSupportedMajorVersion = 1;
constexpr int kMaxArraySide = 1024;

// ---------------------------------------------------------------------------------------------
// session.json

// The manifest's settings other than what goes straight into the Session.
struct Manifest {
  int audioChannel = 0;
};

// Checks a manifest path: relative, and inside the session folder after normalisation.
std::string sessionPath(const JsonReader& json, const Json& value, const std::string& key) {
  std::string text = json.string(value, key);
  const std::string problem = detail::sessionPathProblem(text);
  if (!problem.empty()) json.fail(key, problem);
  return text;
}

// An optional key: absent and null both mean "not given" (writers in other languages write null
// for what they have not got).
const Json* optionalKey(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

// The keys of `object` not in `known`, in the file's order.
Json unknownKeys(const Json& object, std::initializer_list<const char*> known) {
  Json unknown = Json::object();
  for (const auto& item : object.items()) {
    const std::string& key = item.key();
    if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; }))
      unknown[key] = item.value();
  }
  return unknown;
}

TactileArrayLayout parseArray(const JsonReader& json, const Json& value, const std::string& key) {
  json.expectObject(value, key);
  TactileArrayLayout layout;
  layout.name = json.string(json.require(value, key, "name"), key + ".name");
  if (layout.name.empty()) json.fail(key + ".name", "empty array name");
  if (layout.name.find_first_of(",\r\n") != std::string::npos)
    json.fail(key + ".name",
              "'" + layout.name + "' holds a comma or line break (CSV columns cannot)");
  if (layout.name.front() == ' ' || layout.name.back() == ' ' || layout.name.front() == '\t' ||
      layout.name.back() == '\t')
    json.fail(key + ".name", "'" + layout.name + "' begins or ends with a blank");
  for (const char* side : {"rows", "cols"}) {
    const std::string sideKey = key + "." + side;
    const long long n = json.integer(json.require(value, key, side), sideKey);
    if (n <= 0 || n > kMaxArraySide)
      json.fail(sideKey,
                std::to_string(n) + " is not a size from 1 to " + std::to_string(kMaxArraySide));
    (side[0] == 'r' ? layout.rows : layout.cols) = static_cast<int>(n);
  }
  const std::string pitchKey = key + ".pitch";
  const Json& pitch = json.require(value, key, "pitch");
  if (!pitch.is_array() || pitch.size() != 2 || !pitch[0].is_number() || !pitch[1].is_number())
    json.fail(pitchKey, "expected 2 positive numbers [x, y], found " + pitch.dump());
  layout.pitchX = json.number(pitch[0], pitchKey + "[0]");
  layout.pitchY = json.number(pitch[1], pitchKey + "[1]");
  if (!(layout.pitchX > 0) || !(layout.pitchY > 0))
    json.fail(pitchKey, "expected 2 positive numbers [x, y], found " + pitch.dump());
  return layout;
}

Manifest parseManifest(const JsonReader& json, const Json& doc, Session& session) {
  if (!doc.is_object()) json.fail("", "expected a JSON object at the top level");
  Manifest manifest;
  Json unknown = unknownKeys(doc, {"format", "version", "object", "behavior", "model", "audio",
                                   "tactile", "poses", "trials", "notes"});

  const std::string format = json.string(json.require(doc, "", "format"), "format");
  if (format != kFormatName) json.fail("format", "'" + format + "' is not \"" + kFormatName + "\"");
  const Json& version = json.require(doc, "", "version");
  const double v = json.number(version, "version");
  // Minor versions (1.x) only add keys, which this reader keeps and ignores.
  if (std::floor(v) > kSupportedMajorVersion)
    json.fail("version", "version " + version.dump() + " is newer than this reader supports (" +
                             std::to_string(kSupportedMajorVersion) + ")");
  if (v < 1) json.fail("version", "version " + version.dump() + " is not a valid version");

  if (const Json* object = optionalKey(doc, "object"))
    session.object = json.string(*object, "object");
  session.behavior = json.string(json.require(doc, "", "behavior"), "behavior");
  if (session.behavior != "squeeze" && session.behavior != "press")
    json.fail("behavior", "'" + session.behavior + "' is neither \"squeeze\" nor \"press\"");
  if (const Json* model = optionalKey(doc, "model"))
    session.files.model = sessionPath(json, *model, "model");
  if (const Json* notes = optionalKey(doc, "notes")) session.notes = json.string(*notes, "notes");

  // Sections holding just a file name may be left out: their file then has the default name.
  const auto fileSection = [&](const char* section, std::string& file,
                               std::initializer_list<const char*> known) -> const Json* {
    const Json* object = optionalKey(doc, section);
    if (!object) return nullptr;
    json.expectObject(*object, section);
    if (const Json* name = optionalKey(*object, "file"))
      file = sessionPath(json, *name, std::string(section) + ".file");
    Json extra = unknownKeys(*object, known);
    if (!extra.empty()) unknown[section] = std::move(extra);
    return object;
  };

  if (const Json* audio = fileSection("audio", session.files.audio, {"file", "channel"})) {
    if (const Json* channel = optionalKey(*audio, "channel")) {
      const long long c = json.integer(*channel, "audio.channel");
      if (c < 0)
        json.fail("audio.channel",
                  "channel " + std::to_string(c) + " is negative (channels count from 0)");
      if (c > std::numeric_limits<int>::max())
        json.fail("audio.channel", "channel " + std::to_string(c) + " is absurd");
      manifest.audioChannel = static_cast<int>(c);
    }
  }
  fileSection("poses", session.files.poses, {"file"});
  fileSection("trials", session.files.trials, {"file"});

  const Json& tactile = json.require(doc, "", "tactile");
  json.expectObject(tactile, "tactile");
  if (const Json* name = optionalKey(tactile, "file"))
    session.files.tactile = sessionPath(json, *name, "tactile.file");
  Json tactileUnknown =
      unknownKeys(tactile, {"file", "arrays", "localization_arrays", "actuation_array"});

  const Json& arrays = json.require(tactile, "tactile", "arrays");
  json.expectArray(arrays, "tactile.arrays");
  if (arrays.empty()) json.fail("tactile.arrays", "no arrays: a session needs at least one");
  Json arraysUnknown = Json::object();
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const std::string key = "tactile.arrays[" + std::to_string(i) + "]";
    TactileArrayLayout layout = parseArray(json, arrays[i], key);
    if (session.arrayIndex(layout.name) >= 0)
      json.fail(key + ".name", "duplicate array name '" + layout.name + "'");
    Json extra = unknownKeys(arrays[i], {"name", "rows", "cols", "pitch"});
    // Keyed by name, not index, so that they follow the array if arrays are added or removed.
    if (!extra.empty()) arraysUnknown[layout.name] = std::move(extra);
    session.arrays.push_back(std::move(layout));
  }
  if (!arraysUnknown.empty()) tactileUnknown["arrays"] = std::move(arraysUnknown);
  if (!tactileUnknown.empty()) unknown["tactile"] = std::move(tactileUnknown);

  const auto knownArray = [&](const Json& value, const std::string& key) {
    std::string name = json.string(value, key);
    if (session.arrayIndex(name) < 0) {
      std::string names;
      for (const auto& a : session.arrays) names += (names.empty() ? "" : ", ") + a.name;
      json.fail(key, "unknown array '" + name + "' (tactile.arrays has " + names + ")");
    }
    return name;
  };
  const Json& localization = json.require(tactile, "tactile", "localization_arrays");
  json.expectArray(localization, "tactile.localization_arrays");
  for (std::size_t i = 0; i < localization.size(); ++i) {
    const std::string key = "tactile.localization_arrays[" + std::to_string(i) + "]";
    std::string name = knownArray(localization[i], key);
    if (std::find(session.localizationArrays.begin(), session.localizationArrays.end(), name) !=
        session.localizationArrays.end())
      json.fail(key, "array '" + name + "' is listed twice");
    session.localizationArrays.push_back(std::move(name));
  }
  session.actuationArray =
      knownArray(json.require(tactile, "tactile", "actuation_array"), "tactile.actuation_array");

  if (!unknown.empty()) session.unknownManifestKeys = unknown.dump();
  return manifest;
}

// ---------------------------------------------------------------------------------------------
// CSV files

std::string columnList(const std::vector<std::string>& names, std::size_t shown = 8) {
  std::string text;
  for (std::size_t i = 0; i < names.size() && i < shown; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > shown) text += ", ... (" + std::to_string(names.size()) + " in all)";
  return text;
}

// Maps the header of a file with a fixed set of columns (any order) to those columns.
std::vector<int> fixedColumns(const CsvReader& csv, const std::vector<std::string>& expected) {
  std::vector<int> where(expected.size(), -1);
  const auto& columns = csv.columns();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const auto it = std::find(expected.begin(), expected.end(), columns[i]);
    if (it == expected.end())
      csv.failHeader(columns[i], "unknown column (expected " + columnList(expected, 99) + ")");
    int& slot = where[static_cast<std::size_t>(it - expected.begin())];
    if (slot >= 0) csv.failHeader(columns[i], "duplicate column");
    slot = static_cast<int>(i);
  }
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < expected.size(); ++k)
    if (where[k] < 0) missing.push_back(expected[k]);
  if (!missing.empty())
    csv.failHeader("", std::string(missing.size() == 1 ? "missing column " : "missing columns ") +
                           columnList(missing));
  return where;
}

// Parses a column name NAME_I into the array and cell it names.
bool parseCellColumn(const Session& session, const std::string& column, int& array, int& cell) {
  const std::size_t underscore = column.rfind('_');
  if (underscore == std::string::npos || underscore == 0) return false;
  array = session.arrayIndex(column.substr(0, underscore));
  if (array < 0) return false;
  const char* first = column.data() + underscore + 1;
  const char* last = column.data() + column.size();
  const auto [ptr, ec] = std::from_chars(first, last, cell);
  // Only the canonical spelling ("f1_7", not "f1_07" or "f1_+7") names a cell.
  return ec == std::errc() && ptr == last && first != last && cell >= 0 &&
         std::to_string(cell) == std::string(first, last);
}

TactileData readTactile(const fs::path& file, const std::string& name, const Session& session) {
  CsvReader csv(file, name);
  TactileData data;
  for (const auto& a : session.arrays) data.totalCells += a.cellCount();
  const auto total = static_cast<std::size_t>(data.totalCells);

  // Header: t and every cell of every array, in any order.
  const auto& columns = csv.columns();
  int timeColumn = -1;
  std::vector<int> cellOf(columns.size(), -1);
  std::vector<int> columnOfCell(total, -1);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const std::string& column = columns[i];
    if (column == "t") {
      if (timeColumn >= 0) csv.failHeader(column, "duplicate column");
      timeColumn = static_cast<int>(i);
      continue;
    }
    int array = -1, cell = -1;
    if (!parseCellColumn(session, column, array, cell))
      csv.failHeader(column,
                     "unknown column: neither t nor NAME_I for an array NAME of "
                     "session.json");
    const TactileArrayLayout& layout = session.arrays[static_cast<std::size_t>(array)];
    if (cell >= layout.cellCount())
      csv.failHeader(column, "array " + layout.name + " has " + std::to_string(layout.cellCount()) +
                                 " cells (" + layout.name + "_0 to " + layout.name + "_" +
                                 std::to_string(layout.cellCount() - 1) + ")");
    const int target = session.columnOffset(array) + cell;
    int& slot = columnOfCell[static_cast<std::size_t>(target)];
    if (slot >= 0) csv.failHeader(column, "duplicate column");
    slot = static_cast<int>(i);
    cellOf[i] = target;
  }
  std::vector<std::string> missing;
  if (timeColumn < 0) missing.push_back("t");
  for (std::size_t a = 0; a < session.arrays.size(); ++a) {
    const int offset = session.columnOffset(static_cast<int>(a));
    for (int c = 0; c < session.arrays[a].cellCount(); ++c)
      if (columnOfCell[static_cast<std::size_t>(offset + c)] < 0)
        missing.push_back(session.arrays[a].name + "_" + std::to_string(c));
  }
  if (!missing.empty())
    csv.failHeader("", std::string(missing.size() == 1 ? "missing column " : "missing columns ") +
                           columnList(missing));

  // Rows. A 10 % margin over the estimate: rows differ in length.
  const std::size_t estimate = csv.estimatedRowCount() + csv.estimatedRowCount() / 10 + 1;
  data.times.reserve(estimate);
  data.values.reserve(estimate * total);
  const int fieldCount = static_cast<int>(columns.size());
  long previousLine = 0;
  while (csv.next()) {
    const double t = csv.number(timeColumn);
    if (t < 0) csv.fail(timeColumn, "negative time " + messageNumber(t));
    if (!data.times.empty() && !(t > data.times.back()))
      csv.fail(timeColumn, "time " + messageNumber(t) + " is not after that of line " +
                               std::to_string(previousLine) + " (" +
                               messageNumber(data.times.back()) + "): t must strictly increase");
    previousLine = csv.line();
    const std::size_t base = data.values.size();
    data.values.resize(base + total);
    float* row = data.values.data() + base;
    for (int i = 0; i < fieldCount; ++i)
      if (i != timeColumn) row[cellOf[static_cast<std::size_t>(i)]] = csv.floatNumber(i);
    data.times.push_back(t);
  }
  if (data.times.empty()) throw FileError(name, 0, "", "no data rows after the header");
  return data;
}

std::map<std::string, PoseTrack> readPoses(const fs::path& file, const std::string& name,
                                           const Session& session) {
  CsvReader csv(file, name);
  const std::vector<int> col =
      fixedColumns(csv, {"t", "frame", "x", "y", "z", "qx", "qy", "qz", "qw"});
  const int tCol = col[0], frameCol = col[1];

  const std::size_t arrayCount = session.arrays.size();
  std::vector<PoseTrack> tracks(arrayCount);
  std::vector<long> lastLine(arrayCount, 0);
  // Robots log many frames at different rates: the first rows tell each frame's share of the
  // file, from which the tracks are reserved.
  constexpr std::size_t kSampleRows = 2048;
  std::size_t rowsSeen = 0;
  bool reserved = false;
  std::size_t cached = 0;  // rows of one frame tend to come in a fixed cycle
  while (csv.next()) {
    if (!reserved && ++rowsSeen == kSampleRows) {
      for (auto& track : tracks)
        track.reserve(csv.estimatedRowCount() * (track.size() + 1) / kSampleRows * 11 / 10 + 16);
      reserved = true;
    }
    const std::string_view frame = csv.field(frameCol);
    std::size_t a = cached;
    if (a >= arrayCount || session.arrays[a].name != frame) {
      a = 0;
      while (a < arrayCount && session.arrays[a].name != frame) ++a;
      if (a == arrayCount) continue;  // a frame the session does not use
      cached = a;
    }
    PoseTrack& track = tracks[a];
    const double t = csv.number(tCol);
    if (t < 0) csv.fail(tCol, "negative time " + messageNumber(t));
    if (!track.empty() && !(t > track.times().back()))
      csv.fail(tCol, "time " + messageNumber(t) + " of frame " + session.arrays[a].name +
                         " is not after that of its previous row (line " +
                         std::to_string(lastLine[a]) + ", " + messageNumber(track.times().back()) +
                         "): each frame's t must strictly increase");
    lastLine[a] = csv.line();
    Pose pose;
    pose.position = {csv.number(col[2]), csv.number(col[3]), csv.number(col[4])};
    const Eigen::Quaterniond q(csv.number(col[8]), csv.number(col[5]), csv.number(col[6]),
                               csv.number(col[7]));
    if (q.norm() < 1e-12)
      throw FileError(csv.fileName(), csv.line(), "qx,qy,qz,qw",
                      "zero quaternion: it is no rotation and cannot be normalised");
    pose.rotation = q.normalized();
    track.append(t, pose);
  }
  std::map<std::string, PoseTrack> poses;
  for (std::size_t a = 0; a < arrayCount; ++a) {
    if (tracks[a].empty())
      throw FileError(name, 0, "frame",
                      "no rows for array " + session.arrays[a].name +
                          " (every array of session.json needs poses)");
    poses.emplace(session.arrays[a].name, std::move(tracks[a]));
  }
  return poses;
}

std::vector<Trial> readTrials(const fs::path& file, const std::string& name,
                              const AudioSignal& audio) {
  CsvReader csv(file, name);
  const std::vector<std::string> names = {"trial", "localize_start", "localize_end",
                                          "actuate_start", "actuate_end"};
  const std::vector<int> col = fixedColumns(csv, names);
  const double duration = audio.duration();
  // Recorders round their times; one audio sample of slack at the end of the recording.
  const double slack = audio.sampleRate > 0 ? 1.0 / audio.sampleRate : 0.0;

  std::vector<Trial> trials;
  std::set<long long> numbers;
  while (csv.next()) {
    Trial trial;
    const long long number = csv.integer(col[0]);
    if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max())
      csv.fail(col[0], "trial number " + std::to_string(number) + " is out of range");
    if (!numbers.insert(number).second)
      csv.fail(col[0], "trial " + std::to_string(number) + " appears twice");
    trial.index = static_cast<int>(number);
    double* stage[] = {&trial.localizeStart, &trial.localizeEnd, &trial.actuateStart,
                       &trial.actuateEnd};
    for (int k = 0; k < 4; ++k) {
      const int c = col[static_cast<std::size_t>(k + 1)];
      *stage[k] = csv.number(c);
      if (*stage[k] < 0 || *stage[k] > duration + slack)
        csv.fail(c, messageNumber(*stage[k]) + " s is outside the recording (0 to " +
                        messageNumber(duration) + " s)");
    }
    const auto order = [&](int k, const char* relation) {
      csv.fail(col[static_cast<std::size_t>(k + 1)],
               names[static_cast<std::size_t>(k + 1)] + " (" + messageNumber(*stage[k]) + ") " +
                   relation + " " + names[static_cast<std::size_t>(k)] + " (" +
                   messageNumber(*stage[k - 1]) + ")");
    };
    if (!(trial.localizeStart < trial.localizeEnd)) order(1, "must be after");
    if (!(trial.localizeEnd <= trial.actuateStart)) order(2, "must not be before");
    if (!(trial.actuateStart < trial.actuateEnd)) order(3, "must be after");
    if (!trials.empty() && trial.localizeStart < trials.back().actuateEnd)
      csv.fail(col[1], "trial " + std::to_string(trial.index) + " starts at " +
                           messageNumber(trial.localizeStart) + " s, before trial " +
                           std::to_string(trials.back().index) + " ends (" +
                           messageNumber(trials.back().actuateEnd) + " s): overlaps trial " +
                           std::to_string(trials.back().index));
    trials.push_back(trial);
  }
  if (trials.empty()) throw FileError(name, 0, "", "no trials after the header");
  return trials;
}

// Warns where a trial leaves less background than the workbench will look for.
void checkBackgrounds(Session& session, const SessionReadOptions& options) {
  const auto check = [&](const Trial& trial, const Trial* previous, const char* what,
                         const char* stage, double start, double wanted) {
    const double limit = previous ? previous->actuateEnd : 0.0;
    const double available = start - limit;
    // A microsecond of tolerance: recorders round their times.
    if (available >= wanted - 1e-6) return;
    const std::string bound = previous ? "trial " + std::to_string(previous->index) + " ends at " +
                                             messageNumber(previous->actuateEnd) + " s"
                                       : std::string("the recording starts at 0 s");
    session.warnings.push_back("trial " + std::to_string(trial.index) + ": " + what +
                               " background is " + messageNumber(available) + " s before " + stage +
                               " (" + messageNumber(start) + " s), " +
                               messageNumber(wanted - available) + " s short of " +
                               messageNumber(wanted) + " s: " + bound);
  };
  for (std::size_t i = 0; i < session.trials.size(); ++i) {
    const Trial& trial = session.trials[i];
    const Trial* previous = i > 0 ? &session.trials[i - 1] : nullptr;
    check(trial, previous, "tactile", "localize_start", trial.localizeStart,
          options.tactileBackground);
    check(trial, previous, "audio", "actuate_start", trial.actuateStart, options.audioBackground);
  }
}

// Ground truth that refers to the session: trial numbers and array names must exist.
void checkGroundTruth(const GroundTruth& truth, const Session& session, const std::string& name) {
  for (std::size_t i = 0; i < truth.trials.size(); ++i) {
    const GroundTruthTrial& t = truth.trials[i];
    const std::string key = "trials[" + std::to_string(i) + "]";
    if (std::none_of(session.trials.begin(), session.trials.end(),
                     [&](const Trial& s) { return s.index == t.trial; }))
      throw FileError(name, 0, key + ".trial",
                      "trial " + std::to_string(t.trial) + " is not in " + session.files.trials);
    for (std::size_t k = 0; k < t.touched.size(); ++k)
      if (session.arrayIndex(t.touched[k]) < 0)
        throw FileError(name, 0, key + ".touched[" + std::to_string(k) + "]",
                        "unknown array '" + t.touched[k] + "' (not in session.json)");
    for (const auto& [array, point] : t.contacts)
      if (session.arrayIndex(array) < 0)
        throw FileError(name, 0, key + ".contacts." + array,
                        "unknown array '" + array + "' (not in session.json)");
  }
}

}  // namespace

int detail::parseSessionManifest(const JsonReader& json, const Json& doc, Session& session) {
  return parseManifest(json, doc, session).audioChannel;
}

std::vector<Trial> detail::readTrialsCsv(const fs::path& file, const std::string& name,
                                         const AudioSignal& audio) {
  return readTrials(file, name, audio);
}

Session readSession(const fs::path& folder, const SessionReadOptions& options) {
  const auto nameOf = [&](const std::string& relative) {
    return detail::displayPath(folder, relative);
  };
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw FileError(detail::displayPath(folder), 0, "",
                    fs::exists(folder, ec) ? "not a folder" : "session folder not found");

  Session session;
  const std::string manifestName = nameOf("session.json");
  const JsonReader json(manifestName);
  const Manifest manifest =
      parseManifest(json, detail::readJsonFile(folder / "session.json", manifestName), session);

  {
    AudioFileReader audio(folder / session.files.audio, nameOf(session.files.audio));
    const int channels = audio.info().channels;
    if (manifest.audioChannel >= channels)
      json.fail("audio.channel",
                "channel " + std::to_string(manifest.audioChannel) +
                    " does not exist: " + session.files.audio + " has " + std::to_string(channels) +
                    (channels == 1 ? " channel (0)"
                                   : " channels (0 to " + std::to_string(channels - 1) + ")"));
    session.audio = audio.readChannel(manifest.audioChannel);
    // A float WAV may hold NaN or infinite samples: accepted, and said where (AudioFile.h).
    const NonFiniteSamples nonFinite = findNonFiniteSamples(session.audio);
    if (!nonFinite.empty())
      session.warnings.push_back(describeNonFiniteSamples(nonFinite, session.files.audio));
  }
  session.tactile =
      readTactile(folder / session.files.tactile, nameOf(session.files.tactile), session);
  session.poses = readPoses(folder / session.files.poses, nameOf(session.files.poses), session);
  session.trials =
      readTrials(folder / session.files.trials, nameOf(session.files.trials), session.audio);
  checkBackgrounds(session, options);

  if (!session.files.model.empty() && !fs::exists(folder / session.files.model, ec))
    session.warnings.push_back("the model " + session.files.model +
                               " named in session.json is "
                               "not in the session folder");

  const fs::path truthFile = folder / "ground_truth.json";
  if (options.readGroundTruth && fs::exists(truthFile, ec)) {
    session.groundTruth = readGroundTruth(truthFile);
    checkGroundTruth(*session.groundTruth, session, detail::displayPath(truthFile));
  }
  return session;
}

GroundTruth readGroundTruth(const fs::path& file) {
  const std::string name = detail::displayPath(file);
  const JsonReader json(name);
  const Json doc = detail::readJsonFile(file, name);
  if (!doc.is_object()) json.fail("", "expected a JSON object at the top level");

  GroundTruth truth;
  const Json& matrix = json.require(doc, "", "model_from_robot");
  if (!matrix.is_array() || matrix.size() != 4)
    json.fail("model_from_robot", "expected 4 rows of 4 numbers (row-major 4x4)");
  for (int r = 0; r < 4; ++r) {
    const std::string rowKey = "model_from_robot[" + std::to_string(r) + "]";
    const Json& row = matrix[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4) json.fail(rowKey, "expected a row of 4 numbers");
    for (int c = 0; c < 4; ++c)
      truth.modelFromRobot(r, c) =
          json.number(row[static_cast<std::size_t>(c)], rowKey + "[" + std::to_string(c) + "]");
  }
  if (truth.modelFromRobot.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    json.fail("model_from_robot[3]", "the last row of a rigid transform must be [0, 0, 0, 1]");
  truth.functionalPoint =
      json.vector3(json.require(doc, "", "functional_point"), "functional_point");
  truth.functionalRadius =
      json.number(json.require(doc, "", "functional_radius"), "functional_radius");
  if (truth.functionalRadius < 0) json.fail("functional_radius", "negative radius");

  const Json& trials = json.require(doc, "", "trials");
  json.expectArray(trials, "trials");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const std::string key = "trials[" + std::to_string(i) + "]";
    const Json& t = trials[i];
    json.expectObject(t, key);
    GroundTruthTrial trial;
    const long long number = json.integer(json.require(t, key, "trial"), key + ".trial");
    if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max())
      json.fail(key + ".trial", "trial number out of range");
    trial.trial = static_cast<int>(number);
    for (const auto& other : truth.trials)
      if (other.trial == trial.trial)
        json.fail(key + ".trial", "trial " + std::to_string(trial.trial) + " appears twice");
    trial.actuated = json.boolean(json.require(t, key, "actuated"), key + ".actuated");
    if (const Json* touched = optionalKey(t, "touched")) {
      json.expectArray(*touched, key + ".touched");
      for (std::size_t k = 0; k < touched->size(); ++k)
        trial.touched.push_back(
            json.string((*touched)[k], key + ".touched[" + std::to_string(k) + "]"));
    }
    if (const Json* contacts = optionalKey(t, "contacts")) {
      json.expectObject(*contacts, key + ".contacts");
      for (const auto& [array, point] : contacts->items())
        trial.contacts[array] = json.vector3(point, key + ".contacts." + array);
    }
    if (const Json* time = optionalKey(t, "actuation_time"))
      trial.actuationTime = json.number(*time, key + ".actuation_time");
    if (const Json* time = optionalKey(t, "touch_time"))
      trial.touchTime = json.number(*time, key + ".touch_time");
    truth.trials.push_back(std::move(trial));
  }
  // How simulate made it (optional: older files and other simulators have none).
  if (const Json* sim = optionalKey(doc, "simulator")) {
    json.expectObject(*sim, "simulator");
    SimulatorRecord r;
    const Json& seed = json.require(*sim, "simulator", "seed");
    if (!seed.is_number_unsigned()) json.fail("simulator.seed", "expected a non-negative integer");
    r.seed = seed.get<std::uint64_t>();
    const long long randomTrials =
        json.integer(json.require(*sim, "simulator", "trials"), "simulator.trials");
    if (randomTrials < 1 || randomTrials > std::numeric_limits<int>::max())
      json.fail("simulator.trials", "must be a positive number of trials");
    r.trials = static_cast<int>(randomTrials);
    r.object = json.string(json.require(*sim, "simulator", "object"), "simulator.object");
    if (const Json* m = optionalKey(*sim, "model"); m && !m->is_null())
      r.model = json.string(*m, "simulator.model");
    if (const Json* f = optionalKey(*sim, "functional_point"); f && !f->is_null())
      r.functionalPoint = json.vector3(*f, "simulator.functional_point");
    if (const Json* b = optionalKey(*sim, "behavior"); b && !b->is_null())
      r.behavior = json.string(*b, "simulator.behavior");
    auto number = [&](const char* key, double& out) {
      if (const Json* v = optionalKey(*sim, key)) out = json.number(*v, std::string("simulator.") + key);
    };
    number("functional_radius", r.functionalRadius);
    number("explore_radius", r.exploreRadius);
    number("fk_sigma", r.fkSigma);
    number("fk_rotation_sigma_deg", r.fkRotationSigmaDeg);
    number("tactile_noise", r.tactileNoise);
    if (const Json* probes = optionalKey(*sim, "probes")) {
      json.expectArray(*probes, "simulator.probes");
      for (std::size_t i = 0; i < probes->size(); ++i) {
        const std::string key = "simulator.probes[" + std::to_string(i) + "]";
        const Json& p = (*probes)[i];
        json.expectObject(p, key);
        SimulatorRecord::Probe probe;
        probe.point = json.vector3(json.require(p, key, "point"), key + ".point");
        probe.approach = json.vector3(json.require(p, key, "approach"), key + ".approach");
        probe.array = json.string(json.require(p, key, "array"), key + ".array");
        r.probes.push_back(probe);
      }
    }
    truth.simulator = r;
  }
  return truth;
}

}  // namespace actuate
