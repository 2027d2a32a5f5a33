// Peak memory of detection and of `actuate-cli process` on a one-hour session (issue 18), against
// the data the loaded session holds (bench_session_load's data_MB). Each row runs in a child
// process, so its peak RSS (wait4's ru_maxrss) is that run's alone:
//  - BM_DetectionPeakRss/whole:0/sorted:1: read the session, detect with the defaults; the
//    detector computes only the frames it reads (EventDetector's default) and keeps its sorted
//    rows (the workbench's detector).
//  - BM_DetectionPeakRss/whole:0/sorted:0: the same keeping each row's k-th deviation only
//    (actuate-cli's detector, EventDetectorOptions::keepSortedRows = false).
//  - BM_DetectionPeakRss/whole:1/sorted:1: every frame computed and kept (as before issue 18).
//  - BM_ProcessPeakRss: `actuate-cli process SESSION --model drill.ply --seed-transform identity`
//    (detection, registration, density, every file written).
// Counters: peak_rss_MB, data_MB, rss_over_data, spectrogram_MB (the detector's computed frames).
// The session is bench_session_load's (written once under build/bench/work/).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "LongSession.h"
#include "io/ModelIO.h"
#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "model/EventDetector.h"
#include "sim/ToolModel.h"

namespace fs = std::filesystem;
using namespace actuate;

using actuate::bench::hoursFromEnv;
using actuate::bench::sessionBytes;

namespace {

// Runs fn in a child; returns its peak RSS in MB (10^6 bytes) and what it wrote to the pipe.
template <typename Fn>
std::pair<double, std::vector<double>> inChild(Fn fn) {
  int fd[2];
  if (pipe(fd) != 0) std::exit(1);
  const pid_t child = fork();
  if (child == 0) {
    close(fd[0]);
    const std::vector<double> out = fn();
    if (write(fd[1], out.data(), out.size() * sizeof(double)) < 0) _exit(2);
    _exit(0);
  }
  close(fd[1]);
  std::vector<double> got(8, 0.0);
  const ssize_t n = read(fd[0], got.data(), got.size() * sizeof(double));
  close(fd[0]);
  got.resize(n > 0 ? static_cast<std::size_t>(n) / sizeof(double) : 0);
  int status = 0;
  rusage u{};
  wait4(child, &status, 0, &u);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "the measured child failed\n";
    std::exit(1);
  }
  return {u.ru_maxrss * 1024.0 / 1e6, got};  // Linux reports KiB
}

fs::path ensureSession(double hours) {
  const fs::path dir = fs::path(ACTUATE_BENCH_WORK_DIR) / ("session_" + std::to_string(hours) + "h");
  if (fs::exists(dir / "session.json")) return dir;
  std::cerr << "generating a " << hours << " h session in " << dir << " (once) ...\n";
  inChild([&] {
    writeSession(bench::makeLongSession(hours * 3600.0), dir);
    return std::vector<double>{};
  });
  return dir;
}

void BM_DetectionPeakRss(benchmark::State& state) {
  const fs::path dir = ensureSession(hoursFromEnv());
  EventDetectorOptions options;
  options.wholeSpectrogram = state.range(0) != 0;
  options.keepSortedRows = state.range(1) != 0;
  std::pair<double, std::vector<double>> r;
  for (auto _ : state) {
    r = inChild([&] {
      const Session s = readSession(dir);
      EventDetector detector(s, options);
      const DetectionResult result = detector.detect(DetectionParams{});
      const Spectrogram& S = detector.spectrogram();
      return std::vector<double>{double(sessionBytes(s)),
                                 double(S.computedFrames()) * S.bins * sizeof(float),
                                 double(result.clouds.positive.size())};
    });
  }
  const double dataMB = r.second.at(0) / 1e6;
  state.counters["data_MB"] = dataMB;
  state.counters["peak_rss_MB"] = r.first;
  state.counters["rss_over_data"] = r.first / dataMB;
  state.counters["spectrogram_MB"] = r.second.at(1) / 1e6;
  state.counters["A_plus"] = r.second.at(2);
}
BENCHMARK(BM_DetectionPeakRss)
    ->Args({0, 1})->Args({0, 0})->Args({1, 1})
    ->ArgNames({"whole", "sorted"})->Unit(benchmark::kSecond)->Iterations(1);

void BM_ProcessPeakRss(benchmark::State& state) {
  const fs::path dir = ensureSession(hoursFromEnv());
  const fs::path work = fs::path(ACTUATE_BENCH_WORK_DIR);
  const fs::path model = work / "drill.ply";
  if (!fs::exists(model)) writeMesh(builtinToolModel("drill").mesh, model);
  // The long session's clouds are not a drill's: SAC-IA finds no hypothesis there, so the
  // registration starts from a given seed (ICP only). Registration's memory is the clouds'.
  const fs::path seed = work / "identity.json";
  if (!fs::exists(seed)) {
    std::FILE* f = std::fopen(seed.c_str(), "w");
    std::fputs("{\"matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}\n", f);
    std::fclose(f);
  }
  const double dataMB = inChild([&] { return std::vector<double>{sessionBytes(readSession(dir)) / 1e6}; }).second.at(0);
  std::pair<double, std::vector<double>> r;
  for (auto _ : state) {
    r = inChild([&] {
      const std::string out = (work / "process-out").string();
      execl(ACTUATE_CLI, ACTUATE_CLI, "process", dir.c_str(), "--model", model.c_str(),
            "--seed-transform", seed.c_str(), "--out",
            out.c_str(), "--quiet", static_cast<char*>(nullptr));
      _exit(3);  // exec failed
      return std::vector<double>{};
    });
  }
  state.counters["data_MB"] = dataMB;
  state.counters["peak_rss_MB"] = r.first;
  state.counters["rss_over_data"] = r.first / dataMB;
}
BENCHMARK(BM_ProcessPeakRss)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
