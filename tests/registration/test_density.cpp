#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "model/DensityEstimator.h"
#include "model/Error.h"
#include "model/Random.h"

using namespace actuate;

namespace {

// The fast estimate must equal the brute force exactly: counts, F (NaN where undefined) and peak.
void expectSameResult(const DensityResult& a, const DensityResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.nPlus.size(), b.nPlus.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < a.nPlus.size(); ++i)
    if (a.nPlus[i] != b.nPlus[i] || a.nMinus[i] != b.nMinus[i]) {
      if (++wrong <= 5)
        ADD_FAILURE() << "point " << i << ": " << a.nPlus[i] << "/" << a.nMinus[i] << " against "
                      << b.nPlus[i] << "/" << b.nMinus[i];
    }
  EXPECT_EQ(wrong, 0u);
  for (std::size_t i = 0; i < a.F.size(); ++i)
    if (!(a.F[i] == b.F[i] || (std::isnan(a.F[i]) && std::isnan(b.F[i])))) {
      ADD_FAILURE() << "F differs at " << i;
      break;
    }
  EXPECT_EQ(a.withEvidence, b.withEvidence);
  EXPECT_EQ(a.peak.index, b.peak.index);
  EXPECT_EQ(a.peak.highest, b.peak.highest);
  EXPECT_EQ(a.peak.votes, b.peak.votes);
}

// estimateDensity with 1 and 2 threads against the brute force.
void expectEqualsBruteForce(const std::vector<Eigen::Vector3d>& model,
                            const std::vector<Eigen::Vector3d>& pos,
                            const std::vector<Eigen::Vector3d>& neg, DensityParams p,
                            const std::string& what) {
  const DensityResult b = estimateDensityBruteForce(model, pos, neg, p);
  for (int threads : {1, 2}) {
    p.threads = threads;
    expectSameResult(estimateDensity(model, pos, neg, p), b,
                     what + ", threads " + std::to_string(threads));
  }
}

// The benchmark's model: a tool-sized box surface (20 x 8 x 25 cm), events on it.
Eigen::Vector3d onBoxSurface(Random& rng) {
  Eigen::Vector3d p(rng.uniform(0, 0.2), rng.uniform(0, 0.08), rng.uniform(0, 0.25));
  const int face = static_cast<int>(rng.index(3));
  p[face] = (face == 0 ? 0.2 : face == 1 ? 0.08 : 0.25) * static_cast<double>(rng.index(2));
  return p;
}

}  // namespace

TEST(Density, CountsWithinRadiusAndLeavesNoEvidenceUndefined) {
  const std::vector<Eigen::Vector3d> model = {{0, 0, 0}, {0.05, 0, 0}, {1, 1, 1}};
  const std::vector<Eigen::Vector3d> pos = {{0.01, 0, 0}, {0.0, 0.059, 0}};
  const std::vector<Eigen::Vector3d> neg = {{0.1, 0, 0}, {-0.061, 0, 0}};
  DensityParams p;  // d = 6 cm
  const DensityResult r = estimateDensity(model, pos, neg, p);
  EXPECT_EQ(r.nPlus[0], 2u);
  EXPECT_EQ(r.nMinus[0], 0u);  // the negative at 6.1 cm is outside
  EXPECT_FLOAT_EQ(r.F[0], 1.0f);
  EXPECT_EQ(r.nPlus[1], 1u);  // (0, 0.059, 0) is 7.7 cm from (0.05, 0, 0)
  EXPECT_EQ(r.nMinus[1], 1u);
  EXPECT_FLOAT_EQ(r.F[1], 0.5f);
  EXPECT_TRUE(std::isnan(r.F[2]));  // no evidence: undefined, not zero
  EXPECT_EQ(r.withEvidence, 2u);
  p.minEvidence = 3;
  EXPECT_EQ(estimateDensity(model, pos, neg, p).withEvidence, 0u);
}

