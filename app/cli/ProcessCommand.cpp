// actuate-cli process SESSION [--model FILE] [--params FILE] [--seed-transform FILE |
//                     --seed-pairs FILE] [--project FILE [--register]] [--annotations FILE]
//                     [--save-project FILE] --out DIR
// The whole method on one session through model/Pipeline: detection, registration onto the
// model, density; every result as a file, and report.json with what it takes to reproduce them.
// A project's stored transform (version 2) is used as it is unless a seed flag or --register
// asks for a registration (docs/cli.md, "When a stored transform is used as it is"). The
// project's annotations, or those of --annotations (which replace them), are applied through
// Pipeline::setAnnotations, as the workbench applies them.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "actuate/Version.h"
#include "app/cli/CliCommands.h"
#include "app/cli/ProcessCommand.h"
#include "app/cli/DetectionOptions.h"
#include "app/cli/ProgressReporter.h"
#include "app/cli/RegistrationOptions.h"
#ifdef ACTUATE_HAVE_RENDER
#include "app/cli/Snapshot.h"
#include "widgets/OffscreenRenderer.h"
#endif
#include "app/cli/Sha256.h"
#include "io/AnnotationsFile.h"
#include "io/AudioFile.h"
#include "io/EventsWriter.h"
#include "io/LibraryVersions.h"
#include "io/ModelIO.h"
#include "io/ParamsJson.h"
#include "io/ProjectFile.h"
#include "io/ResultWriter.h"
#include "io/SessionReader.h"
#include "io/TransformFile.h"
#include "model/ColorMap.h"
#include "model/Error.h"
#include "model/Pipeline.h"

