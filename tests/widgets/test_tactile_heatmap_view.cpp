// widgets/TactileHeatmapView painted offscreen: deviating cells outlined, raw and z-score modes,
// the touched arrays' frames, the arrangement; and the screenshots of both views.
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTest>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "SimulatedDrill.h"
#include "WidgetTestSupport.h"
#include "model/ColorMap.h"
#include "model/Error.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

namespace actuate {
namespace {

using testing::describe;
using testing::grabImage;
using testing::pixelAt;
using testing::simulatedDrill;

// The shown trial 0.1 s after the simulator's pads reach the object.
double touchedTime() {
  const auto& truth = simulatedDrill().session.groundTruth->trials[testing::kShownTrial];
  return *truth.touchTime + 0.1;
}

TactileFrame frameAt(double t) {
  const auto& d = simulatedDrill();
  return tactileFrameAt(d.session, d.result, testing::kShownTrial, t);
}

class HeatmapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::ensureApplication();
    view = std::make_unique<TactileHeatmapView>();
    view->resize(900, 300);
    view->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(view.get()));
  }
  std::unique_ptr<TactileHeatmapView> view;
};

TEST_F(HeatmapTest, DeviatingCellsAreOutlined) {
  const TactileFrame f = frameAt(touchedTime());
  view->setFrame(f);
  for (auto mode : {TactileHeatmapView::Mode::ZScore, TactileHeatmapView::Mode::Raw}) {
    view->setMode(mode);
    const QImage img = grabImage(*view);
    int outlined = 0, plain = 0;
    for (std::size_t a = 0; a < f.arrays.size(); ++a)
      for (int c = 0; c < 24; ++c) {
        const QRectF r = view->cellRect(int(a), c);
        ASSERT_FALSE(r.isEmpty());
        const QColor edge = pixelAt(img, r.left() + 1, r.center().y());
        const QColor top = pixelAt(img, r.center().x(), r.top() + 1);
        if (f.arrays[a].deviating[static_cast<std::size_t>(c)]) {
          EXPECT_EQ(edge, TactileHeatmapView::outlineColor()) << f.arrays[a].name << " cell " << c;
          EXPECT_EQ(top, TactileHeatmapView::outlineColor());
          ++outlined;
        } else {
          EXPECT_NE(edge, TactileHeatmapView::outlineColor()) << f.arrays[a].name << " cell " << c;
          // Unoutlined: the edge has the cell's own colour.
          EXPECT_EQ(edge, pixelAt(img, r.center().x(), r.center().y()));
          ++plain;
        }
      }
    EXPECT_GE(outlined, 3 * 8);  // the three pressed fingers, at least k cells each
    EXPECT_GT(plain, 0);
  }
}

TEST_F(HeatmapTest, AClickInACellEmitsItsArrayAndCell) {
  const TactileFrame f = frameAt(touchedTime());
  view->setFrame(f);
  QSignalSpy clicked(view.get(), &TactileHeatmapView::cellClicked);
  for (std::size_t a = 0; a < f.arrays.size(); ++a) {
    const int last = f.arrays[a].cellCount() - 1;
    for (int c : {0, 7 % (last + 1), last}) {
      const QRectF r = view->cellRect(int(a), c);
      ASSERT_FALSE(r.isEmpty());
      // Near the cell's far corner, so that a wrong row or column shows.
      QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier,
                        QPoint(int(r.right()) - 2, int(r.bottom()) - 2));
      ASSERT_EQ(clicked.size(), 1) << "array " << a << " cell " << c;
      EXPECT_EQ(clicked.at(0).at(0).toInt(), int(a));
      EXPECT_EQ(clicked.at(0).at(1).toInt(), c);
      clicked.clear();
    }
  }
  // Off the grids (the header, the gap below an array): nothing.
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier, QPoint(3, 3));
  const QRectF g = view->arrayRect(0);
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier, QPoint(int(g.center().x()), int(g.bottom()) + 2));
  EXPECT_TRUE(clicked.isEmpty());
  // Without a frame: nothing either.
  view->clear();
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier, g.center().toPoint());
  EXPECT_TRUE(clicked.isEmpty());
}

