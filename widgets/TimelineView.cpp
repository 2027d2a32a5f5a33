#include "widgets/TimelineView.h"

#include <QEvent>
#include <QFontMetricsF>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QStringList>
#include <QWheelEvent>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "model/ColorMap.h"
#include "model/Error.h"

namespace actuate {

namespace {

constexpr int kLutSize = 256;

struct Tick {
  double value;
  QString label;
};

// 1, 2 or 5 times a power of ten, at least `raw`.
double niceStep(double raw) {
  if (!(raw > 0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  const double nice = m <= 1.0 + 1e-9 ? 1.0 : m <= 2.0 + 1e-9 ? 2.0 : m <= 5.0 + 1e-9 ? 5.0 : 10.0;
  return nice * p;
}

double nextNiceStep(double step) { return niceStep(step * 1.0001 + step * 0.5); }

int decimalsFor(double step) {
  return std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
}

std::vector<Tick> makeTicks(double lo, double hi, double step) {
  std::vector<Tick> out;
  if (!(hi > lo) || !(step > 0)) return out;
  const int decimals = decimalsFor(step);
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0; i < 1000; ++i) {
    const double v = first + i * step;
    if (v > hi + 1e-9 * step) break;
    const double shown = std::abs(v) < step * 1e-6 ? 0.0 : v;
    out.push_back({v, QString::number(shown, 'f', decimals)});
  }
  return out;
}

QColor withAlpha(QColor c, int alpha) {
  c.setAlpha(alpha);
  return c;
}

// Text in a filled, rounded box; returns the box.
QRectF drawTag(QPainter& p, const QPointF& topLeft, const QString& text, const QColor& fill,
               const QColor& ink) {
  const QFontMetricsF fm(p.font());
  const QRectF box(topLeft, QSizeF(fm.horizontalAdvance(text) + 8, fm.height() + 2));
  p.setPen(Qt::NoPen);
  p.setBrush(fill);
  p.drawRoundedRect(box, 2, 2);
  p.setPen(ink);
  p.drawText(box, Qt::AlignCenter, text);
  return box;
}

}  // namespace

struct TimelineView::Internals {
  bool has = false;
  TrialTimeline timeline;
  ColorMap map = ColorMap::byName("viridis");
  std::array<QRgb, kLutSize> lut{};
  bool autoDb = true;
  double dbLo = -100, dbHi = 0;
  double autoLo = -100, autoHi = 0;
  double cursor = 0;
  double v0 = 0, v1 = 1;
  bool dragging = false;
  // A mark being dragged (press x, current x; `moved` once it left the press by 2 pixels).
  enum class GrabKind { None, Actuation, Touch } grab = GrabKind::None;
  int grabArray = -1;
  double pressX = 0, grabX = 0;
  bool grabMoved = false;
  // The static layer (everything but the cursor) at the widget's size, so that moving the
  // cursor repaints with one blit.
  mutable QImage cache;
  mutable bool cacheValid = false;