TEST(Density, GridEqualsBruteForce) {
  Random rng(11);
  std::vector<Eigen::Vector3d> model, pos, neg;
  for (int i = 0; i < 30000; ++i)
    model.emplace_back(rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1), rng.uniform(0, 0.2));
  for (int i = 0; i < 300; ++i)
    (i % 3 ? neg : pos)
        .emplace_back(rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1), rng.uniform(0, 0.2));
  for (double d : {0.01, 0.06, 0.2}) {
    DensityParams p;
    p.radius = d;
    const DensityResult a = estimateDensity(model, pos, neg, p);
    const DensityResult b = estimateDensityBruteForce(model, pos, neg, p);
    EXPECT_EQ(a.nPlus, b.nPlus) << d;
    EXPECT_EQ(a.nMinus, b.nMinus) << d;
    EXPECT_EQ(a.withEvidence, b.withEvidence) << d;
  }
}

TEST(Density, BadParametersAreErrors) {
  DensityParams p;
  p.radius = 0;
  EXPECT_THROW(estimateDensity({}, {}, {}, p), Error);
  p.radius = 0.06;
  EXPECT_THROW(estimateDensity({{0, 0, 0}}, {{NAN, 0, 0}}, {}, p), Error);
}

// A session without a model (the format makes it optional) gave the density an empty model cloud,
// and estimateDensity read past it (SIGSEGV in the workbench). Both estimates refuse it, with
// events and without, whatever the threads.
TEST(Density, AnEmptyModelIsRefusedNotReadPast) {
  const std::vector<Eigen::Vector3d> pos = {{0.01, 0, 0}, {0, 0.02, 0}}, neg = {{0.1, 0, 0}};
  for (int threads : {0, 1, 2}) {
    DensityParams p;
    p.threads = threads;
    for (bool events : {true, false}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + (events ? ", events" : ", no events"));
      const std::vector<Eigen::Vector3d> plus = events ? pos : std::vector<Eigen::Vector3d>{};
      const std::vector<Eigen::Vector3d> minus = events ? neg : std::vector<Eigen::Vector3d>{};
      for (bool brute : {false, true}) {
        try {
          if (brute)
            estimateDensityBruteForce({}, plus, minus, p);
          else
            estimateDensity({}, plus, minus, p);
          ADD_FAILURE() << (brute ? "the brute force" : "estimateDensity")
                        << " accepted an empty model";
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("no model points: open a model"), std::string::npos)
              << e.what();
        }
      }
    }
  }
}

TEST(Density, PeakStaysWithTheActuatingTouchesWhereFsMaximumDrifts) {
  // A flat 30 x 30 cm plate explored around a functional part at the origin: A+ within 1.5 cm,
  // A- around it out to 5 cm (denser near the middle, as a robot exploring around a suspected
  // part makes them). F's maximum drifts to the rim of the explored region; the peak does not.
  std::vector<Eigen::Vector3d> model;
  for (double x = -0.15; x <= 0.15 + 1e-9; x += 0.0025)
    for (double y = -0.15; y <= 0.15 + 1e-9; y += 0.0025) model.emplace_back(x, y, 0);
  Random rng(3);
  std::vector<Eigen::Vector3d> pos, neg;
  for (int i = 0; i < 120; ++i) {
    const double r = rng.uniform(0.0, 0.05), a = rng.uniform(0.0, 2 * M_PI);
    (r <= 0.015 ? pos : neg).emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
  }
  pos.emplace_back(0.14, 0.14, 0.0);  // a spurious A+ far from everything: too little evidence
  const DensityResult d = estimateDensity(model, pos, neg, DensityParams{});
  std::size_t highest = 0;
  for (std::size_t i = 0; i < model.size(); ++i)
    if (d.nPlus[i] + d.nMinus[i] >= 10 && !(d.F[i] <= d.F[highest])) highest = i;
  EXPECT_GT(model[highest].norm(), 0.03);  // the edge effect the peak avoids
  ASSERT_GE(d.peak.index, 0);
  EXPECT_LT(model[static_cast<std::size_t>(d.peak.index)].norm(), 0.005);
  ASSERT_GE(d.peak.highest, 0);
  EXPECT_LT(model[static_cast<std::size_t>(d.peak.highest)].norm(), 0.02);
  EXPECT_EQ(d.peak.votes, pos.size() - 1);  // all but the spurious one
  // The same from the brute-force reference; and no A+, no peak.
  const DensityResult b = estimateDensityBruteForce(model, pos, neg, DensityParams{});
  EXPECT_EQ(b.peak.index, d.peak.index);
  EXPECT_EQ(estimateDensity(model, {}, neg, DensityParams{}).peak.index, -1);
  DensityParams bad;
  bad.peakMinEvidence = 0;
  EXPECT_THROW(estimateDensity(model, pos, neg, bad), Error);
}

