// ROS 1 bag import (issue 18, docs/rosbag.md). The central test records a simulated session as a
// robot would in a bag (tests/data/session_to_bag.py: AudioData chunks, a custom
// acme_hand/TactileArray per array, a two-level TF tree, String stage markers, epoch times),
// imports it and compares with the session written directly: the same samples (audio exact for
// pcm16, tactile values exact, poses within 1e-9) and the same events detected. Hand-built bags
// (tests/data/rosbag_writer.py specs) give the merge and TF composition against values computed
// here, and the errors. Bags are written with Debian's python3-rosbag: without it the tests skip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sndfile.h>

#include "SessionTestUtil.h"
#include "io/BagImport.h"
#include "io/RosBag.h"
#include "model/EventDetector.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"
#include "tests/RosbagTestSupport.h"

using namespace actuate;
using namespace actuate::test;
using nlohmann::json;

namespace {

constexpr std::int64_t kT0 = 1712345678000000000;


void runPython(const std::string& script, const std::string& args) {
  const std::string cmd = std::string(ACTUATE_PYTHON) + " '" + ACTUATE_TEST_DATA_DIR + "/" +
                          script + "' " + args + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// A drill session of six trials, written directly (pcm16) and read back: what any reader sees.
const fs::path& directFolder() {
  static const fs::path folder = [] {
    // One per process: ctest runs each case in its own process, two at a time.
    const fs::path f =
        fs::path(ACTUATE_TEST_WORK_DIR) / ("bag_import_direct-" + std::to_string(::getpid()));
    fs::remove_all(f);
    SimulatorParams params;
    params.trials = 6;
    params.seed = 6;  // three of the six trials actuate
    writeSession(simulateSession(builtinToolModel("drill"), params), f);
    return f;
  }();
  return folder;
}

struct Imported {
  fs::path bag, map, folder;
  Session session;
};

// session_to_bag.py with `options`, then import-bag's library call into a folder, read back.
Imported recordAndImport(const std::string& options, const std::string& suffix = "") {
  Imported r;
  const fs::path dir = scratchFolder(suffix);
  r.bag = dir / "robot.bag";
  r.map = dir / "robot.map.json";
  r.folder = dir / "imported";
  runPython("session_to_bag.py", q(directFolder()) + " " + q(r.bag) + " " + q(r.map) + " " + options);
  importBagToFolder(r.bag, r.map, r.folder);
  r.session = readSession(r.folder);
  return r;
}

void expectSameSamples(const Session& direct, const Session& imported, bool comparePoses = true) {
  EXPECT_EQ(imported.object, direct.object);
  EXPECT_EQ(imported.behavior, direct.behavior);
  ASSERT_EQ(imported.arrays.size(), direct.arrays.size());
  EXPECT_EQ(imported.actuationArray, direct.actuationArray);
  // Audio: PCM16 bytes through AudioData and back: exact.
  EXPECT_EQ(imported.audio.sampleRate, direct.audio.sampleRate);
  EXPECT_EQ(imported.audio.encoding, "pcm16");
  ASSERT_EQ(imported.audio.samples.size(), direct.audio.samples.size());
  EXPECT_TRUE(imported.audio.samples == direct.audio.samples);
  // Tactile: float32 values exact; times from integer ns within a nanosecond.
  ASSERT_EQ(imported.tactile.sampleCount(), direct.tactile.sampleCount());
  ASSERT_EQ(imported.tactile.totalCells, direct.tactile.totalCells);
  for (std::size_t i = 0; i < direct.tactile.sampleCount(); ++i)
    ASSERT_NEAR(imported.tactile.times[i], direct.tactile.times[i], 1e-9) << "row " << i;
  EXPECT_TRUE(imported.tactile.values == direct.tactile.values);
  if (comparePoses) {
    for (const auto& a : direct.arrays) {
      const PoseTrack& want = direct.poses.at(a.name);
      const PoseTrack& got = imported.poses.at(a.name);
      ASSERT_EQ(got.size(), want.size()) << a.name;
      for (std::size_t i = 0; i < want.size(); ++i) {
        ASSERT_NEAR(got.times()[i], want.times()[i], 1e-9) << a.name << " row " << i;
        ASSERT_LT((got.poses()[i].position - want.poses()[i].position).norm(), 1e-9)
            << a.name << " row " << i;
        ASSERT_LT(got.poses()[i].rotation.angularDistance(want.poses()[i].rotation), 1e-9)
            << a.name << " row " << i;
      }
    }
  }
  ASSERT_EQ(imported.trials.size(), direct.trials.size());
  for (std::size_t i = 0; i < direct.trials.size(); ++i) {
    EXPECT_EQ(imported.trials[i].index, direct.trials[i].index);
    EXPECT_NEAR(imported.trials[i].localizeStart, direct.trials[i].localizeStart, 1e-9);
    EXPECT_NEAR(imported.trials[i].localizeEnd, direct.trials[i].localizeEnd, 1e-9);
    EXPECT_NEAR(imported.trials[i].actuateStart, direct.trials[i].actuateStart, 1e-9);
    EXPECT_NEAR(imported.trials[i].actuateEnd, direct.trials[i].actuateEnd, 1e-9);
  }
}

void expectSameEvents(const Session& direct, const Session& imported) {
  EventDetector a(direct), b(imported);
  const DetectionResult da = a.detect(DetectionParams{});
  const DetectionResult db = b.detect(DetectionParams{});
  ASSERT_EQ(db.trials.size(), da.trials.size());
  int actuated = 0, touches = 0;
  for (std::size_t t = 0; t < da.trials.size(); ++t) {
    EXPECT_EQ(db.trials[t].actuated, da.trials[t].actuated) << "trial " << t;
    if (da.trials[t].actuated) {
      ++actuated;
      EXPECT_NEAR(db.trials[t].actuationTime, da.trials[t].actuationTime, 1e-6) << "trial " << t;
    }
    for (std::size_t k = 0; k < da.trials[t].touches.size(); ++k) {
      const ArrayTouch& x = da.trials[t].touches[k];
      const ArrayTouch& y = db.trials[t].touches[k];
      EXPECT_EQ(y.touched, x.touched) << "trial " << t << " array " << k;
      if (!x.touched) continue;
      ++touches;
      EXPECT_NEAR(y.time, x.time, 1e-6) << "trial " << t << " array " << k;
      EXPECT_EQ(y.cells, x.cells);
      EXPECT_LT((y.pointRobot - x.pointRobot).norm(), 1e-9);
    }
  }
  // The comparison says something only if there were events to detect.
  EXPECT_GE(actuated, 1);
  EXPECT_GE(touches, 6);
}

TEST(BagImport, SimulatedSessionThroughABagIsTheSessionWrittenDirectly) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  const Imported r = recordAndImport("");
  expectSameSamples(direct, r.session);
  expectSameEvents(direct, r.session);
  EXPECT_FALSE(fs::exists(r.folder / "ground_truth.json"));
  // The manifest's keys come through; the ros section stays in the map.
  const json manifest = json::parse(readText(r.folder / "session.json"));
  EXPECT_FALSE(manifest.contains("ros"));
  EXPECT_EQ(manifest["tactile"]["actuation_array"], "f3");
}

TEST(BagImport, OneTopicForAllArraysWithNameFieldAndCellOrder) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  // Cells stored reversed on the wire; the map's cells put them back. A pad the session lacks
  // (thumb_base) shares the topic and is skipped.
  const Imported r = recordAndImport("--tactile one-topic --cells reversed");
  expectSameSamples(direct, r.session);
}

