#include "DensityEstimator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "Error.h"

namespace actuate {

namespace {

constexpr const char* kNoModelPoints =
    "no model points: open a model before estimating the density (the model cloud is empty)";

void checkParams(const DensityParams& p) {
  if (!(p.radius > 0) || !std::isfinite(p.radius)) throw Error("density radius d must be positive");
  if (p.minEvidence < 1) throw Error("minimum evidence must be at least 1");
  if (p.peakMinEvidence < 1) throw Error("the peak's minimum evidence must be at least 1");
}

// DensityPeak (see its comment) from the nearest model point of each A+ point: nearest[k] is the
// squared distance (infinity: none within d), at[k] the model point; `nearestTo(centre)` gives
// the model point nearest the weighted centre (-1: none).
template <typename NearestTo>
void vote(DensityResult& r, const std::vector<Eigen::Vector3d>& model,
          const std::vector<Eigen::Vector3d>& positives, const std::vector<double>& nearest,
          const std::vector<std::size_t>& at, const DensityParams& params, NearestTo nearestTo) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double weight = 0;
  for (std::size_t k = 0; k < positives.size(); ++k) {
    const std::size_t i = at[k];
    if (nearest[k] > params.radius * params.radius) continue;
    const std::uint32_t evidence = r.nPlus[i] + r.nMinus[i];
    if (std::isnan(r.F[i]) || evidence < static_cast<std::uint32_t>(params.peakMinEvidence))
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
  r.peak.index = nearestTo(centre);
}

// The model point nearest q (first of equals; -1: none at a finite distance).
std::ptrdiff_t nearestByScan(const std::vector<Eigen::Vector3d>& model, const Eigen::Vector3d& q) {
  std::ptrdiff_t index = -1;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double d2 = (model[i] - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      index = static_cast<std::ptrdiff_t>(i);
    }
  }
  return index;
}

// The reference peak: the nearest model point of each A+ point by brute force, one pass over
// the model for all of them.
void findPeakBruteForce(DensityResult& r, const std::vector<Eigen::Vector3d>& model,
                        const std::vector<Eigen::Vector3d>& positives,
                        const DensityParams& params) {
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
  vote(r, model, positives, nearest, at, params,
       [&](const Eigen::Vector3d& centre) { return nearestByScan(model, centre); });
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

// Checks the model and the parameters and sizes the result for the model's points, counts at
// zero. An empty model is refused: there is nothing to estimate F on (a session without a model).
DensityResult emptyResult(std::size_t points, const DensityParams& params) {
  if (points == 0) throw Error(kNoModelPoints);
  checkParams(params);
  DensityResult r;
  r.F.resize(points);
  r.nPlus.assign(points, 0);
  r.nMinus.assign(points, 0);
  return r;
}

// ---------------------------------------------------------------------------------------------
// The fast estimate. The model points go into an octree (ModelTree) with tight bounding boxes;
// each event walks down it (Walk): a node whose box lies wholly within d of the event gets the
// event counted for all its points at once, a node wholly beyond d drops it, and only the leaves
// that the sphere of radius d cuts test their points one by one. The work follows the spheres'
// surfaces, not their volumes.
//
// Exactness. The decision for a point is the brute force's: (e - m).squaredNorm() <= r2, with
// Eigen's order of summation. The fast tests (for whole boxes, and for the points of a leaf)
// compute squared distances their own way and compare them with r2 moved by a margin (below(),
// above()). Each term of such a sum, and of the brute force's, goes through a subtraction, a
// square and at most two additions, each off by at most a relative 2^-53 (or an absolute
// 2^-1075 near underflow), so both sums lie within a relative 5 * 2^-53 (plus a few 2^-1075) of
// the exact squared distance: a fast value <= below(r2) means that the brute force takes the
// point, one > above(r2) that it does not, and only values in between (within a relative 2^-30
// of d^2) go to the brute force's own test. A box is the tight bounding box of its points, so
// the exact squared distances of its points lie between those of its nearest and farthest
// corners (per axis).
constexpr double kMargin = 0x1.0p-30;
constexpr double kAbsoluteMargin = 0x1.0p-1060;
double below(double r2) { return r2 * (1 - kMargin) - kAbsoluteMargin; }
double above(double r2) { return r2 * (1 + kMargin) + kAbsoluteMargin; }

// A node of the octree: places [begin, end) of the tree order, the tight box lo..hi of their
// points; children (if any) are nodes child .. child + children - 1.
struct Node {
  Eigen::Vector3d lo, hi;
  std::uint32_t begin = 0, end = 0;
  std::uint32_t child = 0;
  std::uint32_t children = 0;
};

// kSpread[v]: the 10 bits of v spread to every third bit (for Morton codes).
constexpr std::array<std::uint32_t, 1024> kSpread = [] {
  std::array<std::uint32_t, 1024> t{};
  for (std::uint32_t v = 0; v < 1024; ++v)
    for (std::uint32_t b = 0; b < 10; ++b) t[v] |= ((v >> b) & 1u) << (3 * b);
  return t;
}();

// Octree over the finite points of model[first, last), with the points copied in tree order.
// A node splits while it holds more than kLeafPoints points, at the middle of a grid cell:
// points are sorted by the Morton code of their cell in a grid of up to 2^10 cells a side over
// their bounding cube, and a node of level l holds the points of one cell of 2^l cells a side.
// Where a level-0 cell still holds too many points, its points get a grid of their own over
// their box, so any spread of coordinates is handled (duplicates end in one leaf). Only the tight
// boxes enter the tests: where the splits fall costs speed, never exactness.
class ModelTree {
 public:
  static constexpr std::uint32_t kLeafPoints = 64;
  static constexpr int kMaxLevels = 10;

  // finestCell: the grid's cells need not be smaller than this. scratchA and scratchB: buffers
  // of last - first words that the sort may overwrite.
  ModelTree(const std::vector<Eigen::Vector3d>& model, std::size_t first, std::size_t last,
            double finestCell, std::uint32_t* scratchA, std::uint32_t* scratchB)
      : model_(model), finestCell_(finestCell), scratchA_(scratchA), scratchB_(scratchB) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    order_.reserve(last - first);
    for (std::size_t i = first; i < last; ++i)
      if (model[i].allFinite()) {
        order_.push_back(static_cast<std::uint32_t>(i));
        lo = lo.cwiseMin(model[i]);
        hi = hi.cwiseMax(model[i]);
      }
    if (order_.empty()) return;
    codes_.reset(new std::uint32_t[order_.size()]);
    points_.reset(new Eigen::Vector3d[order_.size()]);
    nodes_.reserve(order_.size() / (kLeafPoints / 4) + 16);
    nodes_.emplace_back();
    nodes_[0].end = static_cast<std::uint32_t>(order_.size());
    nodes_[0].lo = lo;
    nodes_[0].hi = hi;
    regrid(0);
    codes_.reset();
  }

  bool empty() const { return nodes_.empty(); }
  std::size_t size() const { return order_.size(); }
  const Node& node(std::uint32_t n) const { return nodes_[n]; }
  // The model point index and the position at place j of the tree order.
  std::uint32_t point(std::uint32_t j) const { return order_[j]; }
  const Eigen::Vector3d& position(std::uint32_t j) const { return points_[j]; }

  // The nearest of these model points to q as the brute force finds it: the least squared
  // distance (model[i] - q).squaredNorm(), the lowest index among equals; only d2 <= limit
  // counts. Goes on from `best` and `index` (-1: nothing found yet).
  void nearest(const Eigen::Vector3d& q, double limit, double& best, std::ptrdiff_t& index) const {
    if (empty()) return;
    Search s{q, limit, best, index};
    nearest(s, 0);
    best = s.best;
    index = s.index;
  }

 private:
  struct Search {
    Eigen::Vector3d q;
    double limit, best;
    std::ptrdiff_t index;
    double bound() const { return index < 0 ? limit : best; }
  };

  void nearest(Search& s, std::uint32_t n) const {
    const Node& nd = nodes_[n];
    if (nd.children == 0) {
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        const std::uint32_t i = order_[j];
        const double d2 = (model_[i] - s.q).squaredNorm();
        if (s.index < 0
                ? d2 <= s.limit
                : (d2 < s.best || (d2 == s.best && static_cast<std::ptrdiff_t>(i) < s.index))) {
          s.best = d2;
          s.index = static_cast<std::ptrdiff_t>(i);
        }
      }
      return;
    }
    std::pair<double, std::uint32_t> byDistance[8];
    std::uint32_t count = 0;
    for (std::uint32_t c = nd.child; c < nd.child + nd.children; ++c) {
      const Eigen::Vector3d corner = s.q.cwiseMax(nodes_[c].lo).cwiseMin(nodes_[c].hi);
      byDistance[count++] = {(corner - s.q).squaredNorm(), c};
    }
    std::sort(byDistance, byDistance + count);
    for (std::uint32_t k = 0; k < count; ++k) {
      // No point of this child (nor of the farther ones) can be within the bound (see kMargin).
      if (byDistance[k].first > above(s.bound())) break;
      nearest(s, byDistance[k].second);
    }
  }

