#pragma once
// Shared by the snapshot infrastructure's tests: a scratch folder per test process (CTest runs
// each test case in its own process, in parallel), removed at exit when every test passed.
#include <filesystem>

namespace actuate::snapshot::test {

// ACTUATE_TEST_WORK_DIR/snapshots-<pid>, made on first use.
const std::filesystem::path& processFolder();
// A fresh folder in it for the running test: <suite>.<test>.
std::filesystem::path testFolder();

}  // namespace actuate::snapshot::test
