#pragma once
// A fast reader for the session format's CSV files: UTF-8, LF or CRLF line endings, one header
// row, comma separators, no quoting. The file is read in large blocks and rows are handed out as
// views into the block, so reading allocates nothing per row or per field. Every problem throws
// FileError naming the file, the line (the header is line 1) and the column.
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace actuate {

class CsvReader {
 public:
  // Opens the file and reads the header row. Throws FileError when the file is missing or
  // unreadable, when it has no header row, or when a column name is empty. `displayName` is how
  // errors name the file (default: its absolute path).
  explicit CsvReader(const std::filesystem::path& file, std::string displayName = {});
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  const std::string& fileName() const { return name_; }
  const std::vector<std::string>& columns() const { return columns_; }
  // Index of the column with this name, or -1.
  int column(std::string_view name) const;

  // Moves to the next data row; false at the end of the file. Empty lines are skipped. Throws
  // FileError when the row has more or fewer fields than the header.
  bool next();
  // Line number of the current row (1-based, the header is line 1).
  long line() const { return line_; }
  std::string_view field(int column) const { return fields_[static_cast<std::size_t>(column)]; }

  // The field as a number. Accepts what strtod accepts in decimal (leading '+' and surrounding
  // blanks included, "1e-3" too); empty fields, garbage, NaN, infinities and out-of-range values
  // throw FileError naming the line and the column.
  double number(int column) const;
  float floatNumber(int column) const;
  // An integer; an integral decimal such as "3.0" is accepted too.
  long long integer(int column) const;

  // Number of data rows, estimated from the file size and the rows of the first block, for
  // reserving memory. Not exact: rows vary in length.
  std::size_t estimatedRowCount() const { return estimatedRows_; }

  // Throws FileError at the current line, naming the column (none when column < 0).
  [[noreturn]] void fail(int column, const std::string& problem) const;
  // Throws FileError at the header line.
  [[noreturn]] void failHeader(const std::string& column, const std::string& problem) const;

 private:
  // Finds the next line in the buffer, refilling it as needed; false at the end of the file.
  bool readLine(std::string_view& line);
  bool refill();
  void split(std::string_view line);

  std::string name_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;  // unread bytes of the buffer
  bool eof_ = false;
  long line_ = 0;
  std::vector<std::string> columns_;
  std::vector<std::string_view> fields_;
  std::size_t estimatedRows_ = 0;
};

}  // namespace actuate
