// actuate-cli import-bag (issue 18, docs/rosbag.md), end to end: the simulated drill session
// recorded as a bag by tests/data/session_to_bag.py, listed, imported and checked as another
// program would (inspect, the WAV's bytes), and the refusals. Skips without python3-rosbag.
#include <cstdlib>

#include "CliTestSupport.h"
#include "tests/RosbagTestSupport.h"

namespace actuate::test {

namespace {


struct Recorded {
  fs::path bag, map;
};

// The drill session as a bag, once per process.
const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded out;
    const fs::path dir = workDir() / "bag";
    fs::create_directories(dir);
    out.bag = dir / "drill.bag";
    out.map = dir / "drill.map.json";
    const std::string cmd = std::string(ACTUATE_PYTHON) + " " +
                            quoted(fs::path(ACTUATE_TEST_DATA_DIR) / "session_to_bag.py") + " " +
                            quoted(simulatedSession()) + " " + quoted(out.bag) + " " +
                            quoted(out.map) + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return out;
  }();
  return r;
}

TEST(ImportBagCli, ListPrintsTopicsAndWritesATemplate) {
  SKIP_WITHOUT_ROSBAG();
  const Recorded& r = recorded();
  // A copy of the bag, alone in a folder: its template has no map beside it yet.
  const fs::path dir = testFolder();
  const fs::path bag = dir / "drill.bag";
  fs::copy_file(r.bag, bag);
  const CliRun run = runCli("import-bag " + quoted(bag) + " --list");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  for (const char* text : {"/hand/tactile/f3", "acme_hand/TactileArray", "/tf ", "tf2_msgs/TFMessage",
                           "/mic/audio ", "audio_common_msgs/AudioData", "/behavior/stage",
                           "numeric: header.seq, pressure, status"})
    EXPECT_NE(run.out.find(text), std::string::npos) << text << "\n" << run.out;
  // The default template sits next to the bag, and names the topics the bag has.
  const fs::path templ = dir / "drill.map.json";
  EXPECT_NE(run.out.find("map template written to " + templ.string()), std::string::npos) << run.out;
  ASSERT_TRUE(fs::exists(templ));
  const nlohmann::json t = readJson(templ);
  EXPECT_EQ(t["ros"]["audio"]["topic"], "/mic/audio");
  EXPECT_EQ(t["ros"]["audio"]["info_topic"], "/mic/audio_info");
  EXPECT_EQ(t["ros"]["tactile"]["palm"]["topic"], "/hand/tactile/palm");
  EXPECT_EQ(t["ros"]["trials"]["topic"], "/behavior/stage");
  // --template puts it elsewhere.
  const fs::path other = dir / "mine.json";
  ASSERT_EQ(runCli("import-bag " + quoted(bag) + " --list --template " + quoted(other)).exitCode, 0);
  EXPECT_TRUE(fs::exists(other));

  // A map there (the user's, filled in from the template) is kept: a second --list must not
  // undo their work. --force replaces it.
  const std::string mine = readText(r.map);
  writeText(templ, mine);
  const CliRun again = runCli("import-bag " + quoted(bag) + " --list");
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_NE(again.out.find("map template not written: " + templ.string() + " exists (--force replaces it"),
            std::string::npos)
      << again.out;
  EXPECT_EQ(readText(templ), mine);
  const CliRun forced = runCli("import-bag " + quoted(bag) + " --list --force");
  ASSERT_EQ(forced.exitCode, 0) << forced.err;
  EXPECT_NE(readText(templ), mine);
  EXPECT_EQ(readJson(templ), t);
}

