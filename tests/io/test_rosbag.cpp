// io/RosBag (issue 18): bags written in the test by tests/data/rosbag_writer.py (Debian's
// python3-rosbag over message definition text: a custom type the project has never seen decodes
// as well as the standard ones), read back and compared with the values written; bad bags give
// FileErrors that name the bag, the topic, the message and the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/RosBag.h"
#include "model/Error.h"
#include "tests/RosbagTestSupport.h"

namespace fs = std::filesystem;
using actuate::FileError;
using actuate::RosBag;
using actuate::RosMessage;
using actuate::RosValue;
using nlohmann::json;

namespace {

const std::int64_t kT0 = 1712345678000000000LL;  // record times from here, in ns

// A lab's tactile message: a Header, a string, nested arrays of a type of its own, a fixed int16
// array and a variable float64 one, constants and comments the parser must skip.
const char* kTactileFrame =
    "# One frame of the acme hand's tactile skin\n"
    "int32 VERSION=2   # a constant: no bytes\n"
    "string KIND=a # b = c\n"
    "Header header\n"
    "string name  # the array\n"
    "Cell[] cells\n"
    "int16[24] raw\n"
    "float64[] pressure\n"
    "uint8[] blob\n"
    "duration exposure\n"
    "bool saturated\n"
    "int64 counter\n"
    "uint64 serial\n";
const char* kCell = "uint8 id\nfloat32[3] xyz\ntime touched\nTaxel[2] taxels\n";
const char* kTaxel = "int8 level\nchar[] label\n";


fs::path workDir() {
  const fs::path dir = fs::path(ACTUATE_TEST_WORK_DIR) / "rosbag";
  fs::create_directories(dir);
  return dir;
}

// Writes the spec (see rosbag_writer.py) to a bag named `name`; fails the test when it cannot.
fs::path writeBag(const std::string& name, const json& spec) {
  const fs::path specFile = workDir() / (name + ".json");
  const fs::path bag = workDir() / (name + ".bag");
  std::ofstream(specFile) << spec.dump();
  fs::remove(bag);
  const std::string command = "\"" ACTUATE_PYTHON "\" \"" ACTUATE_TEST_DATA_DIR "/rosbag_writer.py\" \"" +
                              specFile.string() + "\" \"" + bag.string() + "\"";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  return bag;
}

json tactileSpec() {
  json spec;
  spec["definitions"] = {{"acme_hand/TactileFrame", kTactileFrame},
                         {"acme_hand/Cell", kCell},
                         {"acme_hand/Taxel", kTaxel}};
  spec["connections"] = json::array({{{"topic", "/hand/tactile"}, {"type", "acme_hand/TactileFrame"}}});
  json raw = json::array();
  for (int i = 0; i < 24; ++i) raw.push_back(i % 2 ? -1000 * i : 1000 * i);
  spec["messages"] = json::array();
  for (int k = 0; k < 3; ++k) {
    json cells = json::array();
    for (int c = 0; c <= k; ++c)
      cells.push_back({{"id", 10 + c},
                       {"xyz", {0.5 * c, -0.25, 1.0 + c}},
                       {"touched", 1712345600000000000LL + 7 * c + k},
                       {"taxels", {{{"level", -c}, {"label", "t" + std::to_string(c)}},
                                   {{"level", c}, {"label", ""}}}}});
    spec["messages"].push_back(
        {{"topic", "/hand/tactile"},
         {"t", kT0 + k * 10000000LL},
         {"value",
          {{"header", {{"seq", 100 + k}, {"stamp", kT0 + 123456789LL + k}, {"frame_id", "f1_link"}}},
           {"name", "f1"},
           {"cells", cells},
           {"raw", raw},
           {"pressure", {0.125 * k, 1e300, -3.5}},
           {"blob", {{"hex", "00ff7f80"}}},
           {"exposure", -1500000000LL - k},
           {"saturated", k == 1},
           {"counter", -(1LL << 40) - k},
           {"serial", (1ULL << 52) + k}}}});
  }
  return spec;
}

std::vector<RosMessage> readAll(const RosBag& bag, const std::vector<std::string>& topics) {
  std::vector<RosMessage> out;
  bag.read(topics, [&](const RosMessage& m) { out.push_back(m); });
  return out;
}

// The FileError text of `f`, or a failure.
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no error";
  return {};
}