TEST(Density, BallBoundaryIsInclusiveOnAnExactLattice) {
  // Coordinates k/64 make every difference, square and sum exact, so integer arithmetic is the
  // reference, and many events lie exactly at distance d (3-4-5, 0-0-5, 0-3-4). The lattice
  // also puts model points on the octree's cell boundaries (its grid halves the 0.5 m cube).
  std::vector<Eigen::Vector3d> model;
  std::vector<std::array<int, 3>> modelCells;
  for (int x = 0; x <= 32; ++x)
    for (int y = 0; y <= 32; ++y)
      for (int z = 0; z <= 32; z += 2) {
        model.emplace_back(x / 64.0, y / 64.0, z / 64.0);
        modelCells.push_back({x, y, z});
      }
  Random rng(17);
  std::vector<Eigen::Vector3d> pos, neg;
  std::vector<std::array<int, 3>> posCells, negCells;
  for (int i = 0; i < 400; ++i) {
    // Clustered near one corner and spread over (and beyond) the lattice.
    const int span = i < 200 ? 6 : 48, base = i < 200 ? 0 : -8;
    const std::array<int, 3> c = {base + static_cast<int>(rng.index(span)),
                                  base + static_cast<int>(rng.index(span)),
                                  base + static_cast<int>(rng.index(span))};
    (i % 3 ? neg : pos).emplace_back(c[0] / 64.0, c[1] / 64.0, c[2] / 64.0);
    (i % 3 ? negCells : posCells).push_back(c);
  }
  for (int radius : {5, 3, 1}) {
    DensityParams p;
    p.radius = radius / 64.0;
    auto within = [&](const std::array<int, 3>& a, const std::array<int, 3>& b) {
      const int dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
      return dx * dx + dy * dy + dz * dz <= radius * radius;
    };
    std::size_t onBoundary = 0;
    for (int threads : {1, 2}) {
      p.threads = threads;
      const DensityResult r = estimateDensity(model, pos, neg, p);
      std::size_t wrong = 0;
      for (std::size_t i = 0; i < model.size(); ++i) {
        std::uint32_t np = 0, nm = 0;
        for (const auto& e : posCells) np += within(e, modelCells[i]) ? 1 : 0;
        for (const auto& e : negCells) nm += within(e, modelCells[i]) ? 1 : 0;
        if (threads == 1)
          for (const auto& e : posCells) {
            const int dx = e[0] - modelCells[i][0], dy = e[1] - modelCells[i][1],
                      dz = e[2] - modelCells[i][2];
            onBoundary += dx * dx + dy * dy + dz * dz == radius * radius ? 1 : 0;
          }
        if (r.nPlus[i] != np || r.nMinus[i] != nm) ++wrong;
      }
      EXPECT_EQ(wrong, 0u) << "d = " << radius << "/64, threads " << threads;
    }
    EXPECT_GT(onBoundary, 100u) << "the case should hold events exactly at d";
    expectEqualsBruteForce(model, pos, neg, p, "lattice d = " + std::to_string(radius) + "/64");
  }
}

