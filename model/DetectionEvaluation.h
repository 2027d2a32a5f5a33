#pragma once
// Detections against a simulated session's ground truth: precision and recall of actuation per
// trial and of touch per array, and how far detected times are from the true ones.
#include <map>
#include <string>

#include "EventDetector.h"
#include "Session.h"

namespace actuate {

struct Confusion {
  int truePositive = 0, falsePositive = 0, falseNegative = 0, trueNegative = 0;
  // 1 when there is nothing to find or nothing was claimed (no evidence of error).
  double precision() const {
    return truePositive + falsePositive ? double(truePositive) / (truePositive + falsePositive) : 1.0;
  }
  double recall() const {
    return truePositive + falseNegative ? double(truePositive) / (truePositive + falseNegative) : 1.0;
  }
  void add(bool truth, bool detected) {
    if (truth && detected) ++truePositive;
    if (!truth && detected) ++falsePositive;
    if (truth && !detected) ++falseNegative;
    if (!truth && !detected) ++trueNegative;
  }
};

struct DetectionEvaluation {
  Confusion actuation;
  std::map<std::string, Confusion> touch;  // by array name
  Confusion touchAll;                      // all arrays together
  // Mean |detected - true| actuation onset over true positives (s); NaN when none.
  double meanActuationDelay = 0;
  int trialsCompared = 0;
};

// Throws actuate::Error when the session has no ground truth.
DetectionEvaluation evaluateDetection(const Session& session, const DetectionResult& result);

}  // namespace actuate
