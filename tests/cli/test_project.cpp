// Project files: `process --save-project` writes one, `process --project` reruns it to the same
// result, and the reader refuses what the format does not allow.
#include "CliTestSupport.h"

namespace actuate::test {

TEST(Project, SaveAndRerunGiveTheSameTransform) {
  const fs::path project = processedProject();
  processedFolder();  // the run that saved it
  const nlohmann::json p = readJson(project);
  EXPECT_EQ(p.at("format"), "actuate-project");
  EXPECT_EQ(p.at("version"), 1);
  // The session lies beside the project, inside its folder: stored relative to it.
  EXPECT_EQ(p.at("session"), "drill-session");
  EXPECT_TRUE(p.at("model").is_null()) << "the session's own model stays implicit";
  EXPECT_TRUE(p.at("parameters").at("registration").contains("icp_iterations"));
  EXPECT_TRUE(p.at("seed").at("transform").is_null());

  // Rerun with the output folder from the command line (the project's is the first run's).
  const fs::path out = testFolder() / "rerun";
  const CliRun run =
      runCli("process --quiet --project " + quoted(project) + " --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const Eigen::Matrix4d first =
      matrixFromJson(readJson(processedFolder() / "transform.json").at("matrix"));
  const Eigen::Matrix4d again = matrixFromJson(readJson(out / "transform.json").at("matrix"));
  EXPECT_EQ(first, again) << "first\n" << first << "\nrerun\n" << again;
  EXPECT_EQ(readJson(out / "report.json").at("inputs").at("project").at("sha256"),
            sha256sum(project));
}

TEST(Project, RelativePathsAndSeedRoundTrip) {
  // A project beside the session, with relative paths, a seed and parameter overrides: saving
  // it from a run must keep what it says.
  const fs::path dir = testFolder();
  const fs::path session = dir / "session";
  fs::create_directory_symlink(simulatedSession(), session);
  const nlohmann::json truth = readJson(simulatedSession() / "ground_truth.json");
  nlohmann::json project = {
      {"format", "actuate-project"},
      {"version", 1},
      {"session", "session"},
      {"parameters", {{"registration", {{"icp_iterations", 40}}}, {"density", {{"radius", 0.05}}}}},
      {"seed", {{"transform", truth.at("model_from_robot")}, {"pairs", nlohmann::json::array()}}},
      {"output", "out"}};
  writeText(dir / "a.actuate.json", project.dump(2));
  const CliRun run = runCli("process --quiet --project " + quoted(dir / "a.actuate.json") +
                            " --save-project " + quoted(dir / "b.actuate.json"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "report.json")) << "the project's output folder";
  const nlohmann::json saved = readJson(dir / "b.actuate.json");
  EXPECT_EQ(saved.at("session"), "session") << "inside the project's folder: relative";
  EXPECT_EQ(saved.at("output"), "out");
  EXPECT_EQ(saved.at("parameters").at("registration").at("icp_iterations"), 40);
  EXPECT_EQ(saved.at("parameters").at("density").at("radius"), 0.05);
  EXPECT_EQ(matrixFromJson(saved.at("seed").at("transform")),
            matrixFromJson(truth.at("model_from_robot")));
  const nlohmann::json report = readJson(dir / "out" / "report.json");
  EXPECT_EQ(report.at("inputs").at("seed").at("from"), "project");
  EXPECT_EQ(report.at("registration").at("initial_from"), "seed transform");
}

TEST(Project, ReaderIsStrict) {
  const fs::path dir = testFolder();
  auto refuse = [&](const nlohmann::json& doc, const std::string& field,
                    const std::string& problem) {
    writeText(dir / "p.actuate.json", doc.dump());
    const CliRun run = runCli("process --quiet --project " + quoted(dir / "p.actuate.json") +
                              " --out " + quoted(dir / "out"));
    EXPECT_EQ(run.exitCode, 1) << doc.dump();
    EXPECT_NE(run.err.find("p.actuate.json: " + field + ": "), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(problem), std::string::npos) << run.err;
  };
  const nlohmann::json good = {
      {"format", "actuate-project"}, {"version", 1}, {"session", simulatedSession().string()}};
  nlohmann::json doc = good;
  doc["sesion"] = "x";
  refuse(doc, "sesion", "unknown key");
  doc = good;
  doc["version"] = 2;
  refuse(doc, "version", "newer");
  doc = good;
  doc["format"] = "audio-tactile-session";
  refuse(doc, "format", "actuate-project");
  doc = good;
  doc["parameters"] = {{"density", {{"radius", "wide"}}}};
  refuse(doc, "parameters.density.radius", "expected a number");
  doc = good;
  doc["seed"] = {{"pairs", {{0, 0, 0, 1, 1, 1}, {1, 0, 0, 2, 1, 1}}}};
  refuse(doc, "seed.pairs", "at least three point pairs");
  doc = good;
  doc["seed"] = {{"transform", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}}};
  refuse(doc, "seed.transform[3]", "0 0 0 1");
  doc = good;
  doc.erase("session");
  refuse(doc, "session", "missing");
}

}  // namespace actuate::test
