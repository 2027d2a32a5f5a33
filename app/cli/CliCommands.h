#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace actuate {

// The actuate-cli entry point: parses the command line and runs one subcommand.
// Exit codes: 0 success, 1 the input or the work failed (message on stderr), 2 bad usage.
int runCli(int argc, char** argv);
// The arguments runCli was given, argv[0] first (for reports that record how they were made).
const std::vector<std::string>& commandLine();

// Each subcommand registers itself; its callback throws actuate::Error on failure.
void addInspectCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);
void addDetectCommand(CLI::App& app);
void addRegisterCommand(CLI::App& app);
void addProcessCommand(CLI::App& app);
void addEvaluateCommand(CLI::App& app);
void addSuggestCommand(CLI::App& app);
void addExploreCommand(CLI::App& app);
void addImportBagCommand(CLI::App& app);  // a session from a ROS 1 bag (ImportBagCommand.cpp)
void addRenderCommand(CLI::App& app);  // with the scene library (ACTUATE_BUILD_GUI)
void addBatchCommand(CLI::App& app);   // many sessions and sweeps (BatchCommand.cpp)

}  // namespace actuate
