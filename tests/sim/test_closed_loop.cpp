// The closed loop of issue 15 on simulated sessions (bench_explore measures it over seeds; these
// are the cases it found, kept as regression tests):
// - a drill session of 60 trials whose registration leaves a direction unconstrained: following
//   the suggested touches settles it (confident and right against the simulator's ground truth)
//   within 3 rounds of 5, and the same number of reachable touches drawn at random does not;
// - a stapler session of 60 trials registered half a turn wrong: the loop may not settle it
//   (the built-in stapler is two boxes, nearly symmetric under three half turns at the scale
//   of the arm's 3 mm forward-kinematics error), but no round may claim a confident answer
//   that the truth contradicts.
#include <gtest/gtest.h>

#include "model/Mesh.h"
#include "sim/ClosedLoop.h"

namespace actuate {
namespace {

struct Loop {
  ToolModel tool;
  PointCloud model;
  SimulatorParams sim;
  Loop(ToolModel t, std::uint64_t seed) : tool(std::move(t)) {
    SamplingOptions so;
    so.count = 20000;
    model = sampleSurface(tool.mesh, so);
    sim.trials = 60;
    sim.seed = seed;
  }
  ExploreResult run(bool random, std::vector<int>* trialCounts = nullptr) const {
    ExploreParams p;
    p.rounds = 3;
    p.touchesPerRound = 5;
    p.pipeline.registration.method = RegistrationParams::Method::Global;
    p.pipeline.suggest.random = random;
    p.pipeline.suggest.randomSeed = sim.seed;  // as bench_explore draws them
    return exploreLoop(tool, sim, model, p, [&](const ExploreRound&, const Session& s, Pipeline&) {
      if (trialCounts) trialCounts->push_back(static_cast<int>(s.trials.size()));
      return true;
    });
  }
};

TEST(ClosedLoop, SuggestedTouchesSettleADrillThatRandomTouchesDoNot) {
  const Loop loop(makeDrill(), 4);
  std::vector<int> trials;
  const ExploreResult suggested = loop.run(false, &trials);
  ASSERT_FALSE(suggested.rounds.empty());
  const ExploreRound& first = suggested.rounds.front();
  EXPECT_FALSE(first.confident) << "the 60-trial session must start with something unconstrained";
  EXPECT_FALSE(first.registration.unconstrained.empty());
  ASSERT_GE(suggested.settledAt, 1) << "suggested touches did not settle it within 3 rounds";
  EXPECT_LE(suggested.settledAt, 3);
  const ExploreRound& last = suggested.rounds.back();
  EXPECT_TRUE(last.confident && last.right);
  EXPECT_LT(last.evaluation.rotationErrorDeg, 5.0);
  EXPECT_LT(last.evaluation.translationError, 0.01);
  // Each round appended the touches of the one before as trials of the same session.
  ASSERT_EQ(trials.size(), suggested.rounds.size());
  for (std::size_t i = 1; i < trials.size(); ++i)
    EXPECT_EQ(trials[i], trials[i - 1] + static_cast<int>(suggested.rounds[i - 1].touches.size()));

  const ExploreResult random = loop.run(true);
  EXPECT_LT(random.settledAt, 0) << "random touches settled it too (round " << random.settledAt
                                 << "): the test no longer tells suggestions from chance";
  EXPECT_FALSE(random.confidentWrong);
}

TEST(ClosedLoop, AStaplerRegisteredHalfATurnWrongIsNeverClaimedConfident) {
  const Loop loop(makeStapler(), 2);
  const ExploreResult suggested = loop.run(false);
  ASSERT_FALSE(suggested.rounds.empty());
  EXPECT_FALSE(suggested.rounds.front().right) << "the case is a wrong first registration";
  for (const ExploreRound& r : suggested.rounds) {
    EXPECT_FALSE(r.confident && !r.right) << "round " << r.round << ": confident and wrong ("
                                          << r.evaluation.rotationErrorDeg << " deg)";
  }
  EXPECT_FALSE(suggested.confidentWrong);
}

}  // namespace
}  // namespace actuate