  // The tight box of node n's points.
  void box(std::uint32_t n) {
    Node& nd = nodes_[n];
    Eigen::Vector3d lo = points_[nd.begin], hi = lo;
    for (std::uint32_t j = nd.begin + 1; j < nd.end; ++j) {
      lo = lo.cwiseMin(points_[j]);
      hi = hi.cwiseMax(points_[j]);
    }
    nd.lo = lo;
    nd.hi = hi;
  }

  // Gives node n's points (its box known) a grid over its box, sorts them by it (order_ and
  // points_) and builds the subtree.
  void regrid(std::uint32_t n) {
    const std::uint32_t b = nodes_[n].begin, e = nodes_[n].end;
    const bool root = n == 0;  // points_ is not filled yet
    const Eigen::Vector3d lo = nodes_[n].lo;
    const double extent = (nodes_[n].hi - lo).maxCoeff();  // may overflow to infinity
    if (e - b <= kLeafPoints || !(extent > 0)) {           // a leaf (!(extent > 0): all equal)
      if (root)
        for (std::uint32_t j = b; j < e; ++j) points_[j] = model_[order_[j]];
      return;
    }
    int levels = 1;  // even within finestCell_, too many points split once more
    while (levels < kMaxLevels && extent / std::ldexp(1.0, levels) > finestCell_) ++levels;
    const double cells = std::ldexp(1.0, levels);
    const double scale = cells / std::min(extent, std::numeric_limits<double>::max());
    const std::uint32_t top = (std::uint32_t{1} << levels) - 1;
    auto cell = [&](double x, double origin) {
      const double t = (x - origin) * scale;   // >= 0, so truncation is floor
      if (!(t >= 0)) return std::uint32_t{0};  // NaN where scale overflowed and x = origin
      return t < cells ? std::min(top, static_cast<std::uint32_t>(t)) : top;
    };
    for (std::uint32_t j = b; j < e; ++j) {
      const Eigen::Vector3d& p = root ? model_[order_[j]] : points_[j];
      codes_[j] = kSpread[cell(p.x(), lo.x())] | (kSpread[cell(p.y(), lo.y())] << 1) |
                  (kSpread[cell(p.z(), lo.z())] << 2);
    }
    radixSort(b, e, 3 * levels);
    for (std::uint32_t j = b; j < e; ++j) points_[j] = model_[order_[j]];
    split(n, levels);
  }