TEST(BagImport, PerArrayCellOrder) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  const Imported r = recordAndImport("--cells reversed");
  EXPECT_TRUE(r.session.tactile.values == direct.tactile.values);
}

TEST(BagImport, PoseStampedTopicsPerArray) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  const Imported r = recordAndImport("--poses posestamped");
  expectSameSamples(direct, r.session);
}

TEST(BagImport, TrialsCsvBesideTheBag) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  const Imported r = recordAndImport("--trials csv");
  ASSERT_EQ(r.session.trials.size(), direct.trials.size());
  for (std::size_t i = 0; i < direct.trials.size(); ++i)
    EXPECT_EQ(r.session.trials[i].actuateStart, direct.trials[i].actuateStart);  // same text
}

TEST(BagImport, RecordTimesWhenHeadersAreMeaningless) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  // Header stamps all at T0 - 1000 s, record times right; AudioDataStamped audio.
  const Imported r = recordAndImport("--stamp record --audio stamped");
  expectSameSamples(direct, r.session);
  // The same bag read by header stamps: the tactile stamps repeat, and the error says where.
  json map = json::parse(readText(r.map));
  map["ros"]["stamp"] = "header";
  writeText(r.map, map.dump());
  try {
    importBagToFolder(r.bag, r.map, r.folder.parent_path() / "by_header");
    FAIL() << "expected an error";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("message 1 at"), std::string::npos) << what;
    EXPECT_NE(what.find("header.stamp"), std::string::npos) << what;
    EXPECT_NE(what.find("time repeats"), std::string::npos) << what;
  }
}