TEST_F(HeatmapTest, RawAndZScoreColourDifferently) {
  view->setFrame(frameAt(touchedTime()));
  view->setMode(TactileHeatmapView::Mode::Raw);
  EXPECT_EQ(view->mode(), TactileHeatmapView::Mode::Raw);
  const QImage raw = grabImage(*view);
  view->setMode(TactileHeatmapView::Mode::ZScore);
  const QImage z = grabImage(*view);
  int differ = 0;
  for (int a = 0; a < 4; ++a)
    for (int c = 0; c < 24; ++c) {
      const QPointF p = view->cellRect(a, c).center();
      differ += pixelAt(raw, p.x(), p.y()) != pixelAt(z, p.x(), p.y());
    }
  EXPECT_GT(differ, 90);
  // Z-score: symmetric range 2 sigma by default; raw: the frame's readings and means.
  EXPECT_DOUBLE_EQ(view->zRange(), 2 * simulatedDrill().params.tactile.sigma);
  const auto [lo, hi] = view->rawRange();
  for (const auto& a : view->frame().arrays)
    for (float v : a.raw) EXPECT_TRUE(v >= lo && v <= hi);
  // In z mode an untouched background cell is near the middle of the diverging map (light
  // grey), a strongly pressed one at its red end.
  const TactileFrame& f = view->frame();
  for (std::size_t a = 0; a < f.arrays.size(); ++a)
    for (int c = 0; c < 24; ++c) {
      const float zc = f.arrays[a].z[static_cast<std::size_t>(c)];
      const QPointF p = view->cellRect(int(a), c).center();
      const QColor col = pixelAt(z, p.x(), p.y());
      if (zc > 2 * f.sigma) {
        EXPECT_GT(col.red() - col.blue(), 100) << describe(col);
      }
      if (std::abs(zc) < 0.3) {
        EXPECT_LT(std::abs(col.red() - col.blue()), 40) << describe(col);
      }
    }
}

TEST_F(HeatmapTest, TouchedArraysAreFramedAndLabelled) {
  const auto& d = simulatedDrill();
  const Trial& t = d.session.trials[testing::kShownTrial];
  view->setFrame(frameAt(t.localizeStart - 0.2));  // in the background: no touch yet
  const QImage before = grabImage(*view);
  view->setFrame(frameAt(touchedTime()));
  const QImage after = grabImage(*view);
  for (int a = 0; a < 3; ++a) {  // f1, f2, f3 press; the palm does not
    ASSERT_TRUE(view->frame().arrays[static_cast<std::size_t>(a)].touched);
    const QRectF g = view->arrayRect(a);
    EXPECT_EQ(pixelAt(after, g.left() - 3, g.center().y()), TactileHeatmapView::touchColor());
    EXPECT_EQ(pixelAt(after, g.center().x(), g.bottom() + 2), TactileHeatmapView::touchColor());
    EXPECT_NE(pixelAt(before, g.left() - 3, g.center().y()), TactileHeatmapView::touchColor());
  }
  const std::size_t palm = static_cast<std::size_t>(d.session.arrayIndex("palm"));
  ASSERT_LT(palm, 4u);
  EXPECT_FALSE(view->frame().arrays[palm].touched);
  const QRectF g = view->arrayRect(int(palm));
  EXPECT_NE(pixelAt(after, g.left() - 3, g.center().y()), TactileHeatmapView::touchColor());
}

