#include "SessionIoDetail.h"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>

#include "model/Error.h"

namespace actuate::detail {

namespace fs = std::filesystem;

void writeFileAtomically(const fs::path& target,
                         const std::function<void(const fs::path&)>& writeTo) {
  // A hidden name in the same folder: rename() is atomic only within one file system.
  fs::path temp = target;
  temp.replace_filename("." + target.filename().string() + ".tmp");
  try {
    writeTo(temp);
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) throw FileError(displayPath(target), 0, "", "cannot replace the file: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

OutputFile::OutputFile(const fs::path& file) : path_(displayPath(file)) {
  file_ = std::fopen(file.c_str(), "wb");
  if (!file_) throw FileError(path_, 0, "", std::string("cannot create: ") + std::strerror(errno));
  buffer_.reserve(kFlushSize + 256);
}

OutputFile::~OutputFile() {
  if (file_) std::fclose(file_);
}

void OutputFile::write(std::string_view text) {
  buffer_.append(text);
  if (buffer_.size() >= kFlushSize) flush();
}

void OutputFile::writeNumber(double value) {
  if (!std::isfinite(value)) throw FileError(path_, 0, "", "cannot write a non-finite number");
  std::array<char, 32> text;
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  write(std::string_view(text.data(), static_cast<std::size_t>(result.ptr - text.data())));
}

void OutputFile::writeNumber(float value) {
  if (!std::isfinite(value)) throw FileError(path_, 0, "", "cannot write a non-finite number");
  std::array<char, 32> text;
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  write(std::string_view(text.data(), static_cast<std::size_t>(result.ptr - text.data())));
}

void OutputFile::writeInteger(long long value) {
  std::array<char, 24> text;
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  write(std::string_view(text.data(), static_cast<std::size_t>(result.ptr - text.data())));
}

void OutputFile::flush() {
  if (buffer_.empty()) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    throw FileError(path_, 0, "", std::string("write failed: ") + std::strerror(errno));
  buffer_.clear();
}

void OutputFile::close() {
  flush();
  // fsync before the rename: otherwise a power loss can leave the new name on an empty file.
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0) {
    const int err = errno;
    throw FileError(path_, 0, "", std::string("write failed: ") + std::strerror(err));
  }
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw FileError(path_, 0, "", std::string("write failed: ") + std::strerror(errno));
}

std::string shortestNumber(double value) {
  std::array<char, 32> text;
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

std::string messageNumber(double value) {
  std::array<char, 32> text;
  std::snprintf(text.data(), text.size(), "%.6g", value);
  return text.data();
}

std::string displayPath(const fs::path& folder, const fs::path& relative) {
  return displayPath(folder / relative);
}

std::string displayPath(const fs::path& file) {
  std::error_code ec;
  const fs::path full = fs::absolute(file, ec);
  return (ec ? file : full).lexically_normal().string();
}

std::string sessionPathProblem(const std::string& text) {
  if (text.empty()) return "empty path";
  const fs::path path(text);
  if (path.has_root_path())
    return "'" + text + "' is an absolute path; paths must be relative to the session folder";
  const fs::path normal = path.lexically_normal();
  if (!normal.empty() && *normal.begin() == "..") return "'" + text + "' leaves the session folder";
  if (normal.empty() || normal == ".")
    return "'" + text + "' names the session folder itself, not a file";
  return {};
}

}  // namespace actuate::detail
