// The child-process reader (io/IsolatedRead) while other threads allocate, as the workbench's GUI
// thread does while a model loads in the background.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "io/IsolatedRead.h"
#include "model/Error.h"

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

// A streamed result reaches the receiver while the child is still running: the child sends its
// first piece, then waits for the file that the receiver writes on that piece. Were the pieces
// held until the child ended, it would wait out its 20 s and say so in its second piece.
TEST(IsolatedRead, StreamedPiecesArriveWhileTheChildRuns) {
  const std::string marker = ::testing::TempDir() + "isolated-read-stream-marker";
  std::remove(marker.c_str());
  std::vector<std::string> pieces;
  StreamReceiver receiver;
  receiver.piece = [&](const char* data, std::size_t size) {
    pieces.emplace_back(data, size);
    if (pieces.size() == 1)
      if (std::FILE* f = std::fopen(marker.c_str(), "w")) std::fclose(f);
  };
  IsolationOptions options;
  options.timeoutSeconds = 120;
  runIsolatedStreaming(
      "big.bag", "lib",
      [&](const ChildProgress&, const ChildSend& send) {
        send("first");
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (std::chrono::steady_clock::now() < until) {
          if (std::FILE* f = std::fopen(marker.c_str(), "r")) {
            std::fclose(f);
            send("the parent had the first piece");
            return;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        send("the parent never had the first piece");
      },
      receiver, options);
  EXPECT_EQ(pieces, (std::vector<std::string>{"first", "the parent had the first piece"}));
  std::remove(marker.c_str());
}

// Streaming is what lets a result larger than the child's memory limit through: 1 GiB in 1 MiB
// pieces from a child limited to 256 MiB. (Sanitizer builds apply no limit; the bytes still
// count.)
TEST(IsolatedRead, AStreamedResultMayExceedTheChildsMemoryLimit) {
  constexpr std::size_t kPiece = 1 << 20, kPieces = 1024;
  std::uint64_t bytes = 0, pieces = 0, sum = 0;
  StreamReceiver receiver;
  receiver.piece = [&](const char* data, std::size_t size) {
    bytes += size;
    ++pieces;
    sum += static_cast<unsigned char>(data[size - 1]);
  };
  IsolationOptions options;
  options.memoryLimitBytes = 256u << 20;
  options.timeoutSeconds = 300;
  runIsolatedStreaming(
      "huge.bag", "lib",
      [&](const ChildProgress&, const ChildSend& send) {
        std::string piece(kPiece, '\0');
        for (std::size_t i = 0; i < kPieces; ++i) {
          piece.back() = static_cast<char>(i % 251);
          send(piece);
        }
      },
      receiver, options);
  EXPECT_EQ(bytes, std::uint64_t{kPiece} * kPieces);
  EXPECT_EQ(pieces, kPieces);
  std::uint64_t expected = 0;
  for (std::size_t i = 0; i < kPieces; ++i) expected += i % 251;
  EXPECT_EQ(sum, expected);

  // The same bytes as one result are refused: the child runs out of memory.
#if !defined(__SANITIZE_ADDRESS__)
  try {
    runIsolated("huge.bag", "lib", [&](const ChildProgress&) { return std::string(kPiece * kPieces, 'x'); },
                options);
    ADD_FAILURE() << "a 1 GiB result within 256 MiB";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("ran out of memory"), std::string::npos) << e.what();
  }
#endif
}

// A receiver that throws (a message that does not decode) stops the child at once: this child
// would send for ever.
TEST(IsolatedRead, AReceiverThatThrowsStopsTheChild) {
  int pieces = 0;
  StreamReceiver receiver;
  receiver.piece = [&](const char*, std::size_t) {
    if (++pieces == 3) throw std::logic_error("the third piece does not decode");
  };
  IsolationOptions options;
  options.timeoutSeconds = 60;
  const auto started = std::chrono::steady_clock::now();
  try {
    runIsolatedStreaming(
        "f.bag", "lib",
        [](const ChildProgress&, const ChildSend& send) {
          for (;;) send(std::string(4096, 'm'));
        },
        receiver, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "the third piece does not decode");
  }
  EXPECT_EQ(pieces, 3);
  // Not the 60 s deadline: well under it, however loaded the machine.
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(30));
}

// A streaming child forked again (sanitizer builds) sends from the start; the receiver is told
// first, so that it can skip what it has.
TEST(IsolatedRead, AStreamingChildForkedAgainRestartsItsReceiver) {
#if !defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "only AddressSanitizer builds fork a silent child again";
#else
  const std::string marker = ::testing::TempDir() + "isolated-read-stream-hang-marker";
  std::remove(marker.c_str());
  std::vector<std::string> events;
  StreamReceiver receiver;
  receiver.piece = [&](const char* data, std::size_t size) { events.emplace_back(data, size); };
  receiver.restart = [&] { events.emplace_back("restart"); };
  IsolationOptions options;
  options.stuckSeconds = 1;
  options.timeoutSeconds = 120;
  runIsolatedStreaming(
      "f.bag", "lib",
      [&](const ChildProgress&, const ChildSend& send) {
        send("a");
        if (std::FILE* f = std::fopen(marker.c_str(), "r")) {
          std::fclose(f);
          send("b");
          return;
        }
        if (std::FILE* f = std::fopen(marker.c_str(), "w")) std::fclose(f);
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));  // hung, after a piece
      },
      receiver, options);
  EXPECT_EQ(events, (std::vector<std::string>{"a", "restart", "a", "b"}));
  std::remove(marker.c_str());
#endif
}

}  // namespace
}  // namespace actuate::detail
