#include "io/TransformFile.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "io/CsvReader.h"
#include "io/JsonDetail.h"
#include "io/ResultWriter.h"
#include "io/SessionIoDetail.h"
#include "model/Error.h"

namespace actuate {

using detail::Json;

namespace {

constexpr std::array<const char*, 6> kPairColumns = {"source_x", "source_y", "source_z",
                                                     "target_x", "target_y", "target_z"};

}  // namespace

std::string transformRecordToJson(const TransformRecord& record) {
  const RegistrationResult& r = record.result;
  Json j;
  j["matrix"] = detail::rigidTransformToJson(r.transform);
  j["fitness"] = r.fitness;
  j["inlier_rmse"] = r.inlierRmse;
  j["inlier_fraction"] = r.inlierFraction;
  // Figures of what ran only: null for a step that did not (an ICP-only run from a seed has no
  // SAC-IA; a stored transform neither SAC-IA nor ICP).
  const bool sacRan = record.initialFrom == "sac-ia";
  const bool icpRan = record.initialFrom != "project";
  auto ifRan = [](bool ran, auto value) { return ran ? Json(value) : Json(nullptr); };
  j["sac_iterations"] = ifRan(sacRan, r.sacIterations);
  j["sac_hypotheses"] = ifRan(sacRan, r.sacHypotheses);
  j["sac_candidates"] = ifRan(sacRan, r.candidates);
  j["sac_error"] = ifRan(sacRan, r.sacError);
  j["icp_starts"] = ifRan(icpRan, r.candidates);
  j["icp_iterations"] = ifRan(icpRan, r.icpIterations);
  j["converged"] = ifRan(icpRan, r.converged);
  j["iteration_cap_hit"] = ifRan(icpRan, r.iterationCapHit);
  j["icp_no_correspondences"] = ifRan(icpRan, r.icpNoCorrespondences);
  j["correction_refused"] = ifRan(icpRan, r.correctionRefused);
  j["seconds"] = r.seconds;
  // What ran, which differs from params.method when a seed skips SAC-IA.
  j["method"] = sacRan ? "sac-ia+icp" : icpRan ? "icp" : "stored";
  if (!record.madeBy.empty()) j["made_by"] = record.madeBy;
  j["initial_from"] = record.initialFrom;
  j["initial"] = detail::rigidTransformToJson(r.initial);
  j["message"] = r.message;
  j["params"] = detail::registrationParamsToJsonValue(record.params);
  if (!record.inputs.empty()) j["inputs"] = record.inputs;
  return detail::prettyJson(j);
}

void writeTransformFile(const TransformRecord& record, const std::filesystem::path& file) {
  writeTextFile(transformRecordToJson(record), file);
}

Eigen::Matrix4d readTransformFile(const std::filesystem::path& file) {
  const std::string source = file.string();
  const Json j = detail::readJsonFile(file, file.string());
  if (!j.is_object()) throw FileError(source, 0, "(top)", "expected an object with a \"matrix\"");
  const auto it = j.find("matrix");
  if (it == j.end()) throw FileError(source, 0, "matrix", "missing: the 4x4 transform, row-major");
  return detail::rigidTransformFromJson(*it, "matrix", source);
}

std::vector<PointPair> readPointPairsCsv(const std::filesystem::path& file) {
  CsvReader csv(file);
  std::array<int, 6> col{};
  for (std::size_t i = 0; i < kPairColumns.size(); ++i) {
    col[i] = csv.column(kPairColumns[i]);
    if (col[i] < 0)
      csv.failHeader(
          kPairColumns[i],
          "missing column (header: source_x,source_y,source_z,target_x,target_y,target_z)");
  }
  for (const auto& name : csv.columns())
    if (std::find(kPairColumns.begin(), kPairColumns.end(), name) == kPairColumns.end())
      csv.failHeader(name, "unknown column");
  std::vector<PointPair> pairs;
  while (csv.next()) {
    PointPair p;
    for (int k = 0; k < 3; ++k) {
      p.source[k] = csv.number(col[static_cast<std::size_t>(k)]);
      p.target[k] = csv.number(col[static_cast<std::size_t>(k + 3)]);
    }
    pairs.push_back(p);
  }
  // Checked here rather than when the seed is used, so that the message names the file. The
  // fit numbers pairs from 1 in file order (pair n is on line n + 1 without blank lines).
  try {
    fitRigidFromPairs(pairs);
  } catch (const Error& e) {
    throw FileError(csv.fileName(), 0, "", e.what());
  }
  return pairs;
}

void writePointPairsCsv(const std::vector<PointPair>& pairs, const std::filesystem::path& file) {
  std::string text = "source_x,source_y,source_z,target_x,target_y,target_z\n";
  for (const auto& p : pairs) {
    for (int k = 0; k < 6; ++k) {
      const double v = k < 3 ? p.source[k] : p.target[k - 3];
      if (!std::isfinite(v))
        throw FileError(file.string(), 0, kPairColumns[static_cast<std::size_t>(k)],
                        "is not finite");
      text += detail::shortestNumber(v);
      text += k < 5 ? ',' : '\n';
    }
  }
  writeTextFile(text, file);
}

}  // namespace actuate
