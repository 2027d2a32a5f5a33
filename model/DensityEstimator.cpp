#include "DensityEstimator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <thread>
#include <unordered_map>

#include "Error.h"

namespace actuate {

namespace {

void checkParams(const DensityParams& p) {
  if (!(p.radius > 0) || !std::isfinite(p.radius)) throw Error("density radius d must be positive");
  if (p.minEvidence < 1) throw Error("minimum evidence must be at least 1");
  if (p.peakMinEvidence < 1) throw Error("the peak's minimum evidence must be at least 1");
}

// DensityPeak (see its comment). The nearest model point of each A+ point is found by brute
// force: there are a few dozen A+ points, and one pass over the model serves them all.
void findPeak(DensityResult& r, const std::vector<Eigen::Vector3d>& model,
              const std::vector<Eigen::Vector3d>& positives, const DensityParams& params) {
  r.peak = DensityPeak{};
  if (model.empty() || positives.empty()) return;
  std::vector<double> nearest(positives.size(), std::numeric_limits<double>::infinity());
  std::vector<std::size_t> at(positives.size(), 0);
  for (std::size_t i = 0; i < model.size(); ++i)
    for (std::size_t k = 0; k < positives.size(); ++k) {
      const double d2 = (model[i] - positives[k]).squaredNorm();
      if (d2 < nearest[k]) {
        nearest[k] = d2;
        at[k] = i;
      }
    }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double weight = 0;
  for (std::size_t k = 0; k < positives.size(); ++k) {
    const std::size_t i = at[k];
    const std::uint32_t evidence = r.nPlus[i] + r.nMinus[i];
    if (nearest[k] > params.radius * params.radius || std::isnan(r.F[i]) ||
        evidence < static_cast<std::uint32_t>(params.peakMinEvidence))
      continue;
    ++r.peak.votes;
    centre += r.F[i] * model[i];
    weight += r.F[i];
    if (r.peak.highest < 0) {
      r.peak.highest = static_cast<std::ptrdiff_t>(i);
    } else {
      const auto h = static_cast<std::size_t>(r.peak.highest);
      if (r.F[i] > r.F[h] || (r.F[i] == r.F[h] && evidence > r.nPlus[h] + r.nMinus[h]))
        r.peak.highest = static_cast<std::ptrdiff_t>(i);
    }
  }
  if (!(weight > 0)) return;
  centre /= weight;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double d2 = (model[i] - centre).squaredNorm();
    if (d2 < best) {
      best = d2;
      r.peak.index = static_cast<std::ptrdiff_t>(i);
    }
  }
}

void finish(DensityResult& r, int minEvidence) {
  r.withEvidence = 0;
  for (std::size_t i = 0; i < r.F.size(); ++i) {
    const std::uint32_t total = r.nPlus[i] + r.nMinus[i];
    if (total >= static_cast<std::uint32_t>(minEvidence)) {
      r.F[i] = static_cast<float>(double(r.nPlus[i]) / total);
      ++r.withEvidence;
    } else {
      r.F[i] = std::numeric_limits<float>::quiet_NaN();
    }
  }
}

// Event points bucketed by integer cell; each bucket lists (point, is positive).
class EventGrid {
 public:
  EventGrid(const std::vector<Eigen::Vector3d>& pos, const std::vector<Eigen::Vector3d>& neg,
            double cell)
      : inv_(1.0 / cell) {
    add(pos, true);
    add(neg, false);
  }
  template <typename Fn>
  void forNear(const Eigen::Vector3d& p, Fn fn) const {
    const Key c = key(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(pack({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (const auto& e : it->second) fn(e.first, e.second);
        }
  }

 private:
  using Key = std::array<long long, 3>;
  Key key(const Eigen::Vector3d& p) const {
    return {static_cast<long long>(std::floor(p.x() * inv_)),
            static_cast<long long>(std::floor(p.y() * inv_)),
            static_cast<long long>(std::floor(p.z() * inv_))};
  }
  static std::uint64_t pack(const Key& k) {
    // 21 bits per axis: +-1e6 cells, i.e. +-60 km at d = 6 cm.
    auto b = [](long long v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
    return b(k[0]) | (b(k[1]) << 21) | (b(k[2]) << 42);
  }
  void add(const std::vector<Eigen::Vector3d>& pts, bool positive) {
    for (const auto& p : pts) {
      if (!p.allFinite()) throw Error("an event point is not finite");
      cells_[pack(key(p))].push_back({p, positive});
    }
  }
  double inv_;
  std::unordered_map<std::uint64_t, std::vector<std::pair<Eigen::Vector3d, bool>>> cells_;
};

// Checks the parameters and sizes the result for `points` model points, counts at zero.
DensityResult emptyResult(std::size_t points, const DensityParams& params) {
  checkParams(params);
  DensityResult r;
  r.F.resize(points);
  r.nPlus.assign(points, 0);
  r.nMinus.assign(points, 0);
  return r;
}

}  // namespace

DensityResult estimateDensity(const std::vector<Eigen::Vector3d>& model,
                              const std::vector<Eigen::Vector3d>& positives,
                              const std::vector<Eigen::Vector3d>& negatives,
                              const DensityParams& params) {
  DensityResult r = emptyResult(model.size(), params);
  const EventGrid grid(positives, negatives, params.radius);
  const double r2 = params.radius * params.radius;
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::uint32_t np = 0, nm = 0;
      grid.forNear(model[i], [&](const Eigen::Vector3d& e, bool positive) {
        if ((e - model[i]).squaredNorm() <= r2) (positive ? np : nm)++;
      });
      r.nPlus[i] = np;
      r.nMinus[i] = nm;
    }
  };
  unsigned threads = params.threads > 0 ? static_cast<unsigned>(params.threads)
                                        : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, model.size() / 20000)));
  std::vector<std::thread> pool;
  const std::size_t per = (model.size() + threads - 1) / threads;
  for (unsigned t = 1; t < threads; ++t)
    pool.emplace_back(work, std::min(model.size(), t * per), std::min(model.size(), (t + 1) * per));
  work(0, std::min(model.size(), per));
  for (auto& th : pool) th.join();
  finish(r, params.minEvidence);
  findPeak(r, model, positives, params);
  return r;
}

DensityResult estimateDensityBruteForce(const std::vector<Eigen::Vector3d>& model,
                                        const std::vector<Eigen::Vector3d>& positives,
                                        const std::vector<Eigen::Vector3d>& negatives,
                                        const DensityParams& params) {
  DensityResult r = emptyResult(model.size(), params);
  const double r2 = params.radius * params.radius;
  for (std::size_t i = 0; i < model.size(); ++i) {
    for (const auto& e : positives) r.nPlus[i] += (e - model[i]).squaredNorm() <= r2 ? 1 : 0;
    for (const auto& e : negatives) r.nMinus[i] += (e - model[i]).squaredNorm() <= r2 ? 1 : 0;
  }
  finish(r, params.minEvidence);
  findPeak(r, model, positives, params);
  return r;
}

}  // namespace actuate