  void rebuildLut() {
    for (int i = 0; i < kLutSize; ++i) {
      const Rgb c = map.at(i / double(kLutSize - 1));
      lut[static_cast<std::size_t>(i)] = qRgb(c[0], c[1], c[2]);
    }
  }
  double minSpan() const {
    const auto& S = timeline.spectrogram;
    const double frame = S.framesPerColumn ? S.columnSeconds / double(S.framesPerColumn) : 0.0;
    const double full = timeline.t1 - timeline.t0;
    return std::min(full, std::max(0.02, 8 * frame));
  }
};

struct TimelineView::Grab {
  Internals::GrabKind kind = Internals::GrabKind::None;
  int array = -1;
};

struct TimelineView::Layout {
  QSize size;
  QFont font, small;
  double fh = 12, sfh = 10;
  QRectF header, tactileLane, audioLane, spec, count, countCaption, colorBar;
  double tickLabelTop = 0, bottomRowTop = 0;
  bool ok = false;
};

TimelineView::TimelineView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Internals>()) {
  d_->rebuildLut();
  setMouseTracking(false);
  setFocusPolicy(Qt::ClickFocus);
  setAttribute(Qt::WA_OpaquePaintEvent);
  QWidget::setCursor(Qt::CrossCursor);
}

TimelineView::~TimelineView() = default;

void TimelineView::setTimeline(TrialTimeline timeline) {
  d_->timeline = std::move(timeline);
  d_->has = true;
  const TrialTimeline& tl = d_->timeline;
  // Auto dB range: percentiles of (a subsample of) the slice's values.
  const auto& db = tl.spectrogram.db;
  if (!db.empty()) {
    const std::size_t stride = std::max<std::size_t>(1, db.size() / 200000);
    std::vector<float> v;
    v.reserve(db.size() / stride + 1);
    for (std::size_t i = 0; i < db.size(); i += stride) v.push_back(db[i]);
    auto pct = [&](double q) {
      const auto k = static_cast<std::size_t>(q * double(v.size() - 1));
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
      return double(v[k]);
    };
    d_->autoLo = pct(0.02);
    d_->autoHi = pct(0.998);
    if (d_->autoHi - d_->autoLo < 1.0) d_->autoHi = d_->autoLo + 1.0;
  }
  if (d_->cursor < tl.t0 || d_->cursor > tl.t1) d_->cursor = tl.t0;
  d_->v0 = tl.t0;
  d_->v1 = std::max(tl.t1, tl.t0 + 1e-6);
  invalidate();
  emit viewRangeChanged(d_->v0, d_->v1);
}

const TrialTimeline& TimelineView::timeline() const { return d_->timeline; }
bool TimelineView::hasTimeline() const { return d_->has; }

void TimelineView::clear() {
  d_->grab = Internals::GrabKind::None;
  d_->timeline = {};
  d_->has = false;
  invalidate();
}

void TimelineView::setColorMap(const std::string& name) {
  d_->map = ColorMap::byName(name);
  d_->rebuildLut();
  invalidate();
}

std::string TimelineView::colorMap() const { return d_->map.name(); }

void TimelineView::setDbRange(double lo, double hi) {
  if (!(hi > lo)) throw Error("TimelineView::setDbRange: need lo < hi");
  d_->autoDb = false;
  d_->dbLo = lo;
  d_->dbHi = hi;
  invalidate();
}

void TimelineView::setAutoDbRange() {
  d_->autoDb = true;
  invalidate();
}

std::pair<double, double> TimelineView::dbRange() const {
  return d_->autoDb ? std::make_pair(d_->autoLo, d_->autoHi) : std::make_pair(d_->dbLo, d_->dbHi);
}

void TimelineView::setCursorTime(double seconds) {
  if (!std::isfinite(seconds) || seconds == d_->cursor) return;
  d_->cursor = seconds;
  update();
}

double TimelineView::cursorTime() const { return d_->cursor; }

void TimelineView::setViewRange(double t0, double t1) {
  if (!d_->has) return;
  const TrialTimeline& tl = d_->timeline;
  if (t1 < t0) std::swap(t0, t1);
  const double full = tl.t1 - tl.t0;
  const double span = std::max(1e-6, std::clamp(t1 - t0, d_->minSpan(), std::max(full, 1e-6)));
  double a = 0.5 * (t0 + t1) - span / 2;
  a = std::clamp(a, tl.t0, std::max(tl.t0, tl.t1 - span));
  if (a == d_->v0 && a + span == d_->v1) return;
  d_->v0 = a;
  d_->v1 = a + span;
  invalidate();
  emit viewRangeChanged(d_->v0, d_->v1);
}

std::pair<double, double> TimelineView::viewRange() const { return {d_->v0, d_->v1}; }

void TimelineView::resetView() {
  if (!d_->has) return;
  setViewRange(d_->timeline.t0, d_->timeline.t1);
}

QColor TimelineView::cursorColor() { return QColor(255, 0, 200); }
QColor TimelineView::detectionColor() { return QColor(235, 40, 40); }
QColor TimelineView::manualColor() { return QColor(0, 200, 255); }

QColor TimelineView::stageColor(StageKind kind) {
  switch (kind) {
    case StageKind::TactileBackground:
      return QColor(120, 144, 170);
    case StageKind::Localization:
      return QColor(32, 160, 140);
    case StageKind::AudioBackground:
      return QColor(150, 120, 200);
    case StageKind::Actuation:
      return QColor(245, 150, 50);
  }
  return Qt::gray;
}

QSize TimelineView::minimumSizeHint() const { return {480, 260}; }
QSize TimelineView::sizeHint() const { return {1100, 400}; }

void TimelineView::invalidate() {
  d_->cacheValid = false;
  update();
}

TimelineView::Layout TimelineView::layoutFor(const QSize& size) const {
  Layout l;
  l.size = size;
  l.font = font();
  l.small = font();
  l.small.setPointSizeF(std::max(6.0, l.font.pointSizeF() * 0.88));
  const QFontMetricsF fm(l.font), sfm(l.small);
  l.fh = fm.height();
  l.sfh = sfm.height();
  const double W = size.width(), H = size.height();
  const double left = std::ceil(
      std::max(l.fh + 6 + fm.horizontalAdvance("22.5") + 8, sfm.horizontalAdvance("tactile") + 14));
  const double right = std::ceil(10 + 10 + 5 + sfm.horizontalAdvance("-100") + 6);
  const double plotW = W - left - right;
  l.header = QRectF(left, 4, plotW, l.fh + 4);
  const double laneH = std::max(8.0, std::round(l.sfh * 0.9));
  l.tactileLane = QRectF(left, l.header.bottom() + 4, plotW, laneH);
  l.audioLane = QRectF(left, l.tactileLane.bottom() + 2, plotW, laneH);
  const double specTop = l.audioLane.bottom() + 4;
  const double tickH = 5 + l.sfh + 2;
  const double bottomRow = l.fh + 4;
  const double avail = H - specTop - tickH - bottomRow - 6;
  const double countH = std::clamp(std::round(avail * 0.22), 36.0, 110.0);
  const double gap = 4 + l.sfh + 2;  // the count strip's caption
  const double specH = avail - countH - gap;
  l.spec = QRectF(left, specTop, plotW, std::max(1.0, specH));
  l.count = QRectF(left, l.spec.bottom() + gap, plotW, countH);
  l.countCaption = QRectF(left, l.spec.bottom() + 3, plotW, l.sfh);
  l.colorBar = QRectF(l.spec.right() + 10, l.spec.top(), 10, l.spec.height());
  l.tickLabelTop = l.count.bottom() + 5;
  l.bottomRowTop = l.tickLabelTop + l.sfh + 2;
  l.ok = plotW > 20 && specH > 10;
  // Whole pixels, so that an image column is a widget column.
  auto snap = [](QRectF& r) {
    r = QRectF(QRect(int(std::round(r.left())), int(std::round(r.top())),
                     int(std::round(r.width())), int(std::round(r.height()))));
  };
  snap(l.header);
  snap(l.tactileLane);
  snap(l.audioLane);
  snap(l.spec);
  snap(l.count);
  snap(l.countCaption);
  snap(l.colorBar);
  return l;
}

QRectF TimelineView::spectrogramRect() const { return layoutFor(size()).spec; }
QRectF TimelineView::countRect() const { return layoutFor(size()).count; }
QRectF TimelineView::stageRect() const {
  const Layout l = layoutFor(size());
  return l.tactileLane.united(l.audioLane);
}

double TimelineView::timeAtX(double x) const {
  const QRectF r = spectrogramRect();
  return d_->v0 + (x - r.left()) / std::max(1.0, r.width()) * (d_->v1 - d_->v0);
}

double TimelineView::xAtTime(double t) const {
  const QRectF r = spectrogramRect();
  return r.left() + (t - d_->v0) / (d_->v1 - d_->v0) * r.width();
}

void TimelineView::paintStatic(QPainter& p, const Layout& l) const {
  const QPalette& pal = palette();
  const QColor bg = pal.color(QPalette::Window), ink = pal.color(QPalette::WindowText);
  const QColor base = pal.color(QPalette::Base);
  const QColor frameColor = withAlpha(ink, 110);
  const bool dark = bg.lightness() < 128;
  p.fillRect(QRect(QPoint(0, 0), l.size), bg);
  p.setFont(l.font);
  if (!l.ok) return;
  const QFontMetricsF fm(l.font), sfm(l.small);
  const QRectF& spec = l.spec;
  const double v0 = d_->v0, v1 = d_->v1;
  auto X = [&](double t) { return spec.left() + (t - v0) / (v1 - v0) * spec.width(); };
  auto T = [&](double x) { return v0 + (x - spec.left()) / spec.width() * (v1 - v0); };
  const TrialTimeline& tl = d_->timeline;

  if (!d_->has) {
    p.setPen(withAlpha(ink, 160));
    p.drawText(spec, Qt::AlignCenter, tr("No trial selected"));
    p.setPen(frameColor);
    p.setBrush(Qt::NoBrush);
    p.drawRect(spec.adjusted(-0.5, -0.5, 0.5, 0.5));
    return;
  }

  const TimelineTrial* current = nullptr;
  int visible = 0;
  for (const auto& t : tl.trials) {
    if (t.trial == tl.trial) current = &t;
    if (!t.stages.empty() && t.stages.back().end >= v0 && t.stages.front().start <= v1) ++visible;
  }
  // Many trials in view (a whole session zoomed out): events become small ticks, and only the
  // chosen trial's event is labelled.
  const bool dense = visible > spec.width() / 40;

  // --- Header: title left, legend right (shorter names when the full ones leave no room) ---
  {
    QStringList titles;  // longest first
    if (tl.wholeSession) {
      int actuated = 0;
      for (const auto& t : tl.trials) actuated += t.actuated ? 1 : 0;
      titles
          << tr("Whole session \u00b7 %1 trials, %2 actuated").arg(tl.trials.size()).arg(actuated)
          << tr("Whole session");
    } else if (current) {
      const QString trial = tr("Trial %1").arg(current->index);
      if (current->actuationManual) {
        if (current->actuated) {
          const QString at = QString::number(current->actuationTime, 'f', 3);
          titles << tr("%1 \u00b7 actuation at %2 s (manual)").arg(trial, at)
                 << tr("%1 \u00b7 manual at %2 s").arg(trial, at) << trial;
        } else {
          titles << tr("%1 \u00b7 not actuated (manual)").arg(trial)
                 << tr("%1 \u00b7 not actuated").arg(trial) << trial;
        }
      } else if (current->actuated) {
        const QString at = QString::number(current->actuationTime, 'f', 3);
        titles << tr("%1 \u00b7 actuation detected at %2 s").arg(trial, at)
               << tr("%1 \u00b7 actuation at %2 s").arg(trial, at) << trial;
      } else {
        titles << tr("%1 \u00b7 no actuation detected").arg(trial)
               << tr("%1 \u00b7 no actuation").arg(trial) << trial;
      }
    }
    if (current && current->excluded && !tl.wholeSession)
      for (QString& t : titles) t += tr(" \u00b7 excluded");
    if (titles.isEmpty()) titles << QString();
    const QString title = titles.front();
    QFont bold = l.font;
    bold.setBold(true);
    const QFontMetricsF bfm(bold);
    struct Item {
      QString full, brief;
      int kind;  // 0..3: a stage (swatch), 4: touch tick, 5: detection line, 6: manual mark
    };
    std::vector<Item> items = {{tr("tactile background"), tr("tactile bg"), 0},
                               {tr("localization"), tr("localization"), 1},
                               {tr("touch"), tr("touch"), 4},
                               {tr("audio background"), tr("audio bg"), 2},
                               {tr("actuation"), tr("actuation"), 3},
                               {tr("detected actuation"), tr("detected"), 5}};
    // The manual colour joins the legend only where a manual mark is drawn.
    bool anyManual = false;
    for (const auto& t : tl.trials) {
      anyManual = anyManual || t.actuationManual;
      for (const auto& touch : t.touches) anyManual = anyManual || touch.manual;
    }
    if (anyManual) items.push_back({tr("manual"), tr("manual"), 6});
    const std::array<StageKind, 4> kinds = {StageKind::TactileBackground, StageKind::Localization,
                                            StageKind::AudioBackground, StageKind::Actuation};
    const double sw = std::round(l.sfh * 0.75);
    auto legendWidth = [&](bool brief) {
      double w = 0;
      for (const auto& it : items)
        w += sfm.horizontalAdvance(brief ? it.brief : it.full) + sw + 4 + 12;
      return w - 12;
    };
    const double titleW = bfm.horizontalAdvance(title) + 16;
    const bool brief = legendWidth(false) + titleW > l.header.width();
    // No legend at all when even the brief one would crowd out the title.
    const bool legend = legendWidth(true) + std::min(titleW, 160.0) <= l.header.width();
    p.setFont(l.small);
    double x = legend ? l.header.right() - legendWidth(brief) : l.header.right() + 12;
    const double cy = l.header.center().y();
    const double legendLeft = x;
    for (std::size_t i = 0; legend && i < items.size(); ++i) {
      const Item& it = items[i];
      const QRectF r(x, cy - sw / 2, sw, sw);
      if (it.kind < 4) {
        const QColor c = stageColor(kinds[static_cast<std::size_t>(it.kind)]);
        p.setPen(c);
        p.setBrush(withAlpha(c, 170));
        p.drawRect(r.adjusted(0.5, 0.5, -0.5, -0.5));
      } else {
        p.fillRect(QRectF(std::round(r.center().x()) - 1, r.top() - 1, 2, r.height() + 2),
                   it.kind == 4 ? ink : it.kind == 6 ? manualColor() : detectionColor());
      }
      x += sw + 4;
      const QString text = brief ? it.brief : it.full;
      const double w = sfm.horizontalAdvance(text);
      p.setPen(ink);
      p.drawText(QRectF(x, l.header.top(), w + 2, l.header.height()),
                 Qt::AlignVCenter | Qt::AlignLeft, text);
      x += w + 12;
    }
    p.setFont(bold);
    const double room = legendLeft - l.header.left() - 12;
    if (room > 40) {
      QString shown = bfm.elidedText(titles.back(), Qt::ElideRight, room);
      for (const QString& t : titles)
        if (bfm.horizontalAdvance(t) <= room) {
          shown = t;
          break;
        }
      p.setPen(ink);
      p.drawText(QRectF(l.header.left(), l.header.top(), room, l.header.height()),
                 Qt::AlignVCenter | Qt::AlignLeft, shown);
    }
    p.setFont(l.font);
  }

  // --- Stage lanes ---
  p.setFont(l.small);
  p.setPen(ink);
  const double labelRight = spec.left() - 6;
  p.drawText(QRectF(0, l.tactileLane.top() - 2, labelRight, l.tactileLane.height() + 4),
             Qt::AlignRight | Qt::AlignVCenter, tr("tactile"));
  p.drawText(QRectF(0, l.audioLane.top() - 2, labelRight, l.audioLane.height() + 4),
             Qt::AlignRight | Qt::AlignVCenter, tr("audio"));
  p.fillRect(l.tactileLane, withAlpha(base, 255));
  p.fillRect(l.audioLane, withAlpha(base, 255));
  p.save();
  p.setClipRect(l.tactileLane.united(l.audioLane));
  for (const auto& t : tl.trials) {
    const bool isCurrent = &t == current;
    for (const auto& s : t.stages) {
      const bool tactile =
          s.kind == StageKind::TactileBackground || s.kind == StageKind::Localization;
      const QRectF& lane = tactile ? l.tactileLane : l.audioLane;
      const double a = X(s.start), b = X(s.end);
      if (b < lane.left() || a > lane.right()) continue;
      const QColor c = stageColor(s.kind);
      p.fillRect(QRectF(a, lane.top(), std::max(1.0, b - a), lane.height()),
                 withAlpha(c, isCurrent || !tl.wholeSession ? 170 : 110));
    }
    if (dense && !isCurrent) continue;
    // The detector's own mark where a manual value replaced it: faint, dashed (drawn first).
    auto replaced = [&](double time, const QRectF& lane, const QColor& c) {
      const double x = std::floor(X(time));
      for (double y = lane.top(); y < lane.bottom(); y += 4)
        p.fillRect(QRectF(x, y, 1, std::min(2.0, lane.bottom() - y)), withAlpha(c, 140));
    };
    for (const auto& touch : t.touches)
      if (touch.manual && touch.detectedTouched && (!touch.touched || touch.detectedTime != touch.time))
        replaced(touch.detectedTime, l.tactileLane, ink);
    if (t.actuationManual && t.detectedActuated &&
        (!t.actuated || t.detectedActuationTime != t.actuationTime))
      replaced(t.detectedActuationTime, l.audioLane, detectionColor());
    for (const auto& touch : t.touches) {
      if (!touch.touched) continue;
      const double x = X(touch.time);
      // A manual touch is wider and in the manual colour.
      if (touch.manual)
        p.fillRect(QRectF(std::floor(x) - 1, l.tactileLane.top(), 3, l.tactileLane.height()), manualColor());
      else
        p.fillRect(QRectF(std::floor(x) - 1, l.tactileLane.top(), 2, l.tactileLane.height()), ink);
    }
    if (t.actuated) {
      const double x = X(t.actuationTime);
      p.fillRect(QRectF(std::floor(x) - 1, l.audioLane.top(), t.actuationManual ? 3 : 2, l.audioLane.height()),
                 t.actuationManual ? manualColor() : detectionColor());
    }
  }
  p.restore();
  // The chosen trial, framed in the lanes when other trials are shown too.
  if (current && tl.trials.size() > 1 && !current->stages.empty()) {
    double a = current->stages.front().start, b = current->stages.front().end;
    for (const auto& st : current->stages) a = std::min(a, st.start), b = std::max(b, st.end);
    const double xa = std::floor(X(a)), xb = std::ceil(X(b));
    if (xb >= spec.left() && xa <= spec.right()) {
      p.setPen(QPen(ink, 1));
      p.setBrush(Qt::NoBrush);
      p.drawRect(QRectF(xa - 1.5, l.tactileLane.top() - 1.5, std::max(2.0, xb - xa + 2),
                        l.audioLane.bottom() - l.tactileLane.top() + 2));
    }
  }
  p.setPen(frameColor);
  p.setBrush(Qt::NoBrush);
  p.drawRect(l.tactileLane.adjusted(-0.5, -0.5, 0.5, 0.5));
  p.drawRect(l.audioLane.adjusted(-0.5, -0.5, 0.5, 0.5));

  // --- Spectrogram ---
  const TimelineSpectrogram& S = tl.spectrogram;
  const auto [lo, hi] = dbRange();
  const QColor noData = dark ? QColor(40, 40, 40) : QColor(200, 200, 200);
  if (S.columns > 0 && S.bins > 0) {
    const int W = int(spec.width());
    QImage img(W, S.bins, QImage::Format_RGB32);
    img.fill(noData);
    const double start0 = S.times.front() - S.columnSeconds / 2;
    const double cs = S.columnSeconds > 0 ? S.columnSeconds : 1.0;
    const double scale = (kLutSize - 1) / (hi - lo);
    const auto bins = static_cast<std::size_t>(S.bins);
    std::vector<float> col(bins);
    for (int x = 0; x < W; ++x) {
      const double ta = T(spec.left() + x), tb = T(spec.left() + x + 1);
      const double ca = (ta - start0) / cs, cb = (tb - start0) / cs;
      long c0, c1;
      if (cb - ca <= 1.0) {
        c0 = static_cast<long>(std::floor(0.5 * (ca + cb)));
        c1 = c0 + 1;
      } else {
        c0 = static_cast<long>(std::floor(ca));
        c1 = static_cast<long>(std::ceil(cb));
      }
      c0 = std::max(c0, 0L);
      c1 = std::min(c1, static_cast<long>(S.columns));
      if (c1 <= c0) continue;
      const float* first = S.db.data() + static_cast<std::size_t>(c0) * bins;
      std::copy(first, first + bins, col.begin());
      for (long c = c0 + 1; c < c1; ++c) {
        const float* v = S.db.data() + static_cast<std::size_t>(c) * bins;
        for (std::size_t b = 0; b < bins; ++b) col[b] = std::max(col[b], v[b]);
      }
      for (std::size_t b = 0; b < bins; ++b) {
        const int idx = std::clamp(static_cast<int>((col[b] - lo) * scale + 0.5), 0, kLutSize - 1);
        reinterpret_cast<QRgb*>(img.scanLine(S.bins - 1 - static_cast<int>(b)))[x] =
            d_->lut[static_cast<std::size_t>(idx)];
      }
    }
    p.drawImage(spec, img);
  } else {
    p.fillRect(spec, noData);
    p.setPen(ink);
    p.drawText(spec, Qt::AlignCenter, tr("No audio"));
  }

  // Stage edges of the chosen trial on the spectrogram (dashed).
  if (current && !tl.wholeSession) {
    p.save();
    p.setClipRect(spec);
    for (const auto& s : current->stages) {
      if (s.kind == StageKind::TactileBackground) continue;  // its end is the localization start
      QPen pen(withAlpha(stageColor(s.kind), 230), 1, Qt::DashLine);
      p.setPen(pen);
      for (double t : {s.start, s.end}) {
        if (s.kind == StageKind::AudioBackground && t == s.end) continue;  // = actuation start
        const double x = std::floor(X(t)) + 0.5;
        p.drawLine(QPointF(x, spec.top()), QPointF(x, spec.bottom()));
      }
    }
    p.restore();
  }
  p.setPen(frameColor);
  p.setBrush(Qt::NoBrush);
  p.drawRect(spec.adjusted(-0.5, -0.5, 0.5, 0.5));

  // --- Count strip ---
  const QRectF& cr = l.count;
  p.fillRect(cr, base);
  const int bins = std::max(1, S.bins);
  auto Y = [&](double count) { return cr.bottom() - count / bins * cr.height(); };
  p.save();
  p.setClipRect(cr);
  for (const auto& t : tl.trials)
    for (const auto& s : t.stages) {
      if (s.kind != StageKind::AudioBackground && s.kind != StageKind::Actuation) continue;
      const double a = X(s.start), b = X(s.end);
      if (b < cr.left() || a > cr.right()) continue;
      p.fillRect(QRectF(a, cr.top(), std::max(1.0, b - a), cr.height()),
                 withAlpha(stageColor(s.kind), 55));
    }
  // Per pixel column, the largest count of the frames that cover it.
  {
    const int W = int(cr.width());
    std::vector<int> top(static_cast<std::size_t>(std::max(W, 0)), -1);
    const double hop = S.framesPerColumn ? S.columnSeconds / double(S.framesPerColumn) : 0.0;
    for (const auto& t : tl.trials) {
      for (std::size_t f = 0; f < t.counts.size(); ++f) {
        const double tc = t.countTimes[f];
        if (tc + hop < v0 || tc - hop > v1) continue;
        int x0 = static_cast<int>(std::floor(X(tc - hop / 2) - cr.left()));
        int x1 = static_cast<int>(std::ceil(X(tc + hop / 2) - cr.left())) - 1;
        x1 = std::max(x1, x0);
        x0 = std::max(x0, 0);
        x1 = std::min(x1, W - 1);
        for (int x = x0; x <= x1; ++x)
          top[static_cast<std::size_t>(x)] =
              std::max<int>(top[static_cast<std::size_t>(x)], t.counts[f]);
      }
    }
    const QColor below = dark ? QColor(110, 170, 230) : QColor(40, 100, 170);
    const QColor above = detectionColor();
    for (int x = 0; x < W; ++x) {
      const int c = top[static_cast<std::size_t>(x)];
      if (c < 0) continue;
      const double y = Y(c);
      p.fillRect(QRectF(cr.left() + x, y, 1, std::max(1.0, cr.bottom() - y)),
                 c >= tl.k ? above : below);
    }
  }
  // The k line.
  const double yk = std::round(Y(tl.k)) + 0.5;
  p.setPen(QPen(withAlpha(ink, 200), 1, Qt::DashLine));
  p.drawLine(QPointF(cr.left(), yk), QPointF(cr.right(), yk));
  p.restore();

  // --- Excluded trials: hatched over the spectrogram and counts, labelled ---
  {
    p.save();
    p.setClipRect(QRectF(spec.left(), spec.top(), spec.width(), cr.bottom() - spec.top()));
    p.setFont(l.small);
    for (const auto& t : tl.trials) {
      if (!t.excluded || t.stages.empty()) continue;
      double a = t.stages.front().start, b = t.stages.front().end;
      for (const auto& st : t.stages) a = std::min(a, st.start), b = std::max(b, st.end);
      const QRectF span(X(a), spec.top(), std::max(1.0, X(b) - X(a)), cr.bottom() - spec.top());
      if (span.right() < spec.left() || span.left() > spec.right()) continue;
      p.fillRect(span, QBrush(QColor(150, 150, 150, 190), Qt::BDiagPattern));
      if (dense && &t != current) continue;
      const QString label = tr("excluded");
      const double w = sfm.horizontalAdvance(label) + 8;
      const double cx = std::clamp(span.center().x(), spec.left() + w / 2, spec.right() - w / 2);
      drawTag(p, QPointF(cx - w / 2, spec.bottom() - l.sfh - 8), label, QColor(90, 90, 90, 220), Qt::white);
    }
    p.restore();
  }

  // --- Actuation(s): a line across spectrogram and counts, labelled; a manual onset in the
  // manual colour with an "M" tag, the detector's own onset it replaced dashed beside it ---
  {
    p.save();
    p.setClipRect(QRectF(spec.left(), spec.top(), spec.width(), cr.bottom() - spec.top()));
    p.setFont(l.small);
    // Lines first, then the labels over them; labels never overlap one another.
    std::vector<const TimelineTrial*> labelled, overruled;
    for (const auto& t : tl.trials) {
      if (t.actuationManual && t.detectedActuated &&
          (!t.actuated || t.detectedActuationTime != t.actuationTime)) {
        const double x = std::floor(X(t.detectedActuationTime)) + 0.5;
        if (x >= spec.left() - 1 && x <= spec.right() && !(dense && &t != current)) {
          p.setPen(QPen(withAlpha(detectionColor(), 170), 1, Qt::DashLine));
          p.drawLine(QPointF(x, spec.top()), QPointF(x, spec.bottom()));
          p.drawLine(QPointF(x, cr.top()), QPointF(x, cr.bottom()));
          overruled.push_back(&t);
        }
      }
      if (!t.actuated) continue;
      const QColor c = t.actuationManual ? manualColor() : detectionColor();
      const double x = std::floor(X(t.actuationTime));
      if (x < spec.left() - 1 || x > spec.right()) continue;
      if (dense && &t != current) {
        p.fillRect(QRectF(x, spec.top(), 1, 6), c);
        continue;
      }
      // The rule's confirming window, first to last frame: a bar along the spectrogram's foot
      // (the counts strip below shows its frames' counts). A manual onset has no such window.
      if (!t.actuationManual && std::isfinite(t.actuationEndTime) &&
          t.actuationEndTime > t.actuationTime) {
        const double xe = std::floor(X(t.actuationEndTime));
        p.fillRect(QRectF(x, spec.bottom() - 4, std::max(1.0, xe - x + 1), 4), c);
      }
      p.fillRect(QRectF(x - 1, spec.top(), 2, spec.height()), c);
      p.fillRect(QRectF(x - 1, cr.top(), 2, cr.height()), withAlpha(c, 200));
      labelled.push_back(&t);
    }
    double lastLabelRight = -1e9;
    for (const TimelineTrial* t : labelled) {
      const double x = std::floor(X(t->actuationTime));
      const QString label =
          t->actuationManual
              ? tr("M actuation %1 s (manual)").arg(t->actuationTime, 0, 'f', 3)
          : tl.rule == AudioRule::Transient
              ? tr("actuation %1 s (transient: %2 of %3)")
                    .arg(t->actuationTime, 0, 'f', 3)
                    .arg(tl.transientN)
                    .arg(tl.transientM)
              : tr("actuation %1 s (paper: %2 in a row)").arg(t->actuationTime, 0, 'f', 3).arg(tl.n);
      const double w = sfm.horizontalAdvance(label) + 8;
      double lx = x + 4;
      if (lx + w > spec.right()) lx = x - 4 - w;
      if (lx <= lastLabelRight + 4) continue;
      const QRectF box = drawTag(p, QPointF(lx, spec.top() + 3), label,
                                 t->actuationManual ? QColor(0, 90, 130, 220) : QColor(0, 0, 0, 170),
                                 Qt::white);
      lastLabelRight = box.right();
    }
    // The detector's onset a manual value replaced: its dashed line is labelled, at the top
    // when the researcher said "not actuated" (no manual line there), else at the foot.
    double lastFootRight = -1e9;
    for (const TimelineTrial* t : overruled) {
      const double x = std::floor(X(t->detectedActuationTime));
      const QString label = t->actuated
                                ? tr("detector %1 s").arg(t->detectedActuationTime, 0, 'f', 3)
                                : tr("M not actuated (detector: %1 s)").arg(t->detectedActuationTime, 0, 'f', 3);
      const double w = sfm.horizontalAdvance(label) + 8;
      // Away from the manual line: on the side the manual onset is not.
      const bool left = t->actuated ? t->actuationTime > t->detectedActuationTime : x + 4 + w > spec.right();
      double lx = left ? x - 4 - w : x + 4;
      if (lx < spec.left()) lx = x + 4;
      if (t->actuated) {
        if (lx <= lastFootRight + 4) continue;
        lastFootRight = drawTag(p, QPointF(lx, spec.bottom() - sfm.height() - 10), label,
                                QColor(120, 20, 20, 200), Qt::white)
                            .right();
        continue;
      }
      if (lx <= lastLabelRight + 4) continue;
      const QRectF box = drawTag(p, QPointF(lx, spec.top() + 3), label, QColor(0, 90, 130, 220), Qt::white);
      lastLabelRight = box.right();
    }
    p.restore();
  }
  p.setPen(frameColor);
  p.setBrush(Qt::NoBrush);
  p.drawRect(cr.adjusted(-0.5, -0.5, 0.5, 0.5));
  {
    p.setFont(l.small);
    p.setPen(ink);
    const QString kLabel = tr("k = %1").arg(tl.k);
    p.drawText(QRectF(cr.right() + 4, yk - l.sfh / 2, l.size.width() - cr.right() - 4, l.sfh),
               Qt::AlignLeft | Qt::AlignVCenter, kLabel);
    const QString caption =
        tl.rule == AudioRule::Transient
            ? tr("Bands at least %1\u03c3 from the audio background, per frame of the actuation "
                 "stage; transient rule: an actuation is %2 of %3 consecutive frames with at "
                 "least k")
                  .arg(tl.sigma)
                  .arg(tl.transientN)
                  .arg(tl.transientM)
            : tr("Bands at least %1\u03c3 from the audio background, per frame of the actuation "
                 "stage; an actuation is %2 frames in a row with at least k")
                  .arg(tl.sigma)
                  .arg(tl.n);
    p.drawText(l.countCaption, Qt::AlignLeft | Qt::AlignVCenter,
               sfm.elidedText(caption, Qt::ElideRight, l.countCaption.width()));
  }

  // --- Time axis (s) ---
  p.setFont(l.small);
  {
    double step = niceStep((v1 - v0) * 90.0 / spec.width());
    for (int i = 0; i < 8; ++i) {
      const auto ts = makeTicks(v0, v1, step);
      double widest = 0;
      for (const auto& tk : ts) widest = std::max(widest, sfm.horizontalAdvance(tk.label));
      if (step / (v1 - v0) * spec.width() >= widest + 14) break;
      step = nextNiceStep(step);
    }
    const auto ts = makeTicks(v0, v1, step);
    for (const auto& tk : ts) {
      const double x = std::floor(X(tk.value)) + 0.5;
      p.setPen(withAlpha(ink, 40));
      p.drawLine(QPointF(x, cr.top()), QPointF(x, cr.bottom()));
      p.setPen(frameColor);
      p.drawLine(QPointF(x, cr.bottom()), QPointF(x, cr.bottom() + 4));
      p.drawLine(QPointF(x, spec.bottom()), QPointF(x, spec.bottom() + 3));
      const double w = sfm.horizontalAdvance(tk.label);
      double lx = x - w / 2;
      lx = std::clamp(lx, spec.left() - 4, l.size.width() - w - 2);
      p.setPen(ink);
      p.drawText(QRectF(lx, l.tickLabelTop, w + 1, l.sfh), Qt::AlignCenter, tk.label);
    }
  }
  p.setFont(l.font);
  p.setPen(ink);
  {
    // Centred, unless the cursor readout (bottom left, as wide as it can get) is in the way.
    const QString title = tr("time (s)");
    const double w = fm.horizontalAdvance(title);
    const double readout = fm.horizontalAdvance(tr("cursor %1 s").arg(-8888.888, 0, 'f', 3)) + 12;
    const bool centred = spec.center().x() - w / 2 > spec.left() + readout;
    p.drawText(QRectF(spec.left(), l.bottomRowTop, spec.width(), l.fh + 2),
               (centred ? Qt::AlignHCenter : Qt::AlignRight) | Qt::AlignTop, title);
  }

  // --- Frequency axis (kHz) ---
  p.setFont(l.small);
  if (!S.binEdgesHz.empty()) {
    const double fmax = S.binEdgesHz.back() / 1000.0;
    double step = niceStep(fmax * (2.2 * l.sfh) / spec.height());
    const auto ts = makeTicks(0, fmax, step);
    for (const auto& tk : ts) {
      const double y = std::round(spec.bottom() - tk.value / fmax * spec.height()) + 0.5;
      p.setPen(frameColor);
      p.drawLine(QPointF(spec.left() - 4, y), QPointF(spec.left(), y));
      p.setPen(ink);
      double ly = std::clamp(y - l.sfh / 2, spec.top() - l.sfh / 2 + 1, spec.bottom() - l.sfh / 2);
      p.drawText(QRectF(0, ly, spec.left() - 6, l.sfh), Qt::AlignRight | Qt::AlignVCenter,
                 tk.label);
    }
    p.save();
    p.setFont(l.font);
    p.translate(4 + l.fh / 2 - 2, spec.center().y());
    p.rotate(-90);
    const QString title = fm.horizontalAdvance(tr("frequency (kHz)")) <= spec.height()
                              ? tr("frequency (kHz)")
                              : tr("kHz");
    p.drawText(QRectF(-spec.height() / 2, -l.fh / 2, spec.height(), l.fh), Qt::AlignCenter, title);
    p.restore();
  }
  // Count axis.
  {
    p.setFont(l.small);
    p.setPen(ink);
    for (int v : {0, bins}) {
      const double y = std::round(Y(v)) + 0.5;
      p.setPen(frameColor);
      p.drawLine(QPointF(cr.left() - 4, y), QPointF(cr.left(), y));
      p.setPen(ink);
      const double ly = std::clamp(y - l.sfh / 2, cr.top() - 2, cr.bottom() - l.sfh + 2);
      p.drawText(QRectF(0, ly, cr.left() - 6, l.sfh), Qt::AlignRight | Qt::AlignVCenter,
                 QString::number(v));
    }
    p.save();
    p.translate(4 + l.fh / 2 - 2, cr.center().y());
    p.rotate(-90);
    p.setFont(l.font);
    if (fm.horizontalAdvance(tr("bands")) <= cr.height() + 8)
      p.drawText(QRectF(-cr.height() / 2 - 10, -l.fh / 2, cr.height() + 20, l.fh), Qt::AlignCenter,
                 tr("bands"));
    p.restore();
  }

  // --- Colour bar (dB) ---
  {
    const QRectF& cb = l.colorBar;
    const int H = std::max(1, int(cb.height()));
    QImage bar(1, H, QImage::Format_RGB32);
    for (int y = 0; y < H; ++y) {
      const int idx = std::clamp(
          static_cast<int>((H - 1 - y) / double(std::max(1, H - 1)) * (kLutSize - 1) + 0.5), 0,
          kLutSize - 1);
      bar.setPixel(0, y, d_->lut[static_cast<std::size_t>(idx)]);
    }
    p.drawImage(cb, bar);
    p.setPen(frameColor);
    p.setBrush(Qt::NoBrush);
    p.drawRect(cb.adjusted(-0.5, -0.5, 0.5, 0.5));
    p.setFont(l.small);
    const double step = niceStep((hi - lo) * (2.2 * l.sfh) / cb.height());
    for (const auto& tk : makeTicks(lo, hi, step)) {
      const double y = std::round(cb.bottom() - (tk.value - lo) / (hi - lo) * cb.height()) + 0.5;
      p.setPen(frameColor);
      p.drawLine(QPointF(cb.right(), y), QPointF(cb.right() + 3, y));
      p.setPen(ink);
      const double ly = std::clamp(y - l.sfh / 2, cb.top() - l.sfh / 2, cb.bottom() - l.sfh / 2);
      p.drawText(QRectF(cb.right() + 5, ly, l.size.width() - cb.right() - 5, l.sfh),
                 Qt::AlignLeft | Qt::AlignVCenter, tk.label);
    }
    p.setPen(ink);
    p.drawText(QRectF(cb.left() - 4, l.audioLane.top() - 2, l.size.width() - cb.left() + 4,
                      l.audioLane.height() + 4),
               Qt::AlignLeft | Qt::AlignVCenter, tr("dB"));
  }
}

void TimelineView::paintCursor(QPainter& p, const Layout& l) const {
  if (!d_->has || !l.ok) return;
  // A mark being dragged: where it would go, in the manual colour, with its time.
  if (d_->grab != Internals::GrabKind::None && d_->grabMoved) {
    const double gx = std::floor(std::clamp(d_->grabX, l.spec.left(), l.spec.right() - 1));
    const bool touch = d_->grab == Internals::GrabKind::Touch;
    const QColor m = manualColor();
    const double top = touch ? l.tactileLane.top() : l.audioLane.top();
    p.fillRect(QRectF(gx - 1, top, 3, l.count.bottom() - top), withAlpha(m, 220));
    p.setFont(l.small);
    const double t = timeAtX(std::clamp(d_->grabX + 0.5, l.spec.left(), l.spec.right() - 0.5));
    const QString label = touch ? tr("touch \u2192 %1 s").arg(t, 0, 'f', 3) : tr("actuation \u2192 %1 s").arg(t, 0, 'f', 3);
    const QFontMetricsF sfm(l.small);
    const double w = sfm.horizontalAdvance(label) + 8;
    double lx = gx + 4;
    if (lx + w > l.spec.right()) lx = gx - 4 - w;
    drawTag(p, QPointF(lx, l.spec.top() + l.sfh + 8), label, QColor(0, 90, 130, 230), Qt::white);
  }
  const double x = l.spec.left() + (d_->cursor - d_->v0) / (d_->v1 - d_->v0) * l.spec.width();
  const int xi = static_cast<int>(std::floor(x));
  const QColor c = cursorColor();
  if (xi >= l.spec.left() && xi < l.spec.right()) {
    const int top = int(l.tactileLane.top());
    p.fillRect(QRect(xi, top, 1, int(l.count.bottom()) - top), c);
    // A handle above the lanes, for grabbing.
    QPainterPath tri;
    tri.moveTo(xi + 0.5, top - 1);
    tri.lineTo(xi + 0.5 - 4, top - 6);
    tri.lineTo(xi + 0.5 + 4, top - 6);
    tri.closeSubpath();
    p.setRenderHint(QPainter::Antialiasing, true);
    p.fillPath(tri, c);
    p.setRenderHint(QPainter::Antialiasing, false);
  }
  // The cursor's time, bottom left.
  p.setFont(l.font);
  const QFontMetricsF fm(l.font);
  const QString text = tr("cursor %1 s").arg(d_->cursor, 0, 'f', 3);
  p.setPen(c.darker(palette().color(QPalette::Window).lightness() < 128 ? 100 : 130));
  p.drawText(QRectF(l.spec.left(), l.bottomRowTop, fm.horizontalAdvance(text) + 4, l.fh + 2),
             Qt::AlignLeft | Qt::AlignTop, text);
}

void TimelineView::paintEvent(QPaintEvent*) {
  const Layout l = layoutFor(size());
  const qreal dpr = devicePixelRatioF();
  const QSize px(int(std::ceil(width() * dpr)), int(std::ceil(height() * dpr)));
  if (!d_->cacheValid || d_->cache.size() != px) {
    d_->cache = QImage(px, QImage::Format_ARGB32_Premultiplied);
    d_->cache.setDevicePixelRatio(dpr);
    QPainter cp(&d_->cache);
    cp.setRenderHint(QPainter::TextAntialiasing, true);
    paintStatic(cp, l);
    d_->cacheValid = true;
  }
  QPainter p(this);
  p.drawImage(QPointF(0, 0), d_->cache);
  paintCursor(p, l);
}

QImage TimelineView::renderToImage(const QSize& size) const {
  QImage img(size, QImage::Format_ARGB32_Premultiplied);
  const Layout l = layoutFor(size);
  QPainter p(&img);
  p.setRenderHint(QPainter::TextAntialiasing, true);
  paintStatic(p, l);
  paintCursor(p, l);
  p.end();
  return img;
}

void TimelineView::moveCursorToX(double x) {
  if (!d_->has) return;
  const QRectF r = spectrogramRect();
  moveCursorTo(timeAtX(std::clamp(x, r.left(), r.right() - 0.5)));
}

void TimelineView::moveCursorTo(double seconds) {
  const double t = std::clamp(seconds, d_->v0, d_->v1);
  if (t == d_->cursor) return;
  d_->cursor = t;
  update();
  emit cursorMoved(t);
}

void TimelineView::zoomAround(double seconds, double factor) {
  const TrialTimeline& tl = d_->timeline;
  const double full = tl.t1 - tl.t0;
  if (!(full > 0)) return;
  const double span = d_->v1 - d_->v0;
  const double newSpan = std::clamp(span * factor, d_->minSpan(), full);
  // The time `seconds` keeps its place on the axis.
  const double frac = std::clamp((seconds - d_->v0) / span, 0.0, 1.0);
  const double a = std::clamp(seconds - frac * newSpan, tl.t0, std::max(tl.t0, tl.t1 - newSpan));
  if (a == d_->v0 && a + newSpan == d_->v1) return;
  d_->v0 = a;
  d_->v1 = a + newSpan;
  invalidate();
  emit viewRangeChanged(d_->v0, d_->v1);
}

TimelineView::Grab TimelineView::grabAt(const QPointF& at) const {
  Grab g;
  if (!d_->has) return g;
  const TrialTimeline& tl = d_->timeline;
  const TimelineTrial* current = nullptr;
  for (const auto& t : tl.trials)
    if (t.trial == tl.trial) current = &t;
  if (!current) return g;
  const Layout l = layoutFor(size());
  constexpr double reach = 4;  // pixels either side of a mark's drawn column
  auto distance = [&](double t) { return std::abs(std::floor(xAtTime(t)) - at.x()); };
  // Touches are marked in the tactile lane; the onset across the audio lane, spectrogram and
  // counts.
  if (at.y() >= l.tactileLane.top() - reach && at.y() <= l.tactileLane.bottom() + reach / 2) {
    double best = reach + 1;
    for (const auto& touch : current->touches)
      if (touch.touched && std::isfinite(touch.time) && distance(touch.time) < best) {
        best = distance(touch.time);
        g.kind = Internals::GrabKind::Touch;
        g.array = touch.array;
      }
    if (g.kind != Internals::GrabKind::None) return g;
  }
  if (current->actuated && std::isfinite(current->actuationTime) && at.y() >= l.audioLane.top() - 1 &&
      at.y() <= l.count.bottom() && distance(current->actuationTime) <= reach)
    g.kind = Internals::GrabKind::Actuation;
  return g;
}

void TimelineView::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton || !d_->has) return QWidget::mousePressEvent(event);
  // Only presses on the plots (lanes, spectrogram, counts and the time axis) move the cursor.
  const Layout l = layoutFor(size());
  const QRectF plots(l.spec.left() - 4, l.tactileLane.top() - 8, l.spec.width() + 8,
                     l.bottomRowTop - l.tactileLane.top() + 8);
  if (!plots.contains(event->localPos())) return QWidget::mousePressEvent(event);
  event->accept();
  // A press on the chosen trial's onset or a touch mark grabs it; the cursor stays.
  const Grab g = grabAt(event->localPos());
  if (g.kind != Internals::GrabKind::None) {
    d_->grab = g.kind;
    d_->grabArray = g.array;
    d_->pressX = d_->grabX = event->localPos().x();
    d_->grabMoved = false;
    QWidget::setCursor(Qt::SplitHCursor);
    return;
  }
  d_->dragging = true;
  // The pixel's centre: the cursor is then drawn in the clicked column.
  moveCursorToX(event->localPos().x() + 0.5);
}

