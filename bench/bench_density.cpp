// Density on a 1,000,000-point model with 1,000 event points (d = 6 cm): the octree estimate
// against brute force. Brute force runs on a 10,000-point subset (a full run takes over a
// second); scale by 100. The fast estimate also runs on that subset, and must equal the brute
// force there (the benchmark stops with an error if it does not).
#include <benchmark/benchmark.h>

#include "model/DensityEstimator.h"
#include "model/Random.h"

using namespace actuate;

namespace {

struct Data {
  std::vector<Eigen::Vector3d> model, subset, pos, neg;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    Random rng(5);
    // A tool-sized box surface (20 x 8 x 25 cm) sampled with 1M points, events on it.
    auto onSurface = [&] {
      Eigen::Vector3d p(rng.uniform(0, 0.2), rng.uniform(0, 0.08), rng.uniform(0, 0.25));
      const int face = static_cast<int>(rng.index(3));
      p[face] = (face == 0 ? 0.2 : face == 1 ? 0.08 : 0.25) * static_cast<double>(rng.index(2));
      return p;
    };
    for (int i = 0; i < 1000000; ++i) out.model.push_back(onSurface());
    out.subset.assign(out.model.begin(), out.model.begin() + 10000);
    for (int i = 0; i < 1000; ++i) (i % 4 ? out.neg : out.pos).push_back(onSurface());
    return out;
  }();
  return d;
}

bool sameResult(const DensityResult& a, const DensityResult& b) {
  return a.nPlus == b.nPlus && a.nMinus == b.nMinus && a.withEvidence == b.withEvidence &&
         a.peak.index == b.peak.index && a.peak.highest == b.peak.highest &&
         a.peak.votes == b.peak.votes;
}

void BM_DensityGrid(benchmark::State& state) {
  const Data& d = data();
  DensityParams p;
  p.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(estimateDensity(d.model, d.pos, d.neg, p).F.data());
  state.counters["model_points"] = static_cast<double>(d.model.size());
}
BENCHMARK(BM_DensityGrid)
    ->Arg(1)
    ->Arg(2)
    ->ArgNames({"threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_DensityGridSubset(benchmark::State& state) {
  const Data& d = data();
  DensityParams p;
  p.threads = 1;
  if (!sameResult(estimateDensity(d.subset, d.pos, d.neg, p),
                  estimateDensityBruteForce(d.subset, d.pos, d.neg, p))) {
    state.SkipWithError("the estimate differs from the brute force on the subset");
    return;
  }
  for (auto _ : state)
    benchmark::DoNotOptimize(estimateDensity(d.subset, d.pos, d.neg, p).F.data());
  state.counters["model_points"] = static_cast<double>(d.subset.size());
}
BENCHMARK(BM_DensityGridSubset)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DensityBruteForceSubset(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        estimateDensityBruteForce(d.subset, d.pos, d.neg, DensityParams{}).F.data());
  state.counters["model_points"] = static_cast<double>(d.subset.size());
}
BENCHMARK(BM_DensityBruteForceSubset)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
