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

// Errors name files by their absolute, normalised path; CSV errors give the line (the header is
// line 1) and the column, manifest errors the key path ("tactile.arrays[1].pitch").
//
// Required manifest keys: format, version, behavior, tactile.arrays (name, rows, cols, pitch of
// each), tactile.localization_arrays, tactile.actuation_array. Optional (absent or null): object,
// model, notes, and audio/tactile/poses/trials with their file (default names of the format page)
// and audio.channel (default 0). Accepted beyond the letter of the format, as other recorders
// write them: version 1.x, integers written as 4.0, CSV columns in any order, blanks around
// fields, a leading '+', a UTF-8 byte-order mark, empty lines, no final line ending, WAVE_FORMAT_
// EXTENSIBLE WAVs. Rows of pose frames that are not arrays of the manifest are skipped unread.
//
// Session::unknownManifestKeys mirrors the manifest's structure: unknown top-level keys as they
// are, unknown keys of a known section under that section ({"audio": {"gain_db": 6}}), and unknown
// keys of an array under tactile.arrays keyed by the array's name
// ({"tactile": {"arrays": {"palm": {"serial": "P-1"}}}}). writeSession puts them back in place.
Session readSession(const std::filesystem::path& folder, const SessionReadOptions& options = {});

// The ground-truth file alone (simulated sessions), without the checks against a session
// (readSession checks that its trials and arrays exist).
GroundTruth readGroundTruth(const std::filesystem::path& file);

}  // namespace actuate