TEST_F(HeatmapTest, ArraysSitInARowOrTwoByTwoAsSpaceAllows) {
  view->setFrame(frameAt(touchedTime()));
  view->resize(1200, 300);
  std::vector<QRectF> row;
  for (int a = 0; a < 4; ++a) row.push_back(view->arrayRect(a));
  for (int a = 1; a < 4; ++a) {
    EXPECT_EQ(row[static_cast<std::size_t>(a)].top(), row[0].top());
    EXPECT_GT(row[static_cast<std::size_t>(a)].left(),
              row[static_cast<std::size_t>(a) - 1].right());
  }
  view->resize(420, 420);
  std::vector<QRectF> grid;
  for (int a = 0; a < 4; ++a) grid.push_back(view->arrayRect(a));
  EXPECT_EQ(grid[0].top(), grid[1].top());
  EXPECT_EQ(grid[2].top(), grid[3].top());
  EXPECT_GT(grid[2].top(), grid[0].bottom());
  // Each grid is 6 x 4 square cells inside the widget.
  for (const QRectF& r : grid) {
    EXPECT_DOUBLE_EQ(r.width() / 6, r.height() / 4);
    EXPECT_TRUE(QRectF(0, 0, 420, 420).contains(r));
  }
}

// The cursor swept through the shown trial (100 times, background to the end of actuation), as
// the timeline drives the view: at each time the view holds the session's tactile sample nearest
// that time (found here by brute force over the recorded times), paints each cell in the raw
// colour map at that sample's reading (a fixed range, so the colour follows from the reading
// alone), and frames exactly the arrays whose detected touch has happened by then. (What this
// costs per cursor move is in bench/bench_widgets.)
TEST_F(HeatmapTest, SetFrameShowsTheNearestSampleAtEachCursorTime) {
  const auto& d = simulatedDrill();
  const Session& s = d.session;
  const Trial& t = s.trials[testing::kShownTrial];
  const TrialDetection& td = d.result.trials[testing::kShownTrial];
  const double from = t.localizeStart - 0.5, to = t.actuateEnd;
  view->setMode(TactileHeatmapView::Mode::Raw);
  // A fixed range: the readings of the sweep's window, a little widened.
  double lo = 1e30, hi = -1e30;
  for (std::size_t k = 0; k < s.tactile.times.size(); ++k)
    if (s.tactile.times[k] >= from - 0.1 && s.tactile.times[k] <= to + 0.1)
      for (int c = 0; c < s.tactile.totalCells; ++c) {
        const double v = s.tactile.values[k * static_cast<std::size_t>(s.tactile.totalCells) +
                                          static_cast<std::size_t>(c)];
        lo = std::min(lo, v - 1);
        hi = std::max(hi, v + 1);
      }
  ASSERT_LT(lo, hi);
  view->setRawRange(lo, hi);
  const ColorMap map = ColorMap::byName(view->rawColorMap());
  const int n = 100;
  int framed = 0, unframed = 0;
  for (int i = 0; i < n; ++i) {
    const double time = from + (to - from) * i / (n - 1);
    view->setFrame(frameAt(time));
    view->repaint();
    const TactileFrame& f = view->frame();
    ASSERT_TRUE(f.hasSample);
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < s.tactile.times.size(); ++k)
      if (std::abs(s.tactile.times[k] - time) < std::abs(s.tactile.times[nearest] - time))
        nearest = k;
    ASSERT_EQ(f.sample, nearest) << "at t = " << time;
    EXPECT_DOUBLE_EQ(f.time, time);
    const QImage img = grabImage(*view);
    for (std::size_t a = 0; a < s.arrays.size(); ++a) {
      const int offset = s.columnOffset(static_cast<int>(a));
      for (int c = 0; c < s.arrays[a].cellCount(); ++c) {
        const float v = s.tactile.values[nearest * static_cast<std::size_t>(s.tactile.totalCells) +
                                         static_cast<std::size_t>(offset + c)];
        ASSERT_EQ(f.arrays[a].raw[static_cast<std::size_t>(c)], v) << s.arrays[a].name << " cell " << c;
        const Rgb want = map.at((v - lo) / (hi - lo));
        const QPointF p = view->cellRect(int(a), c).center();
        const QColor got = pixelAt(img, p.x(), p.y());
        ASSERT_EQ(got, QColor(want[0], want[1], want[2]))
            << s.arrays[a].name << " cell " << c << " at t = " << time << ": " << describe(got);
      }
      const double touch = td.touches[a].time;
      const bool touched = td.touches[a].touched && touch <= time;
      const QRectF g = view->arrayRect(int(a));
      const bool shown = pixelAt(img, g.left() - 3, g.center().y()) == TactileHeatmapView::touchColor();
      EXPECT_EQ(shown, touched) << s.arrays[a].name << " at t = " << time << " (touch at " << touch << ")";
      (touched ? framed : unframed) += 1;
    }
  }
  // The sweep saw both: arrays before their touch and after it.
  EXPECT_GT(framed, 0);
  EXPECT_GT(unframed, 0);
}

