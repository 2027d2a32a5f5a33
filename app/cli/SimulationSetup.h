#pragma once
// What `simulate` makes a session from, shared with `simulate --extend` and `explore`: the tool
// (built-in, or a mesh with its functional point), the simulator's parameters and the record
// that ground_truth.json's "simulator" section keeps of them.
#include <string>
#include <vector>

#include "model/Session.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

namespace actuate {

struct SimulationSetup {
  ToolModel tool;
  SimulatorParams params;
  SimulatorRecord record;  // matches tool and params (the probes included)
};

// A tool from a mesh file: the functional point must lie on (within 5 mm of) its surface and is
// snapped onto it, so that the ground truth's "functional point on the surface" holds.
ToolModel toolFromMesh(const std::string& file, const std::string& object,
                       const std::vector<double>& point, double radius,
                       const std::string& behavior, double exploreRadius);

// The record of a setup made from these options (the model path made absolute).
SimulatorRecord recordOf(const SimulatorParams& params, const std::string& object,
                         const std::string& model, const std::vector<double>& functionalPoint,
                         double functionalRadius, double exploreRadius, const std::string& behavior);

// The setup a ground_truth.json's simulator section describes; `where` (the file) names it in
// errors (a model file that no longer exists).
SimulationSetup simulationFromRecord(const SimulatorRecord& record, const std::string& where);

}  // namespace actuate
