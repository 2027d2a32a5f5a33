// The scene builder: what it accepts, what each layer shows, and (rendered offscreen) that the
// pixels carry the colour map's colours where the model is, the event colours where the events
// are, and nothing where a layer is off.
#include <gtest/gtest.h>

#include <cstdlib>

#include "model/ColorMap.h"
#include "model/Error.h"
#include "widgets/OffscreenRenderer.h"
#include "widgets/Scene.h"

namespace actuate {
namespace {

TEST(SceneLayers, ParseNamesListsAndAll) {
  EXPECT_EQ(parseLayers("model,A+"), (std::set<SceneLayer>{SceneLayer::Model, SceneLayer::APlus}));
  EXPECT_EQ(parseLayers(" T , a- ,ScalarBar"),
            (std::set<SceneLayer>{SceneLayer::T, SceneLayer::AMinus, SceneLayer::ScalarBar}));
  EXPECT_EQ(parseLayers("all").size(), allLayers().size());
  EXPECT_TRUE(parseLayers("").empty());
  try {
    parseLayers("model,heat");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'heat'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("A+"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace actuate

namespace actuate {
namespace {

// A 1 m square of points on z = 0, seen from the top: F = 0 on the left third, no evidence in
// the middle third, F = 1 on the right third.
SceneContent thirds(double spacing = 0.01) {
  SceneContent c;
  for (double x = 0; x <= 1.0 + 1e-9; x += spacing)
    for (double y = 0; y <= 1.0 + 1e-9; y += spacing) {
      c.model.points.emplace_back(x, y, 0);
      c.F.push_back(x < 1.0 / 3 ? 0.0f : x < 2.0 / 3 ? std::nanf("") : 1.0f);
    }
  return c;
}

SceneStyle onlyModel(const std::string& map = "viridis") {
  SceneStyle s;
  s.colorMap = map;
  s.layers = {SceneLayer::Model};
  s.pointSize = 8;  // no gaps between the points at this size
  s.range = std::make_pair(0.0, 1.0);
  return s;
}

void expectColor(const Image& img, int x, int y, const Rgb& want, int tolerance = 3) {
  const Rgb got = img.at(x, y);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], want[c], tolerance)
        << "pixel (" << x << ", " << y << ") channel " << c << ": got " << int(got[0]) << ","
        << int(got[1]) << "," << int(got[2]) << " want " << int(want[0]) << "," << int(want[1])
        << "," << int(want[2]);
}

TEST(Scene, RefusesInconsistentContent) {
  Scene scene;
  SceneContent c = thirds(0.1);
  c.F.pop_back();
  EXPECT_THROW(scene.setContent(c), Error);
  c = thirds(0.1);
  c.aPlus.emplace_back(0, std::nan(""), 0);
  EXPECT_THROW(scene.setContent(c), Error);
  SceneStyle s;
  s.colorMap = "rainbow";
  EXPECT_THROW(scene.setStyle(s), Error);
  s = SceneStyle{};
  s.range = std::make_pair(1.0, 0.0);
  EXPECT_THROW(scene.setStyle(s), Error);
  s = SceneStyle{};
  s.pointSize = 0;
  EXPECT_THROW(scene.setStyle(s), Error);
}

TEST(Scene, LayersDecideWhatIsShownAndFramed) {
  Scene scene;
  SceneContent c = thirds(0.1);
  c.aPlus = {{5, 5, 5}};
  c.T = {{0.5, 0.5, 0}, {0.6, 0.5, 0}};
  scene.setContent(c);
  EXPECT_EQ(scene.shownPoints(SceneLayer::Model), c.model.size());
  EXPECT_EQ(scene.shownPoints(SceneLayer::T), 2u);
  EXPECT_TRUE(scene.bounds().contains(Eigen::Vector3d(5, 5, 5)));
  SceneStyle s;
  s.layers = {SceneLayer::Model, SceneLayer::T};
  scene.setStyle(s);
  EXPECT_EQ(scene.shownPoints(SceneLayer::APlus), 0u);
  // A hidden far-away A+ point does not stretch the view.
  EXPECT_FALSE(scene.bounds().contains(Eigen::Vector3d(5, 5, 5)));
  EXPECT_NEAR(scene.bounds().max().x(), 1.0, 1e-9);
}

TEST(Scene, AutomaticRangeRoundsTheLargestFUpToATenth) {
  Scene scene;
  SceneContent c = thirds(0.1);
  for (float& f : c.F)
    if (f == 1.0f) f = 0.37f;
  scene.setContent(c);
  EXPECT_DOUBLE_EQ(scene.colorRange().first, 0.0);
  EXPECT_DOUBLE_EQ(scene.colorRange().second, 0.4);
  SceneStyle s;
  s.range = std::make_pair(0.0, 1.0);
  scene.setStyle(s);
  EXPECT_DOUBLE_EQ(scene.colorRange().second, 1.0);
}

TEST(OffscreenRenderer, WithoutADisplayItSaysHowToGetOne) {
  const char* old = std::getenv("DISPLAY");
  const std::string saved = old ? old : "";
  unsetenv("DISPLAY");
  try {
    OffscreenRenderer r(64, 64);
    ADD_FAILURE() << "rendered without a display";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("xvfb-run"), std::string::npos) << e.what();
  }
  setenv("DISPLAY", ":12345", 1);  // set, but nothing listens
  EXPECT_THROW(OffscreenRenderer(64, 64), Error);
  if (old) setenv("DISPLAY", saved.c_str(), 1);
  EXPECT_THROW(OffscreenRenderer(0, 64), Error);
  EXPECT_THROW(OffscreenRenderer(64, 20000), Error);
}

class Rendered : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (the suite runs under xvfb-run)";
  }
};

TEST_F(Rendered, PixelsCarryTheColourMapAndTheNoEvidenceGrey) {
  Scene scene;
  scene.setContent(thirds());
  scene.setStyle(onlyModel("viridis"));
  scene.resetCamera("top", 1.0);
  OffscreenRenderer renderer(240, 240);
  const Image img = renderer.render(scene);
  ASSERT_EQ(img.width, 240);
  ASSERT_EQ(img.height, 240);
  const ColorMap viridis = ColorMap::byName("viridis");
  // Top view: +x to the right, +y up; the square fills the middle of the image.
  expectColor(img, 80, 120, viridis.at(0.0));
  expectColor(img, 120, 120, ColorMap::kNoEvidence);
  expectColor(img, 160, 120, viridis.at(1.0));

  // Another map recolours the same points.
  scene.setStyle(onlyModel("inferno"));
  const Image inferno = renderer.render(scene);
  expectColor(inferno, 160, 120, ColorMap::byName("inferno").at(1.0));
  expectColor(inferno, 120, 120, ColorMap::kNoEvidence);
}

TEST_F(Rendered, TheRangeStretchesTheColours) {
  Scene scene;
  SceneContent c = thirds();
  for (float& f : c.F)
    if (f == 1.0f) f = 0.25f;
  scene.setContent(c);
  SceneStyle s = onlyModel();
  s.range = std::make_pair(0.0, 0.5);
  scene.setStyle(s);
  scene.resetCamera("top", 1.0);
  OffscreenRenderer renderer(240, 240);
  expectColor(renderer.render(scene), 160, 120, ColorMap::byName("viridis").at(0.5));
}

TEST_F(Rendered, EventPointsShowInTheirColoursAndLayersHideThem) {
  Scene scene;
  SceneContent c = thirds();
  c.aPlus = {{0.15, 0.5, 0.05}};   // over the F = 0 third
  c.aMinus = {{0.85, 0.5, 0.05}};  // over the F = 1 third
  scene.setContent(c);
  SceneStyle s = onlyModel();
  s.layers = {SceneLayer::Model, SceneLayer::APlus, SceneLayer::AMinus};
  s.eventPointSize = 16;
  scene.setStyle(s);
  scene.resetCamera("top", 1.0);
  OffscreenRenderer renderer(240, 240);
  const Image shown = renderer.render(scene);
  // Spheres are shaded: the centre pixel is mostly the layer's colour.
  const Rgb plus = shown.at(69, 120), minus = shown.at(171, 120);
  EXPECT_GT(plus[1], plus[0] + 60) << "A+ is green";
  EXPECT_GT(plus[1], plus[2] + 60) << "A+ is green";
  EXPECT_GT(minus[0], minus[1] + 80) << "A- is red";
  EXPECT_GT(minus[0], minus[2] + 80) << "A- is red";
  s.layers = {SceneLayer::Model};
  scene.setStyle(s);
  const Image hidden = renderer.render(scene);
  expectColor(hidden, 69, 120, ColorMap::byName("viridis").at(0.0));
  expectColor(hidden, 171, 120, ColorMap::byName("viridis").at(1.0));
}

TEST_F(Rendered, SameSceneSameBytes) {
  auto renderOnce = [] {
    Scene scene;
    SceneContent c = thirds(0.02);
    c.T = {{0.5, 0.5, 0.1}};
    c.functionalPoint = Eigen::Vector3d(0.7, 0.7, 0);
    scene.setContent(c);
    scene.resetCamera("iso", 4.0 / 3.0);
    OffscreenRenderer renderer(320, 240);
    return renderer.render(scene);
  };
  const Image a = renderOnce(), b = renderOnce();
  EXPECT_TRUE(a.rgb == b.rgb);
}

TEST_F(Rendered, EmptySceneRendersTheBackground) {
  Scene scene;
  scene.setContent({});
  scene.resetCamera("iso");
  OffscreenRenderer renderer(64, 48);
  const Image img = renderer.render(scene);
  // Dark gradient: every pixel darker than mid-grey, and the top lighter than the bottom.
  for (int y = 0; y < 48; y += 8) EXPECT_LT(img.at(32, y)[0], 128);
  EXPECT_GT(img.at(32, 0)[0], img.at(32, 47)[0]);
}

}  // namespace
}  // namespace actuate
