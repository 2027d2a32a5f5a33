// actuate-cli explore SESSION [--model FILE] --rounds N --touches-per-round K --out DIR
//                     [--random [--random-seed S]] [--no-snapshot] [detection/registration flags]
// The closed loop of issue 15 on a simulated session: register (`process`), suggest where to
// touch next, simulate those touches into the same session (`simulate --extend`), register
// again; until the registration is confident or the rounds run out. Per round DIR/round_R/
// holds the session (rounds after the first), the result folder `process` writes (with
// snapshot.png where rendering is available) and round.json: the hypotheses, the unconstrained
// directions, the errors against ground_truth.json and the touches suggested next.
// DIR/explore.json sums the rounds up.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/DemoSession.h"
#include "app/cli/CliCommands.h"
#include "app/cli/ProcessCommand.h"
#include "app/cli/SimulationSetup.h"
#include "io/ModelIO.h"
#include "io/ResultWriter.h"
#include "io/SessionReader.h"
#include "io/TransformFile.h"
#include "model/Error.h"
#include "model/RegistrationEvaluation.h"

namespace actuate {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

struct ExploreOptions {
  std::string session, model, out;
  int rounds = 3, touchesPerRound = 5;
  bool random = false, noSnapshot = false, force = false;
  std::uint64_t randomSeed = 1;
  ProcessOptions process;  // its detection and registration flags are explore's
};

// The round's summary; the hypotheses, unconstrained directions and next touches as the
// round's transform.json (`stored`) writes them.
Json roundJson(int round, const Session& session, const TransformRecord& record, const Json& stored,
               const RegistrationEvaluation& e, int probes) {
  const RegistrationResult& r = record.result;
  return {{"round", round},
          {"trials", session.trials.size()},
          {"probe_trials", probes},
          {"confident", r.confident},
          {"right", e.right},
          {"confident_wrong", e.confidentWrong},
          {"rotation_error_deg", e.rotationErrorDeg},
          {"translation_error_m", e.translationError},
          {"functional_point_moved_m", e.functionalPointMoved},
          {"truth_among_hypotheses", e.truthAmongHypotheses},
          {"along_unconstrained", e.unconstrained.along},
          {"hypotheses", stored.at("hypotheses")},
          {"unconstrained", stored.at("unconstrained")},
          {"next_touches", stored.at("next_touches")}};
}

void run(ExploreOptions& opt) {
  const fs::path out(opt.out);
  if (fs::exists(out / "explore.json") && !opt.force)
    throw Error(out.string() + " already holds an exploration; use --force to overwrite it");
  const fs::path first(opt.session);
  const fs::path truthFile = first / "ground_truth.json";
  if (!fs::exists(truthFile))
    throw Error(truthFile.string() + " does not exist: explore needs a simulated session");
  GroundTruth truth = readGroundTruth(truthFile);
  if (!truth.simulator)
    throw FileError(truthFile.string(), 0, "simulator",
                    "missing: explore simulates the suggested touches into the session, and this "
                    "one does not say how it was simulated (simulate it with this version)");
  SimulationSetup setup = simulationFromRecord(*truth.simulator, truthFile.string());

  // The model the registration uses, loaded once for the evaluation as `process` loads it.
  const Session firstSession = readSession(first);
  fs::path modelPath = opt.model;
  if (modelPath.empty()) {
    if (firstSession.files.model.empty())
      throw Error("no model: give --model FILE (the session's manifest names none)");
    modelPath = first / firstSession.files.model;
  }
  ModelLoadOptions loadOptions;
  if (opt.process.modelPoints) loadOptions.sampling.count = *opt.process.modelPoints;
  if (opt.process.modelSeed) loadOptions.sampling.seed = *opt.process.modelSeed;
  const LoadedModel model = loadModel(modelPath, loadOptions);

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw FileError(out.string(), 0, "", "cannot create the folder: " + ec.message());
  Json rounds = Json::array();
  int settledAt = -1;
  bool confidentWrong = false;
  fs::path sessionDir = first;
  for (int round = 0; round <= opt.rounds; ++round) {
    const fs::path roundDir = out / ("round_" + std::to_string(round));
    if (round > 0) {
      sessionDir = roundDir / "session";
      writeSimulatedSession(setup.tool, setup.params, sessionDir, {}, setup.record);
    }
    ProcessOptions p = opt.process;
    p.session = sessionDir.string();
    p.model = modelPath.string();
    p.out = (roundDir / "result").string();
    p.quiet = true;
    p.defaultMethod = RegistrationParams::Method::Global;
    const int count = round < opt.rounds ? opt.touchesPerRound : 0;
    const bool random = opt.random;
    const std::uint64_t seed = opt.randomSeed * 1000003u + static_cast<std::uint64_t>(round);
    p.adjust = [count, random, seed](PipelineParams& params) {
      params.suggest.count = count;
      params.suggest.random = random;
      params.suggest.randomSeed = seed;
    };
#ifdef ACTUATE_HAVE_RENDER
    if (!opt.noSnapshot) p.snapshot = (roundDir / "snapshot.png").string();
#endif
    std::cout << "round " << round << ": " << sessionDir.string() << "\n";
    runProcess(p);
    const fs::path transformFile = roundDir / "result" / "transform.json";
    const TransformRecord record = readTransformRecord(transformFile);
    const Json stored = Json::parse(std::ifstream(transformFile));
    const Session session = readSession(sessionDir);
    const GroundTruth& gt = session.groundTruth ? *session.groundTruth : truth;
    const RegistrationEvaluation e =
        evaluateRegistration(record.result, gt.modelFromRobot, model.cloud, gt.functionalPoint);
    const Json rj = roundJson(round, session, record, stored, e, static_cast<int>(setup.params.probes.size()));
    writeJsonFile(rj.dump(2), roundDir / "round.json");
    rounds.push_back({{"round", round}, {"trials", session.trials.size()},
                      {"confident", record.result.confident}, {"right", e.right},
                      {"hypotheses", record.result.hypotheses.size()},
                      {"unconstrained", record.result.unconstrained.size()},
                      {"rotation_error_deg", e.rotationErrorDeg},
                      {"translation_error_m", e.translationError},
                      {"touches_suggested", record.nextTouches.size()}});
    char line[256];
    std::snprintf(line, sizeof line,
                  "round %d     %zu trials: %s, %s (%.2f deg, %.1f mm from the truth), %zu touches next\n",
                  round, session.trials.size(), record.result.confident ? "confident" : "not confident",
                  e.right ? "right" : "wrong", e.rotationErrorDeg, e.translationError * 1000,
                  record.nextTouches.size());
    std::cout << line;
    if (record.result.confident) {
      if (e.right) settledAt = round;
      confidentWrong = !e.right;
      break;
    }
    if (record.nextTouches.empty()) break;
    for (const NextTouch& t : record.nextTouches) {
      setup.params.probes.push_back({t.robotPoint, t.robotApproach, t.array});
      setup.record.probes.push_back({t.robotPoint, t.robotApproach, t.array});
    }
  }
  const Json summary = {{"format", "actuate-explore"},
                        {"version", 1},
                        {"session", fs::absolute(first).lexically_normal().string()},
                        {"model", fs::absolute(modelPath).lexically_normal().string()},
                        {"strategy", opt.random ? "random" : "suggested"},
                        {"touches_per_round", opt.touchesPerRound},
                        {"settled_at", settledAt >= 0 ? Json(settledAt) : Json(nullptr)},
                        {"confident_wrong", confidentWrong},
                        {"rounds", rounds}};
  writeJsonFile(summary.dump(2), out / "explore.json");
  std::cout << (settledAt >= 0 ? "settled      confident and right after round " + std::to_string(settledAt)
                : confidentWrong ? std::string("CONFIDENT AND WRONG: the truth disagrees")
                                 : std::string("open         not confident after the last round"))
            << "\nwritten      " << (out / "explore.json").string() << "\n";
}

}  // namespace

