#pragma once
// The closed loop of issue 15, in the simulator: register a simulated session, suggest where to
// touch next, simulate those touches (probe trials appended to the same session: same seed, same
// object pose, same earlier trials), register again. The CLI's `explore`, bench_explore and the
// closed-loop tests run it; a round's callback writes what a caller wants to keep.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "model/Mesh.h"
#include "model/NextTouches.h"
#include "model/Pipeline.h"
#include "model/RegistrationEvaluation.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

namespace actuate {

struct ExploreParams {
  int rounds = 3;            // rounds of new touches after the first registration
  int touchesPerRound = 5;
  PipelineParams pipeline;   // detection, registration (its method), suggestions (count is set
                             // to touchesPerRound; pipeline.suggest.random picks the baseline)
  RegistrationTolerance tolerance;
};

struct ExploreRound {
  int round = 0;     // 0: the session as simulated first
  int trials = 0;    // trials of the session registered in this round
  int probes = 0;    // of which probe trials
  RegistrationResult registration;
  RegistrationEvaluation evaluation;
  bool confident = false;
  bool right = false;
  // The touches suggested after this round's registration (empty in the last round or when
  // the registration is confident).
  std::vector<NextTouch> touches;
  double seconds = 0;  // simulation, detection, registration and suggestion of this round
};

struct ExploreResult {
  std::vector<ExploreRound> rounds;
  // The first round whose registration is confident and right (-1: none). The loop stops at
  // the first confident round, right or wrong: a confident result is what a user would keep.
  int settledAt = -1;
  bool confidentWrong = false;  // it stopped confident and wrong
};

// Runs the loop from `sim` (its probes are kept and the new ones appended). `model` is the
// registration's model cloud (model frame, with normals for the score's terms). `onRound` is
// called after each round with the session and pipeline of that round; it may return false to
// stop (cancel). Throws Error when a round cannot register (no touch, no model points).
ExploreResult exploreLoop(const ToolModel& tool, SimulatorParams sim, const PointCloud& model,
                          const ExploreParams& params,
                          const std::function<bool(const ExploreRound&, const Session&, Pipeline&)>& onRound = {});

// The robot-frame probes of touches (their robot points, approaches and arrays).
std::vector<ProbeTouch> probesOf(const std::vector<NextTouch>& touches);

}  // namespace actuate
