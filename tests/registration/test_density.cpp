#include <gtest/gtest.h>

#include <cmath>

#include "model/DensityEstimator.h"
#include "model/Error.h"
#include "model/Random.h"

using namespace actuate;

TEST(Density, CountsWithinRadiusAndLeavesNoEvidenceUndefined) {
  const std::vector<Eigen::Vector3d> model = {{0, 0, 0}, {0.05, 0, 0}, {1, 1, 1}};
  const std::vector<Eigen::Vector3d> pos = {{0.01, 0, 0}, {0.0, 0.059, 0}};
  const std::vector<Eigen::Vector3d> neg = {{0.1, 0, 0}, {-0.061, 0, 0}};
  DensityParams p;  // d = 6 cm
  const DensityResult r = estimateDensity(model, pos, neg, p);
  EXPECT_EQ(r.nPlus[0], 2u);
  EXPECT_EQ(r.nMinus[0], 0u);  // the negative at 6.1 cm is outside
  EXPECT_FLOAT_EQ(r.F[0], 1.0f);
  EXPECT_EQ(r.nPlus[1], 1u);   // (0, 0.059, 0) is 7.7 cm from (0.05, 0, 0)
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
  for (int i = 0; i < 30000; ++i) model.emplace_back(rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1), rng.uniform(0, 0.2));
  for (int i = 0; i < 300; ++i)
    (i % 3 ? neg : pos).emplace_back(rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1), rng.uniform(0, 0.2));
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
