#include "sim/ClosedLoop.h"

#include <chrono>

#include "model/Error.h"

namespace actuate {

std::vector<ProbeTouch> probesOf(const std::vector<NextTouch>& touches) {
  std::vector<ProbeTouch> out;
  out.reserve(touches.size());
  for (const NextTouch& t : touches) out.push_back({t.robotPoint, t.robotApproach, t.array});
  return out;
}

ExploreResult exploreLoop(const ToolModel& tool, SimulatorParams sim, const PointCloud& model,
                          const ExploreParams& params,
                          const std::function<bool(const ExploreRound&, const Session&, Pipeline&)>& onRound) {
  if (params.rounds < 0) throw Error("explore: rounds must be at least 0");
  if (params.touchesPerRound < 1) throw Error("explore: touches per round must be at least 1");
  SuggestParams suggest = params.pipeline.suggest;
  suggest.count = params.touchesPerRound;
  ExploreResult out;
  for (int round = 0; round <= params.rounds; ++round) {
    const auto start = std::chrono::steady_clock::now();
    const Session session = simulateSession(tool, sim);
    if (!session.groundTruth) throw Error("explore: the simulator wrote no ground truth");
    Pipeline pipeline(session, model);
    const DetectionResult& detection = pipeline.detect(params.pipeline.detection);
    if (detection.clouds.tactile.empty())
      throw Error("explore: round " + std::to_string(round) + " detected no touch");
    ExploreRound r;
    r.round = round;
    r.trials = static_cast<int>(session.trials.size());
    r.probes = static_cast<int>(sim.probes.size());
    r.registration = pipeline.registerEvents(params.pipeline.registration);
    r.evaluation = evaluateRegistration(r.registration, session.groundTruth->modelFromRobot, model,
                                        session.groundTruth->functionalPoint, params.tolerance);
    r.confident = r.registration.confident;
    r.right = r.evaluation.right;
    if (!r.confident && round < params.rounds) {
      // A different draw per round for the random baseline, the same for the same seed.
      SuggestParams s = suggest;
      s.randomSeed = suggest.randomSeed * 1000003u + static_cast<std::uint64_t>(round);
      r.touches = pipeline.nextTouches(s);
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.rounds.push_back(r);
    if (onRound && !onRound(out.rounds.back(), session, pipeline)) throw Error("cancelled");
    if (r.confident) {
      if (r.right) out.settledAt = round;
      out.confidentWrong = !r.right;
      break;
    }
    if (r.touches.empty()) break;  // nothing reachable gains anything: the loop cannot go on
    const auto probes = probesOf(r.touches);
    sim.probes.insert(sim.probes.end(), probes.begin(), probes.end());
  }
  return out;
}

}  // namespace actuate
