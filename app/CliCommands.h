#pragma once
#include <CLI/CLI.hpp>

namespace actuate {

// The actuate-cli entry point: parses the command line and runs one subcommand.
// Exit codes: 0 success, 1 the input or the work failed (message on stderr), 2 bad usage.
int runCli(int argc, char** argv);

// Each subcommand registers itself; its callback throws actuate::Error on failure.
void addInspectCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);
void addDetectCommand(CLI::App& app);

}  // namespace actuate
