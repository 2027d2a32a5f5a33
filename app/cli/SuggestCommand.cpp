// actuate-cli suggest RESULT_DIR --out touches.json [--count N]
// Where to touch next to settle a registration that is not confident (issue 15): the
// next_touches `process` stored in RESULT_DIR/transform.json, as an actuate-touches file a robot
// program reads. More touches than were stored are computed again from the session and model
// that report.json names, with the stored registration (its hypotheses and unconstrained
// directions) as it is.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/cli/CliCommands.h"
#include "app/cli/RegistrationOptions.h"
#include "io/JsonDetail.h"
#include "io/ModelIO.h"
#include "io/ParamsJson.h"
#include "io/SessionReader.h"
#include "io/TouchesFile.h"
#include "io/TransformFile.h"
#include "model/Error.h"
#include "model/Pipeline.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

struct SuggestOptions {
  std::string resultDir, out;
  std::optional<int> count;
  bool quiet = false;
};

// The session, model and parameters report.json says the result was made from.
std::vector<NextTouch> recompute(const fs::path& dir, const TransformRecord& record, int count) {
  const fs::path reportFile = dir / "report.json";
  if (!fs::exists(reportFile))
    throw FileError(reportFile.string(), 0, "",
                    "needed to compute more touches than transform.json holds, and missing");
  const detail::Json report = detail::readJsonFile(reportFile, reportFile.string());
  auto text = [&](const detail::Json& j, const char* key, const std::string& at) -> std::string {
    if (!j.is_object() || !j.contains(key) || !j[key].is_string())
      throw FileError(reportFile.string(), 0, at + key, "expected a path");
    return j[key].get<std::string>();
  };
  if (!report.contains("inputs") || !report["inputs"].is_object())
    throw FileError(reportFile.string(), 0, "inputs", "missing");
  const auto& inputs = report["inputs"];
  const fs::path sessionDir = text(inputs.value("session", detail::Json()), "path", "inputs.session.");
  const detail::Json modelJson = inputs.value("model", detail::Json());
  const fs::path modelPath = text(modelJson, "path", "inputs.model.");
  PipelineParams params;
  if (report.contains("parameters"))
    pipelineParamsFromJson(report["parameters"].dump(), reportFile.string() + ": parameters", params);
  params.suggest.count = count;
  ModelLoadOptions loadOptions;
  if (modelJson.contains("sampling") && modelJson["sampling"].is_object()) {
    const auto& s = modelJson["sampling"];
    if (s.contains("points") && s["points"].is_number_unsigned())
      loadOptions.sampling.count = s["points"].get<std::size_t>();
    if (s.contains("seed") && s["seed"].is_number_unsigned())
      loadOptions.sampling.seed = s["seed"].get<std::uint64_t>();
  }
  SessionReadOptions readOptions;
  readOptions.tactileBackground = params.detection.tactile.backgroundSeconds;
  readOptions.audioBackground = params.detection.audio.backgroundSeconds;
  const Session session = readSession(sessionDir, readOptions);
  const LoadedModel model = loadModel(modelPath, loadOptions);
  EventDetectorOptions oneShot;  // one detection: no sorted rows kept (EventDetector.h)
  oneShot.keepSortedRows = false;
  Pipeline pipeline(session, model.cloud, oneShot);
  const DetectionResult& detection = pipeline.detect(params.detection);
  std::vector<std::string> arrays = session.localizationArrays;
  if (arrays.empty() && !session.actuationArray.empty()) arrays.push_back(session.actuationArray);
  if (arrays.empty()) throw Error(sessionDir.string() + ": the session names no localization array");
  Registration registration;
  registration.setTarget(model.cloud);
  return registration.suggestTouches(registrationInput(detection.clouds), record.result, params.registration,
                                     arrays, params.suggest);
}

void run(const SuggestOptions& opt) {
  const fs::path dir(opt.resultDir);
  const fs::path transformFile = dir / "transform.json";
  if (!fs::exists(transformFile))
    throw FileError(transformFile.string(), 0, "", "missing: is this a folder `process` wrote?");
  const TransformRecord record = readTransformRecord(transformFile);
  std::vector<NextTouch> touches = record.nextTouches;
  if (record.result.confident) {
    touches.clear();
    std::cout << "confident    the registration is confident: no touch to suggest\n";
  } else if (opt.count && *opt.count > static_cast<int>(touches.size()) &&
             static_cast<int>(touches.size()) >= record.suggestCount) {
    // The stored list was cut at its count, not short of reachable places: compute more.
    touches = recompute(dir, record, *opt.count);
  }
  if (opt.count && static_cast<int>(touches.size()) > *opt.count)
    touches.resize(static_cast<std::size_t>(*opt.count));
  const fs::path out(opt.out);
  if (out.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(out.parent_path(), ec);
    if (ec) throw FileError(out.parent_path().string(), 0, "", "cannot create the folder: " + ec.message());
  }
  writeTouchesFile(out, touches);
  for (std::size_t i = 0; i < touches.size(); ++i)
    std::cout << "touch " << i + 1 << "      " << describeTouch(touches[i]) << "\n";
  std::cout << "written      " << out.string() << " (" << touches.size() << " touches)\n";
}

}  // namespace

void addSuggestCommand(CLI::App& app) {
  auto opt = std::make_shared<SuggestOptions>();
  auto* cmd = app.add_subcommand(
      "suggest", "Where to touch next to settle a registration: write an actuate-touches file");
  cmd->add_option("RESULT_DIR", opt->resultDir, "Folder `process` wrote (transform.json, report.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", opt->out, "Touches file to write (JSON)")->required();
  cmd->add_option("--count", opt->count, "At most this many touches (default: those stored)")
      ->check(CLI::Range(0, 100));
  cmd->callback([opt] { run(*opt); });
}

}  // namespace actuate
