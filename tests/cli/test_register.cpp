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

}  // namespace actuate::test
