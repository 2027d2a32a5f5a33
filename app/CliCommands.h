#pragma once
namespace actuate {
// The actuate-cli entry point: parses the command line and runs one subcommand.
int runCli(int argc, char** argv);
}
