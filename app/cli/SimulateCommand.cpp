// actuate-cli simulate --object drill|flashlight|stapler [--model FILE --functional-point x,y,z]
//                      --trials N --seed S --out DIR
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/CliCommands.h"
#include "app/DemoSession.h"
#include "app/cli/ProgressReporter.h"
#include "io/ModelIO.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

// A tool from a mesh file: the functional point must lie on (within 5 mm of) its surface and is
// snapped onto it, so that the ground truth's "functional point on the surface" holds.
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

}  // namespace

void addSimulateCommand(CLI::App& app) {
  struct Options {
    std::string object, model, behavior, out;
    std::vector<double> functionalPoint;
    double functionalRadius = 0.015;
    double exploreRadius = 0.05;
    SimulatorParams sim;
    bool force = false, quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("simulate", "Write a simulated recorded session with ground truth");
  cmd->add_option("--object", opt->object, "drill, flashlight or stapler (or a name for --model)");
  cmd->add_option("--model", opt->model, "Simulate on this mesh instead of a built-in model")
      ->check(CLI::ExistingFile);
  cmd->add_option("--functional-point", opt->functionalPoint,
                  "With --model: the functional part's centre x,y,z (model frame, m)")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--functional-radius", opt->functionalRadius, "With --model: its size, m")
      ->capture_default_str();
  cmd->add_option("--explore-radius", opt->exploreRadius,
                  "With --model: trials touch within this distance of it, m")
      ->capture_default_str();
  cmd->add_option("--behavior", opt->behavior, "With --model: squeeze or press")
      ->check(CLI::IsMember({"squeeze", "press"}));
  cmd->add_option("--trials", opt->sim.trials, "Behaviour executions")->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", opt->sim.seed, "Random seed: the same seed gives the same files")
      ->capture_default_str();
  cmd->add_option("--fk-sigma", opt->sim.fkPositionSigma,
                  "Forward-kinematics position error per axis, m")->capture_default_str();
  cmd->add_option("--fk-rotation-sigma", opt->sim.fkRotationSigmaDeg,
                  "Forward-kinematics rotation error per axis, degrees")->capture_default_str();
  cmd->add_option("--tactile-noise", opt->sim.tactileNoise, "Tactile noise sigma, raw units")
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Session folder to write")->required();
  cmd->add_flag("--force", opt->force, "Overwrite a session already in --out");
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  cmd->callback([opt] {
    ToolModel tool;
    if (!opt->model.empty()) {
      if (opt->functionalPoint.empty())
        throw Error("--model needs --functional-point x,y,z: where the tool's switch or trigger is");
      tool = toolFromMesh(opt->model, opt->object, opt->functionalPoint, opt->functionalRadius,
                          opt->behavior, opt->exploreRadius);
    } else {
      if (opt->object.empty()) throw Error("give --object drill|flashlight|stapler, or --model FILE");
      tool = builtinToolModel(opt->object);
    }
    const fs::path out(opt->out);
    if (fs::exists(out / "session.json") && !opt->force)
      throw Error(out.string() + " already holds a session; use --force to overwrite it");
    ProgressReporter progress("simulate", opt->quiet);
    writeSimulatedSession(tool, opt->sim, out, [&](double f) { progress(f); });
    std::cout << "wrote a simulated " << tool.name << " session (" << opt->sim.trials
              << " trials, seed " << opt->sim.seed << ") to " << out.string() << "\n";
  });
}

}  // namespace actuate
