// The two QPainter views on Qt's offscreen platform (no X needed): what a cursor move costs the
// tactile heatmap (tactileFrameAt + setFrame + repaint at 900x300) and the timeline (a repaint
// from its cache), the whole-session timeline's full paint, and the timeline's figures on a long
// session: buildTrialTimeline for the whole session and one trial, setTimeline, a full paint
// whole and zoomed to 60 s. The timings tests/widgets used to assert, as figures.
//
//   build/bench/bench_widgets                          the 6-trial drill the widget tests use
//   ACTUATE_BENCH_TRIALS=450 build/bench/bench_widgets --benchmark_filter=Long   ~50 minutes
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QImage>
#include <QTest>
#include <cstdlib>
#include <map>
#include <memory>
#include <utility>

#include "model/EventDetector.h"
#include "model/TrialTimeline.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

using namespace actuate;

namespace {

struct Drill {
  Session session;
  DetectionParams params;
  std::unique_ptr<EventDetector> detector;
  DetectionResult result;
};

const Drill& drill(int trials, std::uint64_t seed) {
  static std::map<std::pair<int, std::uint64_t>, std::unique_ptr<Drill>> cache;
  auto& d = cache[{trials, seed}];
  if (!d) {
    d = std::make_unique<Drill>();
    SimulatorParams sim;
    sim.trials = trials;
    sim.seed = seed;
    d->session = simulateSession(builtinToolModel("drill"), sim);
    d->detector = std::make_unique<EventDetector>(d->session);
    d->result = d->detector->detect(d->params);
  }
  return *d;
}

// The widget tests' session (tests/widgets/SimulatedDrill.h): 6 trials, seed 6, trial 3 shown.
const Drill& small() { return drill(6, 6); }
constexpr std::size_t kShownTrial = 3;

int longTrials() {
  const char* env = std::getenv("ACTUATE_BENCH_TRIALS");
  return env ? std::atoi(env) : 450;
}

void BM_HeatmapCursorMove(benchmark::State& state) {
  const Drill& d = small();
  const Trial& t = d.session.trials[kShownTrial];
  TactileHeatmapView view;
  view.resize(900, 300);
  view.show();
  if (!QTest::qWaitForWindowExposed(&view)) state.SkipWithError("the heatmap was never exposed");
  int i = 0;
  for (auto _ : state) {
    const double time = t.localizeStart + (t.actuateEnd - t.localizeStart) * (i++ % 100) / 100;
    view.setFrame(tactileFrameAt(d.session, d.result, kShownTrial, time));
    view.repaint();
  }
}
BENCHMARK(BM_HeatmapCursorMove)->Unit(benchmark::kMillisecond)->UseRealTime();

TrialTimeline wholeTimeline(const Drill& d) {
  return buildTrialTimeline(d.session, *d.detector, d.params, d.result, kShownTrial, true);
}

void BM_TimelineWholeSessionFullPaint(benchmark::State& state) {
  const Drill& d = small();
  TimelineView view;
  view.resize(1200, 400);
  view.setTimeline(wholeTimeline(d));
  for (auto _ : state) benchmark::DoNotOptimize(view.renderToImage(QSize(1200, 400)));
}
BENCHMARK(BM_TimelineWholeSessionFullPaint)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TimelineCursorMove(benchmark::State& state) {
  const Drill& d = small();
  TimelineView view;
  view.resize(1200, 400);
  view.setTimeline(wholeTimeline(d));
  view.show();
  if (!QTest::qWaitForWindowExposed(&view)) state.SkipWithError("the timeline was never exposed");
  view.repaint();  // fills the cache
  int i = 0;
  for (auto _ : state) {
    view.setCursorTime(view.timeline().t0 + (i++ % 50) * 0.5);
    view.repaint();
  }
}
BENCHMARK(BM_TimelineCursorMove)->Unit(benchmark::kMillisecond)->UseRealTime();

// The long session (simulated and detected once, on the first of these to run).
void BM_LongBuildWholeTimeline(benchmark::State& state) {
  const Drill& d = drill(longTrials(), 1);
  for (auto _ : state)
    benchmark::DoNotOptimize(buildTrialTimeline(d.session, *d.detector, d.params, d.result, 0, true));
  state.counters["trials"] = static_cast<double>(d.session.trials.size());
  state.counters["audio_s"] = d.session.duration();
}
BENCHMARK(BM_LongBuildWholeTimeline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LongBuildTrialTimeline(benchmark::State& state) {
  const Drill& d = drill(longTrials(), 1);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        buildTrialTimeline(d.session, *d.detector, d.params, d.result, i++ % d.session.trials.size()));
}
BENCHMARK(BM_LongBuildTrialTimeline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LongSetTimeline(benchmark::State& state) {
  const Drill& d = drill(longTrials(), 1);
  const TrialTimeline whole = buildTrialTimeline(d.session, *d.detector, d.params, d.result, 0, true);
  TimelineView view;
  view.resize(1200, 400);
  for (auto _ : state) view.setTimeline(whole);
}
BENCHMARK(BM_LongSetTimeline)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg 0: the whole session; 1: zoomed to 60 s.
void BM_LongPaint(benchmark::State& state) {
  const Drill& d = drill(longTrials(), 1);
  TimelineView view;
  view.resize(1200, 400);
  view.setTimeline(buildTrialTimeline(d.session, *d.detector, d.params, d.result, 0, true));
  if (state.range(0) == 1) view.setViewRange(600, 660);
  for (auto _ : state) benchmark::DoNotOptimize(view.renderToImage(QSize(1200, 400)));
}
BENCHMARK(BM_LongPaint)->Arg(0)->Arg(1)->ArgNames({"zoomed"})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
