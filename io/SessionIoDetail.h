#pragma once
// Helpers shared by the session reader and writer and the audio file code. Internal to io/: not
// part of the library's interface.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace actuate::detail {

// Writes `target` through a temporary file in the same folder that is renamed over the target
// only once it is complete and synced, so that a crash never leaves a half-written file under the
// target's name. `writeTo` writes the whole file to the path it is given. On failure the temporary
// file is removed and the exception passed on.
void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path&)>& writeTo);

// Buffered output to a new file. Numbers are written in the shortest form that reads back to the
// same value (std::to_chars), so text files round-trip exactly. Every failure throws FileError.
class OutputFile {
 public:
  explicit OutputFile(const std::filesystem::path& file);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view text);
  void write(char c) {
    buffer_.push_back(c);
    if (buffer_.size() >= kFlushSize) flush();
  }
  // Throws when the value is not finite: the session format has no NaN or infinity.
  void writeNumber(double value);
  void writeNumber(float value);
  void writeInteger(long long value);
  // Flushes, syncs to disk and closes; the destructor closes without these checks.
  void close();

 private:
  static constexpr std::size_t kFlushSize = 1 << 20;
  void flush();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
};

// Shortest text that reads back to the same double.
std::string shortestNumber(double value);
// A number for messages: up to 6 significant digits ("0.7", not "0.7000000000000001").
std::string messageNumber(double value);

// Path of `relative` inside `folder`, absolute and normalised: how every error names a file.
std::string displayPath(const std::filesystem::path& folder, const std::filesystem::path& relative);
std::string displayPath(const std::filesystem::path& file);

// Why a path from a manifest may not be used (empty when it may): it must be relative and stay
// inside the session folder after normalisation.
std::string sessionPathProblem(const std::string& path);

}  // namespace actuate::detail
