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
// null for a transform used as it is (method "stored"). `method` is what ran: "global" (the
// global search, initial_from "global search"), "sac-ia+icp" ("sac-ia"), "fpcs+icp" ("fpcs"),
// "icp" (from a seed or the identity) or "stored" ("project").
// What the registration knows it does not know (issue 14; docs/cli.md, "transform.json"):
// confident (one hypothesis and no unconstrained direction), cost and noise (m^2, the one
// scorer every method shares), hypotheses (best first: {"matrix", "cost", "inlier_fraction",
// "objective", "normal_cost", "free_space_cost"}), unconstrained ({"type": "rotation" or
// "translation", "axis": model-frame unit vector, "point": on a rotation's axis, "range":
// degrees or metres, null when unbounded}), used_normals, used_free_space, free_space_points,
// field_seconds; next_touches (where to touch next, issue 15: {"model_point", "model_normal",
// "robot_point", "robot_approach", "array", "gain", "gain_kind"}) and next_touches_count.
// Readers need only "matrix"; a file without the other keys still reads.
//
// pairs CSV: header source_x,source_y,source_z,target_x,target_y,target_z, one row per point
// pair (metres), read with the session format's CSV rules.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "model/NextTouches.h"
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
  // Where to touch next (issue 15; "next_touches", docs/cli.md): empty for a confident result.
  std::vector<NextTouch> nextTouches;
  // The most touches that were asked for ("next_touches_count"; -1: not known): a list shorter
  // than this holds every reachable touch that gains anything.
  int suggestCount = -1;
  // Extra string entries for the "inputs" key (e.g. "source", "target" paths); may be empty.
  std::map<std::string, std::string> inputs;
};

// Writes the file atomically. ICP composes its estimate in single precision, so the rotation
// may be off orthonormal by ~1e-7; it is projected onto the nearest rotation first, so that the
// file always passes readTransformFile's checks.
void writeTransformFile(const TransformRecord& record, const std::filesystem::path& file);
// The JSON text writeTransformFile writes (for reports that embed it).
std::string transformRecordToJson(const TransformRecord& record);

// The "method" key: what ran, from record.initialFrom.
std::string methodRan(const TransformRecord& record);

// A transform file read back: the matrix (into result.transform), fitness, inlier_rmse,
// inlier_fraction, initial_from, made_by, message and the keys of issue 14 (confident, cost,
// noise, hypotheses, unconstrained, used_normals, used_free_space, free_space_points,
// field_seconds); absent keys keep the defaults (an older file: no hypotheses, not confident).
// Throws FileError naming the file and the key ("matrix", "matrix[3]", "matrix[1][2]",
// "hypotheses[1].cost", "unconstrained[0].axis") unless the matrix is 4x4 numbers, all finite,
// the last row 0 0 0 1 and the rotation orthonormal within 1e-6 with determinant +1, and every
// key read has the right type and range. Other keys (params, inputs, ...) are not read.
TransformRecord readTransformRecord(const std::filesystem::path& file);
// Its matrix (every key readTransformRecord reads is checked).
Eigen::Matrix4d readTransformFile(const std::filesystem::path& file);

// Reads a pairs CSV and checks that the pairs determine a rigid transform (fitRigidFromPairs:
// at least three, no two coinciding, not all on a line). Errors name the file, and for a bad
// header or number also the line and the column.
std::vector<PointPair> readPointPairsCsv(const std::filesystem::path& file);
void writePointPairsCsv(const std::vector<PointPair>& pairs, const std::filesystem::path& file);

}  // namespace actuate
