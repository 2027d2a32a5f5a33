#pragma once
// A project file (NAME.actuate.json): everything needed to run the pipeline again on one session.
//
// {
//   "format": "actuate-project", "version": 2,
//   "session": "sessions/drill",          relative to the project file's folder, or absolute
//   "model": "models/drill.ply",           optional (absent or null: the session's own model)
//   "model_sampling": {"points": 20000, "seed": 1},   optional: how a mesh model becomes a cloud
//   "parameters": {"detection": {...}, "registration": {...}, "density": {...}},   optional
//   "seed": {"transform": [[...4x4...]] or null, "pairs": [[sx, sy, sz, tx, ty, tz], ...]},
//   "transform": {"matrix": [[...4x4...]], "made_by": "pairs+icp"} or null,   version 2 only
//   "annotations": [{"trial": 7, "actuated": false, ...}, ...],   optional (io/AnnotationsFile.h)
//   "output": "out/drill"                  optional default output folder
// }
//
// Version 2 adds "transform": the result in use when the project was saved (a rigid 4x4,
// row-major, robot -> model) and how it was made (transformOrigins()). Opening a project with
// one uses it as it is; without one (null, or a version 1 file) the seed is registered from.
// "annotations" (version 2) holds the researcher's labels (model/Annotations.h), applied by the
// workbench and by actuate-cli process alike; written only when there are any. Version 1 files
// are read (they have no "transform"); files are written as
// version 2.
//
// Reading is strict: an unknown key, a wrong type or a bad value is a FileError naming the file
// and the key ("parameters.registration.icp_iterations", "seed.pairs[2][4]",
// "transform.made_by").
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "model/Annotations.h"
#include "model/Pipeline.h"

namespace actuate {

// The transform a project was saved with (version 2): the result itself, used as it is when the
// project is opened (GUI) or processed (CLI) unless a rerun is asked for; `madeBy` says how it
// was made: "registration" (from no seed, with the parameters' method: SAC-IA + ICP, or ICP
// from the identity), "refinement" (ICP from the previous transform), "pairs" (a rigid fit to
// the point pairs), "pairs+icp" (the fit, then ICP), "seed+icp" (ICP from a given transform),
// "manual" (a move by numbers or the gizmo after any of these) or "none" (the identity: nothing
// was done).
struct StoredTransform {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  std::string madeBy = "none";
};
// The names madeBy may take, in the order above.
const std::vector<std::string>& transformOrigins();

struct Project {
  int version = 2;  // as read: 1 or 2 (written: always 2)
  // Absolute and normalised after reading; writeProject stores paths inside the project's
  // folder relative to it (so that the folder can move as a whole) and others as they are.
  std::filesystem::path session;
  std::filesystem::path model;  // empty: the session's own model
  // A mesh model is sampled to a cloud (count and seed; spacing is not used). Part of what a
  // rerun needs: another sampling gives another registration.
  SamplingOptions modelSampling;
  PipelineParams parameters;
  // Pairs win over a transform when both are given, as in Pipeline::registerEvents.
  ManualSeed seed;
  // Version 2: the transform in use when the project was saved. Absent (version 1 files, or a
  // project saved before anything was registered): the seed is registered from, as in
  // Pipeline::registerEvents.
  std::optional<StoredTransform> transform;
  Annotations annotations;  // by trial id; empty: none
  std::filesystem::path output;  // empty: none
};

Project readProject(const std::filesystem::path& file);
// Writes through a temporary file renamed over `file`, so that a failed save keeps the old one.
void writeProject(const Project& project, const std::filesystem::path& file);

}  // namespace actuate
