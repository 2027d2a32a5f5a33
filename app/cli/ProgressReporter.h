#pragma once
// Progress on stderr for long CLI work: "stage: 42%", rewritten in place on a terminal and one
// line per 10% otherwise (so logs stay short).
#include <cstdio>
#include <string>
#include <unistd.h>

namespace actuate {

class ProgressReporter {
 public:
  explicit ProgressReporter(std::string stage, bool quiet = false)
      : stage_(std::move(stage)), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {}
  // Returns true: the CLI never cancels (Ctrl-C ends the process).
  bool operator()(double fraction) {
    if (quiet_) return true;
    const int pct = static_cast<int>(fraction * 100 + 0.5);
    const int step = tty_ ? 1 : 10;
    if (pct / step != last_ / step || pct == 100) {
      if (pct == last_) return true;
      last_ = pct;
      std::fprintf(stderr, tty_ ? "\r%s: %3d%%%s" : "%s: %d%%%s\n", stage_.c_str(), pct,
                   (tty_ && pct == 100) ? "\n" : "");
      std::fflush(stderr);
    }
    return true;
  }

 private:
  std::string stage_;
  bool quiet_;
  bool tty_;
  int last_ = -1;
};

}  // namespace actuate
