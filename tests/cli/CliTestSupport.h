#pragma once
// Shared by the CLI tests: running actuate-cli, a scratch folder per test process, and the
// simulated session and `process` run that most tests read (each made once per process, on
// first use, so that a test run by itself does only what it needs).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace actuate::test {

namespace fs = std::filesystem;

struct CliRun {
  int exitCode = -1;
  std::string out, err;
};

// Runs `actuate-cli ARGS` (ARGS as for a shell: quote paths with quoted()).
CliRun runCli(const std::string& args);
std::string quoted(const fs::path& p);

// This process's scratch folder under ACTUATE_TEST_WORK_DIR (one per process, so that CTest can
// run the tests in parallel); removed at exit when every test passed.
const fs::path& workDir();
// A fresh folder in it for the running test.
fs::path testFolder();

// The drill session: simulate --object drill --trials 30 --seed 2.
const fs::path& simulatedSession();
// `process` on it with default parameters (it also saved its project as project.actuate.json
// beside the output folder).
const fs::path& processedFolder();
// What that run printed.
const CliRun& processedRun();
fs::path processedProject();

std::string readText(const fs::path& file);
void writeText(const fs::path& file, const std::string& text);
nlohmann::json readJson(const fs::path& file);
// The header of a PLY file, up to and including end_header.
std::string plyHeader(const fs::path& file);
// sha256sum's digest of the file (coreutils: an implementation independent of the CLI's).
std::string sha256sum(const fs::path& file);
// A 4x4 "matrix" from JSON rows.
Eigen::Matrix4d matrixFromJson(const nlohmann::json& rows);

}  // namespace actuate::test
