// widgets/TimelineView painted offscreen: where the cursor, the stages and the detected event
// land in the image, and what clicking, dragging and the wheel do to the cursor and the view.
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTest>
#include <QWheelEvent>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <set>

#include "SimulatedDrill.h"
#include "WidgetTestSupport.h"
#include "model/Error.h"
#include "tests/MouseDrag.h"
#include "widgets/TimelineView.h"

namespace actuate {
namespace {

using testing::describe;
using testing::grabImage;
using testing::pixelAt;
using testing::simulatedDrill;

TrialTimeline timelineOf(std::size_t trial, bool whole = false) {
  const auto& d = simulatedDrill();
  return buildTrialTimeline(d.session, *d.detector, d.params, d.result, trial, whole);
}

class TimelineViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::ensureApplication();
    view = std::make_unique<TimelineView>();
    view->resize(1200, 400);
    view->setTimeline(timelineOf(testing::kShownTrial));
    view->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(view.get()));
  }
  const TimelineTrial& trial() const { return view->timeline().current(); }
  std::unique_ptr<TimelineView> view;
};

TEST_F(TimelineViewTest, PaintsANonUniformImageWithTheCursorInItsColumn) {
  const TimelineTrial& m = trial();
  const double t = m.stage(StageKind::Localization).start + 0.37;
  view->setCursorTime(t);
  EXPECT_EQ(view->cursorTime(), t);
  const QImage img = grabImage(*view);
  ASSERT_EQ(img.size(), QSize(1200, 400));
  std::set<QRgb> colours;
  for (int y = 0; y < img.height(); y += 3)
    for (int x = 0; x < img.width(); x += 3) colours.insert(img.pixel(x, y));
  EXPECT_GT(colours.size(), 200u);  // a spectrogram, not a blank

  const QRectF spec = view->spectrogramRect(), counts = view->countRect();
  const int x = static_cast<int>(std::floor(view->xAtTime(t)));
  ASSERT_GT(x, spec.left());
  ASSERT_LT(x, spec.right());
  for (double y : {spec.top() + 5, spec.center().y(), spec.bottom() - 3, counts.center().y()}) {
    EXPECT_EQ(pixelAt(img, x, y), TimelineView::cursorColor())
        << "y " << y << ": " << describe(pixelAt(img, x, y));
    EXPECT_NE(pixelAt(img, x - 2, y), TimelineView::cursorColor());
    EXPECT_NE(pixelAt(img, x + 2, y), TimelineView::cursorColor());
  }
}

TEST_F(TimelineViewTest, StagesAreShadedWhereTheyAre) {
  const TimelineTrial& m = trial();
  view->setCursorTime(view->timeline().t0);  // out of the way
  const QImage img = grabImage(*view);
  const QRectF lanes = view->stageRect();
  const double audioY = lanes.bottom() - 3, tactileY = lanes.top() + 3;
  const StageSpan act = m.stage(StageKind::Actuation), tbg = m.stage(StageKind::TactileBackground);
  const StageSpan loc = m.stage(StageKind::Localization);
  const double inside = view->xAtTime(act.start + 0.8 * (act.end - act.start));
  const double outside = view->xAtTime(0.5 * (tbg.start + tbg.end));  // no audio stage there
  const QColor in = pixelAt(img, inside, audioY), out = pixelAt(img, outside, audioY);
  EXPECT_NE(in, out) << describe(in);
  EXPECT_EQ(out, view->palette().color(QPalette::Base)) << describe(out);
  // The actuation colour (orange) over the base: red well above blue.
  EXPECT_GT(in.red() - in.blue(), 60) << describe(in);
  // Just outside the band's ends, the lane is not orange.
  const QColor before = pixelAt(img, view->xAtTime(act.start) - 40, audioY);  // audio background
  const QColor after = pixelAt(img, view->xAtTime(act.end) + 4, audioY);
  EXPECT_NE(before, in);
  EXPECT_EQ(after, out);
  // The tactile lane: localization shaded, the actuation stage not.
  EXPECT_NE(pixelAt(img, view->xAtTime(loc.start + 0.1), tactileY), pixelAt(img, inside, tactileY));
  // The count strip shades the audio stages too (at its top, above any count bar).
  const QRectF counts = view->countRect();
  const QColor stripIn = pixelAt(
      img, view->xAtTime(m.stage(StageKind::AudioBackground).start + 0.2), counts.top() + 3);
  const QColor stripOut = pixelAt(img, outside, counts.top() + 3);
  EXPECT_NE(stripIn, stripOut);
}

