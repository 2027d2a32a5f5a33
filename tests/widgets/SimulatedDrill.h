#pragma once
// One small simulated drill session shared by the tests of a process: 6 trials with seed 6, of
// which the simulator actuates trials 0, 3 and 5, all touched by f1, f2 and f3. Simulated once
// and detected with the paper's parameters (about half a second).
#include <memory>

#include "model/EventDetector.h"
#include "model/Session.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

namespace actuate::testing {

struct SimulatedDrill {
  Session session;
  DetectionParams params;
  std::unique_ptr<EventDetector> detector;
  DetectionResult result;
};

inline const SimulatedDrill& simulatedDrill() {
  static const SimulatedDrill* drill = [] {
    auto* d = new SimulatedDrill;
    SimulatorParams sim;
    sim.trials = 6;
    sim.seed = 6;
    d->session = simulateSession(builtinToolModel("drill"), sim);
    d->detector = std::make_unique<EventDetector>(d->session);
    d->result = d->detector->detect(d->params);
    return d;
  }();
  return *drill;
}

// The trial the screenshots show: actuated, and not the first (whose background starts at 1 s).
constexpr std::size_t kShownTrial = 3;

}  // namespace actuate::testing
