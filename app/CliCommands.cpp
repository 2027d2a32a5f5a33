#include "app/CliCommands.h"

#include <CLI/CLI.hpp>
#include <iostream>

#include "actuate/Version.h"

namespace actuate {
int runCli(int argc, char** argv) {
  CLI::App app{"actuate-cli: headless Actuate"};
  app.set_version_flag("--version", std::string("actuate-cli ") + kVersion);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
}  // namespace actuate
