// Registration and the density peak on simulated sessions with default parameters, against the
// sessions' ground truth, on three fixed seeds per tool. The counts and bounds are what these
// seeds give today (deterministic), with the margin stated at each: a count that changes, or an
// error that grows past its bound, fails. They stay below 100 % where the tool's shape leaves the
// registration undetermined (docs/registration.md: the flashlight's roll about its barrel, the
// stapler's flat arm); bench/eval_registration measures ten seeds per tool.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "model/DensityEstimator.h"
#include "model/Error.h"
#include "model/Pipeline.h"
#include "model/Random.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;

namespace {

constexpr double kRotationToleranceDeg = 5.0;
constexpr double kTranslationTolerance = 0.01;  // m

struct Outcome {
  std::uint64_t seed = 0;
  double autoRotation = 0, autoTranslation = 0, autoSeconds = 0;
  double seededRotation = 0, seededTranslation = 0;
  bool autoConverged = false, autoCapHit = false, seededConverged = false, seededCapHit = false;
  DensityResult density;  // with the seeded registration
  bool autoWithin() const {
    return autoRotation <= kRotationToleranceDeg && autoTranslation <= kTranslationTolerance;
  }
  bool seededWithin() const {
    return seededRotation <= kRotationToleranceDeg && seededTranslation <= kTranslationTolerance;
  }
};

// A manual seed as eval_registration makes it: the true transform turned by `degrees` about a
// random axis and moved by `metres` in a random direction, in the model frame.
Eigen::Matrix4d perturbed(const Eigen::Matrix4d& truth, double degrees, double metres, Random& rng) {
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  Eigen::Vector3d direction(rng.normal(), rng.normal(), rng.normal());
  Eigen::Matrix4d delta = Eigen::Matrix4d::Identity();
  delta.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  delta.topRightCorner<3, 1>() = metres * direction.normalized();
  return delta * truth;
}

Outcome runSession(const ToolModel& tool, const PointCloud& model, std::uint64_t seed) {
  SimulatorParams sim;
  sim.trials = 120;
  sim.seed = seed;
  const Session session = simulateSession(tool, sim);
  const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
  Pipeline pipeline(session, model);
  pipeline.detect(DetectionParams{});
  Outcome o;
  o.seed = seed;
  const RegistrationResult automatic = pipeline.registerEvents(RegistrationParams{});
  o.autoRotation = rotationErrorDeg(automatic.transform, truth);
  o.autoTranslation = translationError(automatic.transform, truth);
  o.autoSeconds = automatic.seconds;
  o.autoConverged = automatic.converged;
  o.autoCapHit = automatic.iterationCapHit;
  Random rng(1000 + seed);
  ManualSeed manual;
  manual.transform = perturbed(truth, 15.0, 0.03, rng);
  const RegistrationResult seeded = pipeline.registerEvents(RegistrationParams{}, manual);
  o.seededRotation = rotationErrorDeg(seeded.transform, truth);
  o.seededTranslation = translationError(seeded.transform, truth);
  o.seededConverged = seeded.converged;
  o.seededCapHit = seeded.iterationCapHit;
  o.density = pipeline.density(DensityParams{});
  return o;
}

// The sessions of one tool, two at a time (each has its own pipeline, so they share nothing).
std::vector<Outcome> runSessions(const ToolModel& tool, const PointCloud& model,
                                 const std::vector<std::uint64_t>& seeds) {
  std::vector<Outcome> out;
  for (std::size_t i = 0; i < seeds.size(); i += 2) {
    std::vector<std::future<Outcome>> batch;
    for (std::size_t j = i; j < std::min(seeds.size(), i + 2); ++j)
      batch.push_back(std::async(std::launch::async, runSession, std::cref(tool), std::cref(model), seeds[j]));
    for (auto& f : batch) out.push_back(f.get());
  }
  return out;
}

PointCloud modelCloud(const ToolModel& tool) {
  SamplingOptions sampling;
  sampling.count = 20000;
  return sampleSurface(tool.mesh, sampling);
}

int count(const std::vector<Outcome>& outcomes, bool (Outcome::*within)() const) {
  return static_cast<int>(std::count_if(outcomes.begin(), outcomes.end(),
                                        [&](const Outcome& o) { return (o.*within)(); }));
}

void printRegistration(const char* tool, const std::vector<Outcome>& outcomes) {
  double seconds = 0;
  for (const Outcome& o : outcomes) {
    std::printf("[ figures  ] %s seed %llu: automatic %.2f deg %.1f mm (%.1f s, converged %d, cap %d), "
                "seeded %.2f deg %.1f mm (converged %d, cap %d)\n",
                tool, static_cast<unsigned long long>(o.seed), o.autoRotation,
                o.autoTranslation * 1000, o.autoSeconds, o.autoConverged, o.autoCapHit,
                o.seededRotation, o.seededTranslation * 1000, o.seededConverged, o.seededCapHit);
    seconds += o.autoSeconds;
  }
  std::printf("[ figures  ] %s: automatic %d/%zu, seeded %d/%zu within 5 deg and 1 cm; automatic "
              "%.1f s on average\n",
              tool, count(outcomes, &Outcome::autoWithin), outcomes.size(),
              count(outcomes, &Outcome::seededWithin), outcomes.size(), seconds / outcomes.size());
}

double distanceTo(const PointCloud& model, std::ptrdiff_t index, const Eigen::Vector3d& p) {
  if (index < 0) return std::numeric_limits<double>::infinity();
  return (model.points[static_cast<std::size_t>(index)] - p).norm();
}

}  // namespace