TEST_F(TimelineViewTest, DetectedActuationIsAVerticalLine) {
  const TimelineTrial& m = trial();
  ASSERT_TRUE(m.actuated);
  EXPECT_EQ(m.actuationTime, simulatedDrill().result.trials[testing::kShownTrial].actuationTime);
  view->setCursorTime(view->timeline().t0);
  const QImage img = grabImage(*view);
  const int x = static_cast<int>(std::floor(view->xAtTime(m.actuationTime)));
  const QRectF spec = view->spectrogramRect();
  for (double y : {spec.center().y(), spec.bottom() - 4})
    EXPECT_EQ(pixelAt(img, x, y), TimelineView::detectionColor()) << describe(pixelAt(img, x, y));
  EXPECT_NE(pixelAt(img, x + 6, spec.center().y()), TimelineView::detectionColor());
}

TEST_F(TimelineViewTest, TheRulesConfirmingWindowIsABarAlongTheSpectrogramsFoot) {
  const TimelineTrial& m = trial();
  ASSERT_TRUE(m.actuated);
  ASSERT_GT(m.actuationEndTime, m.actuationTime);
  view->setCursorTime(view->timeline().t0);
  const double x0 = std::floor(view->xAtTime(m.actuationTime));
  const double x1 = std::floor(view->xAtTime(m.actuationEndTime));
  ASSERT_GE(x1 - x0, 6) << "the window is too narrow to see at this size";
  const QRectF spec = view->spectrogramRect();
  const double y = spec.bottom() - 2;
  const QImage marked = grabImage(*view);
  for (double x : {x0 + 2, std::floor((x0 + x1) / 2), x1})
    EXPECT_EQ(pixelAt(marked, x, y), TimelineView::detectionColor()) << x << ": " << describe(pixelAt(marked, x, y));
  EXPECT_NE(pixelAt(marked, x1 + 3, y), TimelineView::detectionColor());
  EXPECT_NE(pixelAt(marked, std::floor((x0 + x1) / 2), y - 6), TimelineView::detectionColor());
  // The same timeline without a window: no bar.
  TrialTimeline plain = view->timeline();
  for (auto& t : plain.trials) t.actuationEndTime = std::numeric_limits<double>::quiet_NaN();
  view->setTimeline(plain);
  view->setCursorTime(view->timeline().t0);
  const QImage unmarked = grabImage(*view);
  EXPECT_NE(pixelAt(unmarked, std::floor((x0 + x1) / 2), y), TimelineView::detectionColor());
}

TEST_F(TimelineViewTest, ClickMovesTheCursorToTheTimeOfTheClickedColumn) {
  QSignalSpy moved(view.get(), &TimelineView::cursorMoved);
  const QRectF spec = view->spectrogramRect();
  const auto [v0, v1] = view->viewRange();
  const double perPixel = (v1 - v0) / spec.width();
  for (int dx : {1, 300, 777}) {
    const int x = static_cast<int>(spec.left()) + dx;
    QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier,
                      QPoint(x, int(spec.center().y())));
    ASSERT_FALSE(moved.isEmpty());
    const double t = moved.takeLast().at(0).toDouble();
    EXPECT_NEAR(t, v0 + (x - spec.left()) * perPixel, perPixel) << "x " << x;
    EXPECT_EQ(view->cursorTime(), t);
    const QImage img = grabImage(*view);
    EXPECT_EQ(pixelAt(img, x, spec.center().y()), TimelineView::cursorColor()) << "x " << x;
  }
  // A click in the count strip works too; setCursorTime() does not emit.
  moved.clear();
  view->setCursorTime(v0 + 1.0);
  EXPECT_TRUE(moved.isEmpty());
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier,
                    QPoint(int(spec.left()) + 50, int(view->countRect().center().y())));
  ASSERT_EQ(moved.size(), 1);
  EXPECT_NEAR(moved.at(0).at(0).toDouble(), v0 + 50 * perPixel, perPixel);
}

