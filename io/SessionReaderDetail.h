#pragma once
// The session reader's manifest and trials.csv parsing, for readers of other containers that
// carry a session manifest (io/BagImport: a bag's map is a manifest plus a "ros" section), so
// that they check exactly what readSession checks, with its messages. Internal to io/.
#include <filesystem>
#include <string>
#include <vector>

#include "io/SessionJson.h"
#include "model/Session.h"

namespace actuate::detail {

// Fills the manifest's metadata (object, behavior, model, notes, file names, arrays,
// localization and actuation arrays, unknown keys) into `session`; returns audio.channel.
// Throws FileError naming `json`'s file and the key, as readSession does.
int parseSessionManifest(const JsonReader& json, const Json& doc, Session& session);

// trials.csv, checked against the recording's length (`audio`) as readSession checks it.
std::vector<Trial> readTrialsCsv(const std::filesystem::path& file, const std::string& name,
                                 const AudioSignal& audio);

}  // namespace actuate::detail
