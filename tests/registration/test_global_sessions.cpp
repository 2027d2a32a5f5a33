// The global search on simulated sessions, against their ground truth, three seeds per row
// (bench/eval_registration runs ten). What is asserted is what issue 14 asks of every row: no
// confident wrong answer; each result right or its error along the directions it reports as
// unconstrained, or the truth among its hypotheses. Per tool, what these seeds give today, with
// the margin stated.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "model/Pipeline.h"
#include "model/Registration.h"
#include "model/RegistrationEvaluation.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;

namespace {

struct Row {
  const char* tool;
  int trials;
};

struct Outcome {
  RegistrationEvaluation e;
  RegistrationResult r;
};

std::vector<Outcome> runRow(const Row& row, const RegistrationParams& params) {
  const ToolModel tool = builtinToolModel(row.tool);
  SamplingOptions o;
  o.count = 20000;
  const PointCloud model = sampleSurface(tool.mesh, o);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : model.points) centroid += p;
  centroid /= static_cast<double>(model.size());
  std::vector<Outcome> out;
  for (std::uint64_t seed : {1, 2, 3}) {
    SimulatorParams sim;
    sim.trials = row.trials;
    sim.seed = seed;
    const Session session = simulateSession(tool, sim);
    Pipeline pipeline(session, model);
    pipeline.detect(DetectionParams{});
    const RegistrationResult r = pipeline.registerEvents(params);
    const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
    Outcome oc{evaluateRegistration(r, truth, model, session.groundTruth->functionalPoint), r};
    std::printf("[ figures  ] %s %d seed %llu: %.1f deg %.1f mm, ADD-S %.1f mm, functional point %.1f mm; "
                "%zu hypotheses (truth among: %d), %zu unconstrained (error along: %d), confident %d; %.2f s\n",
                row.tool, row.trials, static_cast<unsigned long long>(seed), oc.e.rotationErrorDeg,
                1000 * oc.e.translationError, 1000 * oc.e.addS, 1000 * oc.e.functionalPointMoved,
                r.hypotheses.size(), oc.e.truthAmongHypotheses, r.unconstrained.size(), oc.e.unconstrained.along,
                r.confident, r.seconds);
    out.push_back(oc);
  }
  return out;
}

RegistrationParams global() {
  RegistrationParams p;
  p.method = RegistrationParams::Method::Global;
  return p;
}

// Every row: never a confident wrong answer, and every wrong answer says where the truth may be.
void expectHonest(const std::vector<Outcome>& row) {
  for (const auto& o : row) {
    EXPECT_FALSE(o.e.confidentWrong);
    EXPECT_TRUE(o.e.right || o.e.unconstrained.along || o.e.truthAmongHypotheses)
        << "a wrong answer that neither reports the truth as a hypothesis nor its error as unconstrained";
    ASSERT_FALSE(o.r.hypotheses.empty());
    EXPECT_EQ(o.r.hypotheses[0].transform, o.r.transform);
  }
}

int count(const std::vector<Outcome>& row, bool RegistrationEvaluation::*flag) {
  int n = 0;
  for (const auto& o : row) n += o.e.*flag;
  return n;
}

// Measured (2026-12-18): 0.9-5.5 deg, 4.7-8.0 mm; seed 1 is 5.5 deg off with a rotation of
// 6 deg reported unconstrained. At least 2 of 3 within.
TEST(GlobalSessions, Drill40) {
  const auto row = runRow({"drill", 40}, global());
  expectHonest(row);
  EXPECT_GE(count(row, &RegistrationEvaluation::within), 2);
}

// Measured: all three within 3.1 deg / 8.1 mm, the roll about the barrel reported (unbounded
// or 14-106 deg). All three right; the roll reported in each.
TEST(GlobalSessions, Flashlight60) {
  const auto row = runRow({"flashlight", 60}, global());
  expectHonest(row);
  EXPECT_EQ(count(row, &RegistrationEvaluation::right), 3);
  for (const auto& o : row) EXPECT_FALSE(o.r.unconstrained.empty()) << "the roll about the barrel";
}

// Measured: the stapler turned round (168-177 deg) ranks first, the truth within the noise of
// it among 8 hypotheses: not confident. The truth among the hypotheses in all three.
TEST(GlobalSessions, Stapler60) {
  const auto row = runRow({"stapler", 60}, global());
  expectHonest(row);
  EXPECT_EQ(count(row, &RegistrationEvaluation::truthAmongHypotheses), 3);
  for (const auto& o : row) EXPECT_FALSE(o.r.confident);
}

}  // namespace
