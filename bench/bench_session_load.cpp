// Load time and memory of a one-hour recorded session: 44.1 kHz mono audio (PCM16), 100 Hz
// tactile with 96 cells, 100 Hz poses of four arrays, one trial every 7 s.
//
// The session is generated and written by a child process, so this process's peak RSS measures
// the reader alone. Counters: peak_rss_MB (the whole process after loading), data_MB (bytes the
// loaded Session holds), and their ratio.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "LongSession.h"

namespace fs = std::filesystem;
using namespace actuate;
using actuate::bench::makeLongSession;

using actuate::bench::hoursFromEnv;
using actuate::bench::sessionBytes;

namespace {

double peakRssMB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux reports KiB
}

fs::path ensureSession(double hours) {
  const fs::path dir = fs::path(ACTUATE_BENCH_WORK_DIR) / ("session_" + std::to_string(hours) + "h");
  if (fs::exists(dir / "session.json")) return dir;
  std::cerr << "generating a " << hours << " h session in " << dir << " (once) ...\n";
  const pid_t child = fork();
  if (child == 0) {
    writeSession(makeLongSession(hours * 3600.0), dir);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "generating the session failed\n";
    std::exit(1);
  }
  return dir;
}

void BM_LoadSession(benchmark::State& state) {
  const double hours = hoursFromEnv();
  const fs::path dir = ensureSession(hours);
  std::size_t bytes = 0;
  for (auto _ : state) {
    Session s = readSession(dir);
    bytes = sessionBytes(s);
    benchmark::DoNotOptimize(s.audio.samples.data());
  }
  state.counters["hours"] = hours;
  state.counters["data_MB"] = bytes / 1e6;
  state.counters["peak_rss_MB"] = peakRssMB() * 1.048576;  // MiB -> MB
  state.counters["rss_over_data"] = peakRssMB() * 1.048576 / (bytes / 1e6);
}
BENCHMARK(BM_LoadSession)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
