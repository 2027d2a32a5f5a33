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

void writeSession(const Session& session, const std::filesystem::path& folder,
                  const SessionWriteOptions& options = {});

void writeGroundTruth(const GroundTruth& truth, const std::filesystem::path& file);

}  // namespace actuate