// Little-endian bytes as hex, for messages written raw (ones that lie about their lengths).
struct Hex {
  std::string text;
  void byte(unsigned v) {
    static const char* digits = "0123456789abcdef";
    text += digits[(v >> 4) & 15];
    text += digits[v & 15];
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) byte((v >> (8 * i)) & 0xFF);
  }
  void f64(double d) {
    std::uint64_t v;
    std::memcpy(&v, &d, 8);
    for (int i = 0; i < 8; ++i) byte(static_cast<unsigned>((v >> (8 * i)) & 0xFF));
  }
  void str(const std::string& s, std::uint32_t claimed) {
    u32(claimed);
    for (char c : s) byte(static_cast<unsigned char>(c));
  }
};

class RosBagTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SKIP_WITHOUT_ROSBAG();
  }
};

}  // namespace

TEST_F(RosBagTest, CustomTactileTypeDecodesToTheValuesWritten) {
  const json spec = tactileSpec();
  const RosBag bag(writeBag("tactile", spec));
  const auto messages = readAll(bag, {"/hand/tactile"});
  ASSERT_EQ(messages.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const RosMessage& m = messages[static_cast<std::size_t>(k)];
    const json& v = spec["messages"][static_cast<std::size_t>(k)]["value"];
    EXPECT_EQ(m.topic, "/hand/tactile");
    EXPECT_EQ(m.type, "acme_hand/TactileFrame");
    EXPECT_EQ(m.index, static_cast<std::size_t>(k));
    EXPECT_EQ(m.recordNs, kT0 + k * 10000000LL);
    ASSERT_TRUE(m.headerStampNs.has_value());
    EXPECT_EQ(*m.headerStampNs, kT0 + 123456789LL + k);  // exact: integer nanoseconds
    ASSERT_EQ(m.value.kind, RosValue::Kind::Message);
    EXPECT_EQ(m.value.names, (std::vector<std::string>{"header", "name", "cells", "raw", "pressure", "blob",
                                                       "exposure", "saturated", "counter", "serial"}));
    EXPECT_EQ(m.value.at("header.seq")->number, 100 + k);
    EXPECT_EQ(m.value.at("header.stamp")->kind, RosValue::Kind::Time);
    EXPECT_EQ(m.value.at("header.frame_id")->text, "f1_link");
    EXPECT_EQ(m.value.field("name")->text, "f1");
    const RosValue* raw = m.value.field("raw");
    ASSERT_EQ(raw->kind, RosValue::Kind::Numbers);
    ASSERT_EQ(raw->numbers.size(), 24u);
    for (std::size_t i = 0; i < 24; ++i) EXPECT_EQ(raw->numbers[i], v["raw"][i].get<double>()) << i;
    EXPECT_EQ(m.value.field("pressure")->numbers, (std::vector<double>{0.125 * k, 1e300, -3.5}));
    ASSERT_EQ(m.value.field("blob")->kind, RosValue::Kind::Bytes);
    EXPECT_EQ(m.value.field("blob")->bytes, (std::vector<std::uint8_t>{0x00, 0xff, 0x7f, 0x80}));
    EXPECT_EQ(m.value.field("exposure")->nanoseconds, -1500000000LL - k);  // a negative duration
    EXPECT_EQ(m.value.field("saturated")->number, k == 1 ? 1.0 : 0.0);
    EXPECT_EQ(m.value.field("counter")->number, static_cast<double>(-(1LL << 40) - k));
    EXPECT_EQ(m.value.field("serial")->number, static_cast<double>((1ULL << 52) + k));
    const RosValue* cells = m.value.field("cells");
    ASSERT_EQ(cells->kind, RosValue::Kind::List);
    ASSERT_EQ(cells->items.size(), static_cast<std::size_t>(k + 1));
    for (int c = 0; c <= k; ++c) {
      const RosValue& cell = cells->items[static_cast<std::size_t>(c)];
      EXPECT_EQ(cell.field("id")->number, 10 + c);
      // float32 values that are exact in binary.
      EXPECT_EQ(cell.field("xyz")->numbers, (std::vector<double>{0.5 * c, -0.25, 1.0 + c}));
      EXPECT_EQ(cell.field("touched")->nanoseconds, 1712345600000000000LL + 7 * c + k);
      const RosValue* taxels = cell.field("taxels");
      ASSERT_EQ(taxels->items.size(), 2u);
      EXPECT_EQ(taxels->items[0].field("level")->number, -c);
      const auto& label = taxels->items[0].field("label")->bytes;
      EXPECT_EQ(std::string(label.begin(), label.end()), "t" + std::to_string(c));
      EXPECT_TRUE(taxels->items[1].field("label")->bytes.empty());
    }
    EXPECT_EQ(*m.value.at("cells")->items[0].at("xyz")->asNumbers(), (std::vector<double>{0, -0.25, 1}));
    EXPECT_EQ(m.value.at("name.x"), nullptr);
    EXPECT_EQ(m.value.at("nothing"), nullptr);
  }
}