TEST(Density, EqualsBruteForceOnTheBenchmarkModel) {
  // The benchmark's case (bench_density: 1,000,000 points on a box surface, 1,000 events,
  // d = 6 cm) on a random 50,000-point subset of its model.
  Random rng(5);
  std::vector<Eigen::Vector3d> full, model, pos, neg;
  for (int i = 0; i < 1000000; ++i) full.push_back(onBoxSurface(rng));
  for (int i = 0; i < 1000; ++i) (i % 4 ? neg : pos).push_back(onBoxSurface(rng));
  Random pick(6);
  for (int i = 0; i < 50000; ++i) model.push_back(full[pick.index(full.size())]);
  DensityParams p;
  expectEqualsBruteForce(model, pos, neg, p, "box surface");
  // Events exactly at d from model points along an axis (as exact as the sums allow).
  std::vector<Eigen::Vector3d> atD;
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d e = model[static_cast<std::size_t>(i) * 97];
    e[i % 3] += (i % 2 ? p.radius : -p.radius);
    atD.push_back(e);
  }
  expectEqualsBruteForce(model, atD, pos, p, "events at d from model points");
  // All hardware threads and odd counts give the same.
  const DensityResult one = estimateDensityBruteForce(model, pos, neg, p);
  for (int threads : {0, 3, 7}) {
    p.threads = threads;
    expectSameResult(estimateDensity(model, pos, neg, p), one,
                     "threads " + std::to_string(threads));
  }
}

TEST(Density, EqualsBruteForceOnAModelMuchLargerThanD) {
  // A 20 x 20 m floor with a low wall; events spread over it and clustered in a 5 cm patch.
  Random rng(23);
  std::vector<Eigen::Vector3d> model, pos, neg;
  for (int i = 0; i < 40000; ++i)
    model.emplace_back(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(0, 0.002));
  for (int i = 0; i < 10000; ++i)
    model.emplace_back(rng.uniform(-10, 10), 3.0, rng.uniform(0, 0.5));
  for (int i = 0; i < 20000; ++i)
    model.emplace_back(rng.uniform(1, 1.1), rng.uniform(2, 2.1), rng.uniform(0, 0.002));
  for (int i = 0; i < 400; ++i)
    (i % 2 ? neg : pos)
        .emplace_back(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-0.05, 0.05));
  for (int i = 0; i < 600; ++i)
    (i % 3 ? neg : pos)
        .emplace_back(rng.uniform(1.03, 1.08), rng.uniform(2.03, 2.08), rng.uniform(-0.01, 0.01));
  DensityParams p;
  expectEqualsBruteForce(model, pos, neg, p, "large floor");
  p.radius = 0.5;
  expectEqualsBruteForce(model, pos, neg, p, "large floor, d = 0.5 m");
}

TEST(Density, EqualsBruteForceWithATinyRadius) {
  // d far below the point spacing and far below the octree's finest cell: events on and next to
  // model points, some exactly on them.
  Random rng(29);
  std::vector<Eigen::Vector3d> model, pos, neg;
  for (int i = 0; i < 30000; ++i)
    model.emplace_back(rng.uniform(0, 0.1), rng.uniform(0, 0.1), rng.uniform(0, 0.1));
  for (double d : {1e-4, 1e-9}) {
    pos.clear();
    neg.clear();
    for (int i = 0; i < 600; ++i) {
      Eigen::Vector3d e = model[rng.index(model.size())];
      if (i % 5) e += Eigen::Vector3d(rng.uniform(-d, d), rng.uniform(-d, d), rng.uniform(-d, d));
      (i % 2 ? neg : pos).push_back(e);
    }
    DensityParams p;
    p.radius = d;
    p.peakMinEvidence = 1;
    const DensityResult r = estimateDensity(model, pos, neg, p);
    EXPECT_GE(r.withEvidence, 120u) << d;  // at least the events on model points
    expectEqualsBruteForce(model, pos, neg, p, "d = " + std::to_string(d));
  }
}

