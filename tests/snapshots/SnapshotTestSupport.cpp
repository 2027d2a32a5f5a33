#include "SnapshotTestSupport.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <system_error>

namespace actuate::snapshot::test {

namespace fs = std::filesystem;

namespace {

bool folderMade = false;

// Keeps the files of a failed run for inspection, removes them otherwise.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!folderMade) return;
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ec;
      fs::remove_all(processFolder(), ec);
    } else {
      std::fprintf(stderr, "snapshot test files kept in %s\n", processFolder().c_str());
    }
  }
};

[[maybe_unused]] ::testing::Environment* const cleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace

const fs::path& processFolder() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(ACTUATE_TEST_WORK_DIR) / ("snapshots-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    folderMade = true;
    return d;
  }();
  return dir;
}

fs::path testFolder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path folder =
      processFolder() / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

}  // namespace actuate::snapshot::test