TEST_F(RosBagTest, TopicsListTypesCountsTimesAndFieldPaths) {
  json spec = tactileSpec();
  spec["connections"].push_back({{"topic", "/tf"}, {"type", "tf2_msgs/TFMessage"}});
  spec["connections"].push_back({{"topic", "/stage"}, {"type", "std_msgs/String"}});
  spec["messages"].push_back({{"topic", "/tf"}, {"t", kT0 - 5}, {"value", {{"transforms", json::array()}}}});
  spec["messages"].push_back(
      {{"topic", "/stage"}, {"t", kT0 + 1}, {"value", {{"data", "localize_start"}}}, {"count", 4}, {"period_ns", 1000}});
  const RosBag bag(writeBag("topics", spec));
  EXPECT_EQ(bag.beginNs(), kT0 - 5);
  EXPECT_EQ(bag.endNs(), kT0 + 20000000LL);
  const auto topics = bag.topics();
  ASSERT_EQ(topics.size(), 3u);  // sorted by name
  const auto& tactile = topics[0];
  EXPECT_EQ(tactile.topic, "/hand/tactile");
  EXPECT_EQ(tactile.type, "acme_hand/TactileFrame");
  EXPECT_EQ(tactile.count, 3u);
  EXPECT_EQ(tactile.firstNs, kT0);
  EXPECT_EQ(tactile.lastNs, kT0 + 20000000LL);
  EXPECT_TRUE(tactile.hasHeader);
  EXPECT_EQ(tactile.numericFields,
            (std::vector<std::string>{"header.seq", "cells[].id", "cells[].xyz", "cells[].taxels[].level",
                                      "cells[].taxels[].label", "raw", "pressure", "blob", "saturated",
                                      "counter", "serial"}));
  EXPECT_EQ(tactile.stringFields, (std::vector<std::string>{"header.frame_id", "name"}));
  EXPECT_EQ(tactile.definition.rfind(kTactileFrame, 0), 0u) << tactile.definition;
  EXPECT_NE(tactile.definition.find("MSG: acme_hand/Taxel"), std::string::npos);
  EXPECT_EQ(topics[1].topic, "/stage");
  EXPECT_EQ(topics[1].count, 4u);
  EXPECT_EQ(topics[1].firstNs, kT0 + 1);
  EXPECT_EQ(topics[1].lastNs, kT0 + 3001);
  EXPECT_FALSE(topics[1].hasHeader);
  EXPECT_EQ(topics[1].stringFields, std::vector<std::string>{"data"});
  EXPECT_TRUE(topics[1].numericFields.empty());
  EXPECT_EQ(topics[2].topic, "/tf");
  EXPECT_FALSE(topics[2].hasHeader);  // the headers are inside the array
  EXPECT_EQ(topics[2].stringFields,
            (std::vector<std::string>{"transforms[].header.frame_id", "transforms[].child_frame_id"}));
  EXPECT_EQ(topics[2].numericFields.size(), 8u);  // seq and the 7 numbers of the transform
}

