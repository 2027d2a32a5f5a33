// The closed loop of issue 15 measured (docs/registration.md, "Where to touch next"): per tool,
// seeds 1..N simulated with --trials trials (60), registered by the global search; while the
// registration is not confident, a round of --touches (5) suggested touches is simulated into
// the same session and it is registered again, up to --rounds (3) rounds. The baseline draws
// the same number of reachable touches at random instead (SuggestParams::random).
// Columns, per tool and strategy, counted over the seeds:
//   settled<=k  confident and right after at most k rounds of touches (0: without any)
//   conf wrong  stopped confident and wrong
//   open        not confident after the last round (or nothing reachable left to suggest)
//   touches     mean touches made until it settled or stopped
//   time        mean wall-clock seconds per round (simulation, detection, registration, suggestion)
//   bench_explore [--seeds N] [--tools drill,flashlight,stapler] [--trials N] [--rounds R]
//                 [--touches K] [--strategies suggested,random] [--csv FILE]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "model/Error.h"
#include "sim/ClosedLoop.h"

using namespace actuate;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (p <= s.size()) {
    const std::size_t q = s.find(',', p);
    out.push_back(s.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) break;
    p = q + 1;
  }
  return out;
}

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "bench_explore: %s\nusage: bench_explore [--seeds N] [--tools a,b] [--trials N] "
               "[--rounds R] [--touches K] [--strategies suggested,random] [--csv FILE]\n",
               why.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10, trials = 60, rounds = 3, touches = 5, firstSeed = 1;
  std::vector<std::string> tools = {"drill", "flashlight", "stapler"};
  std::vector<std::string> strategies = {"suggested", "random"};
  std::string csvPath;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--seeds") seeds = std::atoi(value().c_str());
    else if (a == "--first-seed") firstSeed = std::atoi(value().c_str());
    else if (a == "--tools") tools = split(value());
    else if (a == "--trials") trials = std::atoi(value().c_str());
    else if (a == "--rounds") rounds = std::atoi(value().c_str());
    else if (a == "--touches") touches = std::atoi(value().c_str());
    else if (a == "--strategies") strategies = split(value());
    else if (a == "--csv") csvPath = value();
    else usage("unknown argument " + a);
  }
  if (seeds < 1 || trials < 1 || rounds < 0 || touches < 1) usage("counts must be positive");
  for (const auto& s : strategies)
    if (s != "suggested" && s != "random") usage("unknown strategy " + s);
  FILE* csv = csvPath.empty() ? nullptr : std::fopen(csvPath.c_str(), "w");
  if (!csvPath.empty() && !csv) usage("cannot write " + csvPath);
  if (csv)
    std::fprintf(csv, "tool,seed,strategy,round,trials,probes,confident,right,hypotheses,unconstrained,"
                      "rotation_error_deg,translation_error_m,touches_suggested,seconds\n");

  std::printf("%-11s %-10s %5s %9s %9s %9s %9s %10s %5s %8s %7s\n", "tool", "strategy", "runs",
              "settled<=0", "<=1", "<=2", "<=3", "conf wrong", "open", "touches", "time");
  for (const auto& name : tools) {
    ToolModel tool;
    try {
      tool = builtinToolModel(name);
    } catch (const Error& e) {
      usage(e.what());
    }
    SamplingOptions so;
    so.count = 20000;
    const PointCloud P = sampleSurface(tool.mesh, so);
    for (const auto& strategy : strategies) {
      int runs = 0, wrong = 0, open = 0, roundsTotal = 0;
      std::vector<int> settledWithin(static_cast<std::size_t>(rounds) + 1, 0);
      double touchesMade = 0, seconds = 0;
      for (int seed = firstSeed; seed < firstSeed + seeds; ++seed) {
        SimulatorParams sim;
        sim.trials = trials;
        sim.seed = static_cast<std::uint64_t>(seed);
        ExploreParams ep;
        ep.rounds = rounds;
        ep.touchesPerRound = touches;
        ep.pipeline.registration.method = RegistrationParams::Method::Global;
        ep.pipeline.suggest.random = strategy == "random";
        ep.pipeline.suggest.randomSeed = static_cast<std::uint64_t>(seed);
        ++runs;
        ExploreResult result;
        try {
          result = exploreLoop(tool, sim, P, ep, [&](const ExploreRound& r, const Session&, Pipeline&) {
            if (csv)
              std::fprintf(csv, "%s,%d,%s,%d,%d,%d,%d,%d,%zu,%zu,%.3f,%.4f,%zu,%.2f\n", name.c_str(), seed,
                           strategy.c_str(), r.round, r.trials, r.probes, r.confident ? 1 : 0, r.right ? 1 : 0,
                           r.registration.hypotheses.size(), r.registration.unconstrained.size(),
                           r.evaluation.rotationErrorDeg, r.evaluation.translationError, r.touches.size(),
                           r.seconds);
            if (csv) std::fflush(csv);
            return true;
          });
        } catch (const Error& e) {
          std::printf("%s seed %d %s: failed: %s\n", name.c_str(), seed, strategy.c_str(), e.what());
          ++open;
          continue;
        }
        for (const auto& r : result.rounds) {
          seconds += r.seconds;
          ++roundsTotal;
        }
        const ExploreRound& last = result.rounds.back();
        touchesMade += last.probes;
        if (result.settledAt >= 0) {
          for (int k = result.settledAt; k <= rounds; ++k) ++settledWithin[static_cast<std::size_t>(k)];
        } else if (result.confidentWrong) {
          ++wrong;
        } else {
          ++open;
        }
        std::printf("  %s seed %d %s: %s after %d round(s), %d probe touches\n", name.c_str(), seed,
                    strategy.c_str(),
                    result.settledAt >= 0 ? "settled"
                                          : (result.confidentWrong ? "CONFIDENT WRONG" : "open"),
                    last.round, last.probes);
        std::fflush(stdout);
      }
      std::printf("%-11s %-10s %5d", name.c_str(), strategy.c_str(), runs);
      for (int k = 0; k <= 3; ++k)
        std::printf(" %9d", k <= rounds ? settledWithin[static_cast<std::size_t>(k)] : 0);
      std::printf(" %10d %5d %8.1f %6.1fs\n", wrong, open, touchesMade / runs,
                  roundsTotal ? seconds / roundsTotal : 0.0);
      std::fflush(stdout);
    }
  }
  if (csv) std::fclose(csv);
  return 0;
}
