#include "NextTouches.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <utility>

#include "Error.h"
#include "Random.h"

namespace actuate {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// A touch counts towards telling two hypotheses apart only where their predicted contacts
// differ by more than this (m): below it the contacts' own scatter hides the difference.
constexpr double kMinSeparation = 0.002;
// A touch that counts for less than this towards telling the hypotheses apart is not worth a
// discrete pick: the continuous gain takes over.
constexpr double kMinEvidence = 0.1;

Eigen::Vector3d apply(const Eigen::Matrix4d& t, const Eigen::Vector3d& p) {
  return t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
}

// The model's points on a voxel grid with about `target` occupied cells (the point nearest each
// cell's centre), indices ascending. A farthest-point sample of 60k points costs 60k distances
// per pick; this costs a few passes over the cloud.
std::vector<std::uint32_t> voxelSample(const DistanceField& field, int target) {
  const std::size_t n = field.modelSize();
  std::vector<std::uint32_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<std::uint32_t>(i);
  if (target <= 0 || n <= static_cast<std::size_t>(target)) return all;
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < n; ++i) box.extend(field.point(static_cast<std::uint32_t>(i)));
  const Eigen::Vector3d lo = box.min();
  auto sampleAt = [&](double cell) {
    std::unordered_map<std::uint64_t, std::pair<std::uint32_t, double>> cells;
    cells.reserve(static_cast<std::size_t>(target) * 2);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = field.point(static_cast<std::uint32_t>(i));
      const Eigen::Vector3d q = (p - lo) / cell;
      const auto x = static_cast<std::uint64_t>(q.x()), y = static_cast<std::uint64_t>(q.y()),
                 z = static_cast<std::uint64_t>(q.z());
      const std::uint64_t key = (x << 42) | (y << 21) | z;
      const Eigen::Vector3d centre = lo + cell * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
      const double d = (p - centre).squaredNorm();
      auto it = cells.find(key);
      if (it == cells.end())
        cells.emplace(key, std::make_pair(static_cast<std::uint32_t>(i), d));
      else if (d < it->second.second)
        it->second = {static_cast<std::uint32_t>(i), d};
    }
    std::vector<std::uint32_t> out;
    out.reserve(cells.size());
    for (const auto& c : cells) out.push_back(c.second.first);
    std::sort(out.begin(), out.end());
    return out;
  };
  // The cell grows with the count it must reach: bisect on a log scale.
  double small = std::max(1e-4, box.sizes().maxCoeff() * 1e-4), large = std::max(box.sizes().maxCoeff(), 1e-3);
  std::vector<std::uint32_t> best = sampleAt(large);
  for (int it = 0; it < 14; ++it) {
    const double mid = std::sqrt(small * large);
    std::vector<std::uint32_t> s = sampleAt(mid);
    if (s.size() > static_cast<std::size_t>(target)) {
      small = mid;
    } else {
      large = mid;
      best = std::move(s);
    }
  }
  return best;
}

// Distance along the ray from `start` (unit `dir`) to the first surface of the field within
// `maxLength`, or nullopt-like -1 when none. Sphere tracing on |distance| (never by less than a
// quarter voxel); a hit is |distance| below half a voxel, or the distance turning negative
// (signed field: the crossing is interpolated).
double rayCast(const DistanceField& field, const Eigen::Vector3d& start, const Eigen::Vector3d& dir,
               double maxLength) {
  const double voxel = field.voxel();
  const double hit = 0.5 * voxel;
  double t = 0, previous = field.distance(start);
  if (field.isSigned() ? previous < hit : std::abs(previous) < hit) return 0;
  while (t < maxLength) {
    const double step = std::max(std::abs(previous) - hit, 0.25 * voxel);
    const double next = std::min(t + step, maxLength);
    const double d = field.distance(start + next * dir);
    if (field.isSigned() && d < 0) return t + (next - t) * previous / (previous - d);
    if (std::abs(d) < hit) return next;
    if (next >= maxLength) break;
    t = next;
    previous = d;
  }
  return -1;
}