TEST_F(RosBagTest, StandardTypesDecode) {
  json spec;
  spec["compression"] = "bz2";  // and through a compressed chunk
  spec["connections"] = {{{"topic", "/tf"}, {"type", "tf2_msgs/TFMessage"}},
                         {{"topic", "/f1/pose"}, {"type", "geometry_msgs/PoseStamped"}},
                         {{"topic", "/mic/audio"}, {"type", "audio_common_msgs/AudioDataStamped"}},
                         {{"topic", "/mic/info"}, {"type", "audio_common_msgs/AudioInfo"}},
                         {{"topic", "/tactile"}, {"type", "std_msgs/Float32MultiArray"}}};
  json transforms = json::array();
  for (int i = 0; i < 3; ++i)
    transforms.push_back({{"header", {{"stamp", kT0 + i}, {"frame_id", "base_link"}}},
                          {"child_frame_id", "f" + std::to_string(i) + "_link"},
                          {"transform",
                           {{"translation", {{"x", 0.1 * i}, {"y", -2.0 / 3.0}, {"z", 1e-9 * i}}},
                            {"rotation", {{"x", 0}, {"y", 0}, {"z", std::sin(0.3 * i)}, {"w", std::cos(0.3 * i)}}}}}});
  spec["messages"] = {
      {{"topic", "/tf"}, {"t", kT0 + 1}, {"value", {{"transforms", transforms}}}},
      {{"topic", "/f1/pose"},
       {"t", kT0 + 2},
       {"value",
        {{"header", {{"stamp", kT0 + 999999999LL}, {"frame_id", "base_link"}}},
         {"pose", {{"position", {{"x", 0.3}, {"y", -0.4}, {"z", 0.2}}}, {"orientation", {{"w", 1.0}}}}}}}},
      {{"topic", "/mic/audio"},
       {"t", kT0 + 3},
       {"value", {{"header", {{"stamp", kT0}}}, {"audio", {{"data", {{"ramp", 3000}}}}}}}},
      {{"topic", "/mic/info"},
       {"t", kT0 + 4},
       {"value", {{"channels", 1}, {"sample_rate", 48000}, {"sample_format", "S16LE"}, {"coding_format", "wave"}}}},
      {{"topic", "/tactile"},
       {"t", kT0 + 5},
       {"value",
        {{"layout", {{"dim", {{{"label", "cells"}, {"size", 3}, {"stride", 3}}}}}}, {"data", {0.5, -1.25, 3.0}}}}}};
  const RosBag bag(writeBag("standard", spec));
  const auto m = readAll(bag, {"/tf", "/f1/pose", "/mic/audio", "/mic/info", "/tactile"});
  ASSERT_EQ(m.size(), 5u);
  const RosValue* list = m[0].value.field("transforms");
  ASSERT_EQ(list->items.size(), 3u);
  EXPECT_FALSE(m[0].headerStampNs.has_value());
  for (int i = 0; i < 3; ++i) {
    const RosValue& t = list->items[static_cast<std::size_t>(i)];
    EXPECT_EQ(t.at("header.stamp")->nanoseconds, kT0 + i);
    EXPECT_EQ(t.field("child_frame_id")->text, "f" + std::to_string(i) + "_link");
    // float64 fields come through bit for bit.
    EXPECT_EQ(t.at("transform.translation.x")->number, 0.1 * i);
    EXPECT_EQ(t.at("transform.translation.y")->number, -2.0 / 3.0);
    EXPECT_EQ(t.at("transform.translation.z")->number, 1e-9 * i);
    EXPECT_EQ(t.at("transform.rotation.z")->number, std::sin(0.3 * i));
    EXPECT_EQ(t.at("transform.rotation.w")->number, std::cos(0.3 * i));
  }
  EXPECT_EQ(*m[1].headerStampNs, kT0 + 999999999LL);
  EXPECT_EQ(m[1].value.at("pose.position.y")->number, -0.4);
  EXPECT_EQ(m[1].value.at("pose.orientation.w")->number, 1.0);
  EXPECT_EQ(*m[2].headerStampNs, kT0);
  const auto& audio = m[2].value.at("audio.data")->bytes;
  ASSERT_EQ(audio.size(), 3000u);
  for (std::size_t i = 0; i < audio.size(); ++i) ASSERT_EQ(audio[i], i & 0xFF) << i;
  EXPECT_EQ(m[3].value.field("sample_rate")->number, 48000);
  EXPECT_EQ(m[3].value.field("sample_format")->text, "S16LE");
  EXPECT_EQ(m[4].value.field("data")->numbers, (std::vector<double>{0.5, -1.25, 3.0}));
  EXPECT_EQ(m[4].value.at("layout")->field("dim")->items[0].field("label")->text, "cells");
  EXPECT_EQ(m[4].value.at("layout.data_offset")->number, 0);
}

