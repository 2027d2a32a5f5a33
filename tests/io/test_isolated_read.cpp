// The child-process reader (io/IsolatedRead) while other threads allocate, as the workbench's GUI
// thread does while a model loads in the background.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "io/IsolatedRead.h"

namespace actuate::detail {
namespace {

// Under GCC 12's AddressSanitizer a fork while another thread holds an allocator lock leaves
// the child spinning on it (about 1 fork in 70 here, without the retry); in CI that hung a window
// test's session load. Every read must come back, whatever the build.
TEST(IsolatedRead, EveryReadReturnsWhileOtherThreadsAllocate) {
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  for (int k = 0; k < 2; ++k)
    busy.emplace_back([&] {
      while (!stop) {
        std::vector<std::string> v;
        for (int i = 0; i < 100; ++i) v.emplace_back(static_cast<std::size_t>(16 + i * 8), 'x');
      }
    });
  IsolationOptions options;
  options.stuckSeconds = 2;   // a child this small answers in milliseconds
  options.timeoutSeconds = 60;
  int failures = 0;
  std::string firstFailure;
  constexpr int kReads = 250;
  for (int i = 0; i < kReads; ++i) {
    try {
      const std::string got = runIsolated(
          "mesh.stl", "lib",
          [i](const ChildProgress&) {
            std::vector<std::string> v;  // the parser allocates, as assimp does
            for (int j = 0; j < 1000; ++j) v.emplace_back(static_cast<std::size_t>(40 + j % 200), 'y');
            return "read " + std::to_string(i);
          },
          options);
      EXPECT_EQ(got, "read " + std::to_string(i));
    } catch (const std::exception& e) {
      if (failures++ == 0) firstFailure = e.what();
    }
  }
  stop = true;
  for (std::thread& t : busy) t.join();
  EXPECT_EQ(failures, 0) << "of " << kReads << " reads; the first: " << firstFailure;
}

}  // namespace
}  // namespace actuate::detail