TEST(BagImport, Mp3PayloadsDecodeThroughLibsndfile) {
  SKIP_WITHOUT_ROSBAG();
  const Session direct = readSession(directFolder());
  const fs::path dir = scratchFolder("_mp3");
  // The session's audio as an MP3 stream (libsndfile's LAME encoder), cut into AudioData.
  const fs::path mp3 = dir / "mic.mp3";
  {
    SF_INFO info{};
    info.samplerate = static_cast<int>(direct.audio.sampleRate);
    info.channels = 1;
    info.format = SF_FORMAT_MPEG | SF_FORMAT_MPEG_LAYER_III;
    SNDFILE* f = sf_open(mp3.c_str(), SFM_WRITE, &info);
    if (!f) GTEST_SKIP() << "this libsndfile writes no MP3: " << sf_strerror(nullptr);
    ASSERT_EQ(sf_write_float(f, direct.audio.samples.data(),
                             static_cast<sf_count_t>(direct.audio.samples.size())),
              static_cast<sf_count_t>(direct.audio.samples.size()));
    sf_close(f);
  }
  runPython("session_to_bag.py", q(directFolder()) + " " + q(dir / "robot.bag") + " " +
                                     q(dir / "robot.map.json") + " --audio mp3 --mp3 " + q(mp3));
  const RosBag bag(dir / "robot.bag");
  const Session s = importBag(bag, readBagMap(dir / "robot.map.json"));
  EXPECT_EQ(s.audio.sampleRate, direct.audio.sampleRate);
  EXPECT_EQ(s.audio.encoding, "float32");
  // Lossy: the length within an MP3 frame's padding (2 x 1152 samples), and the waveform where it
  // was (the best lag within 3000 samples is 0 and the correlation there high).
  const auto& x = direct.audio.samples;
  const auto& y = s.audio.samples;
  EXPECT_LT(std::abs(static_cast<long>(y.size()) - static_cast<long>(x.size())), 2 * 1152 + 1200);
  const std::size_t n = std::min(x.size(), y.size()) - 4000;
  double best = -1;
  int bestLag = 0;
  for (int lag = -3000; lag <= 3000; lag += 1) {
    double xy = 0, xx = 0, yy = 0;
    for (std::size_t i = 4000; i < n; i += 7) {
      const double a = x[i], b = y[static_cast<std::size_t>(static_cast<long>(i) + lag)];
      xy += a * b, xx += a * a, yy += b * b;
    }
    const double c = xy / std::sqrt(xx * yy);
    if (c > best) best = c, bestLag = lag;
  }
  std::printf("[ figures  ] mp3 through the bag: correlation %.4f at lag %d samples\n", best, bestLag);
  // Measured: 0.854 at lag 0 (libsndfile's decoder drops the encoder's delay; the session's
  // audio is mostly low-level background noise, which MP3 codes coarsely).
  EXPECT_GT(best, 0.75);
  EXPECT_LE(std::abs(bestLag), 2);
}

// ---------------------------------------------------------------------------------------------
// Hand-built bags: one array "f1" (1 x 2 cells) unless a test adds more.

