// snapshot_check: runs a command that renders an image, then compares the image with its
// committed baseline (docs/testing.md).
//
//   snapshot_check --name NAME --baseline BASELINE.png --output OUTPUT.png --threshold MEAN_SSIM
//                  [--tile-threshold MIN_TILE_SSIM] [--mask X,Y,W,H]... [--expect-mismatch]
//                  -- COMMAND ARGS...
//
// --mask leaves a rectangle out of the comparison (both images are painted black there first):
// for a region whose content varies by design between runs of the same scene, such as an
// elapsed time in a status bar. Keep masks small: what is masked is not tested.
//
// Exit status: 0 when the output matches the baseline (with --expect-mismatch: when it does not);
// 1 when the command fails, the baseline is missing, or the images differ; 2 for bad usage.
// Beside the output it leaves NAME.diff.png on a mismatch and NAME.failed (one word: why) when
// the output is there to be accepted; update-baselines.sh reads the latter.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "ImageCompare.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using actuate::snapshot::ImageComparison;
using actuate::snapshot::ImageFileError;
using actuate::snapshot::SsimThresholds;

constexpr int kPass = 0;
constexpr int kFail = 1;
constexpr int kUsage = 2;

const char* const kUsageText =
    "usage: snapshot_check --name NAME --baseline BASELINE.png --output OUTPUT.png\n"
    "                      --threshold MEAN_SSIM [--tile-threshold MIN_TILE_SSIM (0.90)]\n"
    "                      [--mask X,Y,W,H]... [--expect-mismatch] -- COMMAND ARGS...\n"
    "Runs COMMAND, which must write OUTPUT.png, and compares it with BASELINE.png by SSIM.\n";

struct Options {
  std::string name;
  fs::path baseline, output;
  SsimThresholds thresholds;
  bool haveThreshold = false;
  bool expectMismatch = false;
  std::vector<cv::Rect> masks;
  std::vector<std::string> command;
};

[[noreturn]] void usageError(const std::string& problem) {
  std::fprintf(stderr, "snapshot_check: %s\n%s", problem.c_str(), kUsageText);
  std::exit(kUsage);
}

double parseSsim(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !(v > 0.0 && v <= 1.0))
    usageError(flag + ": expected an SSIM in (0, 1], got '" + text + "'");
  return v;
}

// "X,Y,W,H": non-negative integers, W and H at least 1.
cv::Rect parseRect(const std::string& flag, const std::string& text) {
  int v[4] = {0, 0, 0, 0};
  const char* p = text.c_str();
  for (int k = 0; k < 4; ++k) {
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(p, &end, 10);
    const char want = k < 3 ? ',' : '\0';
    if (end == p || *end != want || errno != 0 || n < 0 || n > 1000000)
      usageError(flag + ": expected X,Y,W,H in pixels, got '" + text + "'");
    v[k] = static_cast<int>(n);
    p = end + (k < 3 ? 1 : 0);
  }
  if (v[2] < 1 || v[3] < 1) usageError(flag + ": width and height must be at least 1, got '" + text + "'");
  return {v[0], v[1], v[2], v[3]};
}

Options parse(int argc, char** argv) {
  Options o;
  int i = 1;
  auto value = [&](const std::string& flag) -> std::string {
    if (i + 1 >= argc) usageError(flag + " needs a value");
    return argv[++i];
  };
  for (; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") {
      o.command.assign(argv + i + 1, argv + argc);
      break;
    } else if (a == "--name") {
      o.name = value(a);
    } else if (a == "--baseline") {
      o.baseline = value(a);
    } else if (a == "--output") {
      o.output = value(a);
    } else if (a == "--threshold") {
      o.thresholds.mean = parseSsim(a, value(a));
      o.haveThreshold = true;
    } else if (a == "--tile-threshold") {
      o.thresholds.tile = parseSsim(a, value(a));
    } else if (a == "--mask") {
      o.masks.push_back(parseRect(a, value(a)));
    } else if (a == "--expect-mismatch") {
      o.expectMismatch = true;
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsageText, stdout);
      std::exit(kPass);
    } else {
      usageError("unknown argument '" + a + "'");
    }
  }
  if (o.name.empty()) usageError("--name is required");
  if (o.baseline.empty()) usageError("--baseline is required");
  if (o.output.empty()) usageError("--output is required");
  if (!o.haveThreshold) usageError("--threshold is required");
  if (o.command.empty()) usageError("no command after '--'");
  return o;
}

// A path or word as a POSIX shell reads it back (quoted only where needed).
std::string shellWord(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789_-+=./:,@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string commandLine(const std::vector<std::string>& command) {
  std::string line;
  for (const auto& w : command) line += (line.empty() ? "" : " ") + shellWord(w);
  return line;
}

// Runs the command with this process's stdout and stderr; nullopt and a message when it could
// not be started or did not exit with status 0.
std::optional<std::string> run(const std::vector<std::string>& command) {
  std::vector<char*> argv;
  for (const auto& w : command) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) return "cannot run '" + command[0] + "': " + std::strerror(spawned);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return std::string("waitpid failed: ") + std::strerror(errno);
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return std::nullopt;
  if (WIFEXITED(status))
    return "the command failed with exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "the command was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "the command ended abnormally";
}

std::string figure(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.5f", v);
  return buffer;
}

// A threshold with two to four decimals: 0.9 -> "0.90", 0.975 -> "0.975".
std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f", v);
  std::string text = buffer;
  while (text.back() == '0' && text.size() > text.find('.') + 3) text.pop_back();
  return text;
}

