#include "io/IsolatedRead.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

#include "model/Error.h"

#if defined(__SANITIZE_ADDRESS__)
#define ACTUATE_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ACTUATE_ASAN 1
#endif
#endif

namespace actuate::detail {

namespace {

// Frames on the pipe: a tag byte, a 64-bit length, the payload.
constexpr char kProgress = 'P', kResult = 'R', kError = 'E', kData = 'D';

// What the child runs: returns its whole result, or sends it in pieces and returns nothing.
using ChildBody = std::function<std::string(const ChildProgress&, const ChildSend&)>;

bool writeAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool writeFrame(int fd, char tag, const std::string& payload) {
  const std::uint64_t size = payload.size();
  return writeAll(fd, &tag, 1) && writeAll(fd, &size, sizeof size) &&
         writeAll(fd, payload.data(), payload.size());
}

[[noreturn]] void childMain(int fd, const ChildBody& body, std::uint64_t memoryLimit) {
  // Default dispositions, so that a crash ends the child at once and the parent reports it (and
  // not a handler inherited from the parent: a sanitizer's or libFuzzer's report of a library's
  // fault, or Qt's).
  for (const int sig : {SIGPIPE, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, SIG_DFL);
#ifndef ACTUATE_ASAN
  if (memoryLimit > 0) {
    rlimit limit{memoryLimit, memoryLimit};
    ::setrlimit(RLIMIT_AS, &limit);
  }
#else
  (void)memoryLimit;
#endif
  int code = 0;
  try {
    const ChildProgress progress = [fd](double f) {
      std::string payload;
      appendValue(payload, f);
      writeFrame(fd, kProgress, payload);
    };
    const ChildSend send = [fd](const std::string& piece) {
      // The parent stopped reading (it was cancelled, or its receiver threw): stop here.
      if (!writeFrame(fd, kData, piece)) throw std::runtime_error("the reading process went away");
    };
    const std::string result = body(progress, send);
    if (!writeFrame(fd, kResult, result)) code = 3;
  } catch (const FileError& e) {
    writeFrame(fd, kError, e.problem());
  } catch (const std::bad_alloc&) {
    writeFrame(fd, kError, "\x01");  // told apart from a parser's message below
  } catch (const std::exception& e) {
    writeFrame(fd, kError, e.what());
  } catch (...) {
    writeFrame(fd, kError, "an unknown exception");
  }
  ::close(fd);
  // _exit: no atexit handlers or static destructors of the parent's state, no stdio flush.
  ::_exit(code);
}

std::uint64_t defaultMemoryLimit() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || pageSize <= 0) return 8ull << 30;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(pageSize) / 2;
}

std::string signalName(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV, a memory fault";
    case SIGABRT: return "SIGABRT, an assertion";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE, an arithmetic fault";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL";
    default: return "signal " + std::to_string(sig);
  }
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", s);
  return text;
}

}  // namespace

void appendBytes(std::string& out, const void* data, std::size_t size) {
  if (size > 0) out.append(static_cast<const char*>(data), size);
}

void ByteReader::truncated() const {
  throw FileError(file_, 0, "", "internal error: the reader's result is truncated");
}

void ByteReader::read(void* data, std::size_t size) {
  if (size == 0) return;  // data may be an empty vector's null pointer
  if (size > remaining()) truncated();
  std::memcpy(data, bytes_.data() + pos_, size);
  pos_ += size;
}

namespace {

// One fork; nullopt when the child was presumed stuck (stuckAfter > 0) and killed.
std::optional<std::string> runIsolatedOnce(const std::string& file, const std::string& library,
                                           const ChildBody& body, const StreamReceiver* receiver,
                                           const IsolationOptions& options, double stuckAfter);

#ifdef ACTUATE_ASAN
// GCC 12's AddressSanitizer allocator has no fork handlers: a child forked while another thread
// holds one of its locks (the GUI thread allocates all the time) spins on that lock forever. It
// happened in about 1 fork in 70 with two threads allocating (tests/io/test_isolated_read.cpp),
// and hung a window test's session load in CI. glibc's malloc locks itself around fork, so other
// builds do not retry.
constexpr int kAttempts = 3;

// How long a first attempt may go without a word from the child before it is presumed stuck.
double stuckSeconds(const std::string& file, const IsolationOptions& options) {
  if (options.stuckSeconds > 0) return options.stuckSeconds;
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(file, ec);
  return 20.0 + (ec ? 0.0 : static_cast<double>(bytes) / (1 << 20));
}
#else
constexpr int kAttempts = 1;
double stuckSeconds(const std::string&, const IsolationOptions&) { return 0; }
#endif

}  // namespace

namespace {

// Forks until a child was not presumed stuck (sanitizer builds: kAttempts), telling the receiver
// before each new child sends from the start.
std::string runWithRetries(const std::string& file, const std::string& library, const ChildBody& body,
                           const StreamReceiver* receiver, const IsolationOptions& options) {
  for (int attempt = 1;; ++attempt) {
    const double stuckAfter = attempt < kAttempts ? stuckSeconds(file, options) : 0;
    if (attempt > 1 && receiver && receiver->restart) receiver->restart();
    if (std::optional<std::string> result =
            runIsolatedOnce(file, library, body, receiver, options, stuckAfter))
      return std::move(*result);
  }
}

}  // namespace