// A session without a model: the pipeline detects, and registration and density refuse with an
// Error that asks for the model (the constructor used to refuse the empty target outright, and
// the density read past an empty model cloud).
TEST(Pipeline, WithoutAModelDetectsAndRefusesRegistrationAndDensity) {
  SimulatorParams sim;
  sim.trials = 6;
  sim.seed = 6;
  const Session session = simulateSession(makeDrill(), sim);
  std::unique_ptr<Pipeline> pipeline;
  ASSERT_NO_THROW(pipeline = std::make_unique<Pipeline>(session, PointCloud{}));
  const DetectionResult& detection = pipeline->detect(DetectionParams{});
  EXPECT_EQ(detection.trials.size(), session.trials.size());
  EXPECT_FALSE(detection.clouds.tactile.empty());
  auto expectRefusal = [](const std::function<void()>& stage, const char* what) {
    try {
      stage();
      ADD_FAILURE() << what << " ran without a model";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no model points: open a model"), std::string::npos)
          << what << ": " << e.what();
    }
  };
  expectRefusal([&] { pipeline->registerEvents(RegistrationParams{}); }, "registration");
  ManualSeed seed;
  seed.transform = Eigen::Matrix4d::Identity();
  expectRefusal([&] { pipeline->registerEvents(RegistrationParams{}, seed); }, "seeded ICP");
  expectRefusal([&] { pipeline->density(DensityParams{}); }, "density");
  EXPECT_EQ(pipeline->registration(), nullptr);
  // Detection goes on working after the refusals.
  DetectionParams lower;
  lower.tactile.sigma = 2.0;
  EXPECT_EQ(pipeline->detect(lower).trials.size(), session.trials.size());
}

TEST(RegistrationAccuracy, DrillRegistersAndItsPeakFindsTheTrigger) {
  const ToolModel tool = makeDrill();
  const PointCloud model = modelCloud(tool);
  const std::vector<Outcome> outcomes = runSessions(tool, model, {1, 2, 3});
  printRegistration("drill", outcomes);
  // Measured: automatic and seeded 3/3 within 5 deg and 1 cm; rotation errors 2.50-3.34 deg,
  // translation 3.4-9.5 mm (the simulated forward-kinematics error); peaks 2.2-4.1 mm from the
  // trigger. Bounds: 4 deg, and 6 mm for the peak.
  EXPECT_EQ(count(outcomes, &Outcome::autoWithin), 3);
  EXPECT_EQ(count(outcomes, &Outcome::seededWithin), 3);
  for (const Outcome& o : outcomes) {
    EXPECT_LE(o.autoRotation, 4.0) << "seed " << o.seed;
    EXPECT_LE(o.seededRotation, 4.0) << "seed " << o.seed;
    EXPECT_TRUE(o.autoConverged && o.seededConverged) << "seed " << o.seed;
    const double peak = distanceTo(model, o.density.peak.index, tool.functionalPoint);
    std::printf("[ figures  ] drill seed %llu: F peak %.1f mm from the trigger (%zu A+ votes)\n",
                static_cast<unsigned long long>(o.seed), peak * 1000, o.density.peak.votes);
    EXPECT_LE(peak, 0.006) << "seed " << o.seed;
  }
}

