#pragma once
// The tactile arrays at one instant (model/TrialTimeline.h, TactileFrame) as cell grids: raw
// readings (colour map over an automatic or fixed range) or z-scores against the trial's
// background (diverging map over a symmetric range). Deviating cells are outlined; an array whose
// touch has happened by the frame's time gets a highlighted frame and its touch time. Cell (r, c)
// is drawn in row r from the top and column c from the left. setFrame() only stores the frame
// and schedules a repaint, so the timeline's cursor can drive it at every mouse move.
#include <QImage>
#include <QRectF>
#include <QWidget>
#include <memory>
#include <string>
#include <utility>

#include "model/TrialTimeline.h"

namespace actuate {

class TactileHeatmapView : public QWidget {
  Q_OBJECT
 public:
  enum class Mode { Raw, ZScore };
  Q_ENUM(Mode)

  explicit TactileHeatmapView(QWidget* parent = nullptr);
  ~TactileHeatmapView() override;

  void setFrame(const TactileFrame& frame);
  const TactileFrame& frame() const;
  bool hasFrame() const;
  void clear();

  void setMode(Mode mode);
  Mode mode() const;

  // Raw mode's colour map (model/ColorMap.h name; throws actuate::Error for an unknown one) and
  // range: automatic (the smallest and largest of the frame's readings and background means)
  // unless fixed with setRawRange.
  void setRawColorMap(const std::string& name);
  std::string rawColorMap() const;
  void setRawRange(double lo, double hi);
  void setAutoRawRange();
  std::pair<double, double> rawRange() const;  // the range in use for the current frame
  // Z-score mode's range is [-r, r]; r <= 0 (the default) means 2 * sigma of the frame.
  void setZRange(double r);
  double zRange() const;  // the range in use

  QImage renderToImage(const QSize& size) const;

  // Geometry at the widget's current size (empty when there is no such array or cell).
  QRectF arrayRect(int array) const;
  QRectF cellRect(int array, int cell) const;

  static QColor outlineColor();  // deviating cells
  static QColor touchColor();    // touched arrays' frame and label

  QSize minimumSizeHint() const override;
  QSize sizeHint() const override;

 signals:
  void modeChanged(actuate::TactileHeatmapView::Mode mode);
  // The user clicked cell `cell` of array `array` (index into Session::arrays): the workbench
  // offers a manual touch of that array at the frame's time (issue 17).
  void cellClicked(int array, int cell);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  struct Internals;
  struct Layout;
  Layout layoutFor(const QSize& size) const;
  void paintAll(QPainter& p, const QSize& size) const;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
