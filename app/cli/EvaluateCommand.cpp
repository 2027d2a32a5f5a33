// actuate-cli evaluate DIR [--session FOLDER] [--f-peak-evidence N] [--json]
// Scores a `process` output folder of a simulated session against its ground truth: the
// registration against model_from_robot, the detections (events.csv) against the true trials, and
// the density's peaks against the functional point.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "app/cli/CliCommands.h"
#include "app/cli/Sha256.h"
#include "io/ResultReader.h"
#include "io/SessionReader.h"
#include "io/TransformFile.h"
#include "model/DetectionEvaluation.h"
#include "model/Error.h"
#include "model/Registration.h"
#include "model/RegistrationEvaluation.h"

namespace actuate {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

struct EvaluateOptions {
  std::string dir, session;
  int fPeakEvidence = 5;
  bool json = false;
};

struct Peak {
  bool found = false;
  std::size_t index = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double F = 0;
  int nPlus = 0, nMinus = 0;
};

// The F peak: the largest F among points with at least `minEvidence` events, ties broken by the
// larger n_plus (more evidence for the same ratio), then by the lower index (deterministic).
Peak findPeak(const DensityCloud& cloud, int minEvidence) {
  Peak best;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (std::isnan(cloud.F[i]) || cloud.nPlus[i] + cloud.nMinus[i] < minEvidence) continue;
    if (best.found &&
        (cloud.F[i] < best.F || (cloud.F[i] == best.F && cloud.nPlus[i] <= best.nPlus)))
      continue;
    best = {true, i, cloud.points[i], cloud.F[i], cloud.nPlus[i], cloud.nMinus[i]};
  }
  return best;
}

