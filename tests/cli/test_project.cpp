// Project files: `process --save-project` writes one, `process --project` reruns it to the same
// result (a version 2 project's stored transform as it is; a version 1 project from its seed),
// and the reader refuses what the format does not allow.
#include <cstring>

#include "CliTestSupport.h"

namespace actuate::test {

namespace {

nlohmann::json rowsOf(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

// The default run's transform moved 2 cm along the model's x: nothing ICP would converge to.
Eigen::Matrix4d movedTransform() {
  Eigen::Matrix4d m = matrixFromJson(readJson(processedFolder() / "transform.json").at("matrix"));
  m(0, 3) += 0.02;
  return m;
}

// A version 2 project on the simulated session holding `transform` as made by `madeBy`.
fs::path storedProject(const fs::path& dir, const Eigen::Matrix4d& transform,
                       const std::string& madeBy) {
  const nlohmann::json doc = {{"format", "actuate-project"},
                              {"version", 2},
                              {"session", simulatedSession().string()},
                              {"transform", {{"matrix", rowsOf(transform)}, {"made_by", madeBy}}}};
  writeText(dir / "stored.actuate.json", doc.dump(2));
  return dir / "stored.actuate.json";
}

// x y z of every vertex of an event cloud PLY (binary: x y z double, trial array int, time double).
std::vector<Eigen::Vector3d> plyPositions(const fs::path& file) {
  const std::string text = readText(file);
  const std::string header = plyHeader(file);
  const std::size_t at = header.find("element vertex ");
  if (at == std::string::npos) return {};
  const std::size_t n = std::stoul(header.substr(at + 15));
  std::vector<Eigen::Vector3d> out(n);
  const std::size_t stride = 3 * 8 + 2 * 4 + 8;
  for (std::size_t i = 0; i < n && header.size() + stride * (i + 1) <= text.size(); ++i)
    std::memcpy(out[i].data(), text.data() + header.size() + stride * i, 3 * sizeof(double));
  return out;
}

void expectNoSacIaFigures(const nlohmann::json& registration) {
  for (const char* key : {"sac_iterations", "sac_hypotheses", "sac_candidates", "sac_error"})
    EXPECT_TRUE(registration.at(key).is_null()) << key << ": " << registration.at(key);
}

}  // namespace

TEST(Project, SaveAndRerunGiveTheSameTransform) {
  const fs::path project = processedProject();
  processedFolder();  // the run that saved it
  const nlohmann::json p = readJson(project);
  EXPECT_EQ(p.at("format"), "actuate-project");
  EXPECT_EQ(p.at("version"), 2);
  // The session lies beside the project, inside its folder: stored relative to it.
  EXPECT_EQ(p.at("session"), "drill-session");
  EXPECT_TRUE(p.at("model").is_null()) << "the session's own model stays implicit";
  EXPECT_TRUE(p.at("parameters").at("registration").contains("icp_iterations"));
  EXPECT_TRUE(p.at("seed").at("transform").is_null());
  // The transform the run made, as transform.json has it, and how: from no seed.
  EXPECT_EQ(p.at("transform").at("made_by"), "registration");
  EXPECT_EQ(matrixFromJson(p.at("transform").at("matrix")),
            matrixFromJson(readJson(processedFolder() / "transform.json").at("matrix")));

  // Rerun with the output folder from the command line (the project's is the first run's).
  const fs::path out = testFolder() / "rerun";
  const CliRun run =
      runCli("process --quiet --project " + quoted(project) + " --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const Eigen::Matrix4d first =
      matrixFromJson(readJson(processedFolder() / "transform.json").at("matrix"));
  const Eigen::Matrix4d again = matrixFromJson(readJson(out / "transform.json").at("matrix"));
  EXPECT_EQ(first, again) << "first\n" << first << "\nrerun\n" << again;
  EXPECT_EQ(readJson(out / "transform.json").at("method"), "stored");
  // The same matrix, so the same density: the first run used the matrix it saved.
  EXPECT_EQ(readJson(out / "report.json").at("density"),
            readJson(processedFolder() / "report.json").at("density"));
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
  doc["version"] = 3;
  refuse(doc, "version", "newer");
  // Version 2's stored transform.
  const nlohmann::json identity = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  doc = good;
  doc["version"] = 2;
  doc["transform"] = {{"matrix", identity}, {"made_by", "by hand"}};
  refuse(doc, "transform.made_by", "'by hand', not one of");
  doc["transform"] = {{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1.5, 0}, {0, 0, 0, 1}}},
                      {"made_by", "manual"}};
  refuse(doc, "transform.matrix", "not orthonormal");
  doc["transform"]["matrix"][1][3] = "far";
  refuse(doc, "transform.matrix[1][3]", "expected a number");
  doc = good;  // version 1
  doc["transform"] = {{"matrix", identity}, {"made_by", "manual"}};
  refuse(doc, "transform", "not in a version 1 project");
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

TEST(Project, Version1WithPairsDoesThePairFitThenIcp) {
  // A version 1 project (no stored transform) with three pairs placed by the ground truth: the
  // CLI fits them and runs ICP from the fit, as it did before version 2.
  const fs::path dir = testFolder();
  const Eigen::Matrix4d truth =
      matrixFromJson(readJson(simulatedSession() / "ground_truth.json").at("model_from_robot"));
  nlohmann::json pairs = nlohmann::json::array();
  for (const Eigen::Vector3d& model :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, 0.05, 0.02)}) {
    const Eigen::Vector3d robot = (truth.inverse() * model.homogeneous()).head<3>();
    pairs.push_back({robot.x(), robot.y(), robot.z(), model.x(), model.y(), model.z()});
  }
  const nlohmann::json doc = {{"format", "actuate-project"},
                              {"version", 1},
                              {"session", simulatedSession().string()},
                              {"seed", {{"transform", nullptr}, {"pairs", pairs}}}};
  writeText(dir / "v1.actuate.json", doc.dump(2));
  const CliRun run =
      runCli("process --quiet --project " + quoted(dir / "v1.actuate.json") + " --out " +
             quoted(dir / "out") + " --save-project " + quoted(dir / "saved.actuate.json"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const nlohmann::json report = readJson(dir / "out" / "report.json");
  const nlohmann::json& reg = report.at("registration");
  EXPECT_EQ(reg.at("initial_from"), "seed pairs");
  EXPECT_EQ(reg.at("method"), "icp");
  EXPECT_EQ(reg.at("made_by"), "pairs+icp");
  EXPECT_GT(reg.at("icp_iterations").get<int>(), 0);
  EXPECT_LT(report.at("inputs").at("seed").at("pair_fit_rmse").get<double>(), 1e-9);
  const Eigen::Matrix4d fit = matrixFromJson(reg.at("initial"));
  const Eigen::Matrix4d result = matrixFromJson(reg.at("matrix"));
  EXPECT_LT((fit - truth).cwiseAbs().maxCoeff(), 1e-9) << "the pair fit is the truth";
  EXPECT_GT((result - fit).cwiseAbs().maxCoeff(), 1e-6) << "ICP moved it";
  // Saved as version 2, with the transform this run made.
  const nlohmann::json saved = readJson(dir / "saved.actuate.json");
  EXPECT_EQ(saved.at("version"), 2);
  EXPECT_EQ(saved.at("transform").at("made_by"), "pairs+icp");
  EXPECT_EQ(matrixFromJson(saved.at("transform").at("matrix")),
            matrixFromJson(readJson(dir / "out" / "transform.json").at("matrix")));
  EXPECT_EQ(saved.at("seed").at("pairs").size(), 3u);
}

TEST(Project, AStoredTransformIsUsedAsItIs) {
  const fs::path dir = testFolder();
  const Eigen::Matrix4d moved = movedTransform();
  const fs::path project = storedProject(dir, moved, "manual");
  const CliRun run =
      runCli("process --quiet --project " + quoted(project) + " --out " + quoted(dir / "out") +
             " --save-project " + quoted(dir / "saved.actuate.json"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_EQ(run.err, "") << "no ICP ran: no convergence warning";
  EXPECT_NE(run.out.find("the project's transform (made by manual)"), std::string::npos) << run.out;
  const nlohmann::json t = readJson(dir / "out" / "transform.json");
  EXPECT_LT((matrixFromJson(t.at("matrix")) - moved).cwiseAbs().maxCoeff(), 1e-12)
      << matrixFromJson(t.at("matrix")) - moved;
  EXPECT_EQ(t.at("method"), "stored");
  EXPECT_EQ(t.at("made_by"), "manual");
  EXPECT_EQ(t.at("initial_from"), "project");
  expectNoSacIaFigures(t);
  for (const char* key : {"icp_starts", "icp_iterations", "converged", "iteration_cap_hit",
                          "icp_no_correspondences", "correction_refused"})
    EXPECT_TRUE(t.at(key).is_null()) << key;
  // Its own figures: 2 cm off fits worse than the registration it was moved from.
  const nlohmann::json first = readJson(processedFolder() / "transform.json");
  EXPECT_GT(t.at("fitness").get<double>(), 2 * first.at("fitness").get<double>());
  EXPECT_LT(t.at("inlier_fraction").get<double>(), first.at("inlier_fraction").get<double>());
  EXPECT_GT(t.at("inlier_fraction").get<double>(), 0.0);
  const nlohmann::json report = readJson(dir / "out" / "report.json");
  EXPECT_EQ(report.at("registration").at("method"), "stored");
  EXPECT_EQ(report.at("registration").at("fitness"), t.at("fitness"));
  // The event clouds and the density follow it: every A+ point 2 cm along x of the first run's
  // (which mapped them with the very matrix its transform.json holds).
  const auto plus = plyPositions(dir / "out" / "A_plus.ply");
  const auto firstPlus = plyPositions(processedFolder() / "A_plus.ply");
  ASSERT_EQ(plus.size(), firstPlus.size());
  ASSERT_FALSE(plus.empty());
  for (std::size_t i = 0; i < plus.size(); ++i)
    EXPECT_LT((plus[i] - firstPlus[i] - Eigen::Vector3d(0.02, 0, 0)).norm(), 1e-12) << i;
  EXPECT_NE(report.at("density"), readJson(processedFolder() / "report.json").at("density"));
  // Saved again as it was: matrix and made_by to the digit.
  const nlohmann::json saved = readJson(dir / "saved.actuate.json");
  EXPECT_EQ(saved.at("version"), 2);
  EXPECT_EQ(saved.at("transform").at("made_by"), "manual");
  EXPECT_EQ(matrixFromJson(saved.at("transform").at("matrix")), moved);
}

TEST(Project, RegisterRecomputesTheStoredTransform) {
  // --register: from the project's seed (none here: SAC-IA + ICP), as the default run did.
  const fs::path dir = testFolder();
  const fs::path project = storedProject(dir, movedTransform(), "manual");
  const CliRun run =
      runCli("process --quiet --register --project " + quoted(project) + " --out " +
             quoted(dir / "out") + " --save-project " + quoted(dir / "saved.actuate.json"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const nlohmann::json t = readJson(dir / "out" / "transform.json");
  EXPECT_EQ(t.at("method"), "sac-ia+icp");
  EXPECT_EQ(t.at("made_by"), "registration");
  EXPECT_EQ(t.at("initial_from"), "sac-ia");
  EXPECT_GT(t.at("sac_iterations").get<int>(), 0);
  EXPECT_EQ(matrixFromJson(t.at("matrix")),
            matrixFromJson(readJson(processedFolder() / "transform.json").at("matrix")));
  EXPECT_EQ(readJson(dir / "saved.actuate.json").at("transform").at("made_by"), "registration");
}

TEST(Project, ASeedFlagRecomputesAndAnIcpOnlyRunHasNoSacIaFigures) {
  const fs::path dir = testFolder();
  const nlohmann::json truth = readJson(simulatedSession() / "ground_truth.json");
  writeText(dir / "truth.json", nlohmann::json{{"matrix", truth.at("model_from_robot")}}.dump());
  // ICP alone, from a seed on the command line.
  const CliRun plain =
      runCli("process " + quoted(simulatedSession()) + " --quiet --seed-transform " +
             quoted(dir / "truth.json") + " --out " + quoted(dir / "plain") + " --save-project " +
             quoted(dir / "plain.actuate.json"));
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  EXPECT_NE(plain.out.find("ICP from 7 starts"), std::string::npos) << plain.out;
  EXPECT_EQ(plain.out.find("SAC-IA"), std::string::npos) << plain.out;
  for (const fs::path& file : {dir / "plain" / "transform.json", dir / "plain" / "report.json"}) {
    const nlohmann::json j = readJson(file);
    const nlohmann::json& reg = j.contains("registration") ? j.at("registration") : j;
    expectNoSacIaFigures(reg);
    EXPECT_EQ(reg.at("method"), "icp");
    EXPECT_EQ(reg.at("made_by"), "seed+icp");
    EXPECT_EQ(reg.at("icp_starts"), 7) << "the seed and six turns of it";
    EXPECT_GT(reg.at("icp_iterations").get<int>(), 0);
    EXPECT_TRUE(reg.at("converged").get<bool>());
    EXPECT_TRUE(reg.at("params").contains("sac_candidates")) << "the parameters stay";
  }
  EXPECT_EQ(readJson(dir / "plain.actuate.json").at("transform").at("made_by"), "seed+icp");

  // The same seed over a project's stored transform: registered, to the same result.
  const Eigen::Matrix4d moved = movedTransform();
  const fs::path project = storedProject(dir, moved, "pairs+icp");
  const CliRun run = runCli("process --quiet --project " + quoted(project) + " --seed-transform " +
                            quoted(dir / "truth.json") + " --out " + quoted(dir / "out"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const nlohmann::json t = readJson(dir / "out" / "transform.json");
  EXPECT_EQ(t.at("initial_from"), "seed transform");
  EXPECT_EQ(t.at("made_by"), "seed+icp");
  const Eigen::Matrix4d m = matrixFromJson(t.at("matrix"));
  EXPECT_EQ(m, matrixFromJson(readJson(dir / "plain" / "transform.json").at("matrix")));
  EXPECT_GT((m.topRightCorner<3, 1>() - moved.topRightCorner<3, 1>()).norm(), 0.01);
}

}  // namespace actuate::test