void TimelineView::mouseMoveEvent(QMouseEvent* event) {
  if (d_->grab != Internals::GrabKind::None) {
    d_->grabX = event->localPos().x();
    if (std::abs(d_->grabX - d_->pressX) >= 2) d_->grabMoved = true;
    update();
    event->accept();
    return;
  }
  if (!d_->dragging) return QWidget::mouseMoveEvent(event);
  moveCursorToX(event->localPos().x() + 0.5);
  event->accept();
}

void TimelineView::mouseReleaseEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && d_->grab != Internals::GrabKind::None) {
    const auto kind = d_->grab;
    const int array = d_->grabArray;
    const double x = event->localPos().x();
    const bool moved = d_->grabMoved || std::abs(x - d_->pressX) >= 2;
    d_->grab = Internals::GrabKind::None;
    d_->grabMoved = false;
    QWidget::setCursor(Qt::CrossCursor);
    update();
    event->accept();
    if (!moved) {  // a click on a mark: the cursor goes there, nothing is edited
      moveCursorToX(x + 0.5);
      return;
    }
    // The pixel's centre, as for the cursor, inside the view.
    const QRectF r = spectrogramRect();
    const double seconds = timeAtX(std::clamp(x + 0.5, r.left(), r.right() - 0.5));
    if (kind == Internals::GrabKind::Actuation)
      emit actuationDragged(seconds);
    else
      emit touchDragged(array, seconds);
    return;
  }
  if (event->button() == Qt::LeftButton) d_->dragging = false;
  QWidget::mouseReleaseEvent(event);
}