namespace actuate {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

fs::path absoluteNormal(const fs::path& p) { return fs::absolute(p).lexically_normal(); }

// Seconds between steps, in the order they ran, for the report.
class StageClock {
 public:
  void lap(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    timings_[stage] = std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  const Json& timings() const { return timings_; }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  Json timings_ = Json::object();
};

Json fileEntry(const fs::path& path, const std::string& name) {
  return {{"file", name}, {"path", absoluteNormal(path).string()}, {"sha256", sha256File(path)}};
}

// Every file of the session the run read (and its ground truth and model when it has them).
Json sessionFiles(const fs::path& folder, const Session& s) {
  Json files = Json::array();
  for (const std::string& name :
       {std::string("session.json"), s.files.audio, s.files.tactile, s.files.poses, s.files.trials})
    files.push_back(fileEntry(folder / name, name));
  if (fs::exists(folder / "ground_truth.json"))
    files.push_back(fileEntry(folder / "ground_truth.json", "ground_truth.json"));
  if (!s.files.model.empty() && fs::exists(folder / s.files.model))
    files.push_back(fileEntry(folder / s.files.model, s.files.model));
  return files;
}

Json matrixJson(const Eigen::Matrix4d& m) {
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

}  // namespace

void runProcess(const ProcessOptions& opt) {
  StageClock clock;
#ifdef ACTUATE_HAVE_RENDER
  if (!opt.snapshot.empty()) {  // fail before the work, not after it
    SnapshotOptions::parseSize(opt.snapshotOptions.sizeText);
    requireDisplay();
  }
#endif
  // Project first: the command line overrides what it holds.
  Project project;
  if (!opt.project.empty()) project = readProject(opt.project);
  const fs::path sessionDir = !opt.session.empty() ? fs::path(opt.session) : project.session;
  if (sessionDir.empty()) throw Error("no session: give a SESSION folder or --project FILE");
  const fs::path outDir = !opt.out.empty() ? fs::path(opt.out) : project.output;
  if (outDir.empty())
    throw Error("no output folder: give --out DIR (or \"output\" in the project file)");
  PipelineParams params;
  params.detection = opt.detection.resolve(project.parameters.detection);
  RegistrationParams baseRegistration = project.parameters.registration;
  if (opt.defaultMethod && opt.project.empty()) baseRegistration.method = *opt.defaultMethod;
  params.registration = opt.registration.resolveRegistration(baseRegistration);
  params.density = opt.registration.resolveDensity(project.parameters.density);
  params.suggest = opt.registration.resolveSuggest(project.parameters.suggest);
  if (opt.adjust) opt.adjust(params);
  // A seed on the command line replaces the project's (it is never combined with it).
  const std::optional<ManualSeed> flagSeed = opt.registration.seed();
  const ManualSeed seed = flagSeed ? *flagSeed : project.seed;
  // The project's transform as it is, unless the command line asks for a registration.
  const std::optional<StoredTransform> stored =
      !flagSeed && !opt.reregister ? project.transform : std::nullopt;
  const ColorMap colors = ColorMap::byName(opt.colorMap);
  // Annotations: the file's replace the project's whole, as a seed flag replaces its seed. The
  // file is read here, before the work; it is checked against the session once that is read.
  Annotations annotations = project.annotations;
  std::string annotationsFrom = annotations.empty() ? "none" : "project";
  fs::path annotationsSource = annotations.empty() ? fs::path() : fs::path(opt.project);
  if (!opt.annotations.empty()) {
    if (!annotations.empty())
      std::cerr << "note: --annotations replaces the " << annotations.size()
                << " annotation(s) of the project\n";
    annotations = readAnnotationsFile(opt.annotations);
    annotationsFrom = "file";
    annotationsSource = opt.annotations;
  }
  SamplingOptions sampling = project.modelSampling;
  if (opt.modelPoints) sampling.count = *opt.modelPoints;
  if (opt.modelSeed) sampling.seed = *opt.modelSeed;
  clock.lap("setup");

  SessionReadOptions readOptions;
  readOptions.tactileBackground = params.detection.tactile.backgroundSeconds;
  readOptions.audioBackground = params.detection.audio.backgroundSeconds;
  const Session session = readSession(sessionDir, readOptions);
  for (const auto& w : session.warnings) std::cerr << "warning: " << w << "\n";
  validateAnnotations(session, annotations, annotationsSource.string());
  clock.lap("load_session");

  // The model: --model, else the project's, else the session's manifest (relative to it).
  fs::path modelPath;
  std::string modelFrom;
  if (!opt.model.empty()) {
    modelPath = opt.model;
    modelFrom = "--model";
  } else if (!project.model.empty()) {
    modelPath = project.model;
    modelFrom = "project";
  } else if (!session.files.model.empty()) {
    modelPath = sessionDir / session.files.model;
    modelFrom = "session manifest";
  } else {
    throw Error("no model: give --model FILE (the session's manifest names none)");
  }
  ModelLoadOptions loadOptions;
  loadOptions.sampling = sampling;
  ProgressReporter modelProgress("model", opt.quiet);
  loadOptions.progress = std::ref(modelProgress);
  const LoadedModel model = loadModel(modelPath, loadOptions);
  for (const auto& w : model.warnings) std::cerr << "warning: " << w << "\n";
  clock.lap("load_model");

  std::unique_ptr<Pipeline> pipeline;
  try {
    // One detection, no slider: the tables keep each row's k-th deviation only (issue 18: an
    // hour's sorted audio rows are 78 MB).
    EventDetectorOptions oneShot;
    oneShot.keepSortedRows = false;
    pipeline = std::make_unique<Pipeline>(session, model.cloud, oneShot);
  } catch (const Error& e) {  // too few or non-finite points: say which file
    throw FileError(modelPath.string(), 0, "", e.what());
  }
  pipeline->setAnnotations(annotations);
  ProgressReporter detectProgress("detect", opt.quiet);
  const DetectionResult& detection = pipeline->detect(params.detection, std::ref(detectProgress));
  clock.lap("detect");
  for (const auto& w : detection.warnings) std::cerr << "warning: " << w << "\n";
  if (detection.clouds.tactile.empty())
    throw Error("no touch events: nothing to register (" + std::to_string(detection.trials.size()) +
                " trials in " + sessionDir.string() + "; see the tactile detection parameters)");

  ProgressReporter registerProgress("register", opt.quiet);
  const RegistrationResult& reg =
      stored ? pipeline->useTransform(stored->matrix, params.registration)
             : pipeline->registerEvents(params.registration, seed, std::ref(registerProgress));
  clock.lap("register");
  if (!stored && !reg.converged) std::cerr << "warning: registration: " << reg.message << "\n";
  const DensityResult& density = pipeline->density(params.density);
  clock.lap("density");
  // Where to touch next (none for a confident registration).
  const std::vector<NextTouch> nextTouches = pipeline->nextTouches(params.suggest);
  clock.lap("suggest");

  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (ec)
    throw FileError(outDir.string(), 0, "", "cannot create the output folder: " + ec.message());
  const Eigen::Matrix4d& T = reg.transform;
  writeEventsCsv(session, detection, outDir / "events.csv");
  writeTransformedEventCloud(detection.clouds.tactile, T, session, outDir / "T.ply");
  writeTransformedEventCloud(detection.clouds.positive, T, session, outDir / "A_plus.ply");
  writeTransformedEventCloud(detection.clouds.negative, T, session, outDir / "A_minus.ply");
  writeDensityCloud(pipeline->modelCloud(), density, colors, outDir / "density.ply");
  writeDensityCloud(pipeline->modelCloud(), density, colors, outDir / "density.pcd");
  TransformRecord record;
  record.result = reg;
  record.params = params.registration;
  record.initialFrom = stored ? "project" : initialFrom(seed, params.registration);
  record.madeBy = stored ? stored->madeBy : madeBy(seed, reg);
  record.inputs = {{"session", absoluteNormal(sessionDir).string()},
                   {"model", absoluteNormal(modelPath).string()}};
  record.nextTouches = nextTouches;
  record.suggestCount = params.suggest.count;
  writeTransformFile(record, outDir / "transform.json");
  clock.lap("write");

  // Counts and the summary.
  std::size_t actuated = 0;
  std::vector<std::size_t> touches(session.arrays.size(), 0);
  for (const auto& t : detection.trials) {
    actuated += t.actuated ? 1 : 0;
    for (std::size_t a = 0; a < t.touches.size(); ++a) touches[a] += t.touches[a].touched ? 1 : 0;
  }
  double maxF = std::nan("");  // stays NaN when no point has evidence
  for (float f : density.F)
    if (!std::isnan(f) && (std::isnan(maxF) || f > maxF)) maxF = f;
  Json touchJson = Json::object();
  for (std::size_t a = 0; a < touches.size(); ++a) touchJson[session.arrays[a].name] = touches[a];

  Json report;
  report["format"] = "actuate-report";
  report["version"] = 1;
  report["actuate_version"] = kVersion;
  report["command_line"] = commandLine();
  Json inputs;
  inputs["session"] = {{"path", absoluteNormal(sessionDir).string()},
                       {"files", sessionFiles(sessionDir, session)}};
  inputs["model"] = {{"path", absoluteNormal(modelPath).string()},
                     {"sha256", sha256File(modelPath)},
                     {"from", modelFrom},
                     {"mesh", model.mesh.has_value()},
                     {"sampling", {{"points", sampling.count}, {"seed", sampling.seed}}},
                     {"applied_scale", model.appliedScale},
                     {"points", model.cloud.size()}};
  inputs["project"] = opt.project.empty() ? Json(nullptr) : fileEntry(opt.project, opt.project);
  inputs["annotations"] = annotationsFrom == "file"
                              ? fileEntry(annotationsSource, annotationsSource.string())
                              : Json(nullptr);
  Json seedJson = {{"from", flagSeed ? "command line" : (seed.empty() ? "none" : "project")}};
  if (flagSeed)
    seedJson["file"] = fileEntry(opt.registration.seedFile(), opt.registration.seedFile());
  seedJson["transform"] = seed.transform ? matrixJson(*seed.transform) : Json(nullptr);
  seedJson["pairs"] = Json::array();
  for (const auto& p : seed.pairs)
    seedJson["pairs"].push_back(
        {p.source.x(), p.source.y(), p.source.z(), p.target.x(), p.target.y(), p.target.z()});
  if (const auto& fit = pipeline->pairFit()) seedJson["pair_fit_rmse"] = fit->rmse;
  inputs["seed"] = seedJson;
  report["inputs"] = inputs;
  report["parameters"] = Json::parse(pipelineParamsToJson(params));
  report["color_map"] = colors.name();
  Json libs = Json::object();
  for (const auto& [name, version] : libraryVersions()) libs[name] = version;
  report["libraries"] = libs;
  report["timings_s"] = clock.timings();
  report["counts"] = {{"trials", detection.trials.size()},
                      {"actuated", actuated},
                      {"touches", touchJson},
                      {"T", detection.clouds.tactile.size()},
                      {"A_plus", detection.clouds.positive.size()},
                      {"A_minus", detection.clouds.negative.size()},
                      {"model_points", pipeline->modelCloud().size()},
                      {"audio_k", detection.audioK}};
  {  // Non-finite audio samples (a float WAV's dropouts) and the frames they left without evidence.
    const NonFiniteSamples nonFinite = findNonFiniteSamples(session.audio);
    Json ranges = Json::array();
    for (const auto& [a, b] : nonFinite.ranges) ranges.push_back({a, b});
    Json lostTrials = Json::array();
    for (const auto& t : detection.trials)
      if (t.audioBackgroundFramesLost + t.audioStageFramesLost > 0)
        lostTrials.push_back({{"trial", t.trial},
                              {"background_frames_lost", t.audioBackgroundFramesLost},
                              {"stage_frames_lost", t.audioStageFramesLost}});
    report["audio"] = {{"non_finite_samples", nonFinite.count},
                       {"non_finite_nan", nonFinite.nan},
                       {"non_finite_runs", nonFinite.runs},
                       {"non_finite_first_ranges_s", ranges},
                       {"frames_without_evidence", pipeline->detector().spectrogram().noEvidenceFrames},
                       {"trials_with_frames_lost", lostTrials}};
    report["warnings"] = session.warnings;
    for (const auto& w : detection.warnings) report["warnings"].push_back(w);
  }
  {  // What the researcher's labels changed (DetectionResult::annotationCounts).
    const AnnotationCounts& n = detection.annotationCounts;
    report["annotations"] = {
        {"from", annotationsFrom},
        {"path", annotationsSource.empty() ? Json(nullptr)
                                           : Json(absoluteNormal(annotationsSource).string())},
        {"trials", n.trials},
        {"actuated", n.actuated},
        {"touches", n.touches},
        {"excluded", n.excluded},
        {"notes", n.notes},
        {"disagreements", n.disagreements}};
  }
  report["registration"] = Json::parse(transformRecordToJson(record));
  // The pipeline's estimate of the functional part (DensityEstimator.h: DensityPeak).
  const PointCloud& modelCloud = pipeline->modelCloud();
  Json peakJson = nullptr;
  if (density.peak.index >= 0) {
    const auto i = static_cast<std::size_t>(density.peak.index);
    const Eigen::Vector3d& at = modelCloud.points[i];
    peakJson = {{"index", density.peak.index},
                {"point", {at.x(), at.y(), at.z()}},
                {"F", density.F[i]},
                {"votes", density.peak.votes}};
  }
  report["density"] = {{"with_evidence", density.withEvidence},
                       {"max_F", std::isnan(maxF) ? Json(nullptr) : Json(maxF)},
                       {"peak", peakJson}};
  Json outputs = Json::array();
  for (const char* name : {"events.csv", "T.ply", "A_plus.ply", "A_minus.ply", "density.ply",
                           "density.pcd", "transform.json"})
    outputs.push_back(fileEntry(outDir / name, name));
  report["outputs"] = outputs;
  writeJsonFile(report.dump(), outDir / "report.json");

  if (!opt.saveProject.empty()) {
    Project saved;
    saved.session = absoluteNormal(sessionDir);
    // A model from the session's own manifest stays implicit, so the project follows the session.
    if (modelFrom != "session manifest") saved.model = absoluteNormal(modelPath);
    saved.modelSampling = sampling;
    saved.parameters = params;
    saved.seed = seed;
    saved.transform = StoredTransform{T, record.madeBy};
    saved.annotations = annotations;
    saved.output = absoluteNormal(outDir);
    const fs::path projectFolder = absoluteNormal(opt.saveProject).parent_path();
    fs::create_directories(projectFolder, ec);
    if (ec)
      throw FileError(projectFolder.string(), 0, "", "cannot create the folder: " + ec.message());
    writeProject(saved, opt.saveProject);
  }

  char line[256];
  std::cout << "trials       " << detection.trials.size() << "\n";
  std::cout << "actuated     " << actuated << " (A+ " << detection.clouds.positive.size() << ", A- "
            << detection.clouds.negative.size() << ")\n";
  std::cout << "touches     ";
  for (std::size_t a = 0; a < touches.size(); ++a)
    std::cout << " " << session.arrays[a].name << " " << touches[a];
  std::cout << "\nT            " << detection.clouds.tactile.size() << " points\n";
  if (!annotations.empty()) {
    const AnnotationCounts& n = detection.annotationCounts;
    std::cout << "annotations  " << n.trials << " trial(s) from " << annotationsSource.string()
              << ": " << n.actuated << " actuation, " << n.touches << " touch, " << n.excluded
              << " excluded, " << n.disagreements << " disagreeing with the detector\n";
  }
  printRegistration(record, std::cout);
  std::snprintf(line, sizeof line,
                "density      %zu of %zu model points with evidence, max F %.3f\n",
                density.withEvidence, modelCloud.size(), maxF);
  std::cout << line;
  if (density.peak.index >= 0) {
    const Eigen::Vector3d& at = modelCloud.points[static_cast<std::size_t>(density.peak.index)];
    std::snprintf(line, sizeof line, "  peak at (%.4f, %.4f, %.4f) m from %zu A+ votes\n", at.x(),
                  at.y(), at.z(), density.peak.votes);
  } else {
    std::snprintf(line, sizeof line, "  no peak: no A+ point with enough evidence around it\n");
  }
  std::cout << line;
  std::cout << "written      " << outDir.string()
            << ": events.csv, T.ply, A_plus.ply, A_minus.ply, density.ply, density.pcd, "
               "transform.json, report.json\n";
  if (!opt.saveProject.empty()) std::cout << "project      " << opt.saveProject << "\n";
#ifdef ACTUATE_HAVE_RENDER
  // From the files just written, as `render` would: the two cannot drift apart.
  if (!opt.snapshot.empty()) {
    SnapshotOptions snapshot = opt.snapshotOptions;
    snapshot.colorMap = colors.name();
    std::cout << renderResultSnapshot(outDir, snapshot, opt.snapshot) << "\n";
  }
#endif
}

void addProcessCommand(CLI::App& app) {
  auto opt = std::make_shared<ProcessOptions>();
  auto* cmd = app.add_subcommand(
      "process", "Detect, register onto the model and estimate the density; write every result");
  cmd->add_option("SESSION", opt->session, "Session folder (or from --project)");
  cmd->add_option("--model", opt->model, "Model (mesh or cloud); default: the session's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model-points", opt->modelPoints, "Points sampled from a mesh model (20000)")
      ->check(CLI::Range(std::size_t{3}, std::size_t{10000000}));
  cmd->add_option("--model-seed", opt->modelSeed, "Seed of the model sampling (1)");
  cmd->add_option("--project", opt->project, "Project file: session, model, parameters, seed")
      ->check(CLI::ExistingFile);
  cmd->add_option("--save-project", opt->saveProject, "Write this run as a project file");
  cmd->add_option("--out", opt->out, "Output folder (or the project's \"output\")");
  cmd->add_option("--color-map", opt->colorMap, "Colours of F in the density cloud")
      ->capture_default_str();
  addAnnotationsOption(*cmd, opt->annotations);
  cmd->add_flag("--register", opt->reregister,
                "Register from the project's seed even when it stores a transform");
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  opt->detection.add(*cmd);
  opt->registration.add(*cmd, true);
#ifdef ACTUATE_HAVE_RENDER
  cmd->add_option("--snapshot", opt->snapshot,
                  "Render the result offscreen to this PNG at the end (as `render`; needs X)");
  opt->snapshotOptions.add(*cmd, "snapshot-");
#endif
  cmd->callback([opt] { runProcess(*opt); });
}

}  // namespace actuate