TEST(Density, NonFiniteAndFarModelPointsMatchBruteForce) {
  // Non-finite model points count nothing (as in the brute force); points 1e308 away and a
  // bounding box that overflows must not break the grid; duplicates fill one cell.
  Random rng(31);
  std::vector<Eigen::Vector3d> model;
  for (int i = 0; i < 3000; ++i)
    model.emplace_back(rng.uniform(0, 0.3), rng.uniform(0, 0.3), rng.uniform(0, 0.3));
  for (int i = 0; i < 200; ++i) model.emplace_back(0.1, 0.1, 0.1);
  const double inf = std::numeric_limits<double>::infinity();
  model.emplace_back(NAN, 0, 0);
  model.emplace_back(inf, 0.1, 0.1);
  model.emplace_back(1.5e308, 0.1, 0.1);
  model.emplace_back(-1.5e308, -1e300, 0.1);  // the box's width overflows
  std::vector<Eigen::Vector3d> pos, neg;
  for (int i = 0; i < 200; ++i)
    (i % 2 ? neg : pos).emplace_back(rng.uniform(0, 0.3), rng.uniform(0, 0.3), rng.uniform(0, 0.3));
  pos.emplace_back(1.5e308, 0.1, 0.1);
  for (int i = 0; i < 5; ++i) pos.emplace_back(0.1, 0.1, 0.1005);  // nearest: 200 equal points
  DensityParams p;
  p.peakMinEvidence = 2;
  expectEqualsBruteForce(model, pos, neg, p, "outliers");
  const DensityResult r = estimateDensity(model, pos, neg, p);
  EXPECT_EQ(r.nPlus[3200] + r.nMinus[3200], 0u);
  EXPECT_TRUE(std::isnan(r.F[3201]));
  EXPECT_EQ(r.nPlus[3202], 1u);  // the A+ at the far point itself
  // Nothing finite at all, and no events at all.
  const std::vector<Eigen::Vector3d> none = {{NAN, 0, 0}, {0, inf, 0}};
  expectEqualsBruteForce(none, pos, neg, p, "no finite model point");
  expectEqualsBruteForce(model, {}, {}, p, "no events");
  EXPECT_THROW(estimateDensity(model, pos, {{0, 0, inf}}, p), Error);
}

TEST(Density, ChunksOfTheModelAgreeOnEqualDistances) {
  // The model is split into chunks with a tree each (at least 20,000 points; with three threads
  // 60,000 points make three). Three copies of one point set, one per chunk: each A+ has three
  // nearest model points at the same distance, and like the brute force the peak must take the
  // first.
  Random rng(37);
  std::vector<Eigen::Vector3d> once, model, pos, neg;
  for (int i = 0; i < 20000; ++i)
    once.emplace_back(rng.uniform(0, 0.2), rng.uniform(0, 0.2), rng.uniform(0, 0.01));
  for (int copy = 0; copy < 3; ++copy) model.insert(model.end(), once.begin(), once.end());
  for (int i = 0; i < 300; ++i)
    (i % 3 ? neg : pos)
        .emplace_back(rng.uniform(0, 0.2), rng.uniform(0, 0.2), rng.uniform(-0.01, 0.02));
  for (int i = 0; i < 20; ++i)
    pos.push_back(once[static_cast<std::size_t>(i) * 991]);  // on model points
  DensityParams p;
  p.peakMinEvidence = 1;
  const DensityResult b = estimateDensityBruteForce(model, pos, neg, p);
  for (int threads : {1, 2, 3, 4}) {
    p.threads = threads;
    expectSameResult(estimateDensity(model, pos, neg, p), b,
                     "copies, threads " + std::to_string(threads));
  }
  ASSERT_GE(b.peak.highest, 0);
  EXPECT_LT(b.peak.highest, 20000);
}

TEST(Density, EqualsBruteForceOverSeveralChunksOnOneThread) {
  // More points than one chunk holds (2^18) on one thread; few events keep the brute force short.
  Random rng(41);
  std::vector<Eigen::Vector3d> model, pos, neg;
  for (int i = 0; i < 300000; ++i) model.push_back(onBoxSurface(rng));
  for (int i = 0; i < 60; ++i) (i % 3 ? neg : pos).push_back(onBoxSurface(rng));
  DensityParams p;
  p.peakMinEvidence = 2;
  p.threads = 1;
  expectSameResult(estimateDensity(model, pos, neg, p),
                   estimateDensityBruteForce(model, pos, neg, p), "300,000 points");
}

