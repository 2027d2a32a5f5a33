// actuate-cli simulate and inspect, run as a user would.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/ModelIO.h"
#include "io/SessionReader.h"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

CliRun cli(const std::string& args) {
  CliRun r;
  const std::string cmd = std::string(ACTUATE_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path work(const std::string& name) {
  const fs::path dir = fs::path(ACTUATE_TEST_WORK_DIR) / "cli_session" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

}  // namespace

class SimulateEachTool : public ::testing::TestWithParam<std::string> {};

TEST_P(SimulateEachTool, WritesASessionThatInspectAccepts) {
  const fs::path dir = work("sim_" + GetParam());
  const CliRun sim = cli("simulate --object " + GetParam() + " --trials 12 --seed 4 --quiet --out " + dir.string());
  ASSERT_EQ(sim.code, 0) << sim.out;
  for (const char* f : {"session.json", "audio.wav", "tactile.csv", "poses.csv", "trials.csv",
                        "ground_truth.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_TRUE(fs::exists(dir / (GetParam() + ".ply")));

  const CliRun text = cli("inspect " + dir.string());
  ASSERT_EQ(text.code, 0) << text.out;
  EXPECT_THAT(text.out, HasSubstr("object      " + GetParam()));
  EXPECT_THAT(text.out, HasSubstr("12 trials"));

  const CliRun js = cli("inspect --json " + dir.string());
  ASSERT_EQ(js.code, 0) << js.out;
  const auto j = nlohmann::json::parse(js.out);
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["object"], GetParam());
  EXPECT_EQ(j["behavior"], GetParam() == "stapler" ? "press" : "squeeze");
  EXPECT_EQ(j["trials"], 12);
  EXPECT_EQ(j["audio"]["sample_rate"], 44100.0);
  EXPECT_EQ(j["arrays"].size(), 4u);
  EXPECT_TRUE(j["ground_truth"].get<bool>());
  EXPECT_TRUE(j["warnings"].empty());
}

INSTANTIATE_TEST_SUITE_P(Tools, SimulateEachTool,
                         ::testing::Values("drill", "flashlight", "stapler"));

TEST(Simulate, SameSeedGivesByteIdenticalFiles) {
  const fs::path a = work("same_a"), b = work("same_b"), c = work("other");
  ASSERT_EQ(cli("simulate --object drill --trials 6 --seed 9 --quiet --out " + a.string()).code, 0);
  ASSERT_EQ(cli("simulate --object drill --trials 6 --seed 9 --quiet --out " + b.string()).code, 0);
  ASSERT_EQ(cli("simulate --object drill --trials 6 --seed 10 --quiet --out " + c.string()).code, 0);
  for (const char* f : {"session.json", "audio.wav", "tactile.csv", "poses.csv", "trials.csv",
                        "ground_truth.json", "drill.ply"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f << " differs between two runs with seed 9";
  }
  EXPECT_NE(slurp(a / "tactile.csv"), slurp(c / "tactile.csv"));
  EXPECT_NE(slurp(a / "ground_truth.json"), slurp(c / "ground_truth.json"));
}

TEST(Simulate, RefusesToOverwriteWithoutForceAndBadArguments) {
  const fs::path a = work("overwrite");
  ASSERT_EQ(cli("simulate --object stapler --trials 3 --quiet --out " + a.string()).code, 0);
  const CliRun again = cli("simulate --object stapler --trials 3 --quiet --out " + a.string());
  EXPECT_EQ(again.code, 1);
  EXPECT_THAT(again.out, HasSubstr("already holds a session; use --force"));
  EXPECT_EQ(cli("simulate --object stapler --trials 3 --quiet --force --out " + a.string()).code, 0);
  const CliRun unknown = cli("simulate --object hammer --out " + work("hammer").string());
  EXPECT_EQ(unknown.code, 1);
  EXPECT_THAT(unknown.out, HasSubstr("unknown object 'hammer'"));
  EXPECT_EQ(cli("simulate --trials 3").code, 2);  // --out is required: a usage error
}

TEST(Simulate, OnAnExternalMeshWithAFunctionalPoint) {
  const fs::path mesh = fs::path(ACTUATE_SHARED_DATA_DIR) / "meshes" / "flashlight.stl";
  if (!fs::exists(mesh)) GTEST_SKIP() << "../shared/data is absent";
  const fs::path dir = work("external");
  // A point on the flashlight's side, 2 cm below its top (it is a 3.4 cm cylinder along z).
  const CliRun far = cli("simulate --model " + mesh.string() +
                      " --functional-point 0.5,0.5,0.5 --trials 4 --quiet --out " + dir.string());
  EXPECT_EQ(far.code, 1);
  EXPECT_THAT(far.out, HasSubstr("from the surface of"));
  // A vertex half-way up the barrel is on the surface.
  const actuate::Mesh m = actuate::readMesh(mesh);
  const double midZ = m.bounds().center().z();
  Eigen::Vector3d best = m.vertices[0];
  for (const auto& v : m.vertices)
    if (std::abs(v.z() - midZ) < std::abs(best.z() - midZ)) best = v;
  char point[128];
  std::snprintf(point, sizeof point, "%.6f,%.6f,%.6f", best.x(), best.y(), best.z());
  const CliRun ok = cli("simulate --model " + mesh.string() + " --object torch --functional-point " +
                     point + " --trials 8 --seed 2 --quiet --out " + dir.string());
  ASSERT_EQ(ok.code, 0) << ok.out;
  const actuate::Session s = actuate::readSession(dir);
  EXPECT_EQ(s.object, "torch");
  EXPECT_EQ(s.trials.size(), 8u);
  ASSERT_TRUE(s.groundTruth);
  EXPECT_LT((s.groundTruth->functionalPoint - best).norm(), 1e-6);
}

TEST(Inspect, RefusesABrokenSessionNamingTheFileAndLine) {
  const fs::path dir = work("broken");
  ASSERT_EQ(cli("simulate --object drill --trials 3 --quiet --out " + dir.string()).code, 0);
  // Break line 5 of tactile.csv with a non-number.
  std::string csv = slurp(dir / "tactile.csv");
  std::size_t pos = 0;
  for (int line = 1; line < 5; ++line) pos = csv.find('\n', pos) + 1;
  const std::size_t comma = csv.find(',', pos);
  csv.replace(comma + 1, csv.find(',', comma + 1) - comma - 1, "oops");
  std::ofstream(dir / "tactile.csv", std::ios::binary) << csv;
  const CliRun r = cli("inspect " + dir.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("tactile.csv:5: f1_0: 'oops' is not a number"));
  const CliRun js = cli("inspect --json " + dir.string());
  EXPECT_EQ(js.code, 1);
  const auto j = nlohmann::json::parse(js.out.substr(0, js.out.rfind('}') + 1));
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_EQ(j["error"]["line"], 5);
  EXPECT_EQ(j["error"]["field"], "f1_0");
  EXPECT_EQ(cli("inspect " + work("missing").string()).code, 1);
}
