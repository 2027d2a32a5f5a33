#pragma once
// Command-line flags for the detection parameters, shared by `detect` and (later) `process`.
// Flags given on the command line override the --params file, which overrides the defaults.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "model/Annotations.h"
#include "model/EventDetector.h"
#include "model/Session.h"

namespace actuate {

// --annotations FILE (detect and process; not explore, whose sessions are made per round).
void addAnnotationsOption(CLI::App& cmd, std::string& file);
// The annotations file read and checked against the session: every error names the file (and
// the key, or the trial and key: validateAnnotations).
Annotations readAnnotationsFor(const std::filesystem::path& file, const Session& session);

class DetectionOptions {
 public:
  void add(CLI::App& cmd);
  // `base` (the defaults, or a project's parameters), then --params FILE, then the flags.
  DetectionParams resolve(const DetectionParams& base = {}) const;

 private:
  std::string paramsFile_;
  std::optional<double> audioSigma_, tactileSigma_, audioBackground_, tactileBackground_;
  std::optional<int> audioK_, tactileK_, audioN_, tactileN_, bins_;
  std::optional<double> frame_, hop_;
  std::optional<std::string> window_, audioRule_;
  std::optional<int> transientN_, transientM_;
  bool audioOneSided_ = false, tactileOneSided_ = false, dense_ = false;
  bool actuationPointWithoutTouch_ = false;
};

}  // namespace actuate
