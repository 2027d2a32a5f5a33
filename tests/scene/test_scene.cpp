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

// Issue 16: what registration is unsure of, drawn in the model frame.
SceneContent uncertain() {
  SceneContent c = thirds(0.1);
  UnconstrainedDirection slide;
  slide.type = UnconstrainedDirection::Type::Translation;
  slide.axis = Eigen::Vector3d::UnitX();
  slide.range = 0.012;
  UnconstrainedDirection turn;
  turn.type = UnconstrainedDirection::Type::Rotation;
  turn.axis = Eigen::Vector3d::UnitZ();
  turn.point = Eigen::Vector3d(0.5, 0.5, 0);
  c.unconstrained = {slide, turn};
  NextTouch a, b, t3;
  a.modelPoint = {0.2, 0.2, 0};
  b.modelPoint = {0.8, 0.2, 0};
  t3.modelPoint = {0.5, 0.8, 0};
  c.nextTouches = {a, b, t3};
  c.hypothesisEvents = {{{0.1, 0.1, 0.1}, {0.2, 0.1, 0.1}}, {{0.3, 0.3, 0.1}, {0.4, 0.3, 0.1}, {0.5, 0.3, 0.1}}};
  return c;
}

TEST(SceneUncertainty, LayersCountDirectionsTouchesAndHypothesisPoints) {
  Scene scene;
  scene.setContent(uncertain());
  // Shown by default: a confident result has none, an unsure one says so.
  EXPECT_EQ(scene.shownPoints(SceneLayer::Unconstrained), 2u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::NextTouches), 3u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::Hypotheses), 5u);
  SceneStyle s;
  s.layers = {SceneLayer::Model, SceneLayer::NextTouches};
  scene.setStyle(s);
  EXPECT_EQ(scene.shownPoints(SceneLayer::Unconstrained), 0u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::Hypotheses), 0u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::NextTouches), 3u);
  // The approach arrows stand off the surface: the view frames them.
  EXPECT_GT(scene.bounds().max().z(), 0.1);
  // New uncertainty without a new model.
  scene.setStyle(SceneStyle{});
  scene.setUncertainty({}, {uncertain().nextTouches[0]}, {});
  EXPECT_EQ(scene.shownPoints(SceneLayer::Unconstrained), 0u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::NextTouches), 1u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::Hypotheses), 0u);
  EXPECT_EQ(scene.shownPoints(SceneLayer::Model), scene.content().model.size());
  // A zero normal or a non-finite point is refused.
  NextTouch bad;
  bad.modelNormal = Eigen::Vector3d::Zero();
  EXPECT_THROW(scene.setUncertainty({}, {bad}, {}), Error);
  EXPECT_THROW(scene.setUncertainty({}, {}, {{{0, std::nan(""), 0}}}), Error);
}

TEST(SceneUncertainty, LabelsSayTheRange) {
  UnconstrainedDirection d;
  d.type = UnconstrainedDirection::Type::Translation;
  EXPECT_EQ(unconstrainedLabel(d), "free slide");
  d.range = 0.012;
  EXPECT_EQ(unconstrainedLabel(d), "slide \xC2\xB1" "12 mm");
  d.range = 0.0035;
  EXPECT_EQ(unconstrainedLabel(d), "slide \xC2\xB1" "3.5 mm");
  d.type = UnconstrainedDirection::Type::Rotation;
  d.range.reset();
  EXPECT_EQ(unconstrainedLabel(d), "free turn");
  d.range = 20.0;
  EXPECT_EQ(unconstrainedLabel(d), "turn \xC2\xB1" "20\xC2\xB0");
}

TEST(SceneLayers, NewLayerNamesParse) {
  EXPECT_EQ(parseLayers("unconstrained,Next-Touches,hypotheses"),
            (std::set<SceneLayer>{SceneLayer::Unconstrained, SceneLayer::NextTouches,
                                  SceneLayer::Hypotheses}));
  for (SceneLayer l : {SceneLayer::Unconstrained, SceneLayer::NextTouches, SceneLayer::Hypotheses})
    EXPECT_TRUE(defaultLayers().count(l)) << layerName(l);
  try {
    parseLayers("next_touches");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("next-touches"), std::string::npos) << e.what();
  }
}

