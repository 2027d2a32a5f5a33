// The 3D view builds its VTK data off the GUI thread and swaps it in (ModelView::showContent,
// editContent): the newest request is what ends up shown, an older build overtaken by a newer
// request is never shown, edits apply to the content last asked for, and a refused content
// leaves the shown one. The contents are made here, so what must be shown is known exactly.
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QThread>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "tests/gui/GuiTestSupport.h"
#include "model/Error.h"
#include "widgets/ModelView.h"
#include "widgets/Scene.h"

namespace actuate {
namespace {

SceneContent cloudOf(std::size_t n, double offset) {
  SceneContent c;
  for (std::size_t i = 0; i < n; ++i)
    c.model.points.emplace_back(offset + 0.001 * static_cast<double>(i), 0.002 * static_cast<double>(i % 7), 0.0);
  return c;
}

std::vector<Eigen::Vector3d> eventsOf(std::size_t n) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(0.01 * static_cast<double>(i), 0.0, 0.01);
  return out;
}

class ModelViewBuildTest : public ::testing::Test {
 protected:
  void SetUp() override {
    view.resize(400, 300);
    view.show();
    // What each swap showed, read when it happened.
    QObject::connect(&view, &ModelView::contentShown, [this] {
      shownModelSizes.push_back(view.shownContent().model.size());
    });
  }
  bool settle() { return waitFor([&] { return !view.building(); }); }

  ModelView view;
  std::vector<std::size_t> shownModelSizes;
};

TEST_F(ModelViewBuildTest, TwoContentsInQuickSuccessionShowOnlyTheSecond) {
  view.showContent(cloudOf(100, 0.0), true);
  // Most likely the first build is done by then and its result waits for the GUI thread, which
  // must drop it once the second request is made (either way only the second may be shown).
  QThread::msleep(300);
  view.showContent(cloudOf(57, 1.0), false);
  EXPECT_TRUE(view.building());
  ASSERT_TRUE(settle());
  EXPECT_EQ(shownModelSizes, std::vector<std::size_t>{57});
  EXPECT_EQ(view.shownContent().model.size(), 57u);
  EXPECT_EQ(view.shownPoints(), 57u);
  EXPECT_DOUBLE_EQ(view.shownContent().model.points.front().x(), 1.0);
}

TEST_F(ModelViewBuildTest, AChangeArrivingDuringABuildDropsTheOlderContent) {
  view.showContent(cloudOf(30, 0.0), true);
  ASSERT_TRUE(settle());
  shownModelSizes.clear();
  // The first request is held on the worker until the second has been made: whatever the
  // worker does with it, the second request arrives while it is being built.
  std::atomic<bool> release{false};
  view.editContent([&release](SceneContent& c) {
    while (!release.load()) std::this_thread::yield();
    c.model = cloudOf(80, 0.0).model;
  });
  view.showContent(cloudOf(45, 2.0), false);
  release = true;
  ASSERT_TRUE(settle());
  EXPECT_EQ(shownModelSizes, std::vector<std::size_t>{45});
  EXPECT_EQ(view.scene().content().model.size(), 45u);
}

TEST_F(ModelViewBuildTest, EditsApplyToTheContentLastAskedFor) {
  view.showContent(cloudOf(40, 0.0), true);
  view.editContent([](SceneContent& c) { c.T = eventsOf(5); });
  view.editContent([](SceneContent& c) { c.F.assign(c.model.size(), 0.25f); });
  ASSERT_TRUE(settle());
  const Scene& s = view.scene();
  EXPECT_EQ(s.shownPoints(SceneLayer::Model), 40u);
  EXPECT_EQ(s.shownPoints(SceneLayer::T), 5u);
  ASSERT_EQ(s.content().F.size(), 40u);
  EXPECT_FLOAT_EQ(s.content().F.front(), 0.25f);

  // A new content replaces the edits; the next edit builds on it.
  view.showContent(cloudOf(12, 3.0), false);
  view.editContent([](SceneContent& c) { c.aPlus = eventsOf(2); });
  ASSERT_TRUE(settle());
  EXPECT_EQ(view.scene().shownPoints(SceneLayer::Model), 12u);
  EXPECT_EQ(view.scene().shownPoints(SceneLayer::T), 0u);
  EXPECT_EQ(view.scene().shownPoints(SceneLayer::APlus), 2u);
}

TEST_F(ModelViewBuildTest, SceneWaitsForTheBuildInFlight) {
  view.showContent(cloudOf(64, 0.0), true);
  // No event loop turn: scene() itself takes the build, so a caller never reads older content.
  EXPECT_EQ(view.scene().content().model.size(), 64u);
  EXPECT_FALSE(view.building());
}

TEST_F(ModelViewBuildTest, ARefusedContentKeepsTheShownOneAndSaysWhy) {
  view.showContent(cloudOf(20, 0.0), true);
  ASSERT_TRUE(settle());
  QSignalSpy failed(&view, &ModelView::buildFailed);
  SceneContent bad = cloudOf(10, 0.0);
  bad.model.points[3].x() = std::nan("");
  view.showContent(std::move(bad), false);
  ASSERT_TRUE(settle());
  ASSERT_EQ(failed.count(), 1);
  EXPECT_TRUE(failed.front().front().toString().contains("not finite")) << failed.front().front().toString().toStdString();
  EXPECT_EQ(view.shownContent().model.size(), 20u);
  // An edit after the refusal starts from what was valid.
  view.editContent([](SceneContent& c) { c.T = eventsOf(3); });
  ASSERT_TRUE(settle());
  EXPECT_EQ(view.scene().shownPoints(SceneLayer::Model), 20u);
  EXPECT_EQ(view.scene().shownPoints(SceneLayer::T), 3u);
}

TEST_F(ModelViewBuildTest, TheSynchronousSetContentThrowsForARefusedContent) {
  SceneContent bad = cloudOf(10, 0.0);
  bad.T = {Eigen::Vector3d(std::nan(""), 0, 0)};
  EXPECT_THROW(view.setContent(std::move(bad)), Error);
  view.setContent(cloudOf(9, 0.0));
  EXPECT_EQ(view.shownPoints(), 9u);
}

}  // namespace
}  // namespace actuate
