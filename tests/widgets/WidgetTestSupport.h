#pragma once
// Qt for widget tests: one QApplication per process on the offscreen platform (no X needed),
// created on first use so that GoogleTest's own main() can run the suite.
#include <QApplication>
#include <QColor>
#include <QImage>
#include <QString>
#include <QWidget>
#include <cstdlib>
#include <string>

namespace actuate::testing {

inline void ensureApplication() {
  if (QApplication::instance()) return;
  qputenv("QT_QPA_PLATFORM", "offscreen");
  static int argc = 1;
  static char name[] = "test_widget_views";
  static char* argv[] = {name, nullptr};
  // Never destroyed: widgets in static test data may outlive main().
  new QApplication(argc, argv);
}

inline QImage grabImage(QWidget& w) {
  return w.grab().toImage().convertToFormat(QImage::Format_RGB32);
}

inline QColor pixelAt(const QImage& img, double x, double y) {
  return QColor(img.pixel(static_cast<int>(x), static_cast<int>(y)));
}

inline std::string describe(const QColor& c) {
  return "rgb(" + std::to_string(c.red()) + "," + std::to_string(c.green()) + "," +
         std::to_string(c.blue()) + ")";
}

// Where screenshots go: $ACTUATE_WIDGET_SCREENSHOTS if set, else the test's work folder.
inline QString screenshotPath(const char* name) {
  const char* dir = std::getenv("ACTUATE_WIDGET_SCREENSHOTS");
  return QString::fromUtf8(dir && *dir ? dir : ACTUATE_TEST_WORK_DIR) + "/" + name;
}

}  // namespace actuate::testing
