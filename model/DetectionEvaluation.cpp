#include "DetectionEvaluation.h"

#include <algorithm>
#include <cmath>

#include "Error.h"

namespace actuate {

DetectionEvaluation evaluateDetection(const Session& session, const DetectionResult& result) {
  if (!session.groundTruth) throw Error("the session has no ground truth to compare with");
  DetectionEvaluation ev;
  std::map<int, const GroundTruthTrial*> truthByTrial;
  for (const auto& t : session.groundTruth->trials) truthByTrial[t.trial] = &t;
  double delay = 0;
  int delays = 0;
  for (const auto& det : result.trials) {
    const auto it = truthByTrial.find(det.trial);
    if (it == truthByTrial.end()) continue;
    const GroundTruthTrial& truth = *it->second;
    ++ev.trialsCompared;
    ev.actuation.add(truth.actuated, det.actuated);
    if (truth.actuated && det.actuated && truth.actuationTime) {
      delay += std::abs(det.actuationTime - *truth.actuationTime);
      ++delays;
    }
    for (const auto& touch : det.touches) {
      const std::string& name = session.arrays[static_cast<std::size_t>(touch.array)].name;
      const bool touched =
          std::find(truth.touched.begin(), truth.touched.end(), name) != truth.touched.end();
      ev.touch[name].add(touched, touch.touched);
      ev.touchAll.add(touched, touch.touched);
    }
  }
  ev.meanActuationDelay = delays ? delay / delays : std::nan("");
  return ev;
}

}  // namespace actuate
