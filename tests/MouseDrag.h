#pragma once
// A left-button drag on a widget from x0 to x1 at height y, as a user's mouse makes it: a press,
// moves every `step` pixels (QTest::mouseMove sends no button state, so the moves are sent by
// hand), the last move onto x1, a release. Shared by the widget and workbench tests.
#include <QApplication>
#include <QMouseEvent>
#include <QPoint>
#include <QTest>
#include <QWidget>

namespace actuate::testing {

inline void mouseDrag(QWidget* w, int x0, int x1, int y, int step = 8) {
  QTest::mousePress(w, Qt::LeftButton, Qt::NoModifier, QPoint(x0, y));
  const int s = x1 > x0 ? step : -step;
  for (int x = x0 + s; s > 0 ? x < x1 : x > x1; x += s) {
    QMouseEvent move(QEvent::MouseMove, QPointF(x, y), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(w, &move);
  }
  QMouseEvent last(QEvent::MouseMove, QPointF(x1, y), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(w, &last);
  QTest::mouseRelease(w, Qt::LeftButton, Qt::NoModifier, QPoint(x1, y));
}

}  // namespace actuate::testing