// Whether the approach from x + standoff n down to x stays `clearance` away from the tool
// (outside it, when the field is signed) beyond 2 clearances from x.
bool pathClear(const DistanceField& field, const Eigen::Vector3d& x, const Eigen::Vector3d& n,
               double standoff, double clearance) {
  const double step = std::max(1e-4, std::min(0.5 * field.voxel(), 0.5 * clearance));
  for (double t = standoff; t >= 2 * clearance; t -= step) {
    const double d = field.distance(x + t * n);
    if (field.isSigned() ? d < clearance : std::abs(d) < clearance) return false;
  }
  return true;
}

// The sum of the k smallest eigenvalues (ascending).
double smallestSum(const Vector6d& ascending, int k) {
  double s = 0;
  for (int i = 0; i < k; ++i) s += ascending(i);
  return s;
}

struct Candidate {
  std::uint32_t index = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();  // model frame, outward
  Vector6d row = Vector6d::Zero();  // its row of the information matrix (balanced scaling)
  std::vector<double> predicted;  // per hypothesis: distance along the approach line to contact
};

}  // namespace

std::vector<NextTouch> suggestTouches(const DistanceField& field, const ScoreTerms& terms,
                                      const ScoreSettings& settings, const RegistrationResult& result,
                                      const std::vector<std::string>& arrays, const SuggestParams& params) {
  if (arrays.empty()) throw Error("suggestTouches: the behaviour has no localization arrays to touch with");
  if (field.empty() || field.modelSize() == 0) throw Error("suggestTouches: the model's distance field is empty");
  if (!(params.up.norm() > 0) || !params.up.allFinite())
    throw Error("suggestTouches: SuggestParams.up must be a non-zero finite vector");
  if (!(params.standoff > 0)) throw Error("suggestTouches: SuggestParams.standoff must be > 0 m");
  std::vector<NextTouch> out;
  if (params.count <= 0) return out;

  std::vector<Eigen::Matrix4d> poses;
  for (const auto& h : result.hypotheses) poses.push_back(h.transform);
  if (poses.empty()) poses.push_back(result.transform);
  for (const auto& t : poses)
    if (!t.allFinite()) throw Error("suggestTouches: a hypothesis transform is not finite");
  const Eigen::Matrix4d& t0 = poses.front();
  const Eigen::Matrix4d t0inv = t0.inverse();
  const Eigen::Matrix3d r0 = t0.topLeftCorner<3, 3>();
  const Eigen::Vector3d up = (r0 * params.up.normalized()).normalized();  // model frame

  // The table: the lowest model point along up under the best hypothesis.
  double table = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < field.modelSize(); ++i)
    table = std::min(table, up.dot(field.point(static_cast<std::uint32_t>(i))));

  std::vector<Eigen::Vector3d> touched;
  for (const auto& c : terms.contacts) touched.push_back(apply(t0, c));
  const double minUp = -std::sin(params.maxBelowHorizontalDeg * M_PI / 180.0);
  const double extent = field.box().sizes().norm();

  // Reachable candidates, model frame.
  std::vector<Candidate> cands;
  for (std::uint32_t i : voxelSample(field, params.candidates)) {
    const Eigen::Vector3d& x = field.point(i);
    if (up.dot(x) - table < params.tableClearance) continue;
    bool near = false;
    for (const auto& c : touched)
      if ((c - x).squaredNorm() < params.touchedRadius * params.touchedRadius) {
        near = true;
        break;
      }
    if (near) continue;
    std::vector<Eigen::Vector3d> normals;
    const Eigen::Vector3d n = field.normal(i).normalized();
    if (field.isSigned()) {
      normals.push_back(n);
    } else {
      // Unoriented: outward is the side a ray leaves the tool from without meeting it again;
      // a thin sheet (both sides open) offers both.
      const double offset = 2 * field.voxel();
      const double plus = rayCast(field, x + offset * n, n, extent);
      const double minus = rayCast(field, x - offset * n, -n, extent);
      if (plus < 0) normals.push_back(n);
      if (minus < 0) normals.push_back(-n);
      if (plus >= 0 && minus >= 0) normals.push_back(plus >= minus ? n : Eigen::Vector3d(-n));
    }
    for (const auto& m : normals) {
      if (!(m.allFinite()) || m.dot(up) < minUp) continue;
      const Eigen::Vector3d start = x + params.standoff * m;
      if (up.dot(start) - table < params.clearance) continue;
      if (!pathClear(field, x, m, params.standoff, params.clearance)) continue;
      Candidate c;
      c.index = i;
      c.point = x;
      c.normal = m;
      cands.push_back(std::move(c));
    }
  }
  if (cands.empty()) return out;

  // The information matrix at the best pose, with both blocks balanced: informationMatrix scales
  // the rotation rows by the radius l ([l (x - c) x n; n]); the turn of the arc length l about c
  // moves a point by (x - c) x n / l along n, the same order as a slide. Rows and columns of the
  // rotation block are therefore divided by l^2.
  Eigen::Vector3d centre;
  double radius = 1;
  Matrix6d h = informationMatrix(field, terms, t0, settings, &centre, &radius);
  if (h.isZero(0)) {
    // No inlier contact: about the candidates' centroid and RMS radius.
    centre.setZero();
    for (const auto& c : cands) centre += c.point;
    centre /= static_cast<double>(cands.size());
    double r2 = 0;
    for (const auto& c : cands) r2 += (c.point - centre).squaredNorm();
    radius = std::max(1e-3, std::sqrt(r2 / static_cast<double>(cands.size())));
  } else {
    const double inv = 1.0 / (radius * radius);
    h.topRows<3>() *= inv;
    h.leftCols<3>() *= inv;
  }
  for (auto& c : cands) c.row = informationRow(c.point, c.normal, centre, 1.0 / radius);

  // Where each hypothesis predicts the contact along each candidate's approach line (robot
  // frame: from T0^-1 (x + standoff n) along -R0^T n).
  const std::size_t nh = poses.size();
  const double miss = params.standoff + params.missDistance;
  if (nh > 1)
    for (auto& c : cands) {
      const Eigen::Vector3d startRobot = apply(t0inv, c.point + params.standoff * c.normal);
      const Eigen::Vector3d dirRobot = -(r0.transpose() * c.normal);
      c.predicted.resize(nh);
      for (std::size_t k = 0; k < nh; ++k) {
        const Eigen::Vector3d start = apply(poses[k], startRobot);
        const Eigen::Vector3d dir = (poses[k].topLeftCorner<3, 3>() * dirRobot).normalized();
        const double s = rayCast(field, start, dir, miss);
        c.predicted[k] = s < 0 ? miss : s;
      }
    }
  // Each pair of hypotheses needs params.evidence decisive touches before it counts as told
  // apart: the hypothesis test of the next registration (a paired test over the contacts)
  // rejects a pose only when several contacts speak against it, however far off each is. A
  // touch whose predicted contacts differ by s counts (min(s, truncation) / (3 sigma))^2, at
  // most 1, sigma the contacts' RMS residual under the best pose (a difference beyond the
  // truncation costs no more in the score). Where a turned pose predicts empty space a touch
  // counts 1; the flashlight's 3.5 mm switch seen through ~2.2 mm of scatter counts 0.28.
  const double sigma2 = std::max(result.hypotheses.empty() ? result.cost : result.hypotheses.front().cost,
                                 0.25 * field.voxel() * field.voxel());
  const double cap = std::max(settings.truncation, kMinSeparation);
  struct Pair {
    std::size_t a, b;
    double need;
  };
  // The best hypothesis against each other one: what decides whether the best stands. (Pairs of
  // alternatives matter only once the best falls, and the next registration ranks them anew;
  // counting them drew touches to where two implausible poses disagree.)
  std::vector<Pair> pairs;
  for (std::size_t b = 1; b < nh; ++b) pairs.push_back({0, b, params.evidence});
  auto evidence = [&](const Candidate& c, const Pair& p) {
    const double s = std::abs(c.predicted[p.a] - c.predicted[p.b]);
    if (!(s > kMinSeparation)) return 0.0;
    const double capped = std::min(s, cap);
    return std::min(1.0, capped * capped / (9.0 * sigma2));
  };
  // The evidence a touch adds towards the pairs still open, and the largest separation it makes.
  auto discreteGain = [&](const Candidate& c, double* widest) {
    double gain = 0;
    *widest = 0;
    for (const Pair& p : pairs)
      if (p.need > 0) {
        const double e = evidence(c, p);
        gain += std::min(p.need, e);
        if (e > 0) *widest = std::max(*widest, std::abs(c.predicted[p.a] - c.predicted[p.b]));
      }
    return gain;
  };
  std::vector<bool> used(cands.size(), false);
  // Suggestions keep params.spacing apart, except repeated touches that tell hypotheses apart:
  // a small feature may need several, a quarter of the spacing apart.
  auto farFromChosen = [&](const Candidate& c, bool discrete) {
    const double spacing = discrete ? 0.25 * params.spacing : params.spacing;
    for (const auto& t : out)
      if ((t.modelPoint - c.point).squaredNorm() < spacing * spacing) return false;
    return true;
  };
  Random rng(params.randomSeed);

  while (static_cast<int>(out.size()) < params.count) {
    // The continuous gain: the rise of the sum of the smallest k eigenvalues of H, k the
    // eigenvalues within 1e-3 of the largest of the smallest (k = 1: lambda_min itself). With
    // several (near) zero eigenvalues one touch cannot raise lambda_min, but it raises their sum
    // by how much its row reaches into the unconstrained subspace.
    const Eigen::SelfAdjointEigenSolver<Matrix6d> base(h, Eigen::EigenvaluesOnly);
    const Vector6d lambda = base.eigenvalues();
    const double top = std::max(lambda(5), 0.0);
    int k = 0;
    while (k < 6 && lambda(k) <= lambda(0) + 1e-3 * top + 1e-12) ++k;
    const double baseSum = smallestSum(lambda, k);
    const double epsilon = 1e-9 * std::max(1.0, top);
    auto continuousGain = [&](const Candidate& c) {
      const Matrix6d g = h + c.row * c.row.transpose();
      const Eigen::SelfAdjointEigenSolver<Matrix6d> e(g, Eigen::EigenvaluesOnly);
      return smallestSum(e.eigenvalues(), k) - baseSum;
    };
    // Discrete first, while some candidate adds evidence towards an open pair.
    bool discrete = false;
    std::vector<double> gains(cands.size(), -1.0), widest(cands.size(), 0.0);
    if (nh > 1) {
      for (std::size_t i = 0; i < cands.size(); ++i)
        if (!used[i] && farFromChosen(cands[i], true)) gains[i] = discreteGain(cands[i], &widest[i]);
      discrete = *std::max_element(gains.begin(), gains.end()) > kMinEvidence;
    }
    if (!discrete)
      for (std::size_t i = 0; i < cands.size(); ++i)
        gains[i] = !used[i] && farFromChosen(cands[i], false) ? continuousGain(cands[i]) : -1.0;
    std::size_t pick = cands.size();
    if (params.random) {
      std::vector<std::size_t> open;
      for (std::size_t i = 0; i < cands.size(); ++i)
        if (gains[i] >= 0) open.push_back(i);
      if (open.empty()) break;
      pick = open[rng.index(open.size())];
    } else {
      double best = discrete ? kMinEvidence : epsilon;
      for (std::size_t i = 0; i < cands.size(); ++i)
        if (gains[i] > best) {
          best = gains[i];
          pick = i;
        }
      if (pick == cands.size()) break;
    }
    const Candidate& c = cands[pick];
    used[pick] = true;
    NextTouch t;
    t.modelPoint = c.point;
    t.modelNormal = c.normal;
    t.robotPoint = apply(t0inv, c.point);
    t.robotApproach = -(r0.transpose() * c.normal);
    t.array = arrays.front();
    t.gain = discrete ? widest[pick] : std::max(0.0, gains[pick]);
    t.gainKind = discrete ? "hypothesis_separation_m" : "min_eigenvalue";
    out.push_back(t);
    h += c.row * c.row.transpose();
    if (nh > 1)
      for (Pair& p : pairs) p.need -= evidence(c, p);
  }
  return out;
}

}  // namespace actuate
