#include "widgets/TactileHeatmapView.h"

#include <QFontMetricsF>
#include <QMouseEvent>
#include <QPainter>
#include <QStringList>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "model/ColorMap.h"
#include "model/Error.h"

namespace actuate {

namespace {

QColor toQColor(const Rgb& c) { return QColor(c[0], c[1], c[2]); }

QColor withAlpha(QColor c, int alpha) {
  c.setAlpha(alpha);
  return c;
}

double niceStep(double raw) {
  if (!(raw > 0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m <= 1.0 + 1e-9 ? 1.0 : m <= 2.0 + 1e-9 ? 2.0 : m <= 5.0 + 1e-9 ? 5.0 : 10.0) * p;
}

QString number(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0;
  return QString::number(v, 'f', decimals).replace('-', QChar(0x2212));
}

}  // namespace

struct TactileHeatmapView::Internals {
  bool has = false;
  TactileFrame frame;
  Mode mode = Mode::ZScore;
  ColorMap rawMap = ColorMap::byName("viridis");
  ColorMap zMap = ColorMap::byName("coolwarm");
  bool autoRaw = true;
  double rawLo = 0, rawHi = 1;
  double autoLo = 0, autoHi = 1;
  double zRange = 0;
};

struct TactileHeatmapView::Layout {
  QFont font, bold, small;
  double fh = 12, sfh = 10;
  QRectF header, colorBar;
  std::vector<QRectF> grids;   // per array: the cell grid
  std::vector<QRectF> titles;  // per array: the two title lines above it
  double cell = 0;
};

TactileHeatmapView::TactileHeatmapView(QWidget* parent)
    : QWidget(parent), d_(std::make_unique<Internals>()) {
  setAttribute(Qt::WA_OpaquePaintEvent);
}

TactileHeatmapView::~TactileHeatmapView() = default;

void TactileHeatmapView::setFrame(const TactileFrame& frame) {
  d_->frame = frame;
  d_->has = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& a : frame.arrays) {
    for (float v : a.raw)
      if (std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    if (frame.hasBackground())
      for (float v : a.mean)
        if (std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  }
  if (!(hi >= lo)) lo = 0, hi = 1;
  if (hi - lo < 1.0) hi = lo + 1.0;
  d_->autoLo = lo;
  d_->autoHi = hi;
  update();
}

const TactileFrame& TactileHeatmapView::frame() const { return d_->frame; }
bool TactileHeatmapView::hasFrame() const { return d_->has; }

void TactileHeatmapView::clear() {
  d_->frame = {};
  d_->has = false;
  update();
}

void TactileHeatmapView::setMode(Mode mode) {
  if (mode == d_->mode) return;
  d_->mode = mode;
  update();
  emit modeChanged(mode);
}

TactileHeatmapView::Mode TactileHeatmapView::mode() const { return d_->mode; }

void TactileHeatmapView::setRawColorMap(const std::string& name) {
  d_->rawMap = ColorMap::byName(name);
  update();
}

std::string TactileHeatmapView::rawColorMap() const { return d_->rawMap.name(); }

void TactileHeatmapView::setRawRange(double lo, double hi) {
  if (!(hi > lo)) throw Error("TactileHeatmapView::setRawRange: need lo < hi");
  d_->autoRaw = false;
  d_->rawLo = lo;
  d_->rawHi = hi;
  update();
}

void TactileHeatmapView::setAutoRawRange() {
  d_->autoRaw = true;
  update();
}

std::pair<double, double> TactileHeatmapView::rawRange() const {
  return d_->autoRaw ? std::make_pair(d_->autoLo, d_->autoHi)
                     : std::make_pair(d_->rawLo, d_->rawHi);
}

void TactileHeatmapView::setZRange(double r) {
  d_->zRange = r;
  update();
}

double TactileHeatmapView::zRange() const {
  if (d_->zRange > 0) return d_->zRange;
  const double s = d_->has && d_->frame.sigma > 0 ? d_->frame.sigma : 2.5;
  return 2 * s;
}

QColor TactileHeatmapView::outlineColor() { return QColor(0, 0, 0); }
QColor TactileHeatmapView::touchColor() { return QColor(255, 170, 0); }

QSize TactileHeatmapView::minimumSizeHint() const { return {360, 240}; }
QSize TactileHeatmapView::sizeHint() const { return {640, 240}; }

TactileHeatmapView::Layout TactileHeatmapView::layoutFor(const QSize& size) const {
  Layout l;
  l.font = font();
  l.bold = font();
  l.bold.setBold(true);
  l.small = font();
  l.small.setPointSizeF(std::max(6.0, l.font.pointSizeF() * 0.88));
  const QFontMetricsF fm(l.font), sfm(l.small);
  l.fh = fm.height();
  l.sfh = sfm.height();
  const double W = size.width(), H = size.height();
  l.header = QRectF(8, 4, W - 16, l.fh + 4);
  const double barLabel = std::max(sfm.horizontalAdvance(QString(QChar(0x2212)) + "10.0"),
                                   sfm.horizontalAdvance("0000"));
  const double right = 12 + 5 + barLabel + 10;
  const QRectF area(8, l.header.bottom() + 6, W - 16 - right, H - l.header.bottom() - 12);
  l.colorBar = QRectF(area.right() + 10, area.top() + 1.5 * l.sfh + 4, 12,
                      std::max(20.0, area.height() - 1.5 * l.sfh - 4));
  const auto& arrays = d_->frame.arrays;
  const int n = static_cast<int>(arrays.size());
  if (n == 0 || area.width() < 20 || area.height() < 20) return l;
  int maxR = 1, maxC = 1;
  for (const auto& a : arrays) maxR = std::max(maxR, a.rows), maxC = std::max(maxC, a.cols);
  const double gap = 24, titleH = l.fh + l.sfh + 4;
  // The arrangement (arrays per row) that gives the largest cells.
  int bestCols = n;
  double best = 0;
  for (int cols = n; cols >= 1; --cols) {
    if (n % cols != 0) continue;  // full rows only: 4 in a row, 2 x 2 or a column, never 3 + 1
    const int rows = n / cols;
    const double s = std::min((area.width() - (cols - 1) * gap) / (cols * maxC),
                              (area.height() - rows * titleH - (rows - 1) * gap) / (rows * maxR));
    if (s > best + 0.5) best = s, bestCols = cols;
  }
  const double s = std::floor(std::clamp(best, 2.0, 64.0));
  l.cell = s;
  const int rows = (n + bestCols - 1) / bestCols;
  const double blockW = maxC * s, blockH = titleH + maxR * s;
  const double totalW = bestCols * blockW + (bestCols - 1) * gap;
  const double totalH = rows * blockH + (rows - 1) * gap;
  const double x0 = std::round(area.left() + (area.width() - totalW) / 2);
  const double y0 = std::round(area.top() + std::max(0.0, (area.height() - totalH) / 2));
  for (int i = 0; i < n; ++i) {
    const int r = i / bestCols, c = i % bestCols;
    const double bx = x0 + c * (blockW + gap), by = y0 + r * (blockH + gap);
    const auto& a = arrays[static_cast<std::size_t>(i)];
    l.titles.push_back(QRectF(bx, by, blockW, titleH));
    l.grids.push_back(QRectF(bx, by + titleH, a.cols * s, a.rows * s));
  }
  // The colour bar spans the grids (from the first row's top to the last row's bottom).
  const double barTop = l.grids.front().top(), barBottom = l.grids.back().bottom();
  const double barH = std::max(60.0, barBottom - barTop);
  l.colorBar = QRectF(l.colorBar.left(), std::max(area.top() + 1.5 * l.sfh + 4, barBottom - barH),
                      12, std::min(barH, area.bottom() - area.top() - 1.5 * l.sfh - 4));
  return l;
}

QRectF TactileHeatmapView::arrayRect(int array) const {
  const Layout l = layoutFor(size());
  if (array < 0 || array >= static_cast<int>(l.grids.size())) return {};
  return l.grids[static_cast<std::size_t>(array)];
}

void TactileHeatmapView::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton || !hasFrame()) return QWidget::mousePressEvent(event);
  const Layout l = layoutFor(size());
  const QPointF at = event->localPos();
  for (std::size_t i = 0; i < l.grids.size() && i < d_->frame.arrays.size(); ++i) {
    const QRectF& g = l.grids[i];
    if (!g.contains(at) || !(l.cell > 0)) continue;
    const auto& a = d_->frame.arrays[i];
    const int col = std::clamp(static_cast<int>((at.x() - g.left()) / l.cell), 0, a.cols - 1);
    const int row = std::clamp(static_cast<int>((at.y() - g.top()) / l.cell), 0, a.rows - 1);
    event->accept();
    emit cellClicked(static_cast<int>(i), row * a.cols + col);
    return;
  }
  QWidget::mousePressEvent(event);
}

QRectF TactileHeatmapView::cellRect(int array, int cell) const {
  const Layout l = layoutFor(size());
  if (array < 0 || array >= static_cast<int>(l.grids.size())) return {};
  const auto& a = d_->frame.arrays[static_cast<std::size_t>(array)];
  if (cell < 0 || cell >= a.cellCount()) return {};
  const QRectF& g = l.grids[static_cast<std::size_t>(array)];
  return QRectF(g.left() + (cell % a.cols) * l.cell, g.top() + (cell / a.cols) * l.cell, l.cell,
                l.cell);
}

void TactileHeatmapView::paintAll(QPainter& p, const QSize& size) const {
  const QPalette& pal = palette();
  const QColor bg = pal.color(QPalette::Window), ink = pal.color(QPalette::WindowText);
  const QColor muted = withAlpha(ink, 140);
  const bool dark = bg.lightness() < 128;
  p.fillRect(QRect(QPoint(0, 0), size), bg);
  p.setRenderHint(QPainter::TextAntialiasing, true);
  const Layout l = layoutFor(size);
  p.setFont(l.font);
  const QFontMetricsF fm(l.font), sfm(l.small), bfm(l.bold);
  if (!d_->has) {
    p.setPen(muted);
    p.drawText(QRect(QPoint(0, 0), size), Qt::AlignCenter, tr("No tactile frame"));
    return;
  }
  const TactileFrame& f = d_->frame;
  const bool z = d_->mode == Mode::ZScore;
  const auto [rlo, rhi] = rawRange();
  const double zr = zRange();
  auto colourOf = [&](const TactileArrayFrame& a, std::size_t c) -> QColor {
    if (z) {
      const float v = a.z[c];
      if (!std::isfinite(v)) return toQColor(ColorMap::kNoEvidence);
      return toQColor(d_->zMap.at(0.5 + 0.5 * v / zr));
    }
    const float v = a.raw[c];
    if (!std::isfinite(v)) return toQColor(ColorMap::kNoEvidence);
    return toQColor(d_->rawMap.at((v - rlo) / (rhi - rlo)));
  };

  // Header: the instant on the left, the mode on the right, each the longest wording that fits.
  auto fitting = [](const QFontMetricsF& m, const QStringList& options, double width) {
    for (const QString& o : options)
      if (m.horizontalAdvance(o) <= width) return o;
    return m.elidedText(options.back(), Qt::ElideRight, width);
  };
  {
    const QString at = tr("t = %1 s").arg(f.time, 0, 'f', 3);
    const QStringList left = f.hasSample ? QStringList{tr("%1 (sample %2 at %3 s)")
                                                           .arg(at)
                                                           .arg(f.sample)
                                                           .arg(f.sampleTime, 0, 'f', 3),
                                                       at}
                                         : QStringList{tr("%1 (no tactile samples)").arg(at), at};
    const QString rule =
        f.twoSided ? tr("|z| \u2265 %1\u03c3").arg(f.sigma) : tr("z \u2265 %1\u03c3").arg(f.sigma);
    const int k = f.arrays.empty() ? 0 : f.arrays.front().k;
    const QString what = z ? tr("z-score against the background") : tr("raw readings");
    const QString brief = z ? tr("z-score") : tr("raw");
    const QStringList right = {
        tr("%1; outlined: %2; touch: %3 cells for %4 samples").arg(what, rule).arg(k).arg(f.n),
        tr("%1; outlined: %2").arg(what, rule), tr("%1; outlined: %2").arg(brief, rule), brief};
    p.setFont(l.bold);
    const QString leftText = fitting(bfm, left, l.header.width() * 0.6);
    const double tw = bfm.horizontalAdvance(leftText) + 2;
    p.setPen(ink);
    p.drawText(QRectF(l.header.left(), l.header.top(), tw, l.header.height()),
               Qt::AlignLeft | Qt::AlignVCenter, leftText);
    p.setFont(l.font);
    const double room = l.header.width() - tw - 16;
    if (room > 30) {
      p.setPen(muted);
      p.drawText(QRectF(l.header.right() - room, l.header.top(), room, l.header.height()),
                 Qt::AlignRight | Qt::AlignVCenter, fitting(fm, right, room));
    }
  }

  // Arrays.
  const double s = l.cell;
  for (std::size_t i = 0; i < l.grids.size() && i < f.arrays.size(); ++i) {
    const TactileArrayFrame& a = f.arrays[i];
    const QRectF& g = l.grids[i];
    const QRectF& title = l.titles[i];
    // Title: name and deviating count; second line: the touch.
    p.setFont(l.bold);
    p.setPen(ink);
    p.drawText(QRectF(title.left(), title.top(), title.width(), l.fh),
               Qt::AlignLeft | Qt::AlignVCenter, QString::fromStdString(a.name));
    p.setFont(l.small);
    p.setPen(muted);
    const double nameW = bfm.horizontalAdvance(QString::fromStdString(a.name)) + 8;
    if (title.width() - nameW > 20) {
      const QString count = fitting(sfm,
                                    {tr("%1/%2 deviate").arg(a.deviatingCount).arg(a.cellCount()),
                                     tr("%1/%2").arg(a.deviatingCount).arg(a.cellCount())},
                                    title.width() - nameW);
      p.drawText(QRectF(title.left() + nameW, title.top(), title.width() - nameW, l.fh),
                 Qt::AlignRight | Qt::AlignVCenter, count);
    }
    QStringList touch;
    QColor touchInk = muted;
    if (a.touched) {
      touch << tr("touch t=%1 s").arg(a.touchTime, 0, 'f', 3)
            << tr("touch t=%1 s").arg(a.touchTime, 0, 'f', 2)
            << tr("touch %1 s").arg(a.touchTime, 0, 'f', 2)
            << tr("t=%1").arg(a.touchTime, 0, 'f', 2) << tr("t=%1").arg(a.touchTime, 0, 'f', 1);
      touchInk = dark ? touchColor() : touchColor().darker(135);
    } else if (!f.hasBackground()) {
      touch << tr("no background");
    } else if (std::isfinite(a.touchTime)) {
      touch << tr("no touch yet");
    } else {
      touch << tr("no touch in this trial") << tr("no touch");
    }
    p.setPen(touchInk);
    QFont tf = l.small;
    tf.setBold(a.touched);
    p.setFont(tf);
    p.drawText(QRectF(title.left(), title.top() + l.fh + 1, title.width(), l.sfh),
               Qt::AlignLeft | Qt::AlignVCenter, fitting(QFontMetricsF(tf), touch, title.width()));

    // Cells.
    for (int c = 0; c < a.cellCount(); ++c) {
      const auto uc = static_cast<std::size_t>(c);
      const QRectF r(g.left() + (c % a.cols) * s, g.top() + (c / a.cols) * s, s, s);
      p.fillRect(r.adjusted(0, 0, -1, -1), colourOf(a, uc));
      if (uc < a.deviating.size() && a.deviating[uc] && s >= 6) {
        const QRectF inner = r.adjusted(0, 0, -1, -1);
        // 2 px outline colour at the cell's edge, 1 px white inside it.
        p.fillRect(QRectF(inner.left(), inner.top(), inner.width(), 2), outlineColor());
        p.fillRect(QRectF(inner.left(), inner.bottom() - 2, inner.width(), 2), outlineColor());
        p.fillRect(QRectF(inner.left(), inner.top(), 2, inner.height()), outlineColor());
        p.fillRect(QRectF(inner.right() - 2, inner.top(), 2, inner.height()), outlineColor());
        const QRectF w = inner.adjusted(2, 2, -2, -2);
        p.setPen(QPen(Qt::white, 1));
        p.setBrush(Qt::NoBrush);
        p.drawRect(w.adjusted(0.5, 0.5, -0.5, -0.5));
      }
    }
    // The array's frame: highlighted once touched.
    p.setBrush(Qt::NoBrush);
    if (a.touched) {
      p.setPen(QPen(touchColor(), 3));
      p.drawRect(g.adjusted(-3.5, -3.5, 2.5, 2.5));
    } else {
      p.setPen(QPen(withAlpha(ink, 90), 1));
      p.drawRect(g.adjusted(-1.5, -1.5, 0.5, 0.5));
    }
  }

  // Colour bar.
  {
    const QRectF& cb = l.colorBar;
    const int H = std::max(1, int(cb.height()));
    QImage bar(1, H, QImage::Format_RGB32);
    for (int y = 0; y < H; ++y) {
      const double t = (H - 1 - y) / double(std::max(1, H - 1));
      const Rgb c = (z ? d_->zMap : d_->rawMap).at(t);
      bar.setPixel(0, y, qRgb(c[0], c[1], c[2]));
    }
    p.drawImage(cb, bar);
    p.setPen(withAlpha(ink, 110));
    p.setBrush(Qt::NoBrush);
    p.drawRect(cb.adjusted(-0.5, -0.5, 0.5, 0.5));
    p.setFont(l.small);
    p.setPen(ink);
    p.drawText(
        QRectF(cb.left() - 6, cb.top() - 1.5 * l.sfh - 2, size.width() - cb.left() + 6, l.sfh),
        Qt::AlignLeft | Qt::AlignVCenter, z ? tr("z (\u03c3)") : tr("raw"));
    const double lo = z ? -zr : rlo, hi = z ? zr : rhi;
    std::vector<std::pair<double, QString>> ticks;
    if (z) {
      const double step = niceStep(f.sigma / 10);
      for (double v : {-zr, -f.sigma, 0.0, f.sigma, zr})
        ticks.emplace_back(v, number(v, std::min(step, 0.5)));
    } else {
      const double labelSlots = std::max(2.0, std::floor(cb.height() / (1.6 * l.sfh)));
      const double step = niceStep((hi - lo) / labelSlots);
      for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
        ticks.emplace_back(v, number(v, step));
    }
    double lastY = 1e9;
    for (const auto& [v, label] : ticks) {
      const double y = std::round(cb.bottom() - (v - lo) / (hi - lo) * cb.height()) + 0.5;
      p.setPen(withAlpha(ink, 110));
      p.drawLine(QPointF(cb.right(), y), QPointF(cb.right() + 3, y));
      if (lastY - y < l.sfh) continue;  // labels would overlap
      lastY = y;
      p.setPen(ink);
      p.drawText(QRectF(cb.right() + 5, y - l.sfh / 2, size.width() - cb.right() - 5, l.sfh),
                 Qt::AlignLeft | Qt::AlignVCenter, label);
    }
  }
}

void TactileHeatmapView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  paintAll(p, size());
}

QImage TactileHeatmapView::renderToImage(const QSize& size) const {
  QImage img(size, QImage::Format_ARGB32_Premultiplied);
  QPainter p(&img);
  paintAll(p, size);
  p.end();
  return img;
}

}  // namespace actuate
