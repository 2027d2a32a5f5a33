// How fluid the workbench stays on a long session: the time each interaction takes to show its
// result, and the longest the GUI thread was blocked meanwhile (a 2 ms timer's largest gap).
// Needs X: xvfb-run -a -s "-screen 0 1920x1200x24" build/bench/bench_workbench [TRIALS]
// The session (default 450 trials, about 51 minutes) is simulated once under build/bench/work.
#include <QApplication>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "app/DemoSession.h"
#include "app/gui/Document.h"
#include "app/gui/MainWindow.h"
#include "widgets/ParametersPanel.h"

using namespace actuate;
namespace fs = std::filesystem;

namespace {

// Runs `act`, then spins the event loop until `done`; returns {elapsed ms, largest gap ms}.
std::pair<double, double> measure(const std::function<void()>& act, const std::function<bool()>& done) {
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
  worst = std::max(worst, gap.nsecsElapsed() / 1e6);
  return {clock.nsecsElapsed() / 1e6, worst};
}

}  // namespace

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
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
  w.show();
  Document* doc = w.document();
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  auto idle = [&] { return !doc->busy() && doc->density(); };

  auto [load, loadGap] = measure([&] { w.openSession(QString::fromStdString(folder.string())); },
                                 [&] { return loaded.count() > 0; });
  auto [pipeline, pipelineGap] = measure([] {}, idle);
  const double minutes = doc->session()->duration() / 60.0;
  std::printf("session: %d trials, %.1f min of recording, %zu model points\n", trials, minutes,
              doc->modelCloud().size());
  std::printf("%-44s %10s %14s\n", "interaction", "result ms", "max block ms");
  std::printf("%-44s %10.0f %14.1f\n", "open (read the files, background)", load, loadGap);
  std::printf("%-44s %10.0f %14.1f\n", "first detection + registration + density", pipeline, pipelineGap);

  auto* sigma = qobject_cast<QDoubleSpinBox*>(w.parameters()->editor("Audio sigma"));
  auto* d = qobject_cast<QDoubleSpinBox*>(w.parameters()->editor("Radius d m"));
  int detections = doc->counters().detections;
  auto r1 = measure([&] { sigma->setValue(3.0); },
                    [&] { return doc->counters().detections > detections && idle(); });
  std::printf("%-44s %10.1f %14.1f\n", "audio sigma 2.5 -> 3.0 (re-detect, table, 3D)", r1.first, r1.second);
  detections = doc->counters().detections;
  // A drag: ten values in a row, as fast as the events come; coalesced to the last.
  auto r2 = measure([&] {
    for (int i = 1; i <= 10; ++i) sigma->setValue(3.0 + 0.1 * i);
  }, [&] { return doc->counters().detections > detections && idle() && doc->params().detection.audio.sigma == 4.0; });
  std::printf("%-44s %10.1f %14.1f  (%d detections ran)\n", "sigma drag over 10 values", r2.first, r2.second,
              doc->counters().detections - detections);
  int densities = doc->counters().densities;
  auto r3 = measure([&] { d->setValue(0.05); },
                    [&] { return doc->counters().densities > densities && idle(); });
  std::printf("%-44s %10.1f %14.1f\n", "d 6 cm -> 5 cm (density only)", r3.first, r3.second);
  int timelines = doc->counters().timelines;
  auto r4 = measure([&] { w.selectTrial(trials / 2); },
                    [&] { return doc->counters().timelines > timelines && !doc->busy(); });
  std::printf("%-44s %10.1f %14.1f\n", "select a trial (3D highlight, timeline)", r4.first, r4.second);
  timelines = doc->counters().timelines;
  auto r5 = measure([&] { doc->requestTimeline(static_cast<std::size_t>(trials / 2), true); },
                    [&] { return doc->counters().timelines > timelines && !doc->busy(); });
  std::printf("%-44s %10.1f %14.1f\n", "whole-session timeline", r5.first, r5.second);
  return 0;
}
