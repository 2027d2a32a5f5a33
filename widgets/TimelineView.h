#pragma once
// A trial's timeline (model/TrialTimeline.h) drawn with QPainter: the spectrogram, the stages,
// the audio detector's per-frame counts against its k line, the detected events and a time cursor
// that the user clicks or drags. The mouse wheel zooms the time axis around the mouse (Shift +
// wheel pans), a double-click shows the whole span again. Keys: Left/Right move the cursor by a
// frame (Shift: ten), +/- zoom around the cursor, 0 shows the whole span.
//
// Manual values (issue 17) are drawn in manualColor() with an "M" tag, the detector's own mark
// that one replaced faint and dashed beside it, and an excluded trial hatched and labelled. The
// chosen trial's actuation onset and touch marks can be dragged: a press within a few pixels of
// one grabs it, and letting go elsewhere emits actuationDragged/touchDragged; a click on a mark
// without moving still moves the cursor.
//
// The cursor setter is setCursorTime(), not setCursor(): QWidget::setCursor(const QCursor&)
// exists, and Qt::CursorShape values convert to double, so an overload would silently catch
// setCursor(Qt::CrossCursor).
#include <QImage>
#include <QRectF>
#include <QWidget>
#include <memory>
#include <string>
#include <utility>

#include "model/TrialTimeline.h"

namespace actuate {

class TimelineView : public QWidget {
  Q_OBJECT
 public:
  explicit TimelineView(QWidget* parent = nullptr);
  ~TimelineView() override;

  // Shows a timeline: the view spans [t0, t1], the dB range is set from its percentiles (unless
  // fixed by setDbRange), and the cursor is kept if inside the span, else put at t0 (without
  // emitting cursorMoved: the caller knows).
  void setTimeline(TrialTimeline timeline);
  const TrialTimeline& timeline() const;
  bool hasTimeline() const;
  void clear();

  // A ColorMap name (model/ColorMap.h); throws actuate::Error naming the known ones otherwise.
  void setColorMap(const std::string& name);
  std::string colorMap() const;
  // Fixes the dB range of the colour map; setAutoDbRange() returns to the 2nd..99.8th
  // percentiles of the timeline's spectrogram values.
  void setDbRange(double lo, double hi);
  void setAutoDbRange();
  std::pair<double, double> dbRange() const;

  // Moves the cursor without emitting cursorMoved.
  void setCursorTime(double seconds);
  double cursorTime() const;

  // The visible time range, clamped to the timeline's span (at least a few frames wide).
  void setViewRange(double t0, double t1);
  std::pair<double, double> viewRange() const;
  void resetView();

  // The same painting at any size (e.g. to export a trial's spectrogram as PNG).
  QImage renderToImage(const QSize& size) const;

  // Geometry at the widget's current size.
  QRectF spectrogramRect() const;
  QRectF countRect() const;
  QRectF stageRect() const;  // the two stage lanes above the spectrogram
  double timeAtX(double x) const;
  double xAtTime(double seconds) const;

  static QColor cursorColor();
  static QColor detectionColor();
  // Marks the researcher set (manual onsets and touches, and a mark being dragged): a colour no
  // detected mark uses, so that the two can be told apart at a glance (issue 17).
  static QColor manualColor();
  static QColor stageColor(StageKind kind);

  QSize minimumSizeHint() const override;
  QSize sizeHint() const override;

 signals:
  // The user clicked or dragged the cursor to this time.
  void cursorMoved(double seconds);
  // The user dragged the chosen trial's actuation onset mark, or array `array`'s touch mark
  // (index into Session::arrays), to `seconds` and let go: the workbench makes it a manual
  // value (issue 17). A press near a mark grabs it; elsewhere the press moves the cursor.
  void actuationDragged(double seconds);
  void touchDragged(int array, double seconds);
  void viewRangeChanged(double t0, double t1);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void changeEvent(QEvent* event) override;

 private:
  struct Internals;
  struct Layout;
  Layout layoutFor(const QSize& size) const;
  void paintStatic(QPainter& p, const Layout& l) const;
  void paintCursor(QPainter& p, const Layout& l) const;
  // The chosen trial's mark under a press at `at` (within a few pixels), if any.
  struct Grab;
  Grab grabAt(const QPointF& at) const;
  void moveCursorToX(double x);
  void moveCursorTo(double seconds);  // clamped to the view; emits cursorMoved when it moves
  void zoomAround(double seconds, double factor);
  void invalidate();
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
