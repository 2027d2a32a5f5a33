// actuate: the workbench. `actuate [SESSION]`, `actuate --demo`.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>

#include "actuate/Version.h"
#include "app/Document.h"
#include "app/MainWindow.h"

int main(int argc, char** argv) {
  // VTK needs its OpenGL format before the QApplication exists.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("actuate");
  QApplication::setOrganizationName("Actuate");
  QApplication::setApplicationVersion(actuate::kVersion);

  QCommandLineParser parser;
  parser.setApplicationDescription("Actuate: find where pressing a tool actuates it");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("session", "Recorded session folder to open");
  QCommandLineOption demo("demo", "Open the built-in demo (a simulated drill session)");
  QCommandLineOption quitAfter("quit-after-load",
                               "Quit once the session has loaded (exit code 1 if it failed)");
  QCommandLineOption screenshot(
      "screenshot", "Once the session is loaded and processed, save the window as PNG and quit",
      "file");
  QCommandLineOption size("size", "Window size for --screenshot (WIDTHxHEIGHT)", "size", "1600x1000");
  parser.addOption(demo);
  parser.addOption(quitAfter);
  parser.addOption(screenshot);
  parser.addOption(size);
  parser.process(app);

  actuate::MainWindow window;
  if (parser.isSet(screenshot)) {
    const QStringList wh = parser.value(size).split('x');
    if (wh.size() == 2) window.resize(wh[0].toInt(), wh[1].toInt());
  }
  window.show();
  if (parser.isSet(screenshot)) {
    window.setInteractive(false);
    const QString file = parser.value(screenshot);
    // Processed: detection, registration and density have all run (the document is idle).
    QObject::connect(&window, &actuate::MainWindow::sessionLoaded, &app, [&window, file] {
      auto* poll = new QTimer(&window);
      QObject::connect(poll, &QTimer::timeout, &window, [&window, poll, file] {
        if (window.document()->busy() || !window.document()->density()) return;
        poll->stop();
        QTimer::singleShot(400, &window, [&window, file] {
          const bool ok = window.grab().save(file);
          if (!ok) std::fprintf(stderr, "actuate: cannot write %s\n", file.toLocal8Bit().constData());
          qApp->exit(ok ? 0 : 1);
        });
      });
      poll->start(100);
    });
    QObject::connect(&window, &actuate::MainWindow::loadFailed, &app, [](const QString& m) {
      std::fprintf(stderr, "actuate: %s\n", m.toLocal8Bit().constData());
      qApp->exit(1);
    });
  }
  if (parser.isSet(quitAfter)) {
    window.setInteractive(false);
    QObject::connect(&window, &actuate::MainWindow::sessionLoaded, &app,
                     [] { QTimer::singleShot(500, qApp, [] { qApp->exit(0); }); });
    QObject::connect(&window, &actuate::MainWindow::loadFailed, &app, [](const QString& m) {
      std::fprintf(stderr, "actuate: %s\n", m.toLocal8Bit().constData());
      qApp->exit(1);
    });
  }
  const QStringList args = parser.positionalArguments();
  if (parser.isSet(demo))
    QTimer::singleShot(0, &window, &actuate::MainWindow::openDemo);
  else if (!args.isEmpty())
    QTimer::singleShot(0, &window, [&window, s = args.first()] { window.openSession(s); });
  return app.exec();
}