TEST(SceneColorBy, NamesAndErrors) {
  for (ColorBy c : {ColorBy::F, ColorBy::Evidence, ColorBy::Spread})
    EXPECT_EQ(colorByFromString(toString(c)), c);
  EXPECT_EQ(colorByFromString("EVIDENCE"), ColorBy::Evidence);
  EXPECT_EQ(colorByFromString("f"), ColorBy::F);
  try {
    colorByFromString("density");
    FAIL();
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'density'"), std::string::npos) << what;
    EXPECT_NE(what.find("F, evidence or spread"), std::string::npos) << what;
  }
}

// Evidence 0..3 cycling, spread a ramp with NaN every fifth point.
SceneContent withEvidenceAndSpread() {
  SceneContent c = thirds(0.1);
  for (std::size_t i = 0; i < c.model.size(); ++i) {
    c.evidence.push_back(static_cast<float>(i % 4) * 2.5f);  // 0, 2.5, 5, 7.5
    c.spread.push_back(i % 5 == 0 ? std::nanf("") : 0.003f * static_cast<float>(i));
  }
  return c;
}

TEST(SceneColorBy, RangeAndTitleFollowTheColouring) {
  Scene scene;
  SceneContent c = withEvidenceAndSpread();
  float maxSpread = 0;
  for (std::size_t i = 0; i < c.model.size(); ++i)
    if (i % 5 != 0) maxSpread = std::max(maxSpread, 0.003f * static_cast<float>(i));
  scene.setContent(c);
  SceneStyle s;
  s.range = std::make_pair(0.2, 0.6);  // for F only
  scene.setStyle(s);
  EXPECT_EQ(scene.colorRange(), std::make_pair(0.2, 0.6));
  s.colorBy = ColorBy::Evidence;
  scene.setStyle(s);
  EXPECT_DOUBLE_EQ(scene.colorRange().first, 0.0);
  EXPECT_DOUBLE_EQ(scene.colorRange().second, 7.5);
  s.colorBy = ColorBy::Spread;
  scene.setStyle(s);
  EXPECT_DOUBLE_EQ(scene.colorRange().first, 0.0);
  EXPECT_DOUBLE_EQ(scene.colorRange().second, static_cast<double>(maxSpread));
  // A confident result's spread is all zero: 0..1, not an empty range.
  std::vector<float> zeros(c.model.size(), 0.0f);
  scene.setDensity(c.F, std::nullopt, c.evidence, zeros);
  EXPECT_EQ(scene.colorRange(), std::make_pair(0.0, 1.0));
  // The two-argument setDensity drops evidence and spread: not available, 0..1.
  scene.setDensity(c.F, std::nullopt);
  EXPECT_TRUE(scene.content().spread.empty());
  EXPECT_EQ(scene.colorRange(), std::make_pair(0.0, 1.0));
  std::vector<float> shortList(3, 1.0f);
  EXPECT_THROW(scene.setDensity(c.F, std::nullopt, shortList, {}), Error);
}

TEST(SceneColorBy, TheScalarBarNamesTheQuantity) {
  Scene scene;
  scene.setContent(withEvidenceAndSpread());
  SceneStyle s;
  EXPECT_EQ(scene.scalarBarTitle(), "P(actuation)");
  s.colorBy = ColorBy::Evidence;
  scene.setStyle(s);
  EXPECT_EQ(scene.scalarBarTitle(), "evidence n+ + n-");
  s.colorBy = ColorBy::Spread;
  scene.setStyle(s);
  EXPECT_EQ(scene.scalarBarTitle(), "F range over hypotheses");
  s.scalarBarTitle = "my title";
  scene.setStyle(s);
  EXPECT_EQ(scene.scalarBarTitle(), "my title");
  s.scalarBarTitle.clear();
  scene.setDensity(scene.content().F, std::nullopt);  // no spread any more
  scene.setStyle(s);
  EXPECT_EQ(scene.scalarBarTitle(), "F range over hypotheses (not available)");
}