struct Spec {
  json connections = json::array();
  json messages = json::array();
  void connect(const std::string& topic, const std::string& type) {
    connections.push_back({{"topic", topic}, {"type", type}});
  }
  void add(const std::string& topic, std::int64_t recordNs, json value) {
    messages.push_back({{"topic", topic}, {"t", recordNs}, {"value", std::move(value)}});
  }
};

json stampHeader(std::int64_t ns, const std::string& frame = "") {
  return {{"stamp", ns}, {"frame_id", frame}};
}

json tfValue(std::vector<json> transforms) { return {{"transforms", transforms}}; }

json transformValue(const std::string& parent, const std::string& child, std::int64_t ns,
                    const Pose& p) {
  return {{"header", stampHeader(ns, parent)},
          {"child_frame_id", child},
          {"transform",
           {{"translation", {{"x", p.position.x()}, {"y", p.position.y()}, {"z", p.position.z()}}},
            {"rotation",
             {{"x", p.rotation.x()}, {"y", p.rotation.y()}, {"z", p.rotation.z()},
              {"w", p.rotation.w()}}}}}};
}

Pose makePose(double x, double y, double z, double angle, const Eigen::Vector3d& axis) {
  Pose p;
  p.position = {x, y, z};
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
  return p;
}

const char* kTactileType = "Header header\nstring name\nfloat32[] pressure\n";

// 4 s at 100 Hz of S16LE audio (a ramp), f1 readings at 10 Hz, a static base -> arm and a
// dynamic arm -> f1_link at 10 Hz, one trial's markers.
Spec baseSpec() {
  Spec s;
  s.connect("/mic", "audio_common_msgs/AudioData");
  s.connect("/f1", "acme_hand/Tactile");
  s.connect("/tf", "tf2_msgs/TFMessage");
  s.connect("/tf_static", "tf2_msgs/TFMessage");
  s.connect("/stage", "std_msgs/String");
  s.add("/tf_static", kT0, tfValue({transformValue("base_link", "arm_link", kT0,
                                                   makePose(0.1, 0, 0.5, 0.3, {0, 0, 1}))}));
  for (int i = 0; i < 4; ++i) {
    // 100 samples of int16 i*1000 + k, little-endian.
    std::string hex;
    for (int k = 0; k < 100; ++k) {
      const int v = i * 1000 + k;
      char b[8];
      std::snprintf(b, sizeof b, "%02x%02x", v & 0xff, (v >> 8) & 0xff);
      hex += b;
    }
    s.add("/mic", kT0 + i * 1000000000LL, {{"data", {{"hex", hex}}}});
  }
  for (int i = 0; i < 40; ++i) {
    const std::int64_t t = kT0 + i * 100000000LL;
    s.add("/f1", t, {{"header", stampHeader(t)}, {"name", "f1"}, {"pressure", {i, 100 + i}}});
    s.add("/tf", t, tfValue({transformValue("arm_link", "f1_link", t,
                                            makePose(0.01 * i, 0.2, 0, 0.05 * i, {1, 0, 0}))}));
  }
  const char* stages[] = {"localize_start", "localize_end", "actuate_start", "actuate_end"};
  const double at[] = {1.2, 2.0, 2.0, 3.0};
  for (int k = 0; k < 4; ++k)
    s.add("/stage", kT0 + static_cast<std::int64_t>(at[k] * 1e9), {{"data", stages[k]}});
  return s;
}

json baseMap() {
  return json::parse(R"({
    "format": "audio-tactile-session", "version": 1, "object": "box", "behavior": "squeeze",
    "tactile": {"arrays": [{"name": "f1", "rows": 1, "cols": 2, "pitch": [0.004, 0.004]}],
                "localization_arrays": ["f1"], "actuation_array": "f1"},
    "ros": {
      "audio": {"topic": "/mic", "sample_rate": 100, "format": "S16LE"},
      "tactile": {"f1": {"topic": "/f1", "field": "pressure"}},
      "poses": {"base_frame": "base_link", "frames": {"f1": "f1_link"}},
      "trials": {"topic": "/stage"}
    }})");
}