// densitySpread against F counted by hand under each of two hypotheses that place the events
// 5 cm apart: where both define F the spread is max - min exactly, where one does it is 0, where
// none does it is NaN; one hypothesis gives 0 wherever F is defined.
TEST(DensitySpread, IsTheRangeOfFOverTheHypotheses) {
  std::vector<Eigen::Vector3d> model;
  for (int i = -20; i <= 40; ++i) model.emplace_back(0.01 * i, 0.003 * (i % 3), 0);
  model.emplace_back(1, 1, 1);  // beyond every event under both
  const std::vector<Eigen::Vector3d> pos = {{0.0, 0, 0}, {0.02, 0.01, 0}};
  const std::vector<Eigen::Vector3d> neg = {{0.08, 0, 0}, {0.1, -0.01, 0}, {0.09, 0, 0.01}};
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity(), b = Eigen::Matrix4d::Identity();
  b.topRightCorner<3, 1>() = Eigen::Vector3d(0.05, 0, 0);
  DensityParams p;  // d = 6 cm, min evidence 1
  // F by brute force, events placed as the hypothesis places them.
  auto handF = [&](const Eigen::Matrix4d& t, std::size_t i) {
    std::uint32_t plus = 0, minus = 0;
    for (const auto& e : pos) plus += ((t * e.homogeneous()).head<3>() - model[i]).squaredNorm() <= p.radius * p.radius;
    for (const auto& e : neg) minus += ((t * e.homogeneous()).head<3>() - model[i]).squaredNorm() <= p.radius * p.radius;
    const std::uint32_t total = plus + minus;
    return total >= 1 ? static_cast<float>(double(plus) / total) : std::numeric_limits<float>::quiet_NaN();
  };
  const std::vector<float> spread = densitySpread(model, pos, neg, {a, b}, p);
  ASSERT_EQ(spread.size(), model.size());
  int both = 0, one = 0, none = 0, changed = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const float fa = handF(a, i), fb = handF(b, i);
    SCOPED_TRACE("model point " + std::to_string(i));
    if (!std::isnan(fa) && !std::isnan(fb)) {
      ++both;
      EXPECT_EQ(spread[i], std::max(fa, fb) - std::min(fa, fb));
      changed += spread[i] > 0;
    } else if (!std::isnan(fa) || !std::isnan(fb)) {
      ++one;
      EXPECT_EQ(spread[i], 0.0f);
    } else {
      ++none;
      EXPECT_TRUE(std::isnan(spread[i]));
    }
  }
  // Every case occurs on this model.
  EXPECT_GT(both, 5);
  EXPECT_GT(changed, 3);
  EXPECT_GT(one, 3);
  EXPECT_GT(none, 3);
  // The order of the hypotheses does not matter.
  const std::vector<float> reversed = densitySpread(model, pos, neg, {b, a}, p);
  for (std::size_t i = 0; i < model.size(); ++i)
    EXPECT_TRUE(reversed[i] == spread[i] || (std::isnan(reversed[i]) && std::isnan(spread[i])));
  // One hypothesis: 0 wherever its F is defined, NaN elsewhere.
  const std::vector<float> single = densitySpread(model, pos, neg, {b}, p);
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (std::isnan(handF(b, i)))
      EXPECT_TRUE(std::isnan(single[i])) << i;
    else
      EXPECT_EQ(single[i], 0.0f) << i;
  }
}

TEST(DensitySpread, BadInputsAreErrors) {
  const std::vector<Eigen::Vector3d> model = {{0, 0, 0}}, pos = {{0.01, 0, 0}}, neg = {};
  DensityParams p;
  auto message = [&](const std::vector<Eigen::Matrix4d>& transforms, const DensityParams& params,
                     const std::vector<Eigen::Vector3d>& m) {
    try {
      densitySpread(m, pos, neg, transforms, params);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const Eigen::Matrix4d id = Eigen::Matrix4d::Identity();
  EXPECT_NE(message({}, p, model).find("at least one registration hypothesis"), std::string::npos);
  Eigen::Matrix4d bad = id;
  bad(0, 3) = std::numeric_limits<double>::infinity();
  EXPECT_NE(message({id, bad}, p, model).find("hypothesis 2's transform is not finite"), std::string::npos)
      << message({id, bad}, p, model);
  EXPECT_NE(message({id}, p, {}).find("no model points"), std::string::npos);
  p.radius = -1;
  EXPECT_NE(message({id}, p, model).find("radius"), std::string::npos);
}