  // Stable LSD radix sort of codes_[b, e) (and order_ with them) on their low `bits` bits.
  void radixSort(std::uint32_t b, std::uint32_t e, int bits) {
    const int passes = (bits + 10) / 11;
    const int width = (bits + passes - 1) / passes;
    const std::uint32_t mask = (std::uint32_t{1} << width) - 1;
    std::vector<std::uint32_t> count(std::size_t{1} << width);
    std::uint32_t *code = codes_.get() + b, *index = order_.data() + b;
    std::uint32_t *codeTo = scratchA_ + b, *indexTo = scratchB_ + b;
    const std::uint32_t size = e - b;
    for (int p = 0; p < passes; ++p) {
      const int shift = p * width;
      std::fill(count.begin(), count.end(), 0);
      for (std::uint32_t j = 0; j < size; ++j) ++count[(code[j] >> shift) & mask];
      if (std::any_of(count.begin(), count.end(), [&](std::uint32_t c) { return c == size; }))
        continue;
      std::uint32_t sum = 0;
      for (auto& c : count) {
        const std::uint32_t here = c;
        c = sum;
        sum += here;
      }
      for (std::uint32_t j = 0; j < size; ++j) {
        const std::uint32_t to = count[(code[j] >> shift) & mask]++;
        codeTo[to] = code[j];
        indexTo[to] = index[j];
      }
      std::swap(code, codeTo);
      std::swap(index, indexTo);
    }
    if (code != codes_.get() + b) {
      std::copy(code, code + size, codes_.get() + b);
      std::copy(index, index + size, order_.data() + b);
    }
  }

