// actuate-cli process: the files it writes, their fields, and report.json's hashes.
#include <sstream>

#include "CliTestSupport.h"

namespace actuate::test {

namespace {

const char* const kOutputs[] = {"events.csv",  "T.ply",       "A_plus.ply",     "A_minus.ply",
                                "density.ply", "density.pcd", "transform.json", "report.json"};

// The PCD header's FIELDS line, without the keyword.
std::string pcdFields(const fs::path& file) {
  std::istringstream lines(readText(file));
  std::string line;
  while (std::getline(lines, line))
    if (line.rfind("FIELDS ", 0) == 0) return line.substr(7);
  return {};
}

}  // namespace

TEST(Process, WritesEveryFile) {
  const fs::path out = processedFolder();
  for (const char* name : kOutputs) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name;
    EXPECT_GT(fs::file_size(out / name), 0u) << name;
  }
}

TEST(Process, PrintsTheSummary) {
  const CliRun& run = processedRun();
  for (const char* expected :
       {"trials       30", "actuated", "touches", "f1", "registration", "fitness", "inlier RMSE",
        "inliers", "converged", "density", "with evidence", "max F"})
    EXPECT_NE(run.out.find(expected), std::string::npos) << expected << " in\n" << run.out;
  EXPECT_EQ(run.err, "") << "--quiet: no progress";
}

TEST(Process, DensityCloudHasTheStatedFields) {
  const std::string header = plyHeader(processedFolder() / "density.ply");
  ASSERT_FALSE(header.empty());
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex 20000\n"), std::string::npos) << header;
  // PCL writes PLY normals under PLY's own names (nx, ny, nz), which MeshLab, CloudCompare and
  // Open3D read as normals; the PCD keeps normal_x, normal_y, normal_z.
  const std::string properties =
      "property double x\nproperty double y\nproperty double z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property float F\nproperty int n_plus\nproperty int n_minus\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property int evidence\nproperty float F_spread\n";  // issue 16, after the colours
  EXPECT_NE(header.find(properties), std::string::npos) << header;
  EXPECT_EQ(pcdFields(processedFolder() / "density.pcd"),
            "x y z normal_x normal_y normal_z F n_plus n_minus red green blue evidence F_spread");
}

TEST(Process, EventCloudsHaveTrialArrayTime) {
  for (const char* name : {"T.ply", "A_plus.ply", "A_minus.ply"}) {
    const std::string header = plyHeader(processedFolder() / name);
    EXPECT_NE(header.find("property double x\nproperty double y\nproperty double z\n"
                          "property int trial\nproperty int array\nproperty double time\n"),
              std::string::npos)
        << name << ":\n"
        << header;
  }
  // One A point per trial in which the actuation array (f3) touched (issue 15: none where it
  // touched nothing): as many as events.csv's rows with a touch_f3 time.
  auto vertices = [](const fs::path& f) {
    const std::string h = plyHeader(f);
    const std::size_t at = h.find("element vertex ");
    return at == std::string::npos ? -1 : std::stoi(h.substr(at + 15));
  };
  std::istringstream rows(readText(processedFolder() / "events.csv"));
  std::string row;
  std::getline(rows, row);
  ASSERT_EQ(row,
            "trial,actuated,actuation_time,touch_f1,touch_f2,touch_f3,touch_palm,actuated_source,"
            "touch_f1_source,touch_f2_source,touch_f3_source,touch_palm_source,excluded");
  int f3Touched = 0;
  while (std::getline(rows, row)) {
    std::vector<std::string> cells;
    std::stringstream fields(row);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    if (cells.size() > 5 && !cells[5].empty()) ++f3Touched;
  }
  EXPECT_GE(f3Touched, 28);  // of 30
  EXPECT_EQ(
      vertices(processedFolder() / "A_plus.ply") + vertices(processedFolder() / "A_minus.ply"),
      f3Touched);
  EXPECT_GT(vertices(processedFolder() / "T.ply"), 30);
}

