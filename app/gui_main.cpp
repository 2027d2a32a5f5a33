// actuate: the workbench. `actuate [SESSION]`, `actuate --demo`.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>

#include "actuate/Version.h"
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
  parser.addOption(demo);
  parser.addOption(quitAfter);
  parser.process(app);

  actuate::MainWindow window;
  window.show();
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
