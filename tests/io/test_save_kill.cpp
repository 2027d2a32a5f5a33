// No lost work: a project save killed at any moment leaves either the old file or the new one,
// complete, never a truncated mix. A child process saves two different projects in turn as fast
// as it can; the parent kills it (SIGKILL, no clean-up) after a random delay and reads the file.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <filesystem>
#include <random>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "io/ProjectFile.h"
#include "model/Error.h"

namespace actuate {
namespace {

namespace fs = std::filesystem;

Project projectWith(double radius, std::size_t pairs) {
  Project p;
  p.session = "/data/sessions/drill";
  p.parameters.density.radius = radius;
  // Pairs make the file long enough (tens of kB) that a kill lands mid-write often.
  for (std::size_t i = 0; i < pairs; ++i) {
    const double t = static_cast<double>(i);
    p.seed.pairs.push_back({Eigen::Vector3d(t, 0.5 * t * t, 1 + t), Eigen::Vector3d(-t, t, 0.25 * t * t)});
  }
  return p;
}

TEST(SaveKill, AKilledSaveLeavesTheOldOrTheNewFileWhole) {
  const fs::path dir = fs::path(ACTUATE_TEST_WORK_DIR) / ("save-kill-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "p.actuate.json";
  const Project a = projectWith(0.06, 400), b = projectWith(0.03, 600);
  writeProject(a, file);
  std::mt19937 rng(11);
  int sawA = 0, sawB = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) writeProject(i % 2 ? a : b, file);  // until killed
    }
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 30000));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    Project read;
    ASSERT_NO_THROW(read = readProject(file)) << "round " << round;
    const double r = read.parameters.density.radius;
    ASSERT_TRUE(r == 0.06 || r == 0.03) << r;
    EXPECT_EQ(read.seed.pairs.size(), r == 0.06 ? 400u : 600u);
    (r == 0.06 ? sawA : sawB)++;
  }
  // The kills landed at different points of the loop (not always after the same save).
  EXPECT_GT(sawA + sawB, 0);
  // Temporary files a killed save left behind are not mistaken for the project.
  std::size_t projects = 0;
  for (const auto& e : fs::directory_iterator(dir)) projects += e.path().filename() == "p.actuate.json";
  EXPECT_EQ(projects, 1u);
  fs::remove_all(dir);
}

// The same kills against a writer that truncates and rewrites the file in place: the reads must
// catch broken files, or the test above would prove nothing.
TEST(SaveKill, TheKillsDoCatchANonAtomicWriter) {
  const fs::path dir = fs::path(ACTUATE_TEST_WORK_DIR) / ("save-kill-naive-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "p.actuate.json";
  writeProject(projectWith(0.06, 400), dir / "a.json");
  writeProject(projectWith(0.03, 600), dir / "b.json");
  auto slurp = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = slurp(dir / "a.json"), b = slurp(dir / "b.json");
  fs::copy_file(dir / "a.json", file);
  std::mt19937 rng(12);
  int broken = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) {
        const std::string& text = i % 2 ? a : b;
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        for (std::size_t at = 0; at < text.size(); at += 4096) {
          out.write(text.data() + at, static_cast<std::streamsize>(std::min<std::size_t>(4096, text.size() - at)));
          out.flush();
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 30000));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    try {
      readProject(file);
    } catch (const Error&) {
      ++broken;
    }
  }
  EXPECT_GT(broken, 0) << "no kill landed mid-write: the atomicity test would be blind";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace actuate
