#pragma once
#include <map>
#include <string>

namespace actuate {
// Versions of the libraries this build reads and writes with (for reports and --version).
std::map<std::string, std::string> libraryVersions();
}
