#include "GlobalSearch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "Error.h"

namespace actuate {

namespace {

}  // namespace

std::vector<std::size_t> farthestPoints(const std::vector<Eigen::Vector3d>& pts, std::size_t m) {
  std::vector<std::size_t> out;
  if (pts.empty()) return out;
  if (pts.size() <= m) {
    out.resize(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) out[i] = i;
    return out;
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  std::vector<double> d(pts.size());
  std::size_t first = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if ((pts[i] - c).squaredNorm() > (pts[first] - c).squaredNorm()) first = i;
  out.push_back(first);
  for (std::size_t i = 0; i < pts.size(); ++i) d[i] = (pts[i] - pts[first]).squaredNorm();
  while (out.size() < m) {
    const std::size_t next = static_cast<std::size_t>(std::max_element(d.begin(), d.end()) - d.begin());
    out.push_back(next);
    for (std::size_t i = 0; i < pts.size(); ++i) d[i] = std::min(d[i], (pts[i] - pts[next]).squaredNorm());
  }
  return out;
}

namespace {

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a * b.transpose()).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

struct Coarse {
  double score = std::numeric_limits<double>::infinity();
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
};

}  // namespace

std::vector<Eigen::Quaterniond> superFibonacci(int n) {
  // Alexa, "Super-Fibonacci Spirals: Fast, Low-Discrepancy Sampling of SO(3)", CVPR 2022.
  const double phi = std::sqrt(2.0);
  const double psi = 1.533751168755204288118041;
  std::vector<Eigen::Quaterniond> out;
  out.reserve(static_cast<std::size_t>(std::max(0, n)));
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5;
    const double r = std::sqrt(s / n);
    const double big = std::sqrt(1.0 - s / n);
    const double alpha = 2.0 * M_PI * s / phi;
    const double beta = 2.0 * M_PI * s / psi;
    out.emplace_back(big * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha), big * std::sin(beta));
    out.back().normalize();
  }
  return out;
}