TEST_F(TimelineViewTest, KeysStepTheCursorByAFrameAndClicksOffThePlotsDoNothing) {
  QSignalSpy moved(view.get(), &TimelineView::cursorMoved);
  const double hop = view->timeline().spectrogram.columnSeconds;  // one frame per column here
  const double t = trial().stage(StageKind::Actuation).start;
  view->setCursorTime(t);
  QTest::keyClick(view.get(), Qt::Key_Right);
  ASSERT_EQ(moved.size(), 1);
  EXPECT_NEAR(view->cursorTime(), t + hop, 1e-12);
  QTest::keyClick(view.get(), Qt::Key_Left, Qt::ShiftModifier);
  EXPECT_NEAR(view->cursorTime(), t + hop - 10 * hop, 1e-12);
  EXPECT_EQ(moved.size(), 2);
  // The colour bar and the header are not the time axis.
  const QRectF spec = view->spectrogramRect();
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier,
                    QPoint(int(spec.right()) + 15, int(spec.center().y())));
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier, QPoint(int(spec.center().x()), 5));
  EXPECT_EQ(moved.size(), 2);
}

TEST_F(TimelineViewTest, DragMovesTheCursorAlong) {
  QSignalSpy moved(view.get(), &TimelineView::cursorMoved);
  const QRectF spec = view->spectrogramRect();
  const int y = int(spec.center().y());
  const int x0 = int(spec.left()) + 100, x1 = int(spec.left()) + 500;
  QTest::mousePress(view.get(), Qt::LeftButton, Qt::NoModifier, QPoint(x0, y));
  for (int x = x0; x <= x1; x += 50) {
    QMouseEvent move(QEvent::MouseMove, QPointF(x, y), Qt::NoButton, Qt::LeftButton,
                     Qt::NoModifier);
    QApplication::sendEvent(view.get(), &move);
  }
  QTest::mouseRelease(view.get(), Qt::LeftButton, Qt::NoModifier, QPoint(x1, y));
  ASSERT_GE(moved.size(), 9);
  const double perPixel = (view->viewRange().second - view->viewRange().first) / spec.width();
  EXPECT_NEAR(moved.last().at(0).toDouble(), view->timeAtX(x1), perPixel);
  for (int i = 1; i < moved.size(); ++i)
    EXPECT_GT(moved.at(i).at(0).toDouble(), moved.at(i - 1).at(0).toDouble());
}

