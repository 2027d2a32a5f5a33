#pragma once
// Runs a third-party parser (assimp, PCL) on a user's file in a child process. Internal to io/.
//
// Why: fuzzing showed that assimp 5.2 and PCL 1.13, as Debian ships them, crash (SIGSEGV, an
// ai_assert abort) on malformed files that pass every cheap check we can make first. No check
// short of a parser of our own for each format catches them all. In a child process such a
// crash is one refused file (FileError naming it), not a lost session; a child can also be given
// a memory limit, a deadline, and be stopped when the user cancels, none of which a call into the
// library in-process allows.
//
// The child is fork()ed, runs `parse` (which serialises its result to bytes), writes the bytes
// into a pipe and _exit()s. fork() copies only the calling thread; the child touches only the
// parser, malloc (fork-safe in glibc) and the pipe, and the deadline covers the rare lock that
// another thread held at fork time (sanitizer builds, whose allocator is not fork-safe, also
// fork again a child that stays silent: IsolationOptions::stuckSeconds).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace actuate::detail {

struct IsolationOptions {
  // The child is killed after this long (the file is then refused as too slow to read).
  double timeoutSeconds = 600;
  // Address-space limit of the child; 0 picks half of the machine's memory. Not applied in
  // AddressSanitizer builds, whose shadow memory needs terabytes of address space.
  std::uint64_t memoryLimitBytes = 0;
  // AddressSanitizer builds only (their allocator is not fork-safe): a child that says nothing
  // for this long is presumed stuck on a lock copied locked, killed and forked again (twice at
  // most; the last try waits the full timeout). 0 picks 20 s plus 1 s per MiB of the file.
  double stuckSeconds = 0;  // silence, from the fork or the child's last progress
  // Fraction 0..1 as the parser reports it, and again every 100 ms while it reports nothing (so
  // that a cancel is seen); returning false stops the child and throws Error("cancelled").
  std::function<bool(double)> progress;
};

// What `parse` may call in the child to report progress (a fraction 0..1).
using ChildProgress = std::function<void(double)>;

// Runs `parse` in a child and returns the bytes it returned. An actuate::Error that `parse`
// throws comes back as a FileError naming `file` with the same problem text. A child that
// crashes, runs out of memory or time, or exits without a result throws FileError naming `file`
// and `library`, saying what happened. fork() failing falls back to running `parse` here.
std::string runIsolated(const std::string& file, const std::string& library,
                        const std::function<std::string(const ChildProgress&)>& parse,
                        const IsolationOptions& options = {});

// Streaming: what the child calls to send a piece of its result as it goes (io/RosBag.cpp sends
// a bag's messages in blocks), so that neither process holds the whole result at once.
using ChildSend = std::function<void(const std::string& piece)>;

struct StreamReceiver {
  // Each piece, in the order the child sent it, as it arrives. It may throw: the child is then
  // killed and the exception goes on to runIsolatedStreaming's caller.
  std::function<void(const char* data, std::size_t size)> piece;
  // Sanitizer builds fork a silent child again (IsolationOptions::stuckSeconds), and the new
  // child sends its result from the start: called before it does, so that the receiver can skip
  // what it already has.
  std::function<void()> restart;
};

// runIsolated for a streamed result: `produce` sends its result through `send`; each piece
// reaches `receiver.piece` in this process while the child goes on. Errors as runIsolated's.
void runIsolatedStreaming(const std::string& file, const std::string& library,
                          const std::function<void(const ChildProgress&, const ChildSend&)>& produce,
                          const StreamReceiver& receiver, const IsolationOptions& options = {});

// Byte (de)serialisation helpers for the results.
void appendBytes(std::string& out, const void* data, std::size_t size);
template <typename T>
void appendValue(std::string& out, const T& value) {
  appendBytes(out, &value, sizeof value);
}
// A vector as its element count and its bytes (trivially copyable elements: Eigen vectors, ints).
template <typename T>
void appendVector(std::string& out, const std::vector<T>& v) {
  appendValue(out, static_cast<std::uint64_t>(v.size()));
  appendBytes(out, v.data(), v.size() * sizeof(T));
}
class ByteReader {
 public:
  ByteReader(const std::string& bytes, std::string file) : bytes_(bytes), file_(std::move(file)) {}
  void read(void* data, std::size_t size);
  template <typename T>
  T value() {
    T v;
    read(&v, sizeof v);
    return v;
  }
  // What appendVector wrote; the count is checked against the bytes left before allocating.
  template <typename T>
  std::vector<T> vector() {
    const auto n = value<std::uint64_t>();
    if (n > remaining() / sizeof(T)) truncated();
    std::vector<T> v(n);
    read(v.data(), n * sizeof(T));
    return v;
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  const std::string& bytes_;
  [[noreturn]] void truncated() const;
  std::string file_;
  std::size_t pos_ = 0;
};

}  // namespace actuate::detail
