#include "app/cli/CliCommands.h"

#include <iostream>

#include "actuate/Version.h"
#include "model/Error.h"

namespace actuate {

namespace {
std::vector<std::string>& storedCommandLine() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

const std::vector<std::string>& commandLine() { return storedCommandLine(); }

int runCli(int argc, char** argv) {
  storedCommandLine().assign(argv, argv + argc);
  CLI::App app{"actuate-cli: the Actuate pipeline without a window"};
  app.set_version_flag("--version", std::string("actuate-cli ") + kVersion);
  app.require_subcommand(1);
  addInspectCommand(app);
  addSimulateCommand(app);
  addDetectCommand(app);
  addRegisterCommand(app);
  addProcessCommand(app);
  addEvaluateCommand(app);
  addSuggestCommand(app);
  addExploreCommand(app);
  addImportBagCommand(app);
  addBatchCommand(app);
#ifdef ACTUATE_HAVE_RENDER
  addRenderCommand(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const Error& e) {
    std::cerr << "actuate-cli: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "actuate-cli: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace actuate