TEST_F(TimelineViewTest, WheelZoomsAroundTheMouseAndDoubleClickResets) {
  const QRectF spec = view->spectrogramRect();
  const auto [a0, a1] = view->viewRange();
  EXPECT_EQ(a0, view->timeline().t0);
  EXPECT_EQ(a1, view->timeline().t1);
  const QPointF at(spec.left() + 400, spec.center().y());
  const double before = view->timeAtX(at.x());
  QWheelEvent wheel(at, view->mapToGlobal(at.toPoint()), QPoint(), QPoint(0, 120), Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(view.get(), &wheel);
  const auto [b0, b1] = view->viewRange();
  EXPECT_NEAR(b1 - b0, 0.8 * (a1 - a0), 1e-9);
  EXPECT_NEAR(view->timeAtX(at.x()), before, (b1 - b0) / spec.width());  // stays under the mouse
  // Zooming out past the span stops at the span.
  for (int i = 0; i < 5; ++i) {
    QWheelEvent out(at, view->mapToGlobal(at.toPoint()), QPoint(), QPoint(0, -240), Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(view.get(), &out);
  }
  EXPECT_NEAR(view->viewRange().first, a0, 1e-9);
  EXPECT_NEAR(view->viewRange().second, a1, 1e-9);
  // Zoom in, then double-click: the whole span again.
  view->setViewRange(a0 + 1, a0 + 2);
  EXPECT_NEAR(view->viewRange().second - view->viewRange().first, 1.0, 1e-9);
  QTest::mouseDClick(view.get(), Qt::LeftButton, Qt::NoModifier, at.toPoint());
  EXPECT_EQ(view->viewRange().first, a0);
  EXPECT_EQ(view->viewRange().second, a1);
}

TEST_F(TimelineViewTest, RenderToImageIsTheWidgetsPainting) {
  view->setCursorTime(trial().stage(StageKind::Actuation).start + 0.25);
  const QImage shown = grabImage(*view);
  const QImage rendered = view->renderToImage(view->size()).convertToFormat(QImage::Format_RGB32);
  EXPECT_EQ(shown, rendered);
  // Another size paints at that size, with the same content scaled.
  const QImage big = view->renderToImage(QSize(1600, 500));
  EXPECT_EQ(big.size(), QSize(1600, 500));
  EXPECT_TRUE(big.save(testing::screenshotPath("timeline-1600x500.png")));
}

TEST_F(TimelineViewTest, ColourMapAndDbRangeAreSettable) {
  view->setCursorTime(view->timeline().t0);
  const QRectF spec = view->spectrogramRect();
  const QImage viridis = grabImage(*view);
  view->setColorMap("inferno");
  EXPECT_EQ(view->colorMap(), "inferno");
  const QImage inferno = grabImage(*view);
  const QPointF p(spec.left() + 200, spec.center().y());
  EXPECT_NE(pixelAt(viridis, p.x(), p.y()), pixelAt(inferno, p.x(), p.y()));
  EXPECT_THROW(view->setColorMap("rainbow"), Error);
  // The automatic range spans the slice's percentiles; a fixed one sticks.
  const auto [lo, hi] = view->dbRange();
  EXPECT_LT(lo, hi);
  view->setDbRange(-200, 100);
  EXPECT_EQ(view->dbRange(), std::make_pair(-200.0, 100.0));
  view->setAutoDbRange();
  EXPECT_EQ(view->dbRange(), std::make_pair(lo, hi));
}

// The whole session at once, then 50 cursor moves as the user drags (each repaint reuses the
// cached painting and draws the cursor over it): the timeline spans every trial, and after each
// move the cursor is in its new column, the old column shows the painting again (no stale
// cursor), and nothing else changed. (What this costs is in bench/bench_widgets.)
TEST_F(TimelineViewTest, WholeSessionCursorMovesRedrawOnlyTheCursor) {
  const auto& d = simulatedDrill();
  view->setTimeline(timelineOf(testing::kShownTrial, true));
  ASSERT_EQ(view->timeline().trials.size(), d.session.trials.size());
  EXPECT_LE(view->timeline().t0, d.session.trials.front().localizeStart);
  EXPECT_GE(view->timeline().t1, d.session.trials.back().actuateEnd);
  const QRectF spec = view->spectrogramRect();
  const double y = spec.center().y();
  // The picture to compare with: the cursor parked at the start (its column x0 is left out).
  view->setCursorTime(view->timeline().t0);
  const QImage base = grabImage(*view);
  const int x0 = static_cast<int>(std::floor(view->xAtTime(view->timeline().t0)));
  EXPECT_TRUE(view->renderToImage(QSize(1200, 400))
                  .save(testing::screenshotPath("timeline-whole-session.png")));
  const int moves = 50;
  int previous = -1;
  for (int i = 1; i <= moves; ++i) {
    const double t = view->timeline().t0 + i * 0.5;
    view->setCursorTime(t);
    view->repaint();
    const QImage img = grabImage(*view);
    const int x = static_cast<int>(std::floor(view->xAtTime(t)));
    ASSERT_GT(x, spec.left());
    ASSERT_LT(x, spec.right());
    EXPECT_EQ(pixelAt(img, x, y), TimelineView::cursorColor()) << "move " << i << " x " << x;
    if (previous >= 0 && std::abs(previous - x) > 2 && std::abs(previous - x0) > 2) {
      EXPECT_EQ(pixelAt(img, previous, y), pixelAt(base, previous, y))
          << "move " << i << ": the cursor's old column " << previous;
    }
    // Away from the cursor (and its label) the picture is the one without it.
    int changed = 0;
    for (int px = int(spec.left()) + 1; px < int(spec.right()); px += 7)
      if (std::abs(px - x) > 60 && std::abs(px - x0) > 60 && pixelAt(img, px, y) != pixelAt(base, px, y))
        ++changed;
    EXPECT_EQ(changed, 0) << "move " << i;
    previous = x;
  }
}

void dragAlong(QWidget* w, int x0, int x1, int y) { testing::mouseDrag(w, x0, x1, y, 10); }

TEST_F(TimelineViewTest, DraggingTheOnsetMarkEmitsTheTimeWhereItIsLetGo) {
  const TimelineTrial& m = trial();
  ASSERT_TRUE(m.actuated);
  view->setCursorTime(view->timeline().t0);  // out of the way
  QSignalSpy moved(view.get(), &TimelineView::cursorMoved);
  QSignalSpy onset(view.get(), &TimelineView::actuationDragged);
  QSignalSpy touch(view.get(), &TimelineView::touchDragged);
  const QRectF spec = view->spectrogramRect();
  const double perPixel = (view->viewRange().second - view->viewRange().first) / spec.width();
  const int x = static_cast<int>(std::floor(view->xAtTime(m.actuationTime)));
  // Grabbed two pixels off the mark (within reach), let go 60 pixels right of it.
  dragAlong(view.get(), x + 2, x + 60, int(spec.center().y()));
  ASSERT_EQ(onset.size(), 1);
  EXPECT_NEAR(onset.at(0).at(0).toDouble(), view->timeAtX(x + 60), perPixel);
  EXPECT_TRUE(touch.isEmpty());
  EXPECT_TRUE(moved.isEmpty()) << "dragging a mark leaves the cursor where it was";
  EXPECT_EQ(view->cursorTime(), view->timeline().t0);
  // Also from the count strip, leftwards.
  dragAlong(view.get(), x, x - 45, int(view->countRect().center().y()));
  ASSERT_EQ(onset.size(), 2);
  EXPECT_NEAR(onset.at(1).at(0).toDouble(), view->timeAtX(x - 45), perPixel);
  // A click on the mark (no movement) edits nothing: it moves the cursor there.
  QTest::mouseClick(view.get(), Qt::LeftButton, Qt::NoModifier, QPoint(x, int(spec.center().y())));
  EXPECT_EQ(onset.size(), 2);
  ASSERT_EQ(moved.size(), 1);
  EXPECT_NEAR(moved.at(0).at(0).toDouble(), view->timeAtX(x), perPixel);
  // A press away from every mark drags the cursor as before.
  moved.clear();
  const int away = x + 200 < spec.right() ? x + 200 : x - 200;
  dragAlong(view.get(), away, away + 30, int(spec.center().y()));
  EXPECT_EQ(onset.size(), 2);
  ASSERT_FALSE(moved.isEmpty());
  EXPECT_NEAR(moved.last().at(0).toDouble(), view->timeAtX(away + 30), perPixel);
}

TEST_F(TimelineViewTest, DraggingATouchMarkEmitsItsArrayAndTheTime) {
  const TimelineTrial& m = trial();
  const TimelineTouch* first = nullptr;
  for (const auto& t : m.touches)
    if (t.touched && (!first || t.time < first->time)) first = &t;
  ASSERT_NE(first, nullptr);
  view->setCursorTime(view->timeline().t1);
  QSignalSpy touch(view.get(), &TimelineView::touchDragged);
  QSignalSpy onset(view.get(), &TimelineView::actuationDragged);
  const QRectF spec = view->spectrogramRect();
  const double perPixel = (view->viewRange().second - view->viewRange().first) / spec.width();
  const int x = static_cast<int>(std::floor(view->xAtTime(first->time)));
  const int y = int(view->stageRect().top()) + 3;  // the tactile lane
  dragAlong(view.get(), x + 1, x - 40, y);
  ASSERT_EQ(touch.size(), 1);
  EXPECT_TRUE(onset.isEmpty());
  const int array = touch.at(0).at(0).toInt();
  ASSERT_GE(array, 0);
  ASSERT_LT(array, static_cast<int>(m.touches.size()));
  // The array grabbed has the mark nearest the press (x + 1; the earliest touch's mark is one
  // pixel off it, so the grabbed one is at most that far; arrays touching together share it).
  EXPECT_TRUE(m.touches[static_cast<std::size_t>(array)].touched);
  EXPECT_LE(std::abs(std::floor(view->xAtTime(m.touches[static_cast<std::size_t>(array)].time)) - (x + 1)), 1.0);
  EXPECT_NEAR(touch.at(0).at(1).toDouble(), view->timeAtX(x - 40), perPixel);
}

// A hand-built timeline with manual values: the chosen trial's onset moved by hand 0.25 s later
// (the detector's onset kept as `detected`), its first touched array set by hand 0.2 s earlier.
TEST_F(TimelineViewTest, ManualMarksArePaintedInTheManualColourAndTheReplacedOnesDashed) {
  TrialTimeline tl = view->timeline();
  TimelineTrial* t = nullptr;
  for (auto& c : tl.trials)
    if (c.trial == tl.trial) t = &c;
  ASSERT_NE(t, nullptr);
  ASSERT_TRUE(t->actuated);
  const double detected = t->actuationTime;
  t->actuationManual = true;
  t->detectedActuated = true;
  t->detectedActuationTime = detected;
  t->actuationTime = detected + 0.25;
  TimelineTouch* touch = nullptr;
  for (auto& c : t->touches)
    if (c.touched && !touch) touch = &c;
  ASSERT_NE(touch, nullptr);
  touch->manual = true;
  touch->detectedTouched = true;
  touch->detectedTime = touch->time;
  touch->time -= 0.2;
  const double touchTime = touch->time;
  view->setTimeline(tl);
  view->setCursorTime(tl.t0);
  const QImage img = view->renderToImage(view->size()).convertToFormat(QImage::Format_RGB32);
  const QRectF spec = view->spectrogramRect();
  const int xm = static_cast<int>(std::floor(view->xAtTime(detected + 0.25)));
  const int xd = static_cast<int>(std::floor(view->xAtTime(detected)));
  ASSERT_GT(xm - xd, 8);
  for (double y : {spec.top() + 40, spec.center().y(), spec.bottom() - 4})
    EXPECT_EQ(pixelAt(img, xm, y), TimelineView::manualColor()) << "y " << y << ": " << describe(pixelAt(img, xm, y));
  EXPECT_NE(pixelAt(img, xm + 6, spec.center().y()), TimelineView::manualColor());
  // The detector's own onset: no longer a solid red line (dashed and faint), but still drawn.
  int red = 0, marked = 0;
  for (int y = int(spec.top()) + 30; y < int(spec.bottom()) - 6; ++y) {
    const QColor c = pixelAt(img, xd, y);
    red += c == TimelineView::detectionColor() ? 1 : 0;
    marked += c.red() > c.green() + 60 && c.red() > c.blue() + 60 ? 1 : 0;
  }
  EXPECT_EQ(red, 0);
  EXPECT_GT(marked, 5) << "the replaced onset is drawn (dashed)";
  // The manual touch in the tactile lane.
  const int xt = static_cast<int>(std::floor(view->xAtTime(touchTime)));
  const double laneY = view->stageRect().top() + 3;
  EXPECT_EQ(pixelAt(img, xt, laneY), TimelineView::manualColor()) << describe(pixelAt(img, xt, laneY));
  // Nothing in the manual colour without manual values (the view as the detector left it).
  view->setTimeline(timelineOf(testing::kShownTrial));
  view->setCursorTime(tl.t0);
  const QImage plain = view->renderToImage(view->size()).convertToFormat(QImage::Format_RGB32);
  EXPECT_NE(pixelAt(plain, xm, spec.center().y()), TimelineView::manualColor());
  EXPECT_NE(pixelAt(plain, xt, laneY), TimelineView::manualColor());
  EXPECT_EQ(pixelAt(plain, xd, spec.center().y()), TimelineView::detectionColor());
}

TEST_F(TimelineViewTest, AnExcludedTrialIsHatched) {
  view->setCursorTime(view->timeline().t0);
  const QImage before = view->renderToImage(view->size()).convertToFormat(QImage::Format_RGB32);
  TrialTimeline tl = view->timeline();
  for (auto& c : tl.trials)
    if (c.trial == tl.trial) c.excluded = true;
  view->setTimeline(tl);
  view->setCursorTime(tl.t0);
  const QImage after = view->renderToImage(view->size()).convertToFormat(QImage::Format_RGB32);
  // The hatch lines cover a good part of the spectrogram and counts (BDiagPattern: one pixel in
  // eight per row), in grey.
  const QRectF spec = view->spectrogramRect();
  int changed = 0, total = 0;
  for (int y = int(spec.top()) + 20; y < int(spec.bottom()) - 20; y += 2)
    for (int x = int(spec.left()) + 1; x < int(spec.right()) - 1; x += 1) {
      ++total;
      changed += before.pixel(x, y) != after.pixel(x, y) ? 1 : 0;
    }
  EXPECT_GT(changed, total / 16) << changed << " of " << total;
  EXPECT_LT(changed, total / 2) << changed << " of " << total;
}

TEST(TimelineViewEmpty, PaintsWithoutATimeline) {
  testing::ensureApplication();
  TimelineView view;
  view.resize(view.minimumSizeHint());
  const QImage img = view.renderToImage(view.minimumSizeHint());
  EXPECT_EQ(img.size(), view.minimumSizeHint());
  QSignalSpy moved(&view, &TimelineView::cursorMoved);
  QTest::mouseClick(&view, Qt::LeftButton, Qt::NoModifier, QPoint(100, 100));
  EXPECT_TRUE(moved.isEmpty());
  EXPECT_FALSE(view.hasTimeline());
}

}  // namespace
}  // namespace actuate
