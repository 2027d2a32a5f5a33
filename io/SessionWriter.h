#pragma once
// Writes a Session as a folder in exactly the recorded-session format (version 1), using the file
// names in Session::files. Writes ground_truth.json when Session::groundTruth is set.
// Output is deterministic: the same Session gives byte-identical files.
#include <filesystem>

#include "model/Session.h"

namespace actuate {

struct SessionWriteOptions {
  std::string audioEncoding = "pcm16";  // "pcm16", "pcm24" or "float32"
};

// The folder is created when missing. Each file is written to a temporary and renamed into place,
// session.json last. The audio is written mono (the signal's one channel), so the manifest's
// audio.channel is 0. Unknown manifest keys (Session::unknownManifestKeys) are written back where
// they were. Without ground truth, a ground_truth.json already in the folder is removed. A session
// that the reader would refuse (e.g. overlapping trials, a non-finite value, a path leaving the
// folder) throws actuate::Error before anything is written; I/O failures throw FileError.
void writeSession(const Session& session, const std::filesystem::path& folder,
                  const SessionWriteOptions& options = {});

void writeGroundTruth(const GroundTruth& truth, const std::filesystem::path& file);

}  // namespace actuate
