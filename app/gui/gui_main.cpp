// actuate: the workbench. `actuate [SESSION]`, `actuate --demo`.
#include <QApplication>
#include <QCommandLineParser>
#include <QDockWidget>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <QDir>
#include <QFileInfo>
#include <QProcess>
#include <QStandardPaths>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/DemoSession.h"

#include "actuate/Version.h"
#include "app/gui/Application.h"
#include "app/gui/Document.h"
#include "app/gui/MainWindow.h"

namespace {

bool haveDisplay() {
  for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"})
    if (const char* s = std::getenv(v); s && *s) return true;
  return false;
}

// `actuate --demo` without a display: the same pipeline, headless, writing its results and a
// snapshot (through Xvfb when it is installed), with actuate-cli from beside this executable.
int headlessDemo(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  QCoreApplication::setApplicationName("actuate");
  QCoreApplication::setOrganizationName("Actuate");
  const QString cache = QStandardPaths::writableLocation(QStandardPaths::CacheLocation);
  const QString out = QDir::current().absoluteFilePath("actuate-demo");
  std::fprintf(stderr, "actuate: no display: running the demo headless into %s\n",
               out.toLocal8Bit().constData());
  try {
    const auto session = actuate::ensureDemoSession((cache + "/demo-drill").toStdString());
    QString cli = QCoreApplication::applicationDirPath() + "/actuate-cli";
    if (!QFileInfo(cli).isExecutable()) cli = QStandardPaths::findExecutable("actuate-cli");
    if (cli.isEmpty()) {
      std::fprintf(stderr, "actuate: actuate-cli is not installed beside actuate\n");
      return 1;
    }
    QStringList args = {"process", QString::fromStdString(session.string()), "--out", out + "/result"};
    QString program = cli;
    const QString xvfb = QStandardPaths::findExecutable("xvfb-run");
    if (!xvfb.isEmpty()) {
      args << "--snapshot" << out + "/snapshot.png";
      args.prepend(cli);
      args = QStringList{"-a", "-s", "-screen 0 1280x1024x24"} + args;
      program = xvfb;
    } else {
      std::fprintf(stderr, "actuate: xvfb-run is not installed: no snapshot (apt install xvfb)\n");
    }
    const int code = QProcess::execute(program, args);
    if (code == 0)
      std::fprintf(stderr, "actuate: results in %s/result%s\n", out.toLocal8Bit().constData(),
                   xvfb.isEmpty() ? "" : (", snapshot " + out + "/snapshot.png").toLocal8Bit().constData());
    return code == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "actuate: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool textOnly = false;  // --help and --version need no display
  for (int i = 1; i < argc; ++i)
    textOnly = textOnly || std::string(argv[i]) == "--help" || std::string(argv[i]) == "--version";
  if (!haveDisplay() && !textOnly) {
    for (int i = 1; i < argc; ++i)
      if (std::string(argv[i]) == "--demo") return headlessDemo(argc, argv);
    std::fprintf(stderr,
                 "actuate: no display ($DISPLAY is not set): the workbench needs one. Without "
                 "one, `actuate --demo` runs the demo headless, and actuate-cli does the rest "
                 "(process, render under xvfb-run).\n");
    return 1;
  }
  if (!haveDisplay()) setenv("QT_QPA_PLATFORM", "offscreen", 1);  // --help, --version
  // VTK needs its OpenGL format before the QApplication exists.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  actuate::Application app(argc, argv);
  QApplication::setApplicationName("actuate");
  QApplication::setOrganizationName("Actuate");
  QApplication::setApplicationVersion(actuate::kVersion);

  QCommandLineParser parser;
  parser.setApplicationDescription("Actuate: find where pressing a tool actuates it");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("path", "A recorded session folder, or a project (.actuate.json), to open");
  QCommandLineOption demo("demo", "Open the built-in demo (a simulated drill session)");
  QCommandLineOption quitAfter("quit-after-load",
                               "Quit once the session has loaded (exit code 1 if it failed)");
  QCommandLineOption screenshot(
      "screenshot", "Once the session is loaded and processed, save the window as PNG and quit",
      "file");
  QCommandLineOption model("model", "Open the session with this model (mesh or cloud) instead of "
                           "its manifest's, or for a session without one", "file");
  QCommandLineOption size("size", "Window size for --screenshot (WIDTHxHEIGHT)", "size", "1600x1000");
  QCommandLineOption raise("raise", "Bring a dock to the front of its tab group (its title, e.g. "
                           "Registration): for screenshots of a dock that shares its place", "dock");
  parser.addOption(demo);
  parser.addOption(raise);
  parser.addOption(quitAfter);
  parser.addOption(screenshot);
  parser.addOption(size);
  parser.addOption(model);
  parser.process(app);

  actuate::MainWindow window;
  if (parser.isSet(screenshot)) {
    const QStringList wh = parser.value(size).split('x');
    if (wh.size() == 2) window.resize(wh[0].toInt(), wh[1].toInt());
  }
  window.show();
  if (parser.isSet(raise)) {
    QDockWidget* found = nullptr;
    for (QDockWidget* d : window.findChildren<QDockWidget*>())
      if (d->windowTitle().compare(parser.value(raise), Qt::CaseInsensitive) == 0) found = d;
    if (!found) {
      QStringList titles;
      for (QDockWidget* d : window.findChildren<QDockWidget*>()) titles << d->windowTitle();
      std::fprintf(stderr, "actuate: --raise: no dock '%s' (docks: %s)\n",
                   parser.value(raise).toLocal8Bit().constData(),
                   titles.join(", ").toLocal8Bit().constData());
      return 2;
    }
    found->raise();
  }
  if (parser.isSet(screenshot)) {
    window.setInteractive(false);
    const QString file = parser.value(screenshot);
    // Processed: detection, registration and density have all run (the document is idle).
    QObject::connect(&window, &actuate::MainWindow::sessionLoaded, &app, [&window, file] {
      auto* poll = new QTimer(&window);
      QObject::connect(poll, &QTimer::timeout, &window, [&window, poll, file] {
        // A session without a model has no density to wait for: its detection is the result.
        const actuate::Document* doc = window.document();
        if (doc->busy() || window.isLoading() || !doc->detection()) return;
        if (doc->hasModel() && !doc->density()) return;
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
  // After a crash: the unsaved project kept by the autosave, offered back (a plain start only).
  if (!parser.isSet(demo) && args.isEmpty() && !parser.isSet(quitAfter) && !parser.isSet(screenshot))
    QTimer::singleShot(0, &window, [&window] { window.offerRecovery(); });
  if (parser.isSet(demo))
    QTimer::singleShot(0, &window, &actuate::MainWindow::openDemo);
  else if (!args.isEmpty())
    QTimer::singleShot(0, &window, [&window, s = args.first(), m = parser.value(model)] { window.openPath(s, m); });
  return app.exec();
}
