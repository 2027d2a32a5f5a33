// actuate-cli register on real scans, when the shared data is there: PCL's bunny view bun0 moved
// by a known motion (recovered to stated bounds), and bun0 onto bun4 (the file's contents).
#include "CliTestSupport.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace actuate::test {

namespace {

// The points of an ASCII PCD file (x y z first in each data row), as a reader independent of
// Actuate's would take them.
std::vector<Eigen::Vector3d> readAsciiPcd(const fs::path& file) {
  std::istringstream in(readText(file));
  std::string line;
  while (std::getline(in, line) && line.rfind("DATA", 0) != 0) {
  }
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d p;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    if (row >> p.x() >> p.y() >> p.z()) points.push_back(p);
  }
  return points;
}

void writeAsciiPcd(const std::vector<Eigen::Vector3d>& points, const fs::path& file) {
  std::ostringstream out;
  out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << points.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size() << "\nDATA ascii\n";
  out.precision(9);
  for (const auto& p : points) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  writeText(file, out.str());
}

double rotationErrorDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d r = a.topLeftCorner<3, 3>() * b.topLeftCorner<3, 3>().transpose();
  return std::acos(std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

TEST(Register, RecoversAKnownMotionOfTheBunny) {
  const fs::path bunny = fs::path(ACTUATE_SHARED_DATA_DIR) / "pcl_bunny";
  if (!fs::exists(bunny / "bun0.pcd")) GTEST_SKIP() << "no PCL bunny in " << bunny;
  // bun0 moved by a known rigid motion (35 degrees about a skew axis, 12 cm): register must
  // find its inverse. (PCL's bun0 -> bun4 matrix is an earlier run's output, not a truth.)
  const std::vector<Eigen::Vector3d> points = readAsciiPcd(bunny / "bun0.pcd");
  ASSERT_EQ(points.size(), 397u);
  Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
  motion.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(35.0 * M_PI / 180.0, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  motion.topRightCorner<3, 1>() = Eigen::Vector3d(0.08, -0.06, 0.06);
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : points) moved.push_back((motion * p.homogeneous()).head<3>());
  const fs::path dir = testFolder();
  writeAsciiPcd(moved, dir / "moved.pcd");
  const fs::path out = dir / "nested" / "transform.json";
  const CliRun run = runCli("register " + quoted(dir / "moved.pcd") + " " + quoted(bunny / "bun0.pcd") +
                            " --quiet --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.out.find("397 points"), std::string::npos) << run.out;
  const nlohmann::json t = readJson(out);
  const Eigen::Matrix4d m = matrixFromJson(t.at("matrix"));
  ASSERT_TRUE(m.allFinite());
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  const Eigen::Matrix4d truth = motion.inverse();
  const double dr = rotationErrorDeg(m, truth);
  const double dt = (m * truth.inverse()).topRightCorner<3, 1>().norm();
  std::printf("[ figures  ] register bun0 moved: %.4f deg, %.4f mm, converged %s, cap %s\n", dr, dt * 1000,
              t.at("converged").dump().c_str(), t.at("iteration_cap_hit").dump().c_str());
  // Measured below 0.0001 deg and 0.0001 mm (the same points, moved): single precision.
  EXPECT_LT(dr, 0.01);
  EXPECT_LT(dt, 2e-5);
  EXPECT_EQ(t.at("method"), "sac-ia+icp");
  EXPECT_TRUE(t.at("converged").get<bool>());
  EXPECT_FALSE(t.at("iteration_cap_hit").get<bool>());
  EXPECT_FALSE(t.at("icp_no_correspondences").get<bool>());
  EXPECT_EQ(t.at("inlier_fraction").get<double>(), 1.0);
  EXPECT_EQ(t.at("inputs").at("target_sha256").get<std::string>(), sha256sum(bunny / "bun0.pcd"));

  // One ICP iteration per stage from the identity cannot get there, and says so.
  const fs::path capped = dir / "capped.json";
  const CliRun once = runCli("register " + quoted(dir / "moved.pcd") + " " + quoted(bunny / "bun0.pcd") +
                             " --quiet --method icp --icp-iterations 1 --out " + quoted(capped));
  ASSERT_EQ(once.exitCode, 0) << once.err;
  const nlohmann::json c = readJson(capped);
  EXPECT_FALSE(c.at("converged").get<bool>());
  EXPECT_TRUE(c.at("iteration_cap_hit").get<bool>());
  EXPECT_NE(once.out.find("converged no (iteration cap hit)"), std::string::npos) << once.out;
}

TEST(Register, BunnyViewsGiveAValidTransform) {
  const fs::path bunny = fs::path(ACTUATE_SHARED_DATA_DIR) / "pcl_bunny";
  if (!fs::exists(bunny / "bun0.pcd") || !fs::exists(bunny / "bun4.pcd"))
    GTEST_SKIP() << "no PCL bunny in " << bunny;
  const fs::path dir = testFolder();
  const fs::path out = dir / "nested" / "transform.json";
  // Fewer SAC-IA draws than the default: the test checks the file; accuracy is checked above.
  const CliRun run =
      runCli("register " + quoted(bunny / "bun0.pcd") + " " + quoted(bunny / "bun4.pcd") +
             " --quiet --sac-iterations 500 --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const nlohmann::json t = readJson(out);
  const Eigen::Matrix4d m = matrixFromJson(t.at("matrix"));
  EXPECT_TRUE(m.allFinite());
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-6);
  EXPECT_EQ(t.at("sac_iterations"), 500);
  EXPECT_EQ(t.at("params").at("sac_iterations"), 500);
  EXPECT_TRUE(t.at("converged").is_boolean());
  EXPECT_TRUE(t.at("iteration_cap_hit").is_boolean());
  EXPECT_EQ(t.at("inputs").at("source_sha256").get<std::string>(), sha256sum(bunny / "bun0.pcd"));

  // The written file is a valid seed: ICP alone from it.
  const fs::path again = dir / "again.json";
  const CliRun seeded =
      runCli("register " + quoted(bunny / "bun0.pcd") + " " + quoted(bunny / "bun4.pcd") +
             " --quiet --seed-transform " + quoted(out) + " --out " + quoted(again));
  ASSERT_EQ(seeded.exitCode, 0) << seeded.err;
  EXPECT_TRUE(readJson(again).at("sac_iterations").is_null()) << "ICP only: no SAC-IA figures";
}

TEST(Register, GlobalOnTwoCloudsUsesThePointsOnlyAndSaysSo) {
  // A box's surface (12 x 8 x 5 cm, 5 mm grid) and a part of it moved: the flags must reach the
  // parameters, and the file must say what ran and what it could not use. Accuracy is the
  // registration tests' business.
  const fs::path dir = testFolder();
  std::vector<Eigen::Vector3d> box, part;
  const Eigen::Vector3d size(0.12, 0.08, 0.05);
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {0.0, 1.0}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (double a = 0; a <= size[u] + 1e-9; a += 0.005)
        for (double b = 0; b <= size[v] + 1e-9; b += 0.005) {
          Eigen::Vector3d p;
          p[axis] = side * size[axis];
          p[u] = a;
          p[v] = b;
          box.push_back(p);
        }
    }
  Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
  motion.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 2).normalized()).toRotationMatrix();
  motion.topRightCorner<3, 1>() = Eigen::Vector3d(0.02, -0.01, 0.03);
  for (std::size_t i = 0; i < box.size(); i += 3) part.push_back((motion * box[i].homogeneous()).head<3>());
  writeAsciiPcd(box, dir / "target.pcd");
  writeAsciiPcd(part, dir / "source.pcd");
  const fs::path out = dir / "t.json";
  const CliRun run = runCli("register " + quoted(dir / "source.pcd") + " " +
                            quoted(dir / "target.pcd") +
                            " --quiet --method global --no-normals --no-free-space"
                            " --global-rotations 256 --global-candidates 2 --max-hypotheses 3"
                            " --field-voxel 0.004 --normal-weight 0.25 --free-space-weight 0.5"
                            " --unconstrained-rotation 4 --unconstrained-translation 0.008"
                            " --global-translation-step 0.02 --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const nlohmann::json t = readJson(out);
  EXPECT_EQ(t.at("method"), "global");
  EXPECT_EQ(t.at("initial_from"), "global search");
  EXPECT_NE(t.at("message").get<std::string>().find("global: points only, no free space (no poses)"),
            std::string::npos) << t.at("message");
  EXPECT_NE(run.out.find("registration global"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("no free space (no poses)"), std::string::npos) << run.out;
  EXPECT_EQ(t.at("used_free_space"), false);
  EXPECT_EQ(t.at("used_normals"), false);
  EXPECT_EQ(t.at("free_space_points"), 0);
  EXPECT_TRUE(t.at("sac_iterations").is_null());
  EXPECT_TRUE(t.at("confident").is_boolean());
  EXPECT_TRUE(t.at("hypotheses").is_array());
  EXPECT_TRUE(t.at("unconstrained").is_array());
  const nlohmann::json& p = t.at("params");
  EXPECT_EQ(p.at("method"), "global");
  EXPECT_EQ(p.at("use_normals"), false);
  EXPECT_EQ(p.at("use_free_space"), false);
  EXPECT_EQ(p.at("global_rotations"), 256);
  EXPECT_EQ(p.at("global_candidates"), 2);
  EXPECT_EQ(p.at("max_hypotheses"), 3);
  EXPECT_DOUBLE_EQ(p.at("field_voxel").get<double>(), 0.004);
  EXPECT_DOUBLE_EQ(p.at("normal_weight").get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(p.at("free_space_weight").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(p.at("unconstrained_rotation_deg").get<double>(), 4);
  EXPECT_DOUBLE_EQ(p.at("unconstrained_translation").get<double>(), 0.008);
  EXPECT_DOUBLE_EQ(p.at("global_translation_step").get<double>(), 0.02);

  // Without the switches the terms stay on in the parameters (the defaults).
  const CliRun plain = runCli("register " + quoted(dir / "source.pcd") + " " +
                              quoted(dir / "target.pcd") +
                              " --quiet --method global --global-rotations 256 --out " +
                              quoted(dir / "plain.json"));
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  const nlohmann::json q = readJson(dir / "plain.json").at("params");
  EXPECT_EQ(q.at("use_normals"), true);
  EXPECT_EQ(q.at("use_free_space"), true);
}

}  // namespace actuate::test