TEST(RegistrationAccuracy, FlashlightsHighRegionCoversTheSwitch) {
  const ToolModel tool = makeFlashlight();
  const PointCloud model = modelCloud(tool);
  const std::vector<Outcome> outcomes = runSessions(tool, model, {1, 2, 3});
  printRegistration("flashlight", outcomes);
  // The barrel is a cylinder: only the 1 cm switch button fixes the roll about its axis, so a
  // seed's roll error mostly survives ICP (see docs/registration.md). Measured: automatic 1/3
  // (seed 1; seed 2 is rolled 15 deg, seed 3 upside down), seeded 1/3 (seed 1; seeds 2 and 3
  // rolled 16.8 and 5.9 deg), seeded translation errors 4.3-5.7 mm. Bounds: the counts, the
  // seeded roll 18 deg and translation 7 mm.
  EXPECT_EQ(count(outcomes, &Outcome::autoWithin), 1);
  EXPECT_EQ(count(outcomes, &Outcome::seededWithin), 1);
  for (const Outcome& o : outcomes) {
    EXPECT_LE(o.seededRotation, 18.0) << "seed " << o.seed;
    EXPECT_LE(o.seededTranslation, 0.007) << "seed " << o.seed;
  }
  // Measured: the high region reaches 56.0-59.6 mm from the switch (the robot explores within
  // 5 cm of it, and F's window is 6 cm), the peak 4.2-10.1 mm. Bounds 62 and 12 mm.
  const double reach = 0.062, peakReach = 0.012;
  for (const Outcome& o : outcomes) {
    const DensityResult& d = o.density;
    // The high region: F within 10 % of its maximum, where the evidence suffices for the peak.
    const auto enough = [&](std::size_t i) {
      return d.nPlus[i] + d.nMinus[i] >= static_cast<std::uint32_t>(DensityParams{}.peakMinEvidence);
    };
    float highest = 0;
    for (std::size_t i = 0; i < model.size(); ++i)
      if (enough(i)) highest = std::max(highest, d.F[i]);
    double farthest = 0;
    for (std::size_t i = 0; i < model.size(); ++i)
      if (enough(i) && d.F[i] >= 0.9f * highest)
        farthest = std::max(farthest, (model.points[i] - tool.functionalPoint).norm());
    const double peak = distanceTo(model, d.peak.index, tool.functionalPoint);
    std::printf("[ figures  ] flashlight seed %llu: high region reaches %.1f mm from the switch, "
                "peak %.1f mm\n",
                static_cast<unsigned long long>(o.seed), farthest * 1000, peak * 1000);
    EXPECT_LE(farthest, reach) << "seed " << o.seed;
    EXPECT_LE(peak, peakReach) << "seed " << o.seed;
  }
}

