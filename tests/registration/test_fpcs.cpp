// model/Fpcs.h: PCL's 4PCS candidates recover a known rigid transform of a partial PCL bunny,
// deterministically for a seed, and refuse bad input with a clear error. Slow (a 4PCS base costs
// up to seconds; the recovery test took 8 minutes on 2 busy cores): labelled `slow`.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "io/ModelIO.h"
#include "model/Error.h"
#include "model/Fpcs.h"
#include "model/Random.h"
#include "model/Registration.h"

using namespace actuate;
namespace fs = std::filesystem;

namespace {

Eigen::Matrix4d robotFromModel() {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topLeftCorner<3, 3>() = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -1, 0.6).normalized()).toRotationMatrix();
  t.topRightCorner<3, 1>() = Eigen::Vector3d(0.55, -0.12, 0.18);
  return t;
}

// The points of `model` within `radius` of `centre`, every `step`-th, moved by `move` with
// Gaussian noise of `sigma` per axis.
PointCloud patch(const PointCloud& model, const Eigen::Vector3d& centre, double radius, std::size_t step,
                 const Eigen::Matrix4d& move, double sigma, std::uint64_t seed) {
  Random rng(seed);
  PointCloud out;
  std::size_t k = 0;
  for (const auto& p : model.points) {
    if ((p - centre).norm() > radius || k++ % step != 0) continue;
    const Eigen::Vector3d noise(rng.normal(), rng.normal(), rng.normal());
    out.points.push_back((move * p.homogeneous()).head<3>() + sigma * noise);
  }
  return out;
}

// Index of the first candidate within the tolerance of `truth` (-1: none).
int firstWithin(const std::vector<FpcsCandidate>& candidates, const Eigen::Matrix4d& truth, double deg,
                double metres) {
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (rotationErrorDeg(candidates[i].transform, truth) <= deg &&
        translationError(candidates[i].transform, truth) <= metres)
      return static_cast<int>(i);
  return -1;
}

std::string describe(const std::vector<FpcsCandidate>& candidates, const Eigen::Matrix4d& truth) {
  std::string s;
  for (const auto& c : candidates)
    s += " [" + std::to_string(rotationErrorDeg(c.transform, truth)) + " deg, " +
         std::to_string(1000 * translationError(c.transform, truth)) + " mm, inliers " +
         std::to_string(c.inlierFraction) + "]";
  return s;
}

}  // namespace

TEST(Fpcs, RecoversTheBunnyFromAPartialNoisyView) {
  const fs::path path = fs::path(ACTUATE_SHARED_DATA_DIR) / "pcl_bunny" / "bun0.pcd";
  if (!fs::exists(path)) GTEST_SKIP() << "../shared/data is absent";
  const PointCloud bunny = readPointCloud(path);
  ASSERT_GT(bunny.size(), 300u);
  // Source: the bunny points within 8 cm of one of its points (about two thirds of it), moved
  // into a "robot" frame with 0.3 mm noise. The truth maps the source back onto the bunny.
  const Eigen::Matrix4d move = robotFromModel();
  const PointCloud source = patch(bunny, bunny.points[0], 0.08, 1, move, 0.0003, 3);
  ASSERT_GT(source.size(), 100u);
  const Eigen::Matrix4d truth = move.inverse();
  FpcsParams p;
  p.timeLimit = 0;  // deterministic: the first match under the score threshold ends each run
  const std::vector<FpcsCandidate> c = fpcsCandidates(source, bunny, p);
  ASSERT_FALSE(c.empty());
  // 4PCS's own accuracy (before ICP) is of the order of delta (4 mm) on a 15 cm object.
  EXPECT_EQ(firstWithin(c, truth, 3, 0.004), 0) << describe(c, truth);
  EXPECT_GT(c[0].inlierFraction, 0.95);
  EXPECT_LT(c[0].cost, p.scoreThreshold);
  for (std::size_t i = 1; i < c.size(); ++i) EXPECT_LE(c[i - 1].cost, c[i].cost);
}

TEST(Fpcs, IsDeterministicForASeed) {
  const fs::path path = fs::path(ACTUATE_SHARED_DATA_DIR) / "pcl_bunny" / "bun0.pcd";
  if (!fs::exists(path)) GTEST_SKIP() << "../shared/data is absent";
  const PointCloud bunny = readPointCloud(path);
  // 2 mm noise: no match gets under the score threshold, every run draws all its bases.
  const PointCloud source = patch(bunny, bunny.points[0], 0.08, 1, robotFromModel(), 0.002, 7);
  FpcsParams p;
  p.runs = 2;
  p.iterations = 4;
  p.modelPoints = 200;
  p.timeLimit = 0;  // the clock must not decide
  const auto a = fpcsCandidates(source, bunny, p);
  const auto b = fpcsCandidates(source, bunny, p);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].transform, b[i].transform) << i;
    EXPECT_EQ(a[i].inlierFraction, b[i].inlierFraction) << i;
  }
  // Another seed draws other bases (PCL seeds std::rand from the clock unless we do): the
  // candidates differ.
  p.seed = 2;
  const auto other = fpcsCandidates(source, bunny, p);
  bool differs = other.size() != a.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i) differs = other[i].transform != a[i].transform;
  EXPECT_TRUE(differs);
}

TEST(Fpcs, BadInputIsAnErrorNotACrash) {
  PointCloud three, ok, withNan;
  three.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0)};
  ok = three;
  ok.points.push_back(Eigen::Vector3d(0, 0, 0.1));
  ok.points.push_back(Eigen::Vector3d(0.1, 0.1, 0.1));
  withNan = ok;
  withNan.points[2].y() = std::nan("");
  auto message = [](const PointCloud& s, const PointCloud& t, const FpcsParams& p) {
    try {
      fpcsCandidates(s, t, p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(three, ok, {}), "4PCS: the event cloud has 3 points; it needs at least 4");
  EXPECT_EQ(message(ok, three, {}), "4PCS: the model cloud has 3 points; it needs at least 4");
  EXPECT_EQ(message(withNan, ok, {}), "4PCS: point 2 of the event cloud is not finite");
  EXPECT_EQ(message(ok, withNan, {}), "4PCS: point 2 of the model cloud is not finite");
  FpcsParams zero;
  zero.delta = 0;
  EXPECT_NE(message(ok, ok, zero).find("delta must be positive"), std::string::npos);
  // Cancelling from the progress callback.
  EXPECT_THROW(fpcsCandidates(ok, ok, {}, [](double) { return false; }), Error);
}
