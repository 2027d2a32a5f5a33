// Detection with default (paper) parameters on simulated sessions, against their ground truth.
#include <gtest/gtest.h>

#include <cstdio>

#include "model/DetectionEvaluation.h"
#include "model/EventDetector.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;

namespace {

struct Case {
  const char* tool;
  std::uint64_t seed;
};

class SimulatedDetection : public ::testing::TestWithParam<Case> {};

TEST_P(SimulatedDetection, PrecisionAndRecallAtLeast95Percent) {
  const Case c = GetParam();
  SimulatorParams sim;
  sim.trials = 120;
  sim.seed = c.seed;
  const Session session = simulateSession(builtinToolModel(c.tool), sim);
  EventDetector detector(session);
  const DetectionResult result = detector.detect(DetectionParams{});
  const DetectionEvaluation ev = evaluateDetection(session, result);
  ASSERT_EQ(ev.trialsCompared, 120);
  std::printf("[ figures  ] %s seed %llu: actuation P %.3f R %.3f (%d true), touch P %.3f R %.3f,"
              " onset error %.1f ms\n",
              c.tool, static_cast<unsigned long long>(c.seed), ev.actuation.precision(),
              ev.actuation.recall(), ev.actuation.truePositive + ev.actuation.falseNegative,
              ev.touchAll.precision(), ev.touchAll.recall(), ev.meanActuationDelay * 1000);
  for (const auto& [name, conf] : ev.touch)
    std::printf("[ figures  ]   touch %-4s P %.3f R %.3f (%d true)\n", name.c_str(), conf.precision(),
                conf.recall(), conf.truePositive + conf.falseNegative);
  EXPECT_GE(ev.actuation.precision(), 0.95);
  EXPECT_GE(ev.actuation.recall(), 0.95);
  EXPECT_GE(ev.touchAll.precision(), 0.95);
  EXPECT_GE(ev.touchAll.recall(), 0.95);
  // Some trials must actuate and some not, or the figures above say little.
  EXPECT_GE(ev.actuation.truePositive, 5);
  EXPECT_GE(ev.actuation.trueNegative, 5);
  // The detected onset is within a few frames of the tool's sound.
  EXPECT_LT(ev.meanActuationDelay, 0.1);
  // Clouds: one A point per trial in which the actuation array registered a touch (none where it
  // touched nothing, issue 15).
  const int actuationArray = session.arrayIndex(session.actuationArray);
  ASSERT_GE(actuationArray, 0);
  std::size_t touchedTrials = 0;
  for (const TrialDetection& td : result.trials)
    if (td.touches[static_cast<std::size_t>(actuationArray)].touched) ++touchedTrials;
  EXPECT_GE(touchedTrials, 114u);  // the touch recall above, 95 % of 120
  EXPECT_EQ(result.clouds.positive.size() + result.clouds.negative.size(), touchedTrials);
}

INSTANTIATE_TEST_SUITE_P(Tools, SimulatedDetection,
                         ::testing::Values(Case{"drill", 1}, Case{"drill", 2},
                                           Case{"flashlight", 1}, Case{"flashlight", 2},
                                           Case{"stapler", 1}, Case{"stapler", 2}),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           return std::string(p.param.tool) + "_seed" + std::to_string(p.param.seed);
                         });

}  // namespace