TEST(RegistrationAccuracy, StaplersDensityRisesAlongTheArm) {
  const ToolModel tool = makeStapler();
  const PointCloud model = modelCloud(tool);
  const std::vector<Outcome> outcomes = runSessions(tool, model, {1, 2, 3});
  printRegistration("stapler", outcomes);
  // The palm only touches the arm's flat top: nothing fixes where along it C lies, nor which way
  // round; a seed's slide mostly survives ICP (see docs/registration.md). Measured: automatic
  // 0/3 (seed 1 slid 27 mm, seeds 2 and 3 turned 178 deg), seeded 1/3 (seed 2: 3.2 deg 2.5 mm;
  // seed 3 6.0 deg, seed 1 88 deg). The counts are asserted as they are.
  EXPECT_EQ(count(outcomes, &Outcome::autoWithin), 0);
  EXPECT_EQ(count(outcomes, &Outcome::seededWithin), 1);
  // The arm's top face: upward points above the base, split into thirds along the arm.
  const Eigen::Vector3d along = (tool.functionalPoint - tool.exploreCentre).normalized();
  std::vector<std::size_t> top;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < model.size(); ++i)
    if (model.normals[i].z() > 0.99 && model.points[i].z() > 0.02) {
      top.push_back(i);
      lo = std::min(lo, model.points[i].dot(along));
      hi = std::max(hi, model.points[i].dot(along));
    }
  ASSERT_GT(top.size(), 100u);
  for (const Outcome& o : outcomes) {
    double sum[3] = {0, 0, 0};
    int n[3] = {0, 0, 0};
    for (std::size_t i : top) {
      if (std::isnan(o.density.F[i])) continue;
      const int third = std::min(2, static_cast<int>(3 * (model.points[i].dot(along) - lo) / (hi - lo)));
      sum[third] += o.density.F[i];
      ++n[third];
    }
    ASSERT_GT(n[0] * n[1] * n[2], 0) << "seed " << o.seed;
    const double back = sum[0] / n[0], middle = sum[1] / n[1], front = sum[2] / n[2];
    std::printf("[ figures  ] stapler seed %llu: mean F along the arm %.2f (back) %.2f %.2f (front)\n",
                static_cast<unsigned long long>(o.seed), back, middle, front);
    EXPECT_LT(back, middle) << "seed " << o.seed;
    EXPECT_LT(middle, front) << "seed " << o.seed;
    // Measured: back 0.01-0.02, middle 0.15-0.24, front 0.46-0.49.
    EXPECT_LE(back, 0.05) << "seed " << o.seed;
    EXPECT_GE(middle, 0.10) << "seed " << o.seed;
    EXPECT_LE(middle, 0.30) << "seed " << o.seed;
    EXPECT_GE(front, 0.42) << "seed " << o.seed;
  }
}

// Pipeline::density fills the spread from the registration's hypotheses: none before a
// registration; after one, densitySpread over its hypotheses (0 wherever F is defined when
// there is one), recomputed when a new registration brings other hypotheses.
TEST(Pipeline, DensitySpreadFollowsTheRegistrationsHypotheses) {
  const ToolModel tool = makeStapler();
  SimulatorParams sim;
  sim.trials = 40;
  sim.seed = 3;
  const Session session = simulateSession(tool, sim);
  const PointCloud model = modelCloud(tool);
  Pipeline pipeline(session, model);
  pipeline.detect(DetectionParams{});
  EXPECT_TRUE(pipeline.density(DensityParams{}).spread.empty());
  std::vector<Eigen::Vector3d> pos, neg;
  for (const auto& p : pipeline.detection()->clouds.positive) pos.push_back(p.position);
  for (const auto& p : pipeline.detection()->clouds.negative) neg.push_back(p.position);
  const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
  Random rng(5);
  int several = 0;
  for (const Eigen::Matrix4d& start : {truth, perturbed(truth, 10.0, 0.02, rng)}) {
    ManualSeed seed;
    seed.transform = start;
    const RegistrationResult& r = pipeline.registerEvents(RegistrationParams{}, seed);
    std::vector<Eigen::Matrix4d> transforms;
    for (const auto& h : r.hypotheses) transforms.push_back(h.transform);
    ASSERT_FALSE(transforms.empty());
    several += transforms.size() > 1;
    const DensityResult& d = pipeline.density(DensityParams{});
    const std::vector<float> expected = densitySpread(model.points, pos, neg, transforms, DensityParams{});
    ASSERT_EQ(d.spread.size(), model.size());
    std::size_t wrong = 0, nonZero = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      wrong += !(d.spread[i] == expected[i] || (std::isnan(d.spread[i]) && std::isnan(expected[i])));
      // Defined exactly where F is (the best hypothesis is the registration's transform).
      wrong += std::isnan(d.spread[i]) && !std::isnan(d.F[i]);
      nonZero += d.spread[i] > 0;
    }
    EXPECT_EQ(wrong, 0u);
    if (transforms.size() == 1) {
      EXPECT_EQ(nonZero, 0u);
    }
    std::printf("[ figures  ] %zu hypothesis(es): F changes at %zu of %zu model points\n", transforms.size(),
                nonZero, model.size());
  }
  std::printf("[ figures  ] %d of 2 registrations had several hypotheses\n", several);
  EXPECT_GE(several, 1) << "the case of several hypotheses went untested";
}
