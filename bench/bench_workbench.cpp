// How fluid the workbench stays on a long session: the time each interaction takes to show its
// result, and the longest the GUI thread was blocked meanwhile (a 2 ms timer's largest gap).
// Needs X: xvfb-run -a -s "-screen 0 1920x1200x24" build/bench/bench_workbench [TRIALS]
// The session (default 450 trials, about 51 minutes) is simulated once under build/bench/work.
// A block counts until the interaction's last repaint: each measurement goes on handling events
// for a moment after the result is there (its repaints), timing the gaps only.
// ACTUATE_BENCH_BLOCKS=MS: also writes to stderr each GUI-thread event that took more than MS
// milliseconds to handle (the interaction, the event type, the receiver's class and name): where
// the blocks are.
#include <QApplication>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "app/DemoSession.h"
#include "app/gui/Document.h"
#include "app/gui/MainWindow.h"
#include "widgets/ModelView.h"
#include "widgets/ParametersPanel.h"

using namespace actuate;
namespace fs = std::filesystem;

namespace {

// Times every event the GUI thread handles (outermost dispatch only) and reports those over a
// threshold: what blocked, during which interaction.
class TimingApplication : public QApplication {
 public:
  TimingApplication(int& argc, char** argv) : QApplication(argc, argv) {
    if (const char* ms = std::getenv("ACTUATE_BENCH_BLOCKS")) threshold_ = std::atof(ms);
  }
  bool notify(QObject* receiver, QEvent* event) override {
    if (threshold_ <= 0 || depth_ > 0) return QApplication::notify(receiver, event);
    ++depth_;
    QElapsedTimer t;
    t.start();
    const int type = event->type();  // the event is gone after delivery
    const char* cls = receiver->metaObject()->className();
    const QString name = receiver->objectName();
    const bool r = QApplication::notify(receiver, event);
    --depth_;
    const double ms = t.nsecsElapsed() / 1e6;
    if (ms > threshold_)
      std::fprintf(stderr, "[block] %7.1f ms  %-34s event %3d -> %s%s%s\n", ms, phase.c_str(), type, cls,
                   name.isEmpty() ? "" : " ", name.toUtf8().constData());
    return r;
  }
  std::string phase = "start";