TEST(Process, EventsCsvHasOneRowPerTrial) {
  std::istringstream lines(readText(processedFolder() / "events.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  // The detector's columns, then where each value came from (issue 17: no annotations here).
  EXPECT_EQ(line,
            "trial,actuated,actuation_time,touch_f1,touch_f2,touch_f3,touch_palm,actuated_source,"
            "touch_f1_source,touch_f2_source,touch_f3_source,touch_palm_source,excluded");
  int rows = 0;
  while (std::getline(lines, line))
    if (!line.empty()) {
      EXPECT_EQ(line.rfind(std::to_string(rows) + ",", 0), 0u) << line;
      EXPECT_NE(line.find(",detected,detected,detected,detected,detected,0"), std::string::npos)
          << line;
      ++rows;
    }
  EXPECT_EQ(rows, 30);
}

TEST(Process, ReportHashesMatchTheFiles) {
  const nlohmann::json report = readJson(processedFolder() / "report.json");
  EXPECT_EQ(report.at("format"), "actuate-report");
  const auto& files = report.at("inputs").at("session").at("files");
  std::vector<std::string> names;
  for (const auto& f : files) {
    names.push_back(f.at("file").get<std::string>());
    EXPECT_EQ(f.at("sha256").get<std::string>(), sha256sum(f.at("path").get<std::string>()))
        << f.at("file");
  }
  for (const char* name :
       {"session.json", "audio.wav", "tactile.csv", "poses.csv", "trials.csv", "ground_truth.json"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  const auto& model = report.at("inputs").at("model");
  EXPECT_EQ(model.at("sha256").get<std::string>(), sha256sum(model.at("path").get<std::string>()));
  EXPECT_EQ(model.at("points"), 20000);
  for (const auto& f : report.at("outputs"))
    EXPECT_EQ(f.at("sha256").get<std::string>(), sha256sum(f.at("path").get<std::string>()))
        << f.at("file");

  // What a rerun needs besides the inputs.
  for (const char* group : {"detection", "registration", "density"})
    EXPECT_TRUE(report.at("parameters").contains(group)) << group;
  for (const char* lib : {"pcl", "eigen", "assimp", "libsndfile", "nlohmann_json"})
    EXPECT_TRUE(report.at("libraries").contains(lib)) << lib;
  for (const char* stage : {"load_session", "load_model", "detect", "register", "density", "write"})
    EXPECT_GE(report.at("timings_s").at(stage).get<double>(), 0.0) << stage;
  EXPECT_EQ(report.at("counts").at("trials"), 30);
  EXPECT_TRUE(report.at("registration").contains("matrix"));
}

TEST(Process, TransformFileHoldsARigidMatrixAndTheReport) {
  const nlohmann::json t = readJson(processedFolder() / "transform.json");
  const Eigen::Matrix4d m = matrixFromJson(t.at("matrix"));
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-6);
  for (const char* key : {"fitness", "inlier_rmse", "inlier_fraction", "sac_iterations",
                          "icp_iterations", "converged", "seconds", "method", "params"})
    EXPECT_TRUE(t.contains(key)) << key;
  EXPECT_EQ(t.at("method"), "sac-ia+icp");
}

TEST(Process, GlobalSearchFlagsReachTheReportAndTheProject) {
  // --method global with one term switched off: the parameters and what ran are recorded, the
  // project keeps them, and a rerun from the project registers with them again.
  const fs::path dir = testFolder();
  const fs::path project = dir / "p.actuate.json";
  const CliRun run = runCli("process " + quoted(simulatedSession()) +
                            " --quiet --method global --no-free-space --global-rotations 512"
                            " --max-hypotheses 5 --save-project " + quoted(project) + " --out " +
                            quoted(dir / "out"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.out.find("registration global"), std::string::npos) << run.out;
  const nlohmann::json report = readJson(dir / "out" / "report.json");
  const nlohmann::json& reg = report.at("registration");
  EXPECT_EQ(reg.at("method"), "global");
  EXPECT_EQ(reg.at("initial_from"), "global search");
  for (const char* key : {"confident", "cost", "noise", "hypotheses", "unconstrained",
                          "used_normals", "used_free_space", "free_space_points"})
    EXPECT_TRUE(reg.contains(key)) << key;
  EXPECT_EQ(reg.at("used_free_space"), false);
  EXPECT_EQ(reg, readJson(dir / "out" / "transform.json"));
  const nlohmann::json& params = report.at("parameters").at("registration");
  EXPECT_EQ(params.at("method"), "global");
  EXPECT_EQ(params.at("use_free_space"), false);
  EXPECT_EQ(params.at("use_normals"), true);
  EXPECT_EQ(params.at("global_rotations"), 512);
  EXPECT_EQ(params.at("max_hypotheses"), 5);
  const nlohmann::json saved = readJson(project).at("parameters").at("registration");
  EXPECT_EQ(saved.at("use_free_space"), false);
  EXPECT_EQ(saved.at("global_rotations"), 512);

  const CliRun again = runCli("process --project " + quoted(project) + " --register --quiet --out " +
                              quoted(dir / "again"));
  ASSERT_EQ(again.exitCode, 0) << again.err;
  const nlohmann::json rerun = readJson(dir / "again" / "report.json");
  EXPECT_EQ(rerun.at("registration").at("method"), "global");
  EXPECT_EQ(rerun.at("parameters").at("registration").at("use_free_space"), false);
  EXPECT_EQ(rerun.at("parameters").at("registration").at("global_rotations"), 512);
}

}  // namespace actuate::test