std::vector<Eigen::Matrix4d> globalSearch(const DistanceField& field, const ScoreTerms& terms,
                                          const RegistrationParams& params, const ScoreSettings& s,
                                          int keep, GlobalSearchStats* stats,
                                          const std::function<bool(double)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  auto report = [&](double f) {
    if (progress && !progress(f)) throw Error("cancelled");
  };
  if (field.empty()) throw Error("the global search needs the model's distance field");
  if (terms.contacts.size() < 3) throw Error("the global search needs at least 3 contacts");
  if (params.globalRotations < 1) throw Error("the global search needs at least 1 rotation");
  if (!(params.globalTranslationStep > 0)) throw Error("the global search's translation step must be positive");

  // The coarse stage: at most 48 contacts and 48 free-space points, truncated at the grid step.
  ScoreTerms sub;
  for (std::size_t i : farthestPoints(terms.contacts, 48)) {
    sub.contacts.push_back(terms.contacts[i]);
    if (s.useNormals) sub.normals.push_back(terms.normals[i]);
  }
  if (s.useFreeSpace) {
    const std::size_t n = terms.freeSpace.size(), taken = std::min<std::size_t>(n, 64);
    for (std::size_t i = 0; i < taken; ++i) sub.freeSpace.push_back(terms.freeSpace[i * n / taken]);
  }
  // The subsample weighs its free space as the whole does.
  sub.freeSpaceTotal = freeSpaceFactor(terms) * static_cast<double>(sub.contacts.size());
  const double step = params.globalTranslationStep;
  const double tau2 = step * step;
  const std::size_t m = sub.contacts.size();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : sub.contacts) centroid += p;
  centroid /= static_cast<double>(m);

  // Translations: the contacts' centroid on a grid over the model's bounds.
  Eigen::AlignedBox3d bounds;
  for (std::size_t i = 0; i < field.modelSize(); ++i) bounds.extend(field.point(static_cast<std::uint32_t>(i)));
  std::vector<Eigen::Vector3d> grid;
  const Eigen::Vector3d size = bounds.sizes();
  const int gx = static_cast<int>(std::floor(size.x() / step)) + 1;
  const int gy = static_cast<int>(std::floor(size.y() / step)) + 1;
  const int gz = static_cast<int>(std::floor(size.z() / step)) + 1;
  const Eigen::Vector3d start = bounds.center() - 0.5 * step * Eigen::Vector3d(gx - 1, gy - 1, gz - 1);
  for (int z = 0; z < gz; ++z)
    for (int y = 0; y < gy; ++y)
      for (int x = 0; x < gx; ++x) grid.push_back(start + step * Eigen::Vector3d(x, y, z));

  std::vector<Eigen::Matrix3d> rotations;
  for (const auto& q : superFibonacci(params.globalRotations)) {
    const Eigen::Matrix3d r = q.toRotationMatrix();
    if (params.maxTiltDeg > 0 && std::acos(std::clamp(r(2, 2), -1.0, 1.0)) * 180.0 / M_PI > params.maxTiltDeg)
      continue;
    rotations.push_back(r);
  }
  if (rotations.empty()) throw Error("no rotation of the global search passes the upright prior");

  const double fsScale = s.useFreeSpace && !sub.freeSpace.empty()
                             ? s.freeSpaceWeight * freeSpaceFactor(terms) * static_cast<double>(m) /
                                   static_cast<double>(sub.freeSpace.size())
                             : 0.0;
  // Sum over the subsample (contacts, normal terms, free-space depths), stopping at `bound`.
  auto coarseScore = [&](const Eigen::Matrix3d& r, const std::vector<Eigen::Vector3d>& q,
                         const std::vector<Eigen::Vector3d>& nq, const std::vector<Eigen::Vector3d>& fq,
                         const Eigen::Vector3d& t, double bound) {
    double sum = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Vector3d p = q[i] + t;
      const double d = field.distance(p);
      sum += std::min(d * d, tau2);
      if (s.useNormals && nq[i].squaredNorm() > 0.25) {
        double gap = 0.3;  // PoseAnalysis's cap
        if (std::abs(d) <= step) {
          const double c = field.surfaceNormal(p).dot(nq[i]);
          gap = std::min(0.3, 1.0 - (field.isSigned() ? c : std::abs(c)));
        }
        sum += s.normalWeight * tau2 * gap;
      }
      if (sum >= bound) return sum;
    }
    (void)r;
    if (fsScale > 0) {
      double fs = 0;
      for (const auto& f : fq) {
        // A coarse pose is a grid step and a rotation sample off: only a free-space point
        // deeper than that inside the model says the pose is wrong.
        const double depth = std::max(0.0, -field.distance(f + t) - s.freeSpaceMargin - step);
        fs += std::min(depth * depth, tau2);
      }
      sum += fsScale * fs;
    }
    return sum;
  };

  // Per rotation, the best translations that lie at least two grid steps apart: along a barrel
  // the coarse score hardly prefers one slide over another, and only the refinement (which sees
  // the ends, a switch) can tell them apart.
  constexpr std::size_t kPerRotation = 4;
  std::vector<Coarse> best(rotations.size() * kPerRotation);
  auto work = [&](std::size_t from, std::size_t to) {
    std::vector<Eigen::Vector3d> q(m), nq(s.useNormals ? m : 0), fq(sub.freeSpace.size());
    for (std::size_t ri = from; ri < to; ++ri) {
      const Eigen::Matrix3d& r = rotations[ri];
      for (std::size_t i = 0; i < m; ++i) q[i] = r * sub.contacts[i];
      for (std::size_t i = 0; i < nq.size(); ++i) nq[i] = r * sub.normals[i];
      for (std::size_t i = 0; i < fq.size(); ++i) fq[i] = r * sub.freeSpace[i];
      const Eigen::Vector3d rc = r * centroid;
      std::vector<std::pair<double, Eigen::Vector3d>> top;  // ascending score
      const double apart = 2.0 * step;
      for (const auto& g : grid) {
        const Eigen::Vector3d t = g - rc;
        const double bound = top.size() < kPerRotation ? std::numeric_limits<double>::infinity() : top.back().first;
        const double sc = coarseScore(r, q, nq, fq, t, bound);
        if (sc >= bound) continue;
        // A better one near a kept one replaces it; a worse one near a kept one is dropped.
        bool dominated = false;
        for (const auto& k : top)
          if ((k.second - t).norm() < apart && k.first <= sc) dominated = true;
        if (dominated) continue;
        top.erase(std::remove_if(top.begin(), top.end(), [&](const auto& k) { return (k.second - t).norm() < apart; }),
                  top.end());
        top.insert(std::upper_bound(top.begin(), top.end(), sc, [](double v, const auto& k) { return v < k.first; }),
                   {sc, t});
        if (top.size() > kPerRotation) top.pop_back();
      }
      // Each moved along the contacts' mean plane offset, twice.
      for (std::size_t j = 0; j < top.size(); ++j) {
        Eigen::Vector3d t = top[j].second;
        for (int it = 0; it < 2; ++it) {
          Eigen::Vector3d shift = Eigen::Vector3d::Zero();
          int used = 0;
          for (std::size_t i = 0; i < m; ++i) {
            const Eigen::Vector3d p = q[i] + t;
            if (!(std::abs(field.distance(p)) < step)) continue;
            const std::uint32_t k = field.nearestIndex(p);
            const Eigen::Vector3d& n = field.normal(k);
            shift -= n * n.dot(p - field.point(k));
            ++used;
          }
          if (used == 0) break;
          t += shift / used;
        }
        Coarse c;
        c.score = coarseScore(r, q, nq, fq, t, std::numeric_limits<double>::infinity());
        c.t.topLeftCorner<3, 3>() = r;
        c.t.topRightCorner<3, 1>() = t;
        best[ri * kPerRotation + j] = c;
      }
    }
  };
  const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
  const std::size_t block = 256;
  for (std::size_t b = 0; b < rotations.size(); b += block) {
    const std::size_t end = std::min(rotations.size(), b + block);
    std::vector<std::thread> pool;
    for (std::size_t k = 0; k < threads; ++k) {
      const std::size_t from = b + (end - b) * k / threads, to = b + (end - b) * (k + 1) / threads;
      if (from < to) pool.emplace_back(work, from, to);
    }
    for (auto& th : pool) th.join();
    report(0.7 * static_cast<double>(end) / static_cast<double>(rotations.size()));
  }

  // The best coarse poses, distinct in rotation (15 deg) or translation (a grid step).
  std::vector<std::size_t> order(best.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return best[a].score < best[b].score; });
  std::vector<Eigen::Matrix4d> seeds;
  const std::size_t maxSeeds = 1500;
  for (std::size_t i : order) {
    if (!std::isfinite(best[i].score)) break;
    bool distinct = true;
    for (const auto& other : seeds)
      if (angleBetween(other.topLeftCorner<3, 3>(), best[i].t.topLeftCorner<3, 3>()) < 15.0 * M_PI / 180.0 &&
          (other.topRightCorner<3, 1>() - best[i].t.topRightCorner<3, 1>()).norm() < step)
        distinct = false;
    if (!distinct) continue;
    seeds.push_back(best[i].t);
    if (seeds.size() >= maxSeeds) break;
  }

  // Refined on the subsample from the coarse truncation, then on every contact.
  struct Final {
    Eigen::Matrix4d t;
    double objective;
  };
  // Every seed is refined on the subsample (cheap); the 40 best of those on every contact, then
  // polished on the objective itself. The coarse score truncates at a grid step and cannot
  // tell a right pose from its neighbours: the refinement does.
  std::vector<Final> rough;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const Eigen::Matrix4d t = refineOnField(field, sub, seeds[i], s, step, 6);
    rough.push_back({t, scorePose(field, terms, t, s).objective});  // ranked on every contact
    if (i % 32 == 31) report(0.7 + 0.15 * static_cast<double>(i + 1) / static_cast<double>(seeds.size()));
  }
  std::stable_sort(rough.begin(), rough.end(), [](const Final& a, const Final& b) { return a.objective < b.objective; });
  // Distinct basins only: seeds that refined to the same place are one.
  std::vector<Final> basins;
  for (const auto& r : rough) {
    bool distinct = true;
    for (const auto& b : basins)
      if (displacement(sub.contacts, b.t, r.t) <= s.inlierDistance) distinct = false;
    if (distinct) basins.push_back(r);
    if (basins.size() >= 150) break;
  }
  // 150 basins: a tool that rolls freely (a flashlight) has a dozen distinct roll basins at each
  // end, and the subsample's ranking must not let one end's fill the list.
  std::vector<Final> refined;
  for (std::size_t i = 0; i < basins.size(); ++i) {
    const Eigen::Matrix4d t = refineOnField(field, terms, basins[i].t, s, 2.0 * s.truncation, 8);
    refined.push_back({t, scorePose(field, terms, t, s).objective});
    if (i % 16 == 15) report(0.85 + 0.1 * static_cast<double>(i + 1) / static_cast<double>(basins.size()));
  }
  std::stable_sort(refined.begin(), refined.end(), [](const Final& a, const Final& b) { return a.objective < b.objective; });
  const std::size_t fine = std::min<std::size_t>(refined.size(), 24);
  for (std::size_t i = 0; i < fine; ++i) {
    refined[i].t = polishOnScore(field, terms, refined[i].t, s);
    refined[i].objective = scorePose(field, terms, refined[i].t, s).objective;
  }
  refined.resize(fine);
  std::stable_sort(refined.begin(), refined.end(), [](const Final& a, const Final& b) { return a.objective < b.objective; });
  std::vector<Eigen::Matrix4d> out;
  for (const auto& f : refined) {
    bool distinct = true;
    for (const auto& o : out)
      if (displacement(terms.contacts, o, f.t) <= s.inlierDistance) distinct = false;
    if (!distinct) continue;
    out.push_back(f.t);
    if (static_cast<int>(out.size()) >= std::max(1, keep)) break;
  }
  if (stats) {
    stats->rotations = static_cast<int>(rotations.size());
    stats->translations = static_cast<int>(grid.size());
    stats->refined = static_cast<int>(seeds.size());
    stats->polished = static_cast<int>(fine);
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return out;
}

}  // namespace actuate
