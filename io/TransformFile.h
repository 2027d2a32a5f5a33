#pragma once
// The two files that carry a registration between tools:
//
// transform.json: {"matrix": [[r00, r01, r02, tx], [..], [..], [0, 0, 0, 1]], ...}, the rigid
// transform (row-major) that maps source points (the event cloud, robot frame) into the target's
// (model) frame, beside the registration's report: fitness, inlier_rmse, inlier_fraction,
// sac_iterations, sac_hypotheses, sac_candidates, sac_error, icp_starts, icp_iterations,
// converged, iteration_cap_hit, icp_no_correspondences, correction_refused, seconds, method,
// made_by, initial_from, initial, message, params (and inputs). Only what ran has figures: the
// sac_* keys are null unless SAC-IA ran (method "sac-ia+icp"), and the ICP ones (icp_starts,
// icp_iterations, converged, iteration_cap_hit, icp_no_correspondences, correction_refused) are
// null for a transform used as it is (method "stored").
// Readers need only "matrix"; the other keys are for people and scripts.
//
// pairs CSV: header source_x,source_y,source_z,target_x,target_y,target_z, one row per point
// pair (metres), read with the session format's CSV rules.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "model/Registration.h"

namespace actuate {

struct TransformRecord {
  RegistrationResult result;
  RegistrationParams params;
  // Where ICP started: "sac-ia", "seed transform", "seed pairs" or "identity"; "project" for a
  // project's stored transform used as it is (no SAC-IA, no ICP: method "stored").
  std::string initialFrom;
  // How the transform was made, as a project's transform.made_by says (transformOrigins() of
  // io/ProjectFile.h): "registration", "pairs", "pairs+icp", "seed+icp", or a stored one's.
  // Empty: not written.
  std::string madeBy;
  // Extra string entries for the "inputs" key (e.g. "source", "target" paths); may be empty.
  std::map<std::string, std::string> inputs;
};

// Writes the file atomically. ICP composes its estimate in single precision, so the rotation
// may be off orthonormal by ~1e-7; it is projected onto the nearest rotation first, so that the
// file always passes readTransformFile's checks.
void writeTransformFile(const TransformRecord& record, const std::filesystem::path& file);
// The JSON text writeTransformFile writes (for reports that embed it).
std::string transformRecordToJson(const TransformRecord& record);

// The "matrix" of a transform file. Throws FileError naming the file and the key ("matrix",
// "matrix[3]", "matrix[1][2]") unless it is 4x4 numbers, all finite, the last row 0 0 0 1 and the
// rotation orthonormal within 1e-6 with determinant +1. Other keys are not read.
Eigen::Matrix4d readTransformFile(const std::filesystem::path& file);

// Reads a pairs CSV and checks that the pairs determine a rigid transform (fitRigidFromPairs:
// at least three, no two coinciding, not all on a line). Errors name the file, and for a bad
// header or number also the line and the column.
std::vector<PointPair> readPointPairsCsv(const std::filesystem::path& file);
void writePointPairsCsv(const std::vector<PointPair>& pairs, const std::filesystem::path& file);

}  // namespace actuate
