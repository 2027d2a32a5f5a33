#pragma once
// SHA-256 of files, for reports that let a run be reproduced and its inputs checked.
#include <filesystem>
#include <string>

namespace actuate {

// Lower-case hex digest of the file's bytes (as `sha256sum` prints it). Throws FileError naming
// the file when it cannot be read.
std::string sha256File(const std::filesystem::path& file);

}  // namespace actuate
