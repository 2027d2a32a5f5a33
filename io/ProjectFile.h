#pragma once
// A project file (NAME.actuate.json): everything needed to run the pipeline again on one session.
//
// {
//   "format": "actuate-project", "version": 1,
//   "session": "sessions/drill",          relative to the project file's folder, or absolute
//   "model": "models/drill.ply",           optional (absent or null: the session's own model)
//   "model_sampling": {"points": 20000, "seed": 1},   optional: how a mesh model becomes a cloud
//   "parameters": {"detection": {...}, "registration": {...}, "density": {...}},   optional
//   "seed": {"transform": [[...4x4...]] or null, "pairs": [[sx, sy, sz, tx, ty, tz], ...]},
//   "output": "out/drill"                  optional default output folder
// }
//
// Reading is strict: an unknown key, a wrong type or a bad value is a FileError naming the file
// and the key ("parameters.registration.icp_iterations", "seed.pairs[2][4]").
#include <filesystem>

#include "model/Pipeline.h"

namespace actuate {

struct Project {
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
  std::filesystem::path output;  // empty: none
};

Project readProject(const std::filesystem::path& file);
// Writes through a temporary file renamed over `file`, so that a failed save keeps the old one.
void writeProject(const Project& project, const std::filesystem::path& file);

}  // namespace actuate