std::string runIsolated(const std::string& file, const std::string& library,
                        const std::function<std::string(const ChildProgress&)>& parse,
                        const IsolationOptions& options) {
  return runWithRetries(
      file, library, [&](const ChildProgress& progress, const ChildSend&) { return parse(progress); },
      nullptr, options);
}

void runIsolatedStreaming(const std::string& file, const std::string& library,
                          const std::function<void(const ChildProgress&, const ChildSend&)>& produce,
                          const StreamReceiver& receiver, const IsolationOptions& options) {
  runWithRetries(
      file, library,
      [&](const ChildProgress& progress, const ChildSend& send) {
        produce(progress, send);
        return std::string();
      },
      &receiver, options);
}

namespace {

// Where the child cannot be started: the same work in this process.
std::string runHere(const ChildBody& body, const StreamReceiver* receiver) {
  return body([](double) {}, [receiver](const std::string& piece) {
    if (receiver && receiver->piece) receiver->piece(piece.data(), piece.size());
  });
}

std::optional<std::string> runIsolatedOnce(const std::string& file, const std::string& library,
                                           const ChildBody& body, const StreamReceiver* receiver,
                                           const IsolationOptions& options, double stuckAfter) {
  int fds[2];
  if (::pipe(fds) != 0) return runHere(body, receiver);
  const std::uint64_t memoryLimit =
      options.memoryLimitBytes > 0 ? options.memoryLimitBytes : defaultMemoryLimit();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return runHere(body, receiver);
  }
  if (pid == 0) {
    ::close(fds[0]);
    childMain(fds[1], body, memoryLimit);
  }
  ::close(fds[1]);
  const int fd = fds[0];

  // Reads frames until the child closes the pipe; kills it on cancel or timeout.
  std::string buffer, result, error;
  bool haveResult = false, haveError = false, cancelled = false, timedOut = false;
  double lastFraction = 0;
  const auto started = std::chrono::steady_clock::now();
  const auto deadline = started + std::chrono::duration<double>(options.timeoutSeconds);
  // Stuck: silent for stuckAfter, from the fork or from the child's last word. A child can hang
  // after it has spoken: the allocator lock it waits on may be one its first allocations missed.
  auto lastHeard = started;
  bool stuck = false;
  char chunk[1 << 16];
  const auto readFrames = [&]() {
    for (;;) {
      pollfd p{fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, 100);
      if (ready < 0 && errno != EINTR) break;
      if (ready > 0) {
        const ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;  // EOF: the child is done (or dead)
        lastHeard = std::chrono::steady_clock::now();
        buffer.append(chunk, static_cast<std::size_t>(n));
        // Complete frames.
        std::size_t pos = 0;
        while (buffer.size() - pos >= 9) {
          std::uint64_t size;
          std::memcpy(&size, buffer.data() + pos + 1, sizeof size);
          if (buffer.size() - pos - 9 < size) {
            // A large result (a mesh's vertices) arrives in 64 KB reads: room for it all at once.
            if (size < (std::uint64_t{1} << 36) && buffer.capacity() < pos + 9 + size)
              buffer.reserve(pos + 9 + size);
            break;
          }
          const char tag = buffer[pos];
          const char* payload = buffer.data() + pos + 9;
          pos += 9 + size;
          if (tag == kData) {
            if (receiver && receiver->piece) receiver->piece(payload, size);
          } else if (tag == kProgress && size == sizeof(double)) {
            double f;
            std::memcpy(&f, payload, sizeof f);
            lastFraction = f;
            if (options.progress && !options.progress(f)) cancelled = true;
          } else if (tag == kResult) {
            result.assign(payload, size);
            haveResult = true;
          } else if (tag == kError) {
            error.assign(payload, size);
            haveError = true;
          }
        }
        buffer.erase(0, pos);
      }
      if (!cancelled && options.progress && ready == 0 && !options.progress(lastFraction)) cancelled = true;
      const auto now = std::chrono::steady_clock::now();
      if (now > deadline) timedOut = true;
      if (stuckAfter > 0 && now - lastHeard > std::chrono::duration<double>(stuckAfter)) stuck = true;
      if (cancelled || timedOut || stuck) {
        ::kill(pid, SIGKILL);
        break;
      }
    }
  };
  try {
    readFrames();
  } catch (...) {
    // The receiver threw (a message that does not decode, the user's cancel): no child is left
    // behind.
    ::kill(pid, SIGKILL);
    ::close(fd);
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    throw;
  }
  ::close(fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (cancelled) throw Error("cancelled");
  if (stuck && !timedOut) return std::nullopt;  // fork it again
  if (timedOut)
    throw FileError(file, 0, "",
                    library + " did not finish reading the file within " +
                        seconds(options.timeoutSeconds) + " s");
  if (haveResult && WIFEXITED(status) && WEXITSTATUS(status) == 0) return result;
  if (haveError) {
    if (error == "\x01")
      throw FileError(file, 0, "",
                      library + " ran out of memory reading the file (limit " +
                          std::to_string(memoryLimit >> 20) + " MiB): it is corrupt or too large");
    throw FileError(file, 0, "", error);
  }
  if (WIFSIGNALED(status))
    throw FileError(file, 0, "",
                    library + " crashed reading the file (" + signalName(WTERMSIG(status)) +
                        "): the file is corrupt or not in a form it supports");
  throw FileError(file, 0, "",
                  library + " stopped reading the file without a result (exit status " +
                      std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
}

}  // namespace

}  // namespace actuate::detail