TEST_F(RosBagTest, ReadsChosenTopicsInRecordOrder) {
  json spec;
  spec["compression"] = "lz4";
  spec["chunk_threshold"] = 200;  // many chunks, whose times overlap
  spec["connections"] = {{{"topic", "/a"}, {"type", "std_msgs/String"}},
                         {{"topic", "/b"}, {"type", "std_msgs/String"}},
                         {{"topic", "/c"}, {"type", "std_msgs/String"}}};
  // Written out of order; the times interleave the topics.
  const std::vector<std::pair<std::string, std::int64_t>> written = {
      {"/a", 50}, {"/b", 10}, {"/c", 30}, {"/a", 20}, {"/b", 60}, {"/c", 5}, {"/a", 40}, {"/b", 35}};
  spec["messages"] = json::array();
  for (std::size_t i = 0; i < written.size(); ++i)
    spec["messages"].push_back({{"topic", written[i].first},
                                {"t", kT0 + written[i].second},
                                {"value", {{"data", written[i].first + std::to_string(written[i].second)}}}});
  const RosBag bag(writeBag("order", spec));
  const auto m = readAll(bag, {"/b", "/a"});
  std::vector<std::string> got;
  for (const auto& msg : m)
    got.push_back(msg.value.field("data")->text + "#" + std::to_string(msg.index) + "@" +
                  std::to_string(msg.recordNs - kT0));
  EXPECT_EQ(got, (std::vector<std::string>{"/b10#0@10", "/a20#0@20", "/b35#1@35", "/a40#1@40", "/a50#2@50",
                                           "/b60#2@60"}));
}

TEST_F(RosBagTest, ProgressCountsMessageBytesAndCancelStops) {
  json spec;
  spec["chunk_threshold"] = 20000;
  spec["connections"] = {{{"topic", "/audio"}, {"type", "audio_common_msgs/AudioData"}},
                         {{"topic", "/other"}, {"type", "std_msgs/String"}}};
  spec["messages"] = {
      {{"topic", "/audio"}, {"t", kT0}, {"value", {{"data", {{"zeros", 4096}}}}}, {"count", 600}, {"period_ns", 1000}},
      {{"topic", "/other"}, {"t", kT0}, {"value", {{"data", "x"}}}, {"count", 10}, {"period_ns", 1}}};
  const RosBag bag(writeBag("progress", spec));
  std::vector<std::pair<std::uint64_t, std::uint64_t>> reports;
  std::size_t visited = 0;
  bag.read({"/audio"}, [&](const RosMessage&) { ++visited; },
           [&](std::uint64_t done, std::uint64_t total) {
             reports.push_back({done, total});
             return true;
           });
  EXPECT_EQ(visited, 600u);
  ASSERT_GE(reports.size(), 3u);
  const std::uint64_t total = 600u * (4 + 4096);  // each message: a uint32 length and its bytes
  EXPECT_EQ(reports.front(), std::make_pair(std::uint64_t(0), total));
  EXPECT_EQ(reports.back(), std::make_pair(total, total));
  for (std::size_t i = 1; i < reports.size(); ++i) EXPECT_GE(reports[i].first, reports[i - 1].first);

  visited = 0;
  int calls = 0;
  try {
    bag.read({"/audio", "/other"}, [&](const RosMessage&) { ++visited; },
             [&](std::uint64_t, std::uint64_t) { return ++calls < 2; });
    ADD_FAILURE() << "not cancelled";
  } catch (const actuate::Cancelled& e) {
    EXPECT_STREQ(e.what(), "cancelled");
  }
  EXPECT_LT(visited, 610u);

  // The visitor's own exceptions come through as they are.
  EXPECT_THROW(bag.read({"/other"}, [](const RosMessage&) { throw std::logic_error("mine"); }),
               std::logic_error);
}

