#include "app/DemoSession.h"

#include "io/ModelIO.h"
#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

void writeSimulatedSession(const ToolModel& tool, const SimulatorParams& params,
                           const fs::path& folder, const std::function<void(double)>& progress,
                           const std::optional<SimulatorRecord>& record) {
  Session session = simulateSession(tool, params, progress);
  if (record && session.groundTruth) session.groundTruth->simulator = record;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FileError(folder.string(), 0, "", "cannot create the folder: " + ec.message());
  writeSession(session, folder);
  if (!session.files.model.empty()) writeMesh(tool.mesh, folder / session.files.model);
}

fs::path ensureDemoSession(const fs::path& folder) {
  if (fs::exists(folder / "session.json")) {
    try {
      readSession(folder);
      return folder;
    } catch (const Error&) {
      // A broken or half-written demo (an older version, a killed run): simulate it again.
    }
  }
  SimulatorParams params;
  params.trials = 120;
  params.seed = 1;
  writeSimulatedSession(makeDrill(), params, folder);
  return folder;
}

}  // namespace actuate