  // Splits node n (its points sorted by their codes in a grid of 2^level cells a side) into the
  // occupied octants, recursively, and sets the boxes bottom-up.
  void split(std::uint32_t n, int level) {
    const std::uint32_t b = nodes_[n].begin, e = nodes_[n].end;
    while (level > 0) {
      const int shift = 3 * (level - 1);
      auto digit = [&](std::uint32_t k) { return (k >> shift) & 7; };
      std::uint32_t cuts[9];
      std::uint32_t parts = 0;
      for (std::uint32_t at = b; at < e;) {
        cuts[parts++] = at;
        const std::uint32_t d = digit(codes_[at]);
        at = static_cast<std::uint32_t>(
            std::partition_point(codes_.get() + at, codes_.get() + e,
                                 [&](std::uint32_t k) { return digit(k) <= d; }) -
            codes_.get());
      }
      cuts[parts] = e;
      --level;
      if (parts == 1) continue;  // all in one octant: the same node one level down
      const auto first = static_cast<std::uint32_t>(nodes_.size());
      nodes_.resize(nodes_.size() + parts);
      nodes_[n].child = first;
      nodes_[n].children = parts;
      for (std::uint32_t c = 0; c < parts; ++c) {
        const std::uint32_t child = first + c;
        nodes_[child].begin = cuts[c];
        nodes_[child].end = cuts[c + 1];
        if (cuts[c + 1] - cuts[c] <= kLeafPoints) {
          box(child);
        } else if (level > 0) {
          split(child, level);
        } else {
          box(child);
          regrid(child);
        }
      }
      Eigen::Vector3d lo = nodes_[first].lo, hi = nodes_[first].hi;
      for (std::uint32_t c = first + 1; c < first + parts; ++c) {
        lo = lo.cwiseMin(nodes_[c].lo);
        hi = hi.cwiseMax(nodes_[c].hi);
      }
      nodes_[n].lo = lo;
      nodes_[n].hi = hi;
      return;
    }
    // One cell of this grid holds them all: a finer grid over their box.
    box(n);
    regrid(n);
  }

  const std::vector<Eigen::Vector3d>& model_;
  double finestCell_;
  std::uint32_t *scratchA_, *scratchB_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;
  std::unique_ptr<std::uint32_t[]> codes_;     // while building
  std::unique_ptr<Eigen::Vector3d[]> points_;  // in tree order
};

// Event points as coordinate arrays, positives first.
struct Events {
  std::vector<double> x, y, z;
  std::size_t positives = 0;
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
  }
};

// The events' walk down one tree; writes the counts of the tree's points into r.
class Walk {
 public:
  Walk(const ModelTree& tree, double r2, DensityResult& r)
      : tree_(tree), r2_(r2), below_(below(r2)), above_(above(r2)), r_(r) {}