Json readReport(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw FileError(file.string(), 0, "",
                    "cannot open: is this a folder `actuate-cli process` wrote?");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return Json::parse(ss.str());
  } catch (const Json::exception& e) {  // parse errors, and numbers too large for a double
    throw FileError(file.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
}

// report.json's inputs.session.path.
fs::path sessionFromReport(const Json& report, const fs::path& file) {
  const Json* at = &report;
  std::string key;
  for (const char* part : {"inputs", "session", "path"}) {
    key += (key.empty() ? "" : ".") + std::string(part);
    if (!at->is_object() || !at->contains(part)) throw FileError(file.string(), 0, key, "missing");
    at = &(*at)[part];
  }
  if (!at->is_string()) throw FileError(file.string(), 0, key, "expected a path");
  return at->get<std::string>();
}

// Inputs that changed since the run make the comparison meaningless; say so, but go on.
void warnChangedInputs(const Json& report) {
  const auto& files = report["inputs"]["session"].value("files", Json::array());
  for (const auto& f : files) {
    if (!f.is_object() || !f.contains("path") || !f.contains("sha256")) continue;
    const fs::path path = f["path"].get<std::string>();
    try {
      if (sha256File(path) != f["sha256"].get<std::string>())
        std::cerr << "warning: " << path.string() << " changed since the run (SHA-256 differs)\n";
    } catch (const Error&) {
      std::cerr << "warning: " << path.string() << " is gone since the run\n";
    }
  }
}

Json confusionJson(const Confusion& c) {
  return {{"precision", c.precision()},        {"recall", c.recall()},
          {"true_positive", c.truePositive},   {"false_positive", c.falsePositive},
          {"false_negative", c.falseNegative}, {"true_negative", c.trueNegative}};
}

Json nullable(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

void run(const EvaluateOptions& opt) {
  const fs::path dir(opt.dir);
  const fs::path reportFile = dir / "report.json";
  const Json report = readReport(reportFile);
  const fs::path sessionDir =
      opt.session.empty() ? sessionFromReport(report, reportFile) : fs::path(opt.session);
  if (opt.session.empty()) warnChangedInputs(report);
  SessionReadOptions readOptions;
  readOptions.readGroundTruth = true;
  const Session session = readSession(sessionDir, readOptions);
  if (!session.groundTruth)
    throw Error(sessionDir.string() +
                " has no ground_truth.json: evaluate needs a simulated session");
  const GroundTruth& truth = *session.groundTruth;

  const TransformRecord record = readTransformRecord(dir / "transform.json");
  const Eigen::Matrix4d& T = record.result.transform;
  const double rotationError = rotationErrorDeg(T, truth.modelFromRobot);
  const double translation = translationError(T, truth.modelFromRobot);

  const DetectionResult detection = readEventsCsv(session, dir / "events.csv");
  const DetectionEvaluation ev = evaluateDetection(session, detection);

  const DensityCloud cloud = readDensityCloudPly(dir / "density.ply");
  const Peak peak = findPeak(cloud, opt.fPeakEvidence);
  // The model cloud as the run used it: the density cloud's points (model frame).
  PointCloud modelCloud;
  modelCloud.points = cloud.points;
  const RegistrationEvaluation reg = evaluateRegistration(
      record.result, truth.modelFromRobot, modelCloud, truth.functionalPoint);
  const double peakDistance = peak.found ? (peak.point - truth.functionalPoint).norm()
                                         : std::numeric_limits<double>::quiet_NaN();

  // The pipeline's own peak estimate, as process recorded it (absent in older reports).
  std::optional<Eigen::Vector3d> pipelinePeak;
  if (const auto* density = report.contains("density") ? &report["density"] : nullptr;
      density && density->is_object() && density->contains("peak") &&
      (*density)["peak"].is_object()) {
    const Json& point = (*density)["peak"].value("point", Json());
    if (point.is_array() && point.size() == 3)
      pipelinePeak =
          Eigen::Vector3d(point[0].get<double>(), point[1].get<double>(), point[2].get<double>());
  }
  const double pipelinePeakDistance = pipelinePeak ? (*pipelinePeak - truth.functionalPoint).norm()
                                                   : std::numeric_limits<double>::quiet_NaN();

  if (opt.json) {
    Json j;
    j["dir"] = fs::absolute(dir).lexically_normal().string();
    j["session"] = fs::absolute(sessionDir).lexically_normal().string();
    Json components = Json::array();
    for (std::size_t i = 0; i < record.result.unconstrained.size(); ++i) {
      const UnconstrainedDirection& u = record.result.unconstrained[i];
      const bool rotation = u.type == UnconstrainedDirection::Type::Rotation;
      components.push_back({{"type", rotation ? "rotation" : "translation"},
                            {"amount", reg.unconstrained.amounts[i]},
                            {"range", u.range ? Json(*u.range) : Json(nullptr)},
                            {"within_range", static_cast<bool>(reg.unconstrained.withinRange[i])}});
    }
    j["registration"] = {
        {"rotation_error_deg", rotationError},
        {"translation_error_m", translation},
        {"method", record.initialFrom.empty() ? Json(nullptr) : Json(methodRan(record))},
        {"within_5deg_1cm", reg.within},
        {"add_s_m", reg.addS},
        {"functional_point_moved_m", reg.functionalPointMoved},
        {"right", reg.right},
        {"hypotheses", reg.hypotheses},
        {"truth_among_hypotheses", reg.truthAmongHypotheses},
        {"unconstrained", record.result.unconstrained.size()},
        {"along_unconstrained", reg.unconstrained.along},
        {"residual_rotation_deg", reg.unconstrained.residualRotationDeg},
        {"residual_translation_m", reg.unconstrained.residualTranslation},
        {"unconstrained_components", components},
        {"confident", reg.confident},
        {"confident_wrong", reg.confidentWrong}};
    Json touch = confusionJson(ev.touchAll);
    Json perArray = Json::object();
    for (const auto& [name, c] : ev.touch) perArray[name] = confusionJson(c);
    touch["arrays"] = perArray;
    j["detection"] = {{"trials_compared", ev.trialsCompared},
                      {"actuation", confusionJson(ev.actuation)},
                      {"mean_actuation_delay_s", nullable(ev.meanActuationDelay)},
                      {"touch", touch}};
    Json maxF = {{"min_evidence", opt.fPeakEvidence}};
    if (peak.found) {
      maxF["index"] = peak.index;
      maxF["point"] = {peak.point.x(), peak.point.y(), peak.point.z()};
      maxF["F"] = peak.F;
      maxF["n_plus"] = peak.nPlus;
      maxF["n_minus"] = peak.nMinus;
      maxF["distance_m"] = peakDistance;
      maxF["within_radius"] = peakDistance <= truth.functionalRadius;
    } else {
      maxF["point"] = nullptr;
      maxF["distance_m"] = nullptr;
      maxF["within_radius"] = false;
    }
    Json pipeline = nullptr;
    if (pipelinePeak)
      pipeline = {{"point", {pipelinePeak->x(), pipelinePeak->y(), pipelinePeak->z()}},
                  {"distance_m", pipelinePeakDistance},
                  {"within_radius", pipelinePeakDistance <= truth.functionalRadius}};
    Json d = {{"functional_point",
               {truth.functionalPoint.x(), truth.functionalPoint.y(), truth.functionalPoint.z()}},
              {"functional_radius", truth.functionalRadius},
              {"f_peak", maxF},
              {"peak", pipeline}};
    j["density"] = d;
    std::cout << j.dump(2) << "\n";
    return;
  }

  char line[320];
  std::snprintf(line, sizeof line,
                "registration rotation error %.3f deg, translation error %.2f mm\n", rotationError,
                translation * 1000);
  std::cout << line;
  std::snprintf(line, sizeof line,
                "             within 5 deg / 1 cm %s; ADD-S %.2f mm; functional point moved "
                "%.1f mm; %s\n",
                reg.within ? "yes" : "no", reg.addS * 1000, reg.functionalPointMoved * 1000,
                reg.right ? "right" : "wrong");
  std::cout << line;
  std::snprintf(line, sizeof line,
                "             %d hypotheses, truth among them %s; %zu unconstrained, error along "
                "them %s (residual %.3f deg, %.2f mm); confident %s%s\n",
                reg.hypotheses, reg.truthAmongHypotheses ? "yes" : "no",
                record.result.unconstrained.size(), reg.unconstrained.along ? "yes" : "no",
                reg.unconstrained.residualRotationDeg, reg.unconstrained.residualTranslation * 1000,
                reg.confident ? "yes" : "no", reg.confidentWrong ? ": CONFIDENT WRONG ANSWER" : "");
  std::cout << line;
  std::snprintf(
      line, sizeof line,
      "actuation    precision %.3f, recall %.3f (TP %d, FP %d, FN %d, TN %d of %d trials)\n",
      ev.actuation.precision(), ev.actuation.recall(), ev.actuation.truePositive,
      ev.actuation.falsePositive, ev.actuation.falseNegative, ev.actuation.trueNegative,
      ev.trialsCompared);
  std::cout << line;
  if (std::isfinite(ev.meanActuationDelay)) {
    std::snprintf(line, sizeof line, "             mean onset error %.1f ms\n",
                  ev.meanActuationDelay * 1000);
    std::cout << line;
  }
  std::snprintf(line, sizeof line, "touch        precision %.3f, recall %.3f (all arrays)\n",
                ev.touchAll.precision(), ev.touchAll.recall());
  std::cout << line;
  for (const auto& [name, c] : ev.touch) {
    std::snprintf(line, sizeof line, "  %-10s precision %.3f, recall %.3f\n", name.c_str(),
                  c.precision(), c.recall());
    std::cout << line;
  }
  if (peak.found) {
    std::snprintf(line, sizeof line,
                  "F peak       F %.3f (n+ %d, n- %d) at (%.4f, %.4f, %.4f): %.1f mm from the "
                  "functional point (radius %.1f mm)\n",
                  peak.F, peak.nPlus, peak.nMinus, peak.point.x(), peak.point.y(), peak.point.z(),
                  peakDistance * 1000, truth.functionalRadius * 1000);
  } else {
    std::snprintf(line, sizeof line, "F peak       none: no model point has %d or more events\n",
                  opt.fPeakEvidence);
  }
  std::cout << line;
  if (pipelinePeak) {
    std::snprintf(line, sizeof line,
                  "peak         at (%.4f, %.4f, %.4f): %.1f mm from the functional point "
                  "(the pipeline's estimate)\n",
                  pipelinePeak->x(), pipelinePeak->y(), pipelinePeak->z(),
                  pipelinePeakDistance * 1000);
    std::cout << line;
  }
}

}  // namespace

void addEvaluateCommand(CLI::App& app) {
  auto opt = std::make_shared<EvaluateOptions>();
  auto* cmd = app.add_subcommand(
      "evaluate", "Score a process output folder of a simulated session against its ground truth");
  cmd->add_option("DIR", opt->dir, "Output folder of `actuate-cli process`")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--session", opt->session, "Session folder (default: the one report.json names)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--f-peak-evidence", opt->fPeakEvidence,
                  "The F peak (max F) is sought among points with at least this many events")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--json", opt->json, "Print the scores as JSON");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace actuate
