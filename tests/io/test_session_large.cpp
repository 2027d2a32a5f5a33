// A one-hour session (44.1 kHz audio, 96 cells at 100 Hz, four arrays' poses at 100 Hz) loads in
// seconds. Disabled by default (it writes about 650 MB): run with --gtest_also_run_disabled_tests.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>

#include "SessionTestUtil.h"

namespace actuate::test {
namespace {

long maxResidentMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;
}

TEST(SessionLarge, DISABLED_OneHourSession) {
  const fs::path folder = scratchFolder();
  const double hour = 3600.0;
  std::size_t dataBytes = 0;
  {
    Session s = makeSession();
    s.groundTruth.reset();
    s.audio.sampleRate = 44100;
    s.audio.samples.resize(static_cast<std::size_t>(hour * 44100));
    for (std::size_t i = 0; i < s.audio.samples.size(); ++i)
      s.audio.samples[i] = static_cast<float>(0.3 * std::sin(0.0627 * static_cast<double>(i)));
    s.arrays.clear();
    for (const char* name : {"f1", "f2", "f3", "palm"})
      s.arrays.push_back({name, 4, 6, 0.0045, 0.0045});
    s.localizationArrays = {"f1", "f2", "f3", "palm"};
    s.actuationArray = "f3";
    s.tactile = {};
    s.tactile.totalCells = 96;
    const std::size_t rows = static_cast<std::size_t>(hour * 100);
    s.tactile.times.resize(rows);
    s.tactile.values.resize(rows * 96);
    for (std::size_t i = 0; i < rows; ++i) {
      s.tactile.times[i] = static_cast<double>(i) * 0.01;
      for (std::size_t c = 0; c < 96; ++c)
        s.tactile.values[i * 96 + c] = static_cast<float>(500 + (i * 7 + c * 13) % 400) + 0.25f;
    }
    s.poses.clear();
    for (const auto& a : s.arrays) {
      PoseTrack track;
      for (std::size_t i = 0; i < rows; ++i) {
        const double t = static_cast<double>(i) * 0.01;
        Pose p;
        p.position = {0.5 + 0.01 * std::sin(t), 0.1 * std::cos(t), 0.2};
        p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * t, Eigen::Vector3d::UnitZ()));
        track.append(t, p);
      }
      s.poses[a.name] = track;
    }
    s.trials.clear();
    for (int k = 0; k < 300; ++k)
      s.trials.push_back({k, 12.0 * k + 2, 12.0 * k + 5, 12.0 * k + 5, 12.0 * k + 9});
    const auto start = std::chrono::steady_clock::now();
    writeSession(s, folder);
    std::printf("write: %.2f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    for (const auto& entry : fs::directory_iterator(folder))
      dataBytes += fs::file_size(entry.path());
  }
  const long before = maxResidentMiB();
  const auto start = std::chrono::steady_clock::now();
  const Session read = readSession(folder);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("read: %.2f s for %.0f MB of files; peak resident %ld MiB before, %ld MiB after\n",
              seconds, static_cast<double>(dataBytes) / 1e6, before, maxResidentMiB());
  EXPECT_EQ(read.tactile.sampleCount(), 360000u);
  EXPECT_EQ(read.poses.at("palm").size(), 360000u);
  EXPECT_LT(seconds, 30.0);
}

}  // namespace
}  // namespace actuate::test
