// The child-process reader (io/IsolatedRead) while other threads allocate, as the workbench's GUI
// thread does while a model loads in the background.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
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

// A child that hangs after it has reported progress (the allocator lock it waits on need not be
// the first it takes) is forked again in sanitizer builds: the silence counts from its last word.
// The first child reports, then sleeps; its marker file tells the second it is the second.
TEST(IsolatedRead, AChildThatHangsAfterItSpokeIsForkedAgainUnderTheSanitizers) {
#if !defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "only AddressSanitizer builds fork a silent child again";
#else
  const std::string marker = ::testing::TempDir() + "isolated-read-hang-marker";
  std::remove(marker.c_str());
  IsolationOptions options;
  options.stuckSeconds = 1;
  options.timeoutSeconds = 120;
  const std::string got = runIsolated(
      "mesh.stl", "lib",
      [&](const ChildProgress& progress) {
        progress(0.1);
        if (std::FILE* f = std::fopen(marker.c_str(), "r")) {
          std::fclose(f);
          return std::string("second");
        }
        std::FILE* f = std::fopen(marker.c_str(), "w");
        if (f) std::fclose(f);
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));  // hung, after speaking
      },
      options);
  // Without the second fork the first child would hold out until the timeout: a FileError.
  EXPECT_EQ(got, "second");
  std::remove(marker.c_str());
#endif
}

}  // namespace
}  // namespace actuate::detail