TEST(ImportBagCli, ImportGivesAValidSessionWithTheSameAudioBytes) {
  SKIP_WITHOUT_ROSBAG();
  const Recorded& r = recorded();
  // session_to_bag.py's bag and map, recorded again in this test's own folder.
  const fs::path dir = testFolder();
  const fs::path bag = dir / "robot.bag", map = dir / "robot.map.json";
  const std::string cmd = std::string(ACTUATE_PYTHON) + " " +
                          quoted(fs::path(ACTUATE_TEST_DATA_DIR) / "session_to_bag.py") + " " +
                          quoted(simulatedSession()) + " " + quoted(bag) + " " + quoted(map);
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  (void)r;
  const fs::path out = dir / "imported";
  const CliRun run = runCli("import-bag " + quoted(bag) + " --map " + quoted(map) + " --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("import-bag: 100%"), std::string::npos) << run.err;
  const CliRun inspected = runCli("inspect --json " + quoted(out));
  ASSERT_EQ(inspected.exitCode, 0) << inspected.err;
  const nlohmann::json summary = nlohmann::json::parse(inspected.out);
  const nlohmann::json direct = nlohmann::json::parse(runCli("inspect --json " + quoted(simulatedSession())).out);
  EXPECT_EQ(summary["trials"], direct["trials"]);
  EXPECT_EQ(summary["tactile"]["samples"], direct["tactile"]["samples"]);
  EXPECT_EQ(summary["audio"]["samples"], direct["audio"]["samples"]);
  // PCM16 through AudioData and the same writer: the same bytes.
  EXPECT_EQ(sha256sum(out / "audio.wav"), sha256sum(simulatedSession() / "audio.wav"));
  // A second import into the same folder needs --force.
  const CliRun again = runCli("import-bag " + quoted(bag) + " --map " + quoted(map) + " --out " + quoted(out));
  EXPECT_EQ(again.exitCode, 1);
  EXPECT_NE(again.err.find("use --force"), std::string::npos) << again.err;
  EXPECT_EQ(runCli("import-bag " + quoted(bag) + " --map " + quoted(map) + " --out " + quoted(out) +
                   " --force --quiet").exitCode, 0);
}

TEST(ImportBagCli, RefusalsNameTheKeyTheTopicAndTheMessage) {
  SKIP_WITHOUT_ROSBAG();
  const Recorded& r = recorded();
  const fs::path dir = testFolder();
  // session_to_bag.py wrote the map next to the bag first; rebuild it from the session here.
  nlohmann::json map = readJson(simulatedSession() / "session.json");
  map["ros"] = {{"audio", {{"topic", "/mic/audio"}, {"info_topic", "/mic/audio_info"}}},
                {"tactile", nlohmann::json::object()},
                {"poses", {{"base_frame", "base_link"}, {"frames", nlohmann::json::object()}}},
                {"trials", {{"topic", "/behavior/stage"}}}};
  for (const char* a : {"f1", "f2", "f3", "palm"}) {
    map["ros"]["tactile"][a] = {{"topic", std::string("/hand/tactile/") + a}, {"field", "pressure"}};
    map["ros"]["poses"]["frames"][a] = std::string(a) + "_pad";
  }
  const auto attempt = [&](const nlohmann::json& m, const std::string& name) {
    writeText(dir / (name + ".json"), m.dump(2));
    return runCli("import-bag " + quoted(r.bag) + " --map " + quoted(dir / (name + ".json")) +
                  " --out " + quoted(dir / name) + " --quiet");
  };
  EXPECT_EQ(attempt(map, "good").exitCode, 0);

  nlohmann::json m = map;
  m["ros"]["tactile"]["f2"]["topic"] = "/hand/tactile/f9";
  CliRun run = attempt(m, "missing");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("actuate-cli: error: " + fs::absolute(r.bag).lexically_normal().string() +
                         ": ros.tactile.f2.topic: topic /hand/tactile/f9 is not in the bag"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir / "missing" / "session.json"));

  m = map;
  m["ros"]["tactile"]["f1"]["field"] = "header.frame_id";
  run = attempt(m, "string");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("/hand/tactile/f1 message 0 at 1712345678.002000000: header.frame_id: "
                         "not a numeric array (a string)"),
            std::string::npos)
      << run.err;

  m = map;
  m["ros"]["poses"]["frames"]["palm"] = "palm_sensor";
  run = attempt(m, "frame");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("frame palm_sensor has no path to the base frame base_link"),
            std::string::npos)
      << run.err;

  m = map;
  m["ros"]["audio"]["rate"] = 44100;
  run = attempt(m, "key");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("key.json: ros.audio.rate: unknown key"), std::string::npos) << run.err;

  // Usage: --map without --out.
  EXPECT_EQ(runCli("import-bag " + quoted(r.bag) + " --map " + quoted(dir / "good.json")).exitCode, 2);
}

}  // namespace

}  // namespace actuate::test