  // Node n with the events `in`, of which plus and minus hold the whole of n's parent.
  void visit(std::uint32_t n, std::uint32_t plus, std::uint32_t minus, const Events& in,
             std::size_t depth = 0) {
    using Array = Eigen::Map<const Eigen::ArrayXd>;
    using Scratch = Eigen::Map<Eigen::ArrayXd>;
    if (cuts_.size() <= depth) cuts_.emplace_back();  // a deque: the parents' lists stay put
    Events& cut = cuts_[depth];
    const Node& nd = tree_.node(n);
    const std::size_t count = in.size();
    if (nearest_.size() < count) {
      nearest_.resize(count);
      farthest_.resize(count);
    }
    const Array x(in.x.data(), static_cast<Eigen::Index>(count)), y(in.y.data(), x.size()),
        z(in.z.data(), x.size());
    // Per axis: the distance to the box (0 inside it) and to its far side.
    Scratch near(nearest_.data(), x.size()), far(farthest_.data(), x.size());
    near = (nd.lo.x() - x).max(x - nd.hi.x()).max(0.0).square() +
           (nd.lo.y() - y).max(y - nd.hi.y()).max(0.0).square() +
           (nd.lo.z() - z).max(z - nd.hi.z()).max(0.0).square();
    far = (x - nd.lo.x()).abs().max((x - nd.hi.x()).abs()).square() +
          (y - nd.lo.y()).abs().max((y - nd.hi.y()).abs()).square() +
          (z - nd.lo.z()).abs().max((z - nd.hi.z()).abs()).square();
    // The ball holds the whole box, misses it, or cuts it: then the event goes on.
    cut.resize(count);
    std::size_t kept = 0, keptPositives = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const unsigned positive = k < in.positives;
      const unsigned holds = far[static_cast<Eigen::Index>(k)] <= below_;
      const unsigned cuts = (near[static_cast<Eigen::Index>(k)] <= above_) & (holds ^ 1u);
      plus += holds & positive;
      minus += holds & (positive ^ 1u);
      cut.x[kept] = in.x[k];
      cut.y[kept] = in.y[k];
      cut.z[kept] = in.z[k];
      kept += cuts;
      keptPositives += cuts & positive;
    }
    cut.resize(kept);
    cut.positives = keptPositives;
    if (kept == 0) {
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        const std::uint32_t i = tree_.point(j);
        r_.nPlus[i] = plus;
        r_.nMinus[i] = minus;
      }
    } else if (nd.children == 0) {
      const auto size = static_cast<Eigen::Index>(kept),
                 positives = static_cast<Eigen::Index>(keptPositives);
      const Array cx(cut.x.data(), size), cy(cut.y.data(), size), cz(cut.z.data(), size);
      Scratch d2(nearest_.data(), size);
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        const Eigen::Vector3d& m = tree_.position(j);
        d2 = (cx - m.x()).square() + (cy - m.y()).square() + (cz - m.z()).square();
        // Sure (<= below) and possible (<= above) events; where they differ, the brute
        // force's test for those near the sphere.
        std::uint32_t p = 0, q = 0, possible = 0;
        for (Eigen::Index k = 0; k < positives; ++k) {
          p += d2[k] <= below_;
          possible += d2[k] <= above_;
        }
        for (Eigen::Index k = positives; k < size; ++k) {
          q += d2[k] <= below_;
          possible += d2[k] <= above_;
        }
        if (possible != p + q)
          for (Eigen::Index k = 0; k < size; ++k)
            if (d2[k] > below_ && d2[k] <= above_ &&
                (Eigen::Vector3d(cx[k], cy[k], cz[k]) - m).squaredNorm() <= r2_)
              (k < positives ? p : q)++;
        const std::uint32_t i = tree_.point(j);
        r_.nPlus[i] = plus + p;
        r_.nMinus[i] = minus + q;
      }
    } else {
      for (std::uint32_t c = nd.child; c < nd.child + nd.children; ++c)
        visit(c, plus, minus, cut, depth + 1);
    }
  }

 private:
  const ModelTree& tree_;
  double r2_, below_, above_;
  DensityResult& r_;
  std::deque<Events> cuts_;                 // the events that cut the node, per depth
  std::vector<double> nearest_, farthest_;  // squared distances to the node's box
};

// Model points per tree (see estimateDensity).
constexpr std::size_t kChunk = std::size_t{1} << 18;
constexpr std::size_t kMinChunk = 20000;

// Runs fn(0) .. fn(threads - 1), fn(0) on this thread.
template <typename Fn>
void inParallel(unsigned threads, Fn fn) {
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(fn, t);
  fn(0u);
  for (auto& th : pool) th.join();
}

}  // namespace