void TimelineView::mouseDoubleClickEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) {
    resetView();
    event->accept();
    return;
  }
  QWidget::mouseDoubleClickEvent(event);
}

void TimelineView::wheelEvent(QWheelEvent* event) {
  if (!d_->has) return QWidget::wheelEvent(event);
  const QPoint delta = event->angleDelta();
  const double span = d_->v1 - d_->v0;
  const bool pan =
      (event->modifiers() & Qt::ShiftModifier) || std::abs(delta.x()) > std::abs(delta.y());
  if (pan) {
    const int steps = delta.x() != 0 ? delta.x() : delta.y();
    const double shift = -steps / 120.0 * 0.1 * span;
    setViewRange(d_->v0 + shift, d_->v1 + shift);
  } else if (delta.y() != 0) {
    zoomAround(timeAtX(event->position().x()), std::pow(0.8, delta.y() / 120.0));
  }
  event->accept();
}

void TimelineView::keyPressEvent(QKeyEvent* event) {
  if (!d_->has) return QWidget::keyPressEvent(event);
  const auto& S = d_->timeline.spectrogram;
  const double frame = S.framesPerColumn && S.columnSeconds > 0
                           ? S.columnSeconds / double(S.framesPerColumn)
                           : (d_->v1 - d_->v0) / 1000;
  const double step = (event->modifiers() & Qt::ShiftModifier ? 10 : 1) * frame;
  switch (event->key()) {
    case Qt::Key_Left:
      moveCursorTo(d_->cursor - step);
      break;
    case Qt::Key_Right:
      moveCursorTo(d_->cursor + step);
      break;
    case Qt::Key_Plus:
    case Qt::Key_Equal:
      zoomAround(d_->cursor, 0.8);
      break;
    case Qt::Key_Minus:
      zoomAround(d_->cursor, 1.25);
      break;
    case Qt::Key_0:
      resetView();
      break;
    default:
      return QWidget::keyPressEvent(event);
  }
  event->accept();
}

void TimelineView::changeEvent(QEvent* event) {
  if (event->type() == QEvent::PaletteChange || event->type() == QEvent::FontChange ||
      event->type() == QEvent::StyleChange)
    invalidate();
  QWidget::changeEvent(event);
}

}  // namespace actuate
