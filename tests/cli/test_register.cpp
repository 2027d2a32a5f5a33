// actuate-cli register on real scans: PCL's bunny views (bun0 onto bun4), when the shared data
// is there.
#include "CliTestSupport.h"

namespace actuate::test {

TEST(Register, BunnyViewsGiveAValidTransform) {
  const fs::path bunny = fs::path(ACTUATE_SHARED_DATA_DIR) / "pcl_bunny";
  if (!fs::exists(bunny / "bun0.pcd") || !fs::exists(bunny / "bun4.pcd"))
    GTEST_SKIP() << "no PCL bunny in " << bunny;
  const fs::path dir = testFolder();
  const fs::path out = dir / "nested" / "transform.json";
  // Fewer SAC-IA draws than the default: the test checks the file, not the last millimetre.
  const CliRun run =
      runCli("register " + quoted(bunny / "bun0.pcd") + " " + quoted(bunny / "bun4.pcd") +
             " --quiet --sac-iterations 500 --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.out.find("397 points"), std::string::npos) << run.out;
  const nlohmann::json t = readJson(out);
  const Eigen::Matrix4d m = matrixFromJson(t.at("matrix"));
  EXPECT_TRUE(m.allFinite());
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-6);
  EXPECT_EQ(t.at("sac_iterations"), 500);
  EXPECT_EQ(t.at("params").at("sac_iterations"), 500);
  EXPECT_TRUE(t.at("converged").get<bool>());
  // Two views of one bunny overlap mostly: most points find the other view within 1 cm.
  EXPECT_GT(t.at("inlier_fraction").get<double>(), 0.5);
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