fs::path writeBag(const Spec& spec, const fs::path& dir, const std::string& name = "hand.bag") {
  const json doc = {{"definitions", {{"acme_hand/Tactile", kTactileType}}},
                    {"connections", spec.connections},
                    {"messages", spec.messages}};
  const fs::path specFile = dir / (name + ".spec.json");
  writeText(specFile, doc.dump());
  runPython("rosbag_writer.py", q(specFile) + " " + q(dir / name));
  return dir / name;
}

Session importWith(const fs::path& bagFile, const json& map) {
  const RosBag bag(bagFile);
  return importBag(bag, parseBagMap(map.dump(), "map.json"));
}

// The message of the FileError that importing throws ("" when it does not throw).
std::string importError(const Spec& spec, const json& map) {
  const fs::path dir = scratchFolder();
  const fs::path bag = writeBag(spec, dir);
  try {
    importWith(bag, map);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(BagImportBuilt, AudioTactilePosesAndTrialsAgainstHandComputedValues) {
  SKIP_WITHOUT_ROSBAG();
  const fs::path dir = scratchFolder();
  const Session s = importWith(writeBag(baseSpec(), dir), baseMap());
  // Audio: 400 samples, S16LE scaled by 1/32768, sample 0 at time zero.
  ASSERT_EQ(s.audio.samples.size(), 400u);
  EXPECT_EQ(s.audio.samples[0], 0.0f);
  EXPECT_EQ(s.audio.samples[250], static_cast<float>((2 * 1000 + 50) / 32768.0));
  EXPECT_EQ(s.audio.sampleRate, 100.0);
  // Tactile: 40 rows at 0.1 s steps, values as sent.
  ASSERT_EQ(s.tactile.sampleCount(), 40u);
  EXPECT_DOUBLE_EQ(s.tactile.times[7], 0.7);
  EXPECT_EQ(s.tactile.value(7, 0), 7.0f);
  EXPECT_EQ(s.tactile.value(7, 1), 107.0f);
  // Poses: static base -> arm composed with each arm -> f1_link.
  const PoseTrack& track = s.poses.at("f1");
  ASSERT_EQ(track.size(), 40u);
  const Pose arm = makePose(0.1, 0, 0.5, 0.3, {0, 0, 1});
  const Pose link = makePose(0.01 * 13, 0.2, 0, 0.05 * 13, {1, 0, 0});
  const Eigen::Isometry3d want = arm.isometry() * link.isometry();
  EXPECT_LT((track.poses()[13].position - want.translation()).norm(), 1e-12);
  EXPECT_LT(track.poses()[13].rotation.angularDistance(Eigen::Quaterniond(want.rotation())), 1e-12);
  // One trial, localize_end and actuate_start at one time.
  ASSERT_EQ(s.trials.size(), 1u);
  EXPECT_DOUBLE_EQ(s.trials[0].localizeStart, 1.2);
  EXPECT_DOUBLE_EQ(s.trials[0].localizeEnd, 2.0);
  EXPECT_DOUBLE_EQ(s.trials[0].actuateStart, 2.0);
  EXPECT_DOUBLE_EQ(s.trials[0].actuateEnd, 3.0);
}

// A latched AudioInfo is often recorded after the first audio chunk (the same record time, or a
// publisher that starts late): its layout applies to the whole stream all the same.
TEST(BagImportBuilt, AnInfoTopicRecordedAfterTheFirstAudioChunkStillGivesTheLayout) {
  SKIP_WITHOUT_ROSBAG();
  Spec spec = baseSpec();
  spec.connect("/mic_info", "audio_common_msgs/AudioInfo");
  spec.add("/mic_info", kT0 + 2500000000LL,
           {{"channels", 1}, {"sample_rate", 100}, {"sample_format", "S16LE"}, {"bitrate", 0},
            {"coding_format", "wave"}});
  json map = baseMap();
  map["ros"]["audio"] = {{"topic", "/mic"}, {"info_topic", "/mic_info"}};
  const Session s = importWith(writeBag(spec, scratchFolder()), map);
  ASSERT_EQ(s.audio.samples.size(), 400u);
  EXPECT_EQ(s.audio.sampleRate, 100.0);
  EXPECT_EQ(s.audio.samples[250], static_cast<float>((2 * 1000 + 50) / 32768.0));
}

TEST(BagImportBuilt, ArraysAtDifferentTimesMergeIntoRowsHoldingTheLatestReading) {
  SKIP_WITHOUT_ROSBAG();
  Spec spec = baseSpec();
  spec.connect("/palm", "acme_hand/Tactile");
  // palm at 0.05 s past f1's times, from 0.05 s: rows at the union, each array holding its last.
  for (int i = 0; i < 10; ++i) {
    const std::int64_t t = kT0 + 50000000LL + i * 100000000LL;
    spec.add("/palm", t, {{"header", stampHeader(t)}, {"pressure", {-i}}});
  }
  json map = baseMap();
  map["tactile"]["arrays"].push_back({{"name", "palm"}, {"rows", 1}, {"cols", 1}, {"pitch", {0.009, 0.009}}});
  map["ros"]["tactile"]["palm"] = {{"topic", "/palm"}, {"field", "pressure"}};
  map["ros"]["poses"]["frames"]["palm"] = "arm_link";  // a frame on the static edge only
  const Session s = importWith(writeBag(spec, scratchFolder()), map);
  // f1 at 0, 0.1, ...; palm from 0.05: the first row (f1 alone at 0) is left out, then rows at
  // 0.05 (f1 0, palm 0), 0.1 (f1 1, palm 0), 0.15 (f1 1, palm -1), ... up to palm's last (0.95),
  // then f1's own times to 3.9.
  ASSERT_GE(s.tactile.sampleCount(), 3u);
  EXPECT_NEAR(s.tactile.times[0], 0.05, 1e-12);
  EXPECT_EQ(s.tactile.value(0, 0), 0.0f);
  EXPECT_EQ(s.tactile.value(0, 2), 0.0f);
  EXPECT_NEAR(s.tactile.times[1], 0.1, 1e-12);
  EXPECT_EQ(s.tactile.value(1, 0), 1.0f);
  EXPECT_EQ(s.tactile.value(1, 2), 0.0f);
  EXPECT_NEAR(s.tactile.times[2], 0.15, 1e-12);
  EXPECT_EQ(s.tactile.value(2, 0), 1.0f);
  EXPECT_EQ(s.tactile.value(2, 2), -1.0f);
  EXPECT_EQ(s.tactile.sampleCount(), 19u + 30u);  // 0.05..0.95 (19 rows), then 1.0..3.9 (30)
  EXPECT_EQ(s.tactile.value(s.tactile.sampleCount() - 1, 2), -9.0f);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("1 tactile row"), std::string::npos) << s.warnings[0];
  // palm's frame sits on the static edge alone: one row at time 0, the static pose.
  const PoseTrack& palm = s.poses.at("palm");
  ASSERT_EQ(palm.size(), 1u);
  EXPECT_EQ(palm.times()[0], 0.0);
  EXPECT_LT((palm.poses()[0].position - Eigen::Vector3d(0.1, 0, 0.5)).norm(), 1e-15);
}

TEST(BagImportBuilt, TfEdgesAtDifferentRatesInterpolateTheOtherEdge) {
  SKIP_WITHOUT_ROSBAG();
  Spec spec = baseSpec();
  // base -> arm becomes dynamic, at 2 Hz (0 to 3.5 s), while arm -> f1_link stays at 10 Hz.
  spec.messages.erase(spec.messages.begin());  // the static base -> arm
  for (int i = 0; i < 8; ++i) {
    const std::int64_t t = kT0 + i * 500000000LL;
    spec.add("/tf", t + 1, tfValue({transformValue("base_link", "arm_link", t,
                                                   makePose(0.1 * i, 0, 0.5, 0, {0, 0, 1}))}));
  }
  const Session s = importWith(writeBag(spec, scratchFolder()), baseMap());
  // Rows at the union of both edges' stamps: f1's 40 (the 0.5 s steps are among them).
  const PoseTrack& track = s.poses.at("f1");
  ASSERT_EQ(track.size(), 40u);
  // At 0.7 s the arm edge is interpolated between 0.5 s (x 0.1) and 1.0 s (x 0.2): x 0.14.
  const Pose link = makePose(0.01 * 7, 0.2, 0, 0.05 * 7, {1, 0, 0});
  const Eigen::Vector3d want = Eigen::Vector3d(0.14, 0, 0.5) + link.position;
  EXPECT_NEAR(track.times()[7], 0.7, 1e-12);
  EXPECT_LT((track.poses()[7].position - want).norm(), 1e-12);
  // After the arm's last transform (3.5 s) it is held: at 3.8 s x stays 0.7.
  const Pose late = makePose(0.01 * 38, 0.2, 0, 0.05 * 38, {1, 0, 0});
  EXPECT_LT((track.poses()[38].position - (Eigen::Vector3d(0.7, 0, 0.5) + late.position)).norm(), 1e-12);
}

TEST(BagImportBuilt, ErrorsNameTheTopicTheMessageAndTheField) {
  SKIP_WITHOUT_ROSBAG();
  {  // a topic the bag lacks
    json map = baseMap();
    map["ros"]["tactile"]["f1"]["topic"] = "/hand/f9";
    const std::string e = importError(baseSpec(), map);
    EXPECT_NE(e.find("ros.tactile.f1.topic"), std::string::npos) << e;
    EXPECT_NE(e.find("/hand/f9 is not in the bag"), std::string::npos) << e;
  }
  {  // a field that is not numeric
    json map = baseMap();
    map["ros"]["tactile"]["f1"]["field"] = "name";
    const std::string e = importError(baseSpec(), map);
    EXPECT_NE(e.find("/f1 message 0 at 1712345678.000000000: name"), std::string::npos) << e;
    EXPECT_NE(e.find("not a numeric array (a string)"), std::string::npos) << e;
  }
  {  // a field that does not exist
    json map = baseMap();
    map["ros"]["tactile"]["f1"]["field"] = "pressures";
    const std::string e = importError(baseSpec(), map);
    EXPECT_NE(e.find("/f1 message 0 at"), std::string::npos) << e;
    EXPECT_NE(e.find("pressures: no such field"), std::string::npos) << e;
  }
  {  // the wrong number of cells
    Spec spec = baseSpec();
    spec.messages[1 + 4 + 2 * 5]["value"]["pressure"] = {1, 2, 3};  // /f1 message 5
    const std::string e = importError(spec, baseMap());
    EXPECT_NE(e.find("/f1 message 5 at 1712345678.500000000: pressure"), std::string::npos) << e;
    EXPECT_NE(e.find("3 values, array f1 has 2 cells"), std::string::npos) << e;
  }
  {  // time going backwards on a topic (header stamps)
    Spec spec = baseSpec();
    spec.messages[1 + 4 + 2 * 6]["value"]["header"]["stamp"] = kT0 + 100000000LL;  // message 6
    const std::string e = importError(spec, baseMap());
    EXPECT_NE(e.find("/f1 message 6 at 1712345678.600000000: header.stamp"), std::string::npos) << e;
    EXPECT_NE(e.find("time goes backwards"), std::string::npos) << e;
  }
  {  // a frame with no path to the base frame
    json map = baseMap();
    map["ros"]["poses"]["frames"]["f1"] = "camera_link";
    Spec spec = baseSpec();
    spec.add("/tf_static", kT0, tfValue({transformValue("camera_mount", "camera_link", kT0,
                                                        makePose(0, 0, 0, 0, {0, 0, 1}))}));
    const std::string e = importError(spec, map);
    EXPECT_NE(e.find("/tf"), std::string::npos) << e;
    EXPECT_NE(e.find("frame camera_link has no path to the base frame base_link"), std::string::npos) << e;
    EXPECT_NE(e.find("ends at camera_mount"), std::string::npos) << e;
  }
  {  // markers out of order
    Spec spec = baseSpec();
    spec.messages.back()["value"]["data"] = "localize_end";  // actuate_end replaced
    spec.add("/stage", kT0 + 3500000000LL, {{"data", "actuate_end"}});
    const std::string e = importError(spec, baseMap());
    EXPECT_NE(e.find("/stage message 3 at 1712345681.000000000: data"), std::string::npos) << e;
    EXPECT_NE(e.find("localize_end out of order: expected actuate_end of trial 0"), std::string::npos) << e;
  }
  {  // a raw PCM payload that is not whole frames
    Spec spec = baseSpec();
    spec.messages[2]["value"]["data"] = {{"hex", "010203"}};  // /mic message 1
    const std::string e = importError(spec, baseMap());
    EXPECT_NE(e.find("/mic message 1 at 1712345679.000000000: data"), std::string::npos) << e;
    EXPECT_NE(e.find("3 bytes are not whole frames"), std::string::npos) << e;
  }
}

TEST(BagImportMap, UnknownAndWrongKeysAreErrorsNamingTheKey) {
  const auto error = [](const json& map) -> std::string {
    try {
      parseBagMap(map.dump(), "map.json");
    } catch (const FileError& e) {
      EXPECT_EQ(e.file(), "map.json");
      return e.field() + " | " + e.problem();
    }
    return "";
  };
  EXPECT_EQ(error(baseMap()), "");
  json m = baseMap();
  m["ros"]["tactile"]["f1"]["feild"] = "x";
  EXPECT_EQ(error(m), "ros.tactile.f1.feild | unknown key");
  m = baseMap();
  m["ros"]["stamps"] = "header";
  EXPECT_EQ(error(m), "ros.stamps | unknown key");
  m = baseMap();
  m["ros"]["stamp"] = "arrival";
  EXPECT_NE(error(m).find("ros.stamp | 'arrival' is neither"), std::string::npos);
  m = baseMap();
  m["ros"]["tactile"]["f2"] = {{"topic", "/f2"}, {"field", "p"}};
  EXPECT_NE(error(m).find("ros.tactile.f2 | unknown key: no array of that name"), std::string::npos);
  m = baseMap();
  m["ros"]["tactile"]["f1"].erase("field");
  EXPECT_EQ(error(m), "ros.tactile.f1.field | missing (required)");
  m = baseMap();
  m["ros"]["tactile"]["f1"]["cells"] = {1, 1};
  EXPECT_EQ(error(m), "ros.tactile.f1.cells[1] | element 1 is used twice");
  m = baseMap();
  m["ros"]["poses"]["frames"].erase("f1");
  EXPECT_EQ(error(m), "ros.poses.frames.f1 | missing: every array needs its frame");
  m = baseMap();
  m["ros"]["trials"]["csv"] = "trials.csv";
  EXPECT_NE(error(m).find("ros.trials | give exactly one"), std::string::npos);
  m = baseMap();
  m.erase("ros");
  EXPECT_NE(error(m).find("ros | missing"), std::string::npos);
  // The manifest part goes through the session reader's checks.
  m = baseMap();
  m["behavior"] = "twist";
  EXPECT_NE(error(m).find("behavior | 'twist' is neither"), std::string::npos);
  // Unknown manifest keys are kept, as session.json keeps them.
  m = baseMap();
  m["recorder"] = {{"name", "lab"}};
  const BagImportMap parsed = parseBagMap(m.dump(), "map.json");
  EXPECT_NE(parsed.manifest.unknownManifestKeys.find("recorder"), std::string::npos);
  EXPECT_EQ(parsed.manifest.unknownManifestKeys.find("ros"), std::string::npos);
}

TEST(BagImportBuilt, TemplateGuessesTopicsAndParsesOnceFilled) {
  SKIP_WITHOUT_ROSBAG();
  const fs::path dir = scratchFolder();
  const RosBag bag(writeBag(baseSpec(), dir));
  json t = json::parse(bagMapTemplate(bag));
  EXPECT_EQ(t["ros"]["audio"]["topic"], "/mic");
  EXPECT_EQ(t["ros"]["poses"]["topic"], "/tf");
  EXPECT_EQ(t["ros"]["poses"]["static_topic"], "/tf_static");
  EXPECT_EQ(t["ros"]["trials"]["topic"], "/stage");
  EXPECT_EQ(t["ros"]["tactile"]["f1"]["topic"], "/f1");
  EXPECT_EQ(t["ros"]["tactile"]["f1"]["field"], "pressure");
  EXPECT_EQ(t["ros"]["tactile"]["palm"]["topic"], "?");
  EXPECT_NO_THROW(parseBagMap(t.dump(), "template"));
}

}  // namespace
