#pragma once
// What the workbench tests share: a work folder per process, a simulated drill session, waiting
// on the event loop, and opening a session until its pipeline has run.
#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTableView>
#include <filesystem>
#include <functional>
#include <string>
#include <unistd.h>

#include "app/DemoSession.h"
#include "app/gui/Document.h"
#include "app/gui/MainWindow.h"

namespace actuate {

namespace fs = std::filesystem;

inline fs::path workDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(ACTUATE_TEST_WORK_DIR) / ("gui-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// A simulated drill session of `trials` trials (seed 4) in workDir()/name; the caller keeps it
// (a function-local static) so that it is simulated once per process.
inline fs::path simulateDrill(int trials, const std::string& name) {
  SimulatorParams p;
  p.trials = trials;
  p.seed = 4;
  const fs::path f = workDir() / name;
  writeSimulatedSession(makeDrill(), p, f);
  return f;
}

// A 24-trial drill session, simulated once per process.
inline const fs::path& sessionFolder() {
  static const fs::path folder = simulateDrill(24, "drill");
  return folder;
}

// The default wait only catches a hang: it is generous because under the sanitizers, with the
// other core running tests, one project load has taken over a minute (a 60 s wait failed in CI).
inline bool waitFor(const std::function<bool()>& done, int ms = 180000) {
  QElapsedTimer t;
  t.start();
  while (!done()) {
    if (t.elapsed() > ms) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  }
  return true;
}

// Opens the session and waits until detection, registration and density have run.
inline void openAndWait(MainWindow& w, const fs::path& folder) {
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  w.openSession(QString::fromStdString(folder.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; })) << "session did not load";
  ASSERT_TRUE(waitFor([&] { return !w.document()->busy() && w.document()->density(); }))
      << "pipeline did not finish";
}

inline int tableCount(MainWindow& w, int column, const QString& value) {
  const auto* model = w.trialTable()->model();
  int n = 0;
  for (int r = 0; r < model->rowCount(); ++r)
    n += model->index(r, column).data().toString() == value ? 1 : 0;
  return n;
}


}  // namespace actuate