TEST(HeatmapEmpty, PaintsWithoutAFrame) {
  testing::ensureApplication();
  TactileHeatmapView view;
  EXPECT_FALSE(view.hasFrame());
  EXPECT_TRUE(view.cellRect(0, 0).isEmpty());
  EXPECT_EQ(view.renderToImage(QSize(300, 200)).size(), QSize(300, 200));
  EXPECT_THROW(view.setRawColorMap("nope"), Error);
}

// Both views on the shown drill trial with the cursor just after the touch, saved for a look.
TEST(Screenshots, DrillTrial) {
  testing::ensureApplication();
  const auto& d = simulatedDrill();
  TimelineView timeline;
  timeline.resize(1200, 400);
  timeline.setTimeline(
      buildTrialTimeline(d.session, *d.detector, d.params, d.result, testing::kShownTrial));
  TactileHeatmapView heatmap;
  QObject::connect(&timeline, &TimelineView::cursorMoved, &heatmap, [&](double t) {
    heatmap.setFrame(tactileFrameAt(d.session, d.result, testing::kShownTrial, t));
  });
  timeline.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&timeline));
  // Click where the touch has just happened: the heatmap follows the cursor.
  const int x = static_cast<int>(std::floor(timeline.xAtTime(touchedTime())));
  QTest::mouseClick(&timeline, Qt::LeftButton, Qt::NoModifier,
                    QPoint(x, int(timeline.spectrogramRect().center().y())));
  ASSERT_TRUE(heatmap.hasFrame());
  EXPECT_NEAR(heatmap.frame().time, touchedTime(),
              2 * (timeline.viewRange().second - timeline.viewRange().first) / 1100);
  const QImage t = timeline.renderToImage(QSize(1200, 400));
  const QImage h = heatmap.renderToImage(QSize(1200, 400));
  EXPECT_TRUE(t.save(testing::screenshotPath("widgets-timeline.png")));
  EXPECT_TRUE(h.save(testing::screenshotPath("widgets-heatmap.png")));
  heatmap.setMode(TactileHeatmapView::Mode::Raw);
  EXPECT_TRUE(heatmap.renderToImage(QSize(700, 300))
                  .save(testing::screenshotPath("widgets-heatmap-raw-700x300.png")));
  // The smallest sizes, and a dark palette.
  EXPECT_TRUE(timeline.renderToImage(timeline.minimumSizeHint())
                  .save(testing::screenshotPath("widgets-timeline-min.png")));
  EXPECT_TRUE(heatmap.renderToImage(heatmap.minimumSizeHint())
                  .save(testing::screenshotPath("widgets-heatmap-min.png")));
  QPalette dark;
  dark.setColor(QPalette::Window, QColor(37, 37, 38));
  dark.setColor(QPalette::WindowText, QColor(220, 220, 220));
  dark.setColor(QPalette::Base, QColor(25, 25, 26));
  dark.setColor(QPalette::Text, QColor(220, 220, 220));
  timeline.setPalette(dark);
  heatmap.setPalette(dark);
  heatmap.setMode(TactileHeatmapView::Mode::ZScore);
  const QImage darkTimeline = timeline.renderToImage(QSize(1200, 400));
  EXPECT_EQ(QColor(darkTimeline.pixel(2, 2)), QColor(37, 37, 38));  // follows the palette
  EXPECT_TRUE(darkTimeline.save(testing::screenshotPath("widgets-timeline-dark.png")));
  EXPECT_TRUE(heatmap.renderToImage(QSize(900, 300))
                  .save(testing::screenshotPath("widgets-heatmap-dark.png")));
}

}  // namespace
}  // namespace actuate
