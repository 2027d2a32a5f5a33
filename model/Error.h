#pragma once
// Errors that name where the problem is: the file, the line (1-based, 0 when not known)
// and the field (a CSV column or a JSON key path such as "tactile.arrays[2].rows").
#include <stdexcept>
#include <string>

namespace actuate {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FileError : public Error {
 public:
  FileError(std::string file, long line, std::string field, std::string problem)
      : Error(compose(file, line, field, problem)),
        file_(std::move(file)),
        line_(line),
        field_(std::move(field)),
        problem_(std::move(problem)) {}

  const std::string& file() const { return file_; }
  long line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  static std::string compose(const std::string& file, long line, const std::string& field,
                             const std::string& problem) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!field.empty()) s += ": " + field;
    return s + ": " + problem;
  }
  std::string file_;
  long line_;
  std::string field_;
  std::string problem_;
};

}  // namespace actuate