void addExploreCommand(CLI::App& app) {
  auto opt = std::make_shared<ExploreOptions>();
  auto* cmd = app.add_subcommand(
      "explore", "Closed loop on a simulated session: register, suggest touches, simulate them, again");
  cmd->add_option("SESSION", opt->session, "A session `simulate` wrote (its ground_truth.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--model", opt->model, "Model (mesh or cloud); default: the session's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model-points", opt->process.modelPoints, "Points sampled from a mesh model (20000)")
      ->check(CLI::Range(std::size_t{3}, std::size_t{10000000}));
  cmd->add_option("--rounds", opt->rounds, "Rounds of touches after the first registration")
      ->capture_default_str()
      ->check(CLI::Range(0, 50));
  cmd->add_option("--touches-per-round", opt->touchesPerRound, "Touches per round")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  cmd->add_flag("--random", opt->random,
                "The baseline: reachable touches drawn at random instead of the suggested ones");
  cmd->add_option("--random-seed", opt->randomSeed, "Seed of --random's draws")->capture_default_str();
  cmd->add_flag("--no-snapshot", opt->noSnapshot, "No snapshot.png per round");
  cmd->add_flag("--force", opt->force, "Overwrite an exploration already in --out");
  cmd->add_option("--out", opt->out, "Folder to write the rounds into")->required();
  opt->process.detection.add(*cmd);
  opt->process.registration.add(*cmd, true);
  cmd->callback([opt] { run(*opt); });
}

}  // namespace actuate