void printFigures(const ImageComparison& c, const SsimThresholds& t) {
  const cv::Rect& w = c.worstTile;
  std::printf("  mean SSIM   %s  (threshold %s)%s\n", figure(c.meanSsim).c_str(),
              number(t.mean).c_str(), c.meanSsim < t.mean ? "  BELOW" : "");
  std::printf("  worst tile  %s  (tile threshold %s)%s  at x %d..%d, y %d..%d\n",
              figure(c.minTileSsim).c_str(), number(t.tile).c_str(),
              c.minTileSsim < t.tile ? "  BELOW" : "", w.x, w.x + w.width - 1, w.y,
              w.y + w.height - 1);
}

void printAccept(const Options& o, const char* lead) {
  std::printf("%s\n  cp %s %s\n", lead, shellWord(o.output.string()).c_str(),
              shellWord(o.baseline.string()).c_str());
}

void writeMarker(const fs::path& marker, const char* why) { std::ofstream(marker) << why << "\n"; }

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  const fs::path folder = o.output.has_parent_path() ? o.output.parent_path() : fs::path(".");
  const fs::path diff = folder / (o.name + ".diff.png");
  const fs::path marker = folder / (o.name + ".failed");
  const char* const tag = o.name.c_str();

  // Nothing from an earlier run may be mistaken for this one's.
  std::error_code ec;
  fs::create_directories(folder, ec);
  for (const auto& stale : {o.output, diff, marker}) fs::remove(stale, ec);

  std::printf("snapshot %s: %s\n", tag, commandLine(o.command).c_str());
  for (const cv::Rect& m : o.masks)
    std::printf("  masked (not compared): x %d..%d, y %d..%d\n", m.x, m.x + m.width - 1, m.y,
                m.y + m.height - 1);
  if (const auto failure = run(o.command)) {
    std::printf("snapshot %s: FAILED: %s\n  command: %s\n", tag, failure->c_str(),
                commandLine(o.command).c_str());
    return kFail;
  }
  if (!fs::exists(o.output)) {
    std::printf("snapshot %s: FAILED: the command succeeded but did not write %s\n", tag,
                o.output.string().c_str());
    return kFail;
  }

  if (!fs::exists(o.baseline)) {
    if (o.expectMismatch) {
      std::printf(
          "snapshot %s: FAILED: no baseline at %s to differ from\n"
          "  (it is the baseline of another snapshot test; make that one first)\n"
          "  output: %s\n",
          tag, o.baseline.string().c_str(), o.output.string().c_str());
      return kFail;
    }
    writeMarker(marker, "missing-baseline");
    std::printf("snapshot %s: FAILED: no baseline at %s\n  output: %s\n", tag,
                o.baseline.string().c_str(), o.output.string().c_str());
    printAccept(o, "Look at the output; if it is right, accept it as the baseline with:");
    return kFail;
  }

  ImageComparison c;
  try {
    if (o.masks.empty()) {
      c = actuate::snapshot::compareImageFiles(o.baseline, o.output);
    } else {
      cv::Mat baseline = actuate::snapshot::readImage(o.baseline);
      cv::Mat output = actuate::snapshot::readImage(o.output);
      for (cv::Mat* image : {&baseline, &output})
        for (const cv::Rect& m : o.masks) (*image)(m & cv::Rect(0, 0, image->cols, image->rows)).setTo(0);
      c = actuate::snapshot::compareImages(baseline, output);
    }
  } catch (const ImageFileError& e) {
    std::printf("snapshot %s: FAILED: %s\n", tag, e.what());
    return kFail;
  }

  if (c.passes(o.thresholds)) {
    if (o.expectMismatch) {
      std::printf(
          "snapshot %s: FAILED: the output was expected to differ from %s, but it matches\n", tag,
          o.baseline.string().c_str());
      printFigures(c, o.thresholds);
      std::printf("  output: %s\n", o.output.string().c_str());
      return kFail;
    }
    std::printf("snapshot %s: pass\n", tag);
    printFigures(c, o.thresholds);
    return kPass;
  }

  // A mismatch.
  std::string diffNote;
  if (c.comparable) {
    cv::Mat picture = c.difference;
    if (c.minTileSsim < o.thresholds.tile) actuate::snapshot::outlineTile(picture, c.worstTile);
    try {
      actuate::snapshot::writeImage(diff, picture);
      char gain[16];
      std::snprintf(gain, sizeof gain, "%g", actuate::snapshot::CompareOptions{}.differenceGain);
      diffNote = "  difference: " + diff.string() + "  (|output - baseline| x" + gain +
                 (c.minTileSsim < o.thresholds.tile ? ", worst tile framed in magenta)" : ")");
    } catch (const ImageFileError& e) {
      diffNote = std::string("  difference: not written: ") + e.what();
    }
  }
  if (o.expectMismatch) {
    std::printf("snapshot %s: pass: the output differs from %s, as expected\n", tag,
                o.baseline.string().c_str());
    if (c.comparable)
      printFigures(c, o.thresholds);
    else
      std::printf("  %s\n", c.problem.c_str());
    if (!diffNote.empty()) std::printf("%s\n", diffNote.c_str());
    return kPass;
  }
  writeMarker(marker, "mismatch");
  if (c.comparable) {
    std::printf("snapshot %s: MISMATCH: the output differs from the baseline\n", tag);
    printFigures(c, o.thresholds);
  } else {
    std::printf("snapshot %s: MISMATCH: %s\n", tag, c.problem.c_str());
  }
  std::printf("  baseline:   %s\n  output:     %s\n", o.baseline.string().c_str(),
              o.output.string().c_str());
  if (!diffNote.empty()) std::printf("%s\n", diffNote.c_str());
  printAccept(o, c.comparable
                     ? "If the change is intended, look at the output and the difference, "
                       "then accept it with:"
                     : "If the change is intended, look at the output, then accept it with:");
  return kFail;
}
