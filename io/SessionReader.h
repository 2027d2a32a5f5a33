#pragma once
// Reads a recorded session folder (../shared/session-format.md, version 1) into model types.
// Every violation of the format throws actuate::FileError naming the file, the line (or JSON
// key) and the problem; non-fatal findings go to Session::warnings.
#include <filesystem>

#include "model/Session.h"

namespace actuate {

struct SessionReadOptions {
  // Background windows the reader checks each trial against (warnings only).
  double tactileBackground = 1.0;  // seconds before localize_start
  double audioBackground = 0.5;    // seconds before actuate_start
  bool readGroundTruth = true;     // ground_truth.json, when present
};

Session readSession(const std::filesystem::path& folder, const SessionReadOptions& options = {});

// The ground-truth file alone (simulated sessions).
GroundTruth readGroundTruth(const std::filesystem::path& file);

}  // namespace actuate