TEST_F(Rendered, EvidenceAndSpreadColourThePoints) {
  Scene scene;
  SceneContent c = thirds();
  for (std::size_t i = 0; i < c.model.size(); ++i) {
    const double x = c.model.points[i].x();
    c.evidence.push_back(x < 0.5 ? 0.0f : 8.0f);     // left half none, right half the most
    c.spread.push_back(x < 0.5 ? std::nanf("") : 0.2f);
  }
  scene.setContent(c);
  SceneStyle s = onlyModel();
  s.colorBy = ColorBy::Evidence;
  scene.setStyle(s);
  scene.resetCamera("top", 1.0);
  OffscreenRenderer renderer(240, 240);
  const ColorMap viridis = ColorMap::byName("viridis");
  Image img = renderer.render(scene);
  expectColor(img, 80, 120, viridis.at(0.0));
  expectColor(img, 160, 120, viridis.at(1.0));
  s.colorBy = ColorBy::Spread;
  scene.setStyle(s);
  img = renderer.render(scene);
  expectColor(img, 80, 120, ColorMap::kNoEvidence);  // undefined spread
  expectColor(img, 160, 120, viridis.at(1.0));
  // Without spread data every point is the no-evidence grey.
  scene.setDensity(c.F, std::nullopt, c.evidence, {});
  img = renderer.render(scene);
  expectColor(img, 160, 120, ColorMap::kNoEvidence);
  expectColor(img, 80, 120, ColorMap::kNoEvidence);
}

// Non-white pixels of a render on white with only `layer` on, and the orange ones among them in
// the rectangle [x0, x1) x [y0, y1).
struct Ink {
  std::size_t any = 0, orangeIn = 0;
};
Ink inkOf(Scene& scene, SceneLayer layer, int x0 = 0, int x1 = 0, int y0 = 0, int y1 = 0) {
  SceneStyle s;
  s.layers = {layer};
  s.background = SceneBackground::White;
  scene.setStyle(s);
  scene.resetCamera("top", 1.0);
  OffscreenRenderer renderer(240, 240);
  const Image img = renderer.render(scene);
  Ink ink;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb p = img.at(x, y);
      ink.any += (p[0] < 250 || p[1] < 250 || p[2] < 250) ? 1 : 0;
      if (x >= x0 && x < x1 && y >= y0 && y < y1 && p[0] > 180 && p[2] < 100 && p[1] > 60 && p[1] < 200)
        ++ink.orangeIn;
    }
  return ink;
}

TEST_F(Rendered, TheUncertaintyLayersDrawSomethingOnlyWhenThereIsSomething) {
  Scene scene;
  SceneContent c = uncertain();
  scene.setContent(c);
  // Top view of the 1 m square: the slide's shaft runs along the middle row through the centre,
  // where neither the turn's arc (0.42 m round the centre) nor a label is.
  const Ink arrows = inkOf(scene, SceneLayer::Unconstrained, 80, 160, 116, 124);
  const Ink touches = inkOf(scene, SceneLayer::NextTouches);
  const Ink others = inkOf(scene, SceneLayer::Hypotheses);
  EXPECT_GT(arrows.any, 500u);
  EXPECT_GT(arrows.orangeIn, 100u) << "the slide's double arrow, orange, through the centre";
  EXPECT_GT(touches.any, 200u);
  EXPECT_GT(others.any, 20u);
  scene.setUncertainty({}, {}, {});
  EXPECT_EQ(inkOf(scene, SceneLayer::Unconstrained).any, 0u);
  EXPECT_EQ(inkOf(scene, SceneLayer::NextTouches).any, 0u);
  EXPECT_EQ(inkOf(scene, SceneLayer::Hypotheses).any, 0u);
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