TEST_F(RosBagTest, UnknownTopicIsNamedWithTheBagsTopics) {
  const fs::path file = writeBag("tactile_only", tactileSpec());
  const RosBag bag(file);
  const std::string e = errorOf([&] { readAll(bag, {"/hand/tactile", "/mic/audio"}); });
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("no topic /mic/audio"), std::string::npos) << e;
  EXPECT_NE(e.find("its topics: /hand/tactile"), std::string::npos) << e;
}

TEST_F(RosBagTest, FilesThatAreNoBagAreRefusedByName) {
  const fs::path dir = workDir();
  const auto open = [](const fs::path& p) { return errorOf([&] { RosBag bag(p); }); };
  std::string e = open(dir / "absent.bag");
  EXPECT_NE(e.find("absent.bag: no such file"), std::string::npos) << e;
  std::ofstream(dir / "empty.bag").close();
  e = open(dir / "empty.bag");
  EXPECT_NE(e.find("empty.bag: the file is empty"), std::string::npos) << e;
  std::ofstream(dir / "text.bag") << "time,value\n0,1\n";
  e = open(dir / "text.bag");
  EXPECT_NE(e.find("text.bag: not a ROS bag"), std::string::npos) << e;
  std::ofstream(dir / "old.bag") << "#ROSBAG V1.2\n" << std::string(100, '\0');
  e = open(dir / "old.bag");
  EXPECT_NE(e.find("old.bag: a ROS bag of version 1.2; only version 2.0"), std::string::npos) << e;
  std::ofstream(dir / "short.bag") << "#ROSBAG V2.0\n\x10";
  e = open(dir / "short.bag");
  EXPECT_NE(e.find("short.bag: the bag's header record is cut short"), std::string::npos) << e;
}

TEST_F(RosBagTest, UnindexedAndTruncatedBagsSayHowToRecover) {
  json spec = tactileSpec();
  spec["unindexed"] = true;
  fs::path file = writeBag("unindexed", spec);
  std::string e = errorOf([&] { RosBag bag(file); });
  EXPECT_NE(e.find(file.string() + ": the bag is not indexed"), std::string::npos) << e;
  EXPECT_NE(e.find("run `rosbag reindex unindexed.bag`"), std::string::npos) << e;

  // Cut inside the messages: the index that the header points to is gone.
  spec = tactileSpec();
  spec["truncate"] = 2000;
  file = writeBag("truncated", spec);
  e = errorOf([&] { RosBag bag(file); });
  EXPECT_NE(e.find(file.string() + ": the bag is truncated: its index should start at byte "), std::string::npos) << e;
  EXPECT_NE(e.find("rosbag reindex truncated.bag"), std::string::npos) << e;

  // Cut inside the index itself: librosbag's complaint, named.
  spec["truncate"] = -10;
  file = writeBag("truncated_index", spec);
  e = errorOf([&] { RosBag bag(file); });
  EXPECT_NE(e.find(file.string() + ": librosbag cannot open it: "), std::string::npos) << e;
  EXPECT_NE(e.find("rosbag reindex"), std::string::npos) << e;
}