DensityResult estimateDensity(const std::vector<Eigen::Vector3d>& model,
                              const std::vector<Eigen::Vector3d>& positives,
                              const std::vector<Eigen::Vector3d>& negatives,
                              const DensityParams& params) {
  DensityResult r = emptyResult(model.size(), params);
  Events all;
  for (const auto* set : {&positives, &negatives})
    for (const auto& p : *set) {
      if (!p.allFinite()) throw Error("an event point is not finite");
      all.x.push_back(p.x());
      all.y.push_back(p.y());
      all.z.push_back(p.z());
    }
  all.positives = positives.size();
  if (model.size() >= std::numeric_limits<std::uint32_t>::max())
    throw Error("the density takes at most 2^32 - 2 model points");
  if (all.size() == 0) {
    finish(r, params.minEvidence);  // no evidence anywhere, and no peak
    return r;
  }
  unsigned threads = params.threads > 0 ? static_cast<unsigned>(params.threads)
                                        : std::max(1u, std::thread::hardware_concurrency());
  const double r2 = params.radius * params.radius;
  // The model in chunks of consecutive points, each with its own tree, walked by one thread:
  // the memory stays bounded (by threads x kChunk points), the threads share nothing, and a
  // chunk's data stays in cache. A chunk's counts are its sort's scratch until the walk writes
  // them (for every finite point; the others get 0, as in the brute force).
  const std::size_t chunk =
      std::max(kMinChunk, std::min(kChunk, (model.size() + threads - 1) / threads));
  const std::size_t chunks = (model.size() + chunk - 1) / chunk;
  threads = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, chunks)));
  // The nearest model point of each A+ (within d) in each chunk.
  const std::size_t np = positives.size();
  std::vector<double> nearest(chunks * np, std::numeric_limits<double>::infinity());
  std::vector<std::ptrdiff_t> at(chunks * np, -1);
  std::atomic<std::size_t> next{0};
  inParallel(threads, [&](unsigned) {
    for (std::size_t c; (c = next.fetch_add(1)) < chunks;) {
      const std::size_t first = c * chunk, last = std::min(model.size(), first + chunk);
      const ModelTree tree(model, first, last, params.radius / 16, r.nPlus.data() + first,
                           r.nMinus.data() + first);
      std::fill(r.nPlus.begin() + first, r.nPlus.begin() + last, 0);
      std::fill(r.nMinus.begin() + first, r.nMinus.begin() + last, 0);
      if (tree.empty()) continue;
      Walk(tree, r2, r).visit(0, 0, 0, all);
      for (std::size_t k = 0; k < np; ++k)
        tree.nearest(positives[k], r2, nearest[c * np + k], at[c * np + k]);
    }
  });
  // Over the chunks in order: the least d2, the lowest index among equals.
  for (std::size_t c = 1; c < chunks; ++c)
    for (std::size_t k = 0; k < np; ++k)
      if (at[c * np + k] >= 0 && (at[k] < 0 || nearest[c * np + k] < nearest[k])) {
        nearest[k] = nearest[c * np + k];
        at[k] = at[c * np + k];
      }
  finish(r, params.minEvidence);
  nearest.resize(np);
  std::vector<std::size_t> atIndex(np, 0);
  for (std::size_t k = 0; k < np; ++k)
    if (at[k] >= 0) atIndex[k] = static_cast<std::size_t>(at[k]);
  // One point for the centre: a pass over the model, as in the brute force.
  vote(r, model, positives, nearest, atIndex, params,
       [&](const Eigen::Vector3d& centre) { return nearestByScan(model, centre); });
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
  findPeakBruteForce(r, model, positives, params);
  return r;
}

std::vector<float> densitySpread(const std::vector<Eigen::Vector3d>& model,
                                 const std::vector<Eigen::Vector3d>& positivesRobot,
                                 const std::vector<Eigen::Vector3d>& negativesRobot,
                                 const std::vector<Eigen::Matrix4d>& transforms,
                                 const DensityParams& params) {
  if (transforms.empty())
    throw Error("the density's spread needs at least one registration hypothesis (none given)");
  for (std::size_t k = 0; k < transforms.size(); ++k)
    if (!transforms[k].allFinite())
      throw Error("the density's spread: hypothesis " + std::to_string(k + 1) + "'s transform is not finite");
  // F's least and greatest value per point over the hypotheses that define it (NaN: none yet).
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> low(model.size(), nan), high(model.size(), nan);
  auto place = [](const std::vector<Eigen::Vector3d>& points, const Eigen::Matrix4d& t) {
    std::vector<Eigen::Vector3d> out;
    out.reserve(points.size());
    // As Pipeline's transformPoints places them, so that one transform gives the density's F.
    for (const auto& p : points) out.push_back((t * p.homogeneous()).head<3>());
    return out;
  };
  for (const Eigen::Matrix4d& t : transforms) {
    const DensityResult r =
        estimateDensity(model, place(positivesRobot, t), place(negativesRobot, t), params);
    for (std::size_t i = 0; i < model.size(); ++i) {
      const float f = r.F[i];
      if (std::isnan(f)) continue;
      if (std::isnan(low[i]) || f < low[i]) low[i] = f;
      if (std::isnan(high[i]) || f > high[i]) high[i] = f;
    }
  }
  std::vector<float> spread(model.size(), nan);
  for (std::size_t i = 0; i < model.size(); ++i)
    if (!std::isnan(low[i])) spread[i] = high[i] - low[i];
  return spread;
}

}  // namespace actuate
