#pragma once
// `actuate-cli process` as a function, for commands that run it on sessions they make
// (`explore`: one session per round).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "app/cli/DetectionOptions.h"
#include "app/cli/RegistrationOptions.h"
#ifdef ACTUATE_HAVE_RENDER
#include "app/cli/Snapshot.h"
#endif

namespace actuate {

struct ProcessOptions {
  std::string session, model, project, saveProject, out, colorMap = "viridis";
  // --annotations FILE: replaces the project's annotations (never merged with them).
  std::string annotations;
  std::optional<std::size_t> modelPoints;
  std::optional<std::uint64_t> modelSeed;
  bool quiet = false;
  bool reregister = false;  // --register: from the project's seed, not its stored transform
  DetectionOptions detection;
  RegistrationOptions registration;
  // The registration method when neither the command line nor the project names one
  // (`explore` registers by the global search).
  std::optional<RegistrationParams::Method> defaultMethod;
  // Applied to the parameters after the project and the flags (explore: the touches per round).
  std::function<void(PipelineParams&)> adjust;
#ifdef ACTUATE_HAVE_RENDER
  std::string snapshot;
  SnapshotOptions snapshotOptions;
#endif
};

// Runs the whole method on opt.session and writes every result into opt.out (see
// ProcessCommand.cpp). Throws Error.
void runProcess(const ProcessOptions& opt);

}  // namespace actuate
