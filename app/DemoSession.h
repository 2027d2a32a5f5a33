#pragma once
#include <filesystem>
#include <functional>
#include <optional>

#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

namespace actuate {

// Simulates a session of `tool` and writes it, with the tool's mesh as the session's model,
// into `folder` (created if needed). `record` (optional): how it was made, written into
// ground_truth.json's "simulator" section.
void writeSimulatedSession(const ToolModel& tool, const SimulatorParams& params,
                           const std::filesystem::path& folder,
                           const std::function<void(double)>& progress = {},
                           const std::optional<SimulatorRecord>& record = std::nullopt);

// The built-in demo: a 120-trial drill session, seed 1. Simulated into `folder` unless a valid
// one is already there; returns the folder.
std::filesystem::path ensureDemoSession(const std::filesystem::path& folder);

}  // namespace actuate
