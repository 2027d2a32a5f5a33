#include "app/cli/SimulationSetup.h"

#include <filesystem>
#include <limits>

#include "io/ModelIO.h"
#include "model/Error.h"
#include "model/Mesh.h"

namespace actuate {

namespace fs = std::filesystem;

ToolModel toolFromMesh(const std::string& file, const std::string& object,
                       const std::vector<double>& point, double radius,
                       const std::string& behavior, double exploreRadius) {
  if (point.size() != 3)
    throw Error("--functional-point needs three numbers x,y,z (model frame, metres)");
  ToolModel tool;
  tool.mesh = readMesh(file);
  tool.name = object.empty() ? fs::path(file).stem().string() : object;
  tool.behavior = behavior.empty() ? (tool.name == "stapler" ? "press" : "squeeze") : behavior;
  const Eigen::Vector3d p(point[0], point[1], point[2]);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d snapped = p;
  for (const auto& t : tool.mesh.triangles) {
    const Eigen::Vector3d q = closestPointOnTriangle(
        p, tool.mesh.vertices[static_cast<std::size_t>(t[0])],
        tool.mesh.vertices[static_cast<std::size_t>(t[1])],
        tool.mesh.vertices[static_cast<std::size_t>(t[2])]);
    if ((q - p).norm() < best) {
      best = (q - p).norm();
      snapped = q;
    }
  }
  if (best > 0.005)
    throw Error("--functional-point is " + std::to_string(best * 1000) +
                " mm from the surface of " + file + " (at most 5 mm)");
  tool.functionalPoint = snapped;
  tool.functionalRadius = radius;
  tool.exploreCentre = snapped;
  tool.exploreRadius = exploreRadius;
  return tool;
}

SimulatorRecord recordOf(const SimulatorParams& params, const std::string& object,
                         const std::string& model, const std::vector<double>& functionalPoint,
                         double functionalRadius, double exploreRadius, const std::string& behavior) {
  SimulatorRecord r;
  r.seed = params.seed;
  r.trials = params.trials;
  r.object = object;
  r.model = model.empty() ? std::string() : fs::absolute(model).string();
  if (functionalPoint.size() == 3)
    r.functionalPoint = Eigen::Vector3d(functionalPoint[0], functionalPoint[1], functionalPoint[2]);
  r.functionalRadius = functionalRadius;
  r.exploreRadius = exploreRadius;
  r.behavior = behavior;
  r.fkSigma = params.fkPositionSigma;
  r.fkRotationSigmaDeg = params.fkRotationSigmaDeg;
  r.tactileNoise = params.tactileNoise;
  for (const ProbeTouch& p : params.probes) r.probes.push_back({p.point, p.approach, p.array});
  return r;
}

SimulationSetup simulationFromRecord(const SimulatorRecord& record, const std::string& where) {
  SimulationSetup s;
  s.record = record;
  s.params.seed = record.seed;
  s.params.trials = record.trials;
  s.params.fkPositionSigma = record.fkSigma;
  s.params.fkRotationSigmaDeg = record.fkRotationSigmaDeg;
  s.params.tactileNoise = record.tactileNoise;
  for (const SimulatorRecord::Probe& p : record.probes)
    s.params.probes.push_back({p.point, p.approach, p.array});
  if (!record.model.empty()) {
    if (!fs::exists(record.model))
      throw FileError(where, 0, "simulator.model", "'" + record.model + "' no longer exists");
    if (!record.functionalPoint)
      throw FileError(where, 0, "simulator.functional_point", "missing (needed with a model)");
    const Eigen::Vector3d& f = *record.functionalPoint;
    s.tool = toolFromMesh(record.model, record.object, {f.x(), f.y(), f.z()},
                          record.functionalRadius, record.behavior, record.exploreRadius);
  } else {
    s.tool = builtinToolModel(record.object);
  }
  return s;
}

}  // namespace actuate
