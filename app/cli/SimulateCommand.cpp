// actuate-cli simulate --object drill|flashlight|stapler [--model FILE --functional-point x,y,z]
//                      --trials N --seed S [--touches FILE]... --out DIR
// actuate-cli simulate --extend SESSION_DIR --touches FILE [--touches FILE]... --out DIR
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "app/cli/CliCommands.h"
#include "app/DemoSession.h"
#include "app/cli/ProgressReporter.h"
#include "app/cli/SimulationSetup.h"
#include "io/ModelIO.h"
#include "io/SessionReader.h"
#include "io/TouchesFile.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

void addSimulateCommand(CLI::App& app) {
  struct Options {
    std::string object, model, behavior, out;
    std::vector<double> functionalPoint;
    double functionalRadius = 0.015;
    double exploreRadius = 0.05;
    SimulatorParams sim;
    std::vector<std::string> touches;
    std::string extend;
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
  cmd->add_option("--touches", opt->touches,
                  "Append a probe trial per touch of this file (actuate-touches, transform.json or "
                  "report.json); repeatable, in order")
      ->check(CLI::ExistingFile)
      ->take_all();
  cmd->add_option("--extend", opt->extend,
                  "Simulate this session again (its ground_truth.json's simulator section) with "
                  "the --touches appended")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", opt->out, "Session folder to write")->required();
  cmd->add_flag("--force", opt->force, "Overwrite a session already in --out");
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  cmd->callback([opt, cmd] {
    std::optional<SimulationSetup> extended;
    if (!opt->extend.empty()) {
      for (const char* own : {"--object", "--model", "--functional-point", "--functional-radius",
                              "--explore-radius", "--behavior", "--trials", "--seed", "--fk-sigma",
                              "--fk-rotation-sigma", "--tactile-noise"})
        if (cmd->count(own) > 0)
          throw Error(std::string(own) + " cannot be given with --extend: the session's " +
                      "ground_truth.json decides it");
      const fs::path truthFile = fs::path(opt->extend) / "ground_truth.json";
      if (!fs::exists(truthFile))
        throw Error(truthFile.string() + " does not exist: --extend needs a simulated session");
      const GroundTruth truth = readGroundTruth(truthFile);
      if (!truth.simulator)
        throw FileError(truthFile.string(), 0, "simulator",
                        "missing: the session was not written by this version's simulate, so it "
                        "cannot be extended");
      std::error_code ec;
      if (fs::equivalent(opt->extend, opt->out, ec))
        throw Error("--out must be another folder than --extend's " + opt->extend);
      extended = simulationFromRecord(*truth.simulator, truthFile.string());
    }
    SimulationSetup setup;
    if (extended) {
      setup = *extended;
    } else {
      if (!opt->model.empty()) {
        if (opt->functionalPoint.empty())
          throw Error("--model needs --functional-point x,y,z: where the tool's switch or trigger is");
        setup.tool = toolFromMesh(opt->model, opt->object, opt->functionalPoint,
                                  opt->functionalRadius, opt->behavior, opt->exploreRadius);
      } else {
        if (opt->object.empty()) throw Error("give --object drill|flashlight|stapler, or --model FILE");
        setup.tool = builtinToolModel(opt->object);
      }
      setup.params = opt->sim;
    }
    // The probes, file by file in the order given; the hand's arrays are f1, f2, f3 and palm.
    for (const std::string& file : opt->touches)
      for (const NextTouch& t : readTouchesFile(file, {"f1", "f2", "f3", "palm"}))
        setup.params.probes.push_back({t.robotPoint, t.robotApproach, t.array});
    if (extended) {
      setup.record.probes.clear();
      for (const ProbeTouch& p : setup.params.probes)
        setup.record.probes.push_back({p.point, p.approach, p.array});
    } else {
      setup.record = recordOf(setup.params, opt->object.empty() ? setup.tool.name : opt->object,
                              opt->model, opt->functionalPoint, opt->functionalRadius,
                              opt->exploreRadius, opt->behavior);
    }
    const ToolModel& tool = setup.tool;
    const fs::path out(opt->out);
    if (fs::exists(out / "session.json") && !opt->force)
      throw Error(out.string() + " already holds a session; use --force to overwrite it");
    ProgressReporter progress("simulate", opt->quiet);
    writeSimulatedSession(tool, setup.params, out, [&](double f) { progress(f); }, setup.record);
    std::cout << "wrote a simulated " << tool.name << " session (" << setup.params.trials
              << " trials";
    if (!setup.params.probes.empty())
      std::cout << " and " << setup.params.probes.size() << " probe trials";
    std::cout << ", seed " << setup.params.seed << ") to " << out.string() << "\n";
  });
}

}  // namespace actuate