TEST_F(RosBagTest, MessagesThatLieAboutTheirLengthsNameTopicIndexTimeAndField) {
  // TFMessage bytes by hand: the third transform's frame_id claims 1000 bytes.
  const auto transform = [](Hex& h, const std::string& frame, std::uint32_t claimed) {
    h.u32(7);  // seq
    h.u32(1712345678);
    h.u32(5);
    h.str(frame, claimed);
    h.str("child", 5);
    for (int i = 0; i < 7; ++i) h.f64(i);
  };
  Hex good, lying, trailing, shortArray;
  good.u32(1);
  transform(good, "base", 4);
  lying.u32(3);
  transform(lying, "base", 4);
  transform(lying, "base", 4);
  transform(lying, "base", 1000);
  trailing = good;
  trailing.byte(0);
  shortArray.u32(0x7fffffff);  // two billion transforms in a 4-byte message
  json spec;
  spec["connections"] = {{{"topic", "/tf"}, {"type", "tf2_msgs/TFMessage"}}};
  spec["messages"] = {{{"topic", "/tf"}, {"t", kT0 + 1}, {"raw_hex", good.text}},
                      {{"topic", "/tf"}, {"t", kT0 + 2}, {"raw_hex", good.text}},
                      {{"topic", "/tf"}, {"t", kT0 + 3}, {"raw_hex", lying.text}}};
  fs::path file = writeBag("lying", spec);
  {
    const RosBag bag(file);
    std::size_t visited = 0;
    const std::string e = errorOf([&] { bag.read({"/tf"}, [&](const RosMessage&) { ++visited; }); });
    EXPECT_EQ(visited, 2u);
    EXPECT_NE(e.find(file.string() + ": transforms[2].header.frame_id: topic /tf, message 2 (recorded "
                     "1712345678.000000003, type tf2_msgs/TFMessage): a string of 1000 bytes"),
              std::string::npos)
        << e;
  }
  spec["messages"] = {{{"topic", "/tf"}, {"t", kT0}, {"raw_hex", trailing.text}}};
  file = writeBag("trailing", spec);
  std::string e = errorOf([&] { readAll(RosBag(file), {"/tf"}); });
  EXPECT_NE(e.find("topic /tf, message 0 (recorded 1712345678.000000000"), std::string::npos) << e;
  EXPECT_NE(e.find("1 bytes are left over after the last field"), std::string::npos) << e;

  spec["messages"] = {{{"topic", "/tf"}, {"t", kT0}, {"raw_hex", shortArray.text}}};
  file = writeBag("huge_array", spec);
  e = errorOf([&] { readAll(RosBag(file), {"/tf"}); });
  EXPECT_NE(e.find(": transforms: topic /tf, message 0"), std::string::npos) << e;
  EXPECT_NE(e.find("an array of 2147483647 elements"), std::string::npos) << e;
}

TEST_F(RosBagTest, DefinitionsThatDoNotParseRefuseTheirTopicOnly) {
  json spec;
  spec["connections"] = {
      {{"topic", "/ok"}, {"type", "std_msgs/String"}},
      // Uses acme_hand/Cell but the text leaves its section out.
      {{"topic", "/missing"}, {"type", "acme_hand/Frame"}, {"definition", "uint32 seq\nCell[] cells\n"}},
      {{"topic", "/garbled"}, {"type", "acme_hand/Bad"}, {"definition", "float64[x] values\n"}},
      {{"topic", "/loop"}, {"type", "acme_hand/Loop"}, {"definition", "Loop[1] again\n"}}};
  spec["messages"] = {{{"topic", "/ok"}, {"t", kT0}, {"value", {{"data", "fine"}}}},
                      {{"topic", "/missing"}, {"t", kT0 + 1}, {"raw_hex", "00"}},
                      {{"topic", "/garbled"}, {"t", kT0 + 2}, {"raw_hex", "00"}},
                      {{"topic", "/loop"}, {"t", kT0 + 3}, {"raw_hex", "00"}}};
  const fs::path file = writeBag("bad_definitions", spec);
  const RosBag bag(file);
  EXPECT_EQ(readAll(bag, {"/ok"}).size(), 1u);
  EXPECT_EQ(bag.topics().size(), 4u);
  std::string e = errorOf([&] { readAll(bag, {"/ok", "/missing"}); });
  EXPECT_NE(e.find(file.string() + ": /missing: the definition of acme_hand/Frame"), std::string::npos) << e;
  EXPECT_NE(e.find("type acme_hand/Cell (used by acme_hand/Frame.cells) has no definition"), std::string::npos) << e;
  e = errorOf([&] { readAll(bag, {"/garbled"}); });
  EXPECT_NE(e.find("/garbled: the definition of acme_hand/Bad"), std::string::npos) << e;
  EXPECT_NE(e.find("\"float64[x]\" is not a type"), std::string::npos) << e;
  e = errorOf([&] { readAll(bag, {"/loop"}); });
  EXPECT_NE(e.find("type acme_hand/Loop contains itself"), std::string::npos) << e;
}

TEST(FormatRosTime, NineDecimals) {
  EXPECT_EQ(actuate::formatRosTime(1712345678123456789LL), "1712345678.123456789");
  EXPECT_EQ(actuate::formatRosTime(5), "0.000000005");
  EXPECT_EQ(actuate::formatRosTime(-1500000000LL), "-1.500000000");
}
