#include "CsvReader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>

#include "SessionIoDetail.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kBlockSize = std::size_t{4} << 20;
constexpr std::size_t kMaxLineBytes = std::size_t{16} << 20;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A field quoted for a message, cut short when long (a whole garbled line must not end up in it).
std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 40;
  if (s.size() <= kMax) return "'" + std::string(s) + "'";
  return "'" + std::string(s.substr(0, kMax)) + "...'";
}

// from_chars rejects the leading '+' that strtod (and so most CSV writers' readers) accept.
std::string_view skipPlus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' &&
      (std::isdigit(static_cast<unsigned char>(s[1])) || s[1] == '.'))
    s.remove_prefix(1);
  return s;
}

}  // namespace

CsvReader::CsvReader(const fs::path& file, std::string displayName)
    : name_(displayName.empty() ? detail::displayPath(file) : std::move(displayName)) {
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (!fs::exists(status)) throw FileError(name_, 0, "", "file not found");
  if (fs::is_directory(status)) throw FileError(name_, 0, "", "is a folder, not a file");
  file_ = std::fopen(file.c_str(), "rb");
  if (!file_) throw FileError(name_, 0, "", std::string("cannot open: ") + std::strerror(errno));
  const std::uintmax_t size = fs::file_size(file, ec);
  const std::size_t fileSize = ec ? kBlockSize : static_cast<std::size_t>(size);
  buffer_.resize(std::clamp<std::size_t>(fileSize + 1, 4096, kBlockSize));

  std::string_view header;
  if (!readLine(header)) failHeader("", "empty file: no header row");
  const std::size_t headerBytes = header.size() + 1;
  // Editors on Windows put a byte-order mark before UTF-8 text.
  if (header.substr(0, 3) == "\xEF\xBB\xBF") header.remove_prefix(3);
  if (trim(header).empty()) failHeader("", "empty header row");
  split(header);
  columns_.reserve(fields_.size());
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    if (fields_[i].empty())
      failHeader("", "column " + std::to_string(i + 1) + " has an empty name" +
                         (i + 1 == fields_.size() ? " (a trailing comma?)" : ""));
    columns_.emplace_back(fields_[i]);
  }

  // Row count estimate from the lines in what the first block holds after the header.
  const std::size_t sampleBytes = end_ - begin_;
  const std::size_t lines =
      static_cast<std::size_t>(std::count(buffer_.data() + begin_, buffer_.data() + end_, '\n'));
  const std::size_t dataBytes = fileSize > headerBytes ? fileSize - headerBytes : 0;
  if (sampleBytes == 0 || dataBytes == 0)
    estimatedRows_ = 0;
  else if (lines == 0)
    estimatedRows_ = 1;
  else
    estimatedRows_ = static_cast<std::size_t>(static_cast<double>(dataBytes) * lines /
                                              static_cast<double>(sampleBytes)) +
                     1;
}

CsvReader::~CsvReader() {
  if (file_) std::fclose(file_);
}

int CsvReader::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return static_cast<int>(i);
  return -1;
}

bool CsvReader::refill() {
  if (eof_) return false;
  // Keep the partial line at the front; grow only when one line fills the whole buffer.
  const std::size_t kept = end_ - begin_;
  if (begin_ > 0 && kept > 0) std::memmove(buffer_.data(), buffer_.data() + begin_, kept);
  begin_ = 0;
  end_ = kept;
  if (end_ == buffer_.size()) {
    // A session row is a few hundred bytes; a line this long is a broken or hostile file, and
    // growing the buffer for it would take the machine's memory.
    if (buffer_.size() >= kMaxLineBytes)
      throw FileError(name_, line_ + 1, "",
                      "the line is longer than " + std::to_string(kMaxLineBytes >> 20) +
                          " MiB: not a session CSV");
    buffer_.resize(buffer_.size() * 2);
  }
  const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
  if (got == 0) {
    if (std::ferror(file_)) throw FileError(name_, line_ + 1, "", "read error");
    eof_ = true;
    return false;
  }
  end_ += got;
  return true;
}

bool CsvReader::readLine(std::string_view& line) {
  std::size_t searched = begin_;  // bytes before this hold no newline
  for (;;) {
    const char* start = buffer_.data() + searched;
    const void* nl = std::memchr(start, '\n', end_ - searched);
    if (nl) {
      const std::size_t pos =
          static_cast<std::size_t>(static_cast<const char*>(nl) - buffer_.data());
      line = std::string_view(buffer_.data() + begin_, pos - begin_);
      begin_ = pos + 1;
      break;
    }
    const std::size_t offset = searched - begin_;
    if (!refill()) {
      if (begin_ == end_) return false;
      line = std::string_view(buffer_.data() + begin_, end_ - begin_);  // no final newline
      begin_ = end_;
      break;
    }
    searched = begin_ + offset;
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  ++line_;
  return true;
}

void CsvReader::split(std::string_view line) {
  fields_.clear();
  for (;;) {
    const std::size_t comma = line.find(',');
    fields_.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
}

bool CsvReader::next() {
  std::string_view text;
  do {
    if (!readLine(text)) return false;
  } while (text.empty());
  split(text);
  if (fields_.size() != columns_.size())
    fail(-1, std::string(fields_.size() < columns_.size() ? "too few" : "too many") +
                 " fields: " + std::to_string(fields_.size()) + ", but the header has " +
                 std::to_string(columns_.size()) + " columns");
  return true;
}

double CsvReader::number(int column) const {
  const std::string_view text = field(column);
  if (text.empty()) fail(column, "empty value");
  const std::string_view digits = skipPlus(text);
  double value = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range) fail(column, quoted(text) + " is out of range");
  if (ec != std::errc() || ptr != digits.data() + digits.size())
    fail(column, quoted(text) + " is not a number");
  // from_chars reads "nan" and "inf"; the format forbids them.
  if (!std::isfinite(value)) fail(column, quoted(text) + " is not a finite number");
  return value;
}

float CsvReader::floatNumber(int column) const {
  const std::string_view text = field(column);
  if (text.empty()) fail(column, "empty value");
  const std::string_view digits = skipPlus(text);
  float value = 0;
  // Parsed as float directly: going through double could round twice.
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range) fail(column, quoted(text) + " is out of range");
  if (ec != std::errc() || ptr != digits.data() + digits.size())
    fail(column, quoted(text) + " is not a number");
  if (!std::isfinite(value)) fail(column, quoted(text) + " is not a finite number");
  return value;
}

long long CsvReader::integer(int column) const {
  const std::string_view text = field(column);
  const std::string_view digits = skipPlus(text);
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc() && ptr == digits.data() + digits.size()) return value;
  // Some recorders write every number as a decimal ("3.0"); that is still an integer.
  const double d = number(column);
  if (d != std::floor(d) || std::fabs(d) > 9.0e15)
    fail(column, quoted(text) + " is not an integer");
  return static_cast<long long>(d);
}

void CsvReader::fail(int column, const std::string& problem) const {
  throw FileError(name_, line_, column >= 0 ? columns_[static_cast<std::size_t>(column)] : "",
                  problem);
}

void CsvReader::failHeader(const std::string& column, const std::string& problem) const {
  throw FileError(name_, 1, column, problem);
}

}  // namespace actuate