 private:
  double threshold_ = 0;
  int depth_ = 0;
};

TimingApplication* timing = nullptr;

// Runs `act`, then spins the event loop until `done`; returns {elapsed ms, largest gap ms}.
// After `done` it goes on for `settleMs` (the result's repaints), counting gaps only.
std::pair<double, double> measure(const std::string& phase, const std::function<void()>& act,
                                  const std::function<bool()>& done, int settleMs = 300) {
  timing->phase = phase;
  QElapsedTimer clock, gap;
  double worst = 0;
  QTimer tick;
  tick.setInterval(2);
  QObject::connect(&tick, &QTimer::timeout, [&] {
    worst = std::max(worst, gap.nsecsElapsed() / 1e6);
    gap.restart();
  });
  clock.start();
  gap.start();
  tick.start();
  act();
  while (!done()) QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
  const double result = clock.nsecsElapsed() / 1e6;
  QElapsedTimer settle;
  settle.start();
  while (settle.elapsed() < settleMs) QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
  worst = std::max(worst, gap.nsecsElapsed() / 1e6);
  timing->phase = "between";
  return {result, worst};
}

}  // namespace

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  TimingApplication app(argc, argv);
  timing = &app;
  const int trials = argc > 1 ? std::atoi(argv[1]) : 450;
  const fs::path folder = fs::path(ACTUATE_BENCH_WORK_DIR) / ("workbench-" + std::to_string(trials));
  if (!fs::exists(folder / "session.json")) {
    std::printf("simulating %d trials into %s ...\n", trials, folder.string().c_str());
    SimulatorParams p;
    p.trials = trials;
    p.seed = 7;
    writeSimulatedSession(makeDrill(), p, folder);
  }
  MainWindow w;
  w.setInteractive(false);
  w.resize(1600, 1000);
  Document* doc = w.document();
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  ModelView* view = w.view();
  // The window's first expose (OpenGL contexts, the compositor's shaders) before the session:
  // it belongs to starting the workbench, not to opening a session in it.
  auto [shown, shownGap] = measure("show window", [&] { w.show(); },
                                   [&] { return QTest::qWaitForWindowExposed(&w, 1); });
  // Done: the document has nothing left to run and the 3D view shows its last result.
  auto idle = [&] { return !doc->busy() && doc->density() && !view->building(); };

  auto [load, loadGap] = measure("open", [&] { w.openSession(QString::fromStdString(folder.string())); },
                                 [&] { return loaded.count() > 0 && !view->building(); }, 0);
  auto [pipeline, pipelineGap] = measure("first pipeline", [] {}, idle);
  const double minutes = doc->session()->duration() / 60.0;
  std::printf("session: %d trials, %.1f min of recording, %zu model points\n", trials, minutes,
              doc->modelCloud().size());
  std::printf("%-44s %10s %14s\n", "interaction", "result ms", "max block ms");
  std::printf("%-44s %10.0f %14.1f\n", "show the empty window (first expose)", shown, shownGap);
  std::printf("%-44s %10.0f %14.1f\n", "open (read the files, background)", load, loadGap);
  std::printf("%-44s %10.0f %14.1f\n", "first detection + registration + density", pipeline, pipelineGap);

  auto* sigma = qobject_cast<QDoubleSpinBox*>(w.parameters()->editor("Audio sigma"));
  auto* d = qobject_cast<QDoubleSpinBox*>(w.parameters()->editor("Radius d m"));
  int detections = doc->counters().detections;
  auto r1 = measure("re-detect", [&] { sigma->setValue(3.0); },
                    [&] { return doc->counters().detections > detections && idle(); });
  std::printf("%-44s %10.1f %14.1f\n", "audio sigma 2.5 -> 3.0 (re-detect, table, 3D)", r1.first, r1.second);
  detections = doc->counters().detections;
  // A drag: ten values in a row, as fast as the events come; coalesced to the last.
  auto r2 = measure("sigma drag", [&] {
    for (int i = 1; i <= 10; ++i) sigma->setValue(3.0 + 0.1 * i);
  }, [&] { return doc->counters().detections > detections && idle() && doc->params().detection.audio.sigma == 4.0; });
  std::printf("%-44s %10.1f %14.1f  (%d detections ran)\n", "sigma drag over 10 values", r2.first, r2.second,
              doc->counters().detections - detections);
  int densities = doc->counters().densities;
  auto r3 = measure("d", [&] { d->setValue(0.05); },
                    [&] { return doc->counters().densities > densities && idle(); });
  std::printf("%-44s %10.1f %14.1f\n", "d 6 cm -> 5 cm (density only)", r3.first, r3.second);
  int timelines = doc->counters().timelines;
  auto r4 = measure("select", [&] { w.selectTrial(trials / 2); },
                    [&] { return doc->counters().timelines > timelines && !doc->busy() && !view->building(); });
  std::printf("%-44s %10.1f %14.1f\n", "select a trial (3D highlight, timeline)", r4.first, r4.second);
  timelines = doc->counters().timelines;
  auto r5 = measure("whole timeline", [&] { doc->requestTimeline(static_cast<std::size_t>(trials / 2), true); },
                    [&] { return doc->counters().timelines > timelines && !doc->busy(); });
  std::printf("%-44s %10.1f %14.1f\n", "whole-session timeline", r5.first, r5.second);
  // What one frame of the 3D view costs here (software OpenGL under Xvfb): the floor of any
  // interaction that changes the scene.
  timing->phase = "render";
  std::vector<double> frames;
  for (int i = 0; i < 7; ++i) {
    QElapsedTimer t;
    t.start();
    view->render();
    frames.push_back(t.nsecsElapsed() / 1e6);
  }
  std::sort(frames.begin(), frames.end());
  std::printf("%-44s %10.1f %14s  (view %dx%d, median of 7)\n", "one render of the 3D view", frames[3], "-",
              view->width(), view->height());
  return 0;
}
