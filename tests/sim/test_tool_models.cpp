// The built-in procedural tool models: closed, outward-facing, real sizes, functional part on the
// surface.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "model/Error.h"
#include "sim/ToolModel.h"

namespace actuate {
namespace {

std::string testNameOf(const ::testing::TestParamInfo<std::string>& tool) { return tool.param; }

// Plausible bounding-box sizes (metres) of each tool, generous around the real objects.
struct SizeRange {
  Eigen::Vector3d min, max;
};
const std::map<std::string, SizeRange>& sizeRanges() {
  static const std::map<std::string, SizeRange> ranges{
      {"drill", {{0.18, 0.06, 0.18}, {0.30, 0.10, 0.30}}},
      {"flashlight", {{0.03, 0.03, 0.15}, {0.07, 0.07, 0.25}}},
      {"stapler", {{0.12, 0.03, 0.03}, {0.20, 0.06, 0.07}}},
  };
  return ranges;
}

// Each part is a closed, consistently wound surface: after welding coincident vertices, every
// directed edge a->b is matched by as many edges b->a.
bool isClosed(const Mesh& mesh) {
  std::map<std::tuple<long, long, long>, int> weld;
  std::vector<int> id(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& v = mesh.vertices[i];
    const auto key = std::make_tuple(std::lround(v.x() * 1e8), std::lround(v.y() * 1e8),
                                     std::lround(v.z() * 1e8));
    id[i] = weld.emplace(key, static_cast<int>(weld.size())).first->second;
  }
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      ++edges[{id[static_cast<std::size_t>(t[k])], id[static_cast<std::size_t>(t[(k + 1) % 3])]}];
  for (const auto& [edge, count] : edges) {
    const auto reverse = edges.find({edge.second, edge.first});
    if (reverse == edges.end() || reverse->second != count) return false;
  }
  return true;
}

// Signed volume (divergence theorem): positive when the triangles face outward.
double signedVolume(const Mesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles)
    v += mesh.vertices[static_cast<std::size_t>(t[0])].dot(
             mesh.vertices[static_cast<std::size_t>(t[1])].cross(
                 mesh.vertices[static_cast<std::size_t>(t[2])])) /
         6.0;
  return v;
}

class BuiltinTool : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinTool, IsClosedOutwardAndOfRealSize) {
  const ToolModel tool = builtinToolModel(GetParam());
  EXPECT_EQ(tool.name, GetParam());
  ASSERT_FALSE(tool.mesh.empty());
  EXPECT_TRUE(isClosed(tool.mesh));

  const Eigen::AlignedBox3d box = tool.mesh.bounds();
  const SizeRange& range = sizeRanges().at(GetParam());
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(box.sizes()[k], range.min[k]) << "axis " << k;
    EXPECT_LE(box.sizes()[k], range.max[k]) << "axis " << k;
  }
  EXPECT_NEAR(box.min().z(), 0.0, 1e-12) << "stands on the table at z = 0";

  // Outward faces give a positive volume, at most that of the bounding box (parts overlap, so
  // the sum of part volumes may exceed the union's, but not the box's by much).
  const double volume = signedVolume(tool.mesh);
  EXPECT_GT(volume, 0.05 * box.volume());
  EXPECT_LT(volume, 1.1 * box.volume());
  EXPECT_GT(tool.mesh.surfaceArea(), 0.005);  // m^2
}

TEST_P(BuiltinTool, FunctionalPartLiesOnTheSurfaceInsideTheExploredRegion) {
  const ToolModel tool = builtinToolModel(GetParam());
  EXPECT_LT(distanceToSurface(tool.mesh, tool.functionalPoint), 1e-6);
  EXPECT_GT(tool.functionalRadius, 0.005);
  EXPECT_LT(tool.functionalRadius, 0.03);
  EXPECT_LT(distanceToSurface(tool.mesh, tool.exploreCentre), 1e-6);
  EXPECT_LE((tool.functionalPoint - tool.exploreCentre).norm(), tool.exploreRadius);
  EXPECT_TRUE(tool.behavior == "squeeze" || tool.behavior == "press");
}

INSTANTIATE_TEST_SUITE_P(Tools, BuiltinTool, ::testing::Values("drill", "flashlight", "stapler"),
                         testNameOf);

TEST(BuiltinTools, ListsAndBuildsEachByName) {
  const auto names = builtinToolNames();
  ASSERT_EQ(names.size(), 3u);
  for (const auto& name : names) EXPECT_EQ(builtinToolModel(name).name, name);
  EXPECT_EQ(makeStapler().behavior, "press");
  EXPECT_EQ(makeDrill().behavior, "squeeze");
  EXPECT_EQ(makeFlashlight().behavior, "squeeze");
}

TEST(BuiltinTools, UnknownNameNamesTheKnownOnes) {
  try {
    builtinToolModel("hammer");
    FAIL() << "expected actuate::Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown object 'hammer' (built-in: drill, flashlight, stapler)");
  }
}

TEST_P(BuiltinTool, FunctionalPointIsReachableFromOutside) {
  // The trigger and the switch face forward (+x); the stapler's arm is pressed from above.
  const ToolModel tool = builtinToolModel(GetParam());
  const Eigen::Vector3d direction =
      tool.behavior == "press" ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const auto hits = intersectRay(tool.mesh, tool.functionalPoint + 0.3 * direction, -direction);
  ASSERT_FALSE(hits.empty());
  EXPECT_LT((hits.front().point - tool.functionalPoint).norm(), 1e-9);
  EXPECT_GT(hits.front().normal.dot(direction), 0.99);
}

}  // namespace
}  // namespace actuate
