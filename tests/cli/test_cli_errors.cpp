// Bad inputs: each must end with a non-zero exit and a message naming the file and the field.
#include "CliTestSupport.h"

namespace actuate::test {

namespace {

CliRun processWith(const std::string& flags, const fs::path& out) {
  return runCli("process " + quoted(simulatedSession()) + " --quiet " + flags + " --out " +
                quoted(out));
}

void expectFailure(const CliRun& run, const std::vector<std::string>& mentions) {
  EXPECT_NE(run.exitCode, 0);
  for (const auto& m : mentions)
    EXPECT_NE(run.err.find(m), std::string::npos) << m << " in: " << run.err;
}

}  // namespace

TEST(CliErrors, MissingSession) {
  const fs::path dir = testFolder();
  const CliRun run =
      runCli("process " + quoted(dir / "no-such-session") + " --out " + quoted(dir / "out"));
  expectFailure(run, {"no-such-session", "not found"});
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliErrors, UnknownParameterNamesTheKey) {
  const fs::path dir = testFolder();
  writeText(dir / "params.json", R"({"registration": {"icp_iteratons": 5}})");
  expectFailure(processWith("--params " + quoted(dir / "params.json"), dir / "out"),
                {"params.json", "registration.icp_iteratons", "unknown parameter"});
  writeText(dir / "params.json", R"({"detection": {"audio": {"sigma": 2}}, "densty": {}})");
  expectFailure(processWith("--params " + quoted(dir / "params.json"), dir / "out"),
                {"params.json", "densty", "unknown parameter"});
  writeText(dir / "params.json", R"({"density": {"min_evidence": 0}})");
  expectFailure(processWith("--params " + quoted(dir / "params.json"), dir / "out"),
                {"params.json", "density.min_evidence", "at least 1"});
  expectFailure(processWith("--icp-iterations 0", dir / "out"),
                {"command line", "registration.icp_iterations"});
}

TEST(CliErrors, GlobalSearchValuesAreCheckedAndNamed) {
  const fs::path dir = testFolder();
  // Flags go through the parameters JSON's checks: the message names the key.
  expectFailure(processWith("--global-rotations 0", dir / "out"),
                {"command line", "registration.global_rotations", "at least 1"});
  expectFailure(processWith("--field-voxel -0.003", dir / "out"),
                {"command line", "registration.field_voxel", "positive"});
  expectFailure(processWith("--normal-weight -1", dir / "out"),
                {"command line", "registration.normal_weight", "negative"});
  expectFailure(processWith("--max-hypotheses 0", dir / "out"),
                {"command line", "registration.max_hypotheses"});
  writeText(dir / "params.json", R"({"registration": {"use_free_space": "no"}})");
  expectFailure(processWith("--params " + quoted(dir / "params.json"), dir / "out"),
                {"params.json", "registration.use_free_space", "true or false"});
  // A method the CLI does not know is bad usage (exit 2), naming the flag and the choices.
  const CliRun bad = processWith("--method global-search", dir / "out");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("--method"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("fpcs+icp"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliErrors, TwoPointPairs) {
  const fs::path dir = testFolder();
  writeText(
      dir / "pairs.csv",
      "source_x,source_y,source_z,target_x,target_y,target_z\n0,0,0,1,1,1\n0.1,0,0,1.1,1,1\n");
  expectFailure(processWith("--seed-pairs " + quoted(dir / "pairs.csv"), dir / "out"),
                {"pairs.csv", "at least three point pairs (2 given)"});
  writeText(
      dir / "pairs.csv",
      "source_x,source_y,source_z,target_x,target_y,target_z\n0,0,0,1,1,1\n0.1,0,x,1.1,1,1\n");
  expectFailure(processWith("--seed-pairs " + quoted(dir / "pairs.csv"), dir / "out"),
                {"pairs.csv:3", "source_z"});
  writeText(dir / "pairs.csv", "source_x,source_y,source_z,target_x,target_y\n0,0,0,1,1\n");
  expectFailure(processWith("--seed-pairs " + quoted(dir / "pairs.csv"), dir / "out"),
                {"pairs.csv:1", "target_z", "missing column"});
}

TEST(CliErrors, MalformedTransformFile) {
  const fs::path dir = testFolder();
  const fs::path t = dir / "seed.json";
  auto check = [&](const std::string& text, const std::vector<std::string>& mentions) {
    writeText(t, text);
    std::vector<std::string> all = {"seed.json"};
    all.insert(all.end(), mentions.begin(), mentions.end());
    expectFailure(processWith("--seed-transform " + quoted(t), dir / "out"), all);
  };
  check(R"({"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])", {"invalid JSON"});
  check(R"({"fitness": 1})", {"matrix", "missing"});
  check(R"({"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]})", {"matrix", "four rows"});
  check(R"({"matrix": [[1,0,0,0],[0,1,"0",0],[0,0,1,0],[0,0,0,1]]})",
        {"matrix[1][2]", "expected a number"});
  check(R"({"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0.5,1]]})", {"matrix[3]", "0 0 0 1"});
  check(R"({"matrix": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})", {"matrix", "orthonormal"});
  check(R"({"matrix": [[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})", {"matrix", "determinant"});
  EXPECT_FALSE(fs::exists(dir / "out")) << "the seed is checked before any work";
}

TEST(CliErrors, NoTouchEvents) {
  const fs::path dir = testFolder();
  expectFailure(processWith("--tactile-sigma 1000000", dir / "out"),
                {"no touch events: nothing to register"});
}

TEST(CliErrors, NoModel) {
  // A copy of the session whose manifest names no model.
  const fs::path dir = testFolder();
  const fs::path session = dir / "session";
  fs::create_directories(session);
  for (const auto& entry : fs::directory_iterator(simulatedSession()))
    if (entry.path().filename() != "session.json")
      fs::create_symlink(entry.path(), session / entry.path().filename());
  nlohmann::json manifest = readJson(simulatedSession() / "session.json");
  manifest.erase("model");
  writeText(session / "session.json", manifest.dump());
  expectFailure(runCli("process --quiet " + quoted(session) + " --out " + quoted(dir / "out")),
                {"no model", "--model"});
  writeText(dir / "broken.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n");
  expectFailure(runCli("process --quiet " + quoted(session) + " --model " +
                       quoted(dir / "broken.ply") + " --out " + quoted(dir / "out")),
                {"broken.ply"});
}

}  // namespace actuate::test
