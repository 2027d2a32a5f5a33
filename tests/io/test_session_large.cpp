// A one-hour session (44.1 kHz PCM16 audio, 96 cells at 100 Hz, four arrays' poses at 100 Hz,
// 300 trials: about 650 MB of files) written and read back whole: every sample, reading, pose
// and trial comes back as written, checked against the formulas that made them (nothing is
// kept in memory to compare with). Sizes that small sessions never reach: 159 million audio
// samples, 360,000 rows per CSV. Labelled `slow` (tests/io/CMakeLists.txt): it writes and reads
// 650 MB. How long loading takes and how much memory it needs is bench/bench_session_load's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "SessionTestUtil.h"

namespace actuate::test {
namespace {

constexpr double kHour = 3600.0;
constexpr std::size_t kRows = 360000;  // 100 Hz for an hour
constexpr std::size_t kCells = 96;

float audioAt(std::size_t i) { return static_cast<float>(0.3 * std::sin(0.0627 * static_cast<double>(i))); }
float readingAt(std::size_t row, std::size_t cell) {
  return static_cast<float>(500 + (row * 7 + cell * 13) % 400) + 0.25f;
}
Pose poseAt(double t) {
  Pose p;
  p.position = {0.5 + 0.01 * std::sin(t), 0.1 * std::cos(t), 0.2};
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * t, Eigen::Vector3d::UnitZ()));
  return p;
}

TEST(SessionLarge, OneHourSessionReadsBackWhole) {
  const fs::path folder = scratchFolder();
  {
    Session s = makeSession();
    s.groundTruth.reset();
    s.audio.sampleRate = 44100;
    s.audio.encoding = "pcm16";
    s.audio.samples.resize(static_cast<std::size_t>(kHour * 44100));
    for (std::size_t i = 0; i < s.audio.samples.size(); ++i) s.audio.samples[i] = audioAt(i);
    s.arrays.clear();
    for (const char* name : {"f1", "f2", "f3", "palm"})
      s.arrays.push_back({name, 4, 6, 0.0045, 0.0045});
    s.localizationArrays = {"f1", "f2", "f3", "palm"};
    s.actuationArray = "f3";
    s.tactile = {};
    s.tactile.totalCells = static_cast<int>(kCells);
    s.tactile.times.resize(kRows);
    s.tactile.values.resize(kRows * kCells);
    for (std::size_t i = 0; i < kRows; ++i) {
      s.tactile.times[i] = static_cast<double>(i) * 0.01;
      for (std::size_t c = 0; c < kCells; ++c) s.tactile.values[i * kCells + c] = readingAt(i, c);
    }
    s.poses.clear();
    for (const auto& a : s.arrays) {
      PoseTrack track;
      for (std::size_t i = 0; i < kRows; ++i) track.append(static_cast<double>(i) * 0.01, poseAt(static_cast<double>(i) * 0.01));
      s.poses[a.name] = track;
    }
    s.trials.clear();
    for (int k = 0; k < 300; ++k)
      s.trials.push_back({k, 12.0 * k + 2, 12.0 * k + 5, 12.0 * k + 5, 12.0 * k + 9});
    writeSession(s, folder);
  }
  const Session read = readSession(folder);

  ASSERT_EQ(read.audio.sampleRate, 44100);
  ASSERT_EQ(read.audio.samples.size(), static_cast<std::size_t>(kHour * 44100));
  // PCM16: within half a quantization step (plus float rounding) of what was written.
  double worstAudio = 0;
  std::size_t worstAt = 0;
  for (std::size_t i = 0; i < read.audio.samples.size(); ++i) {
    const double e = std::fabs(static_cast<double>(read.audio.samples[i]) - audioAt(i));
    if (e > worstAudio) worstAudio = e, worstAt = i;
  }
  EXPECT_LE(worstAudio, 0.5 / 32768 + 1e-7) << "audio sample " << worstAt;

  ASSERT_EQ(read.tactile.totalCells, static_cast<int>(kCells));
  ASSERT_EQ(read.tactile.sampleCount(), kRows);
  std::size_t badTimes = 0, badReadings = 0;
  for (std::size_t i = 0; i < kRows; ++i) {
    badTimes += read.tactile.times[i] != static_cast<double>(i) * 0.01;
    for (std::size_t c = 0; c < kCells; ++c) badReadings += read.tactile.values[i * kCells + c] != readingAt(i, c);
  }
  EXPECT_EQ(badTimes, 0u);     // shortest round-trip text: exact
  EXPECT_EQ(badReadings, 0u);  // exact to float

  ASSERT_EQ(read.poses.size(), 4u);
  for (const char* name : {"f1", "f2", "f3", "palm"}) {
    const PoseTrack& track = read.poses.at(name);
    ASSERT_EQ(track.size(), kRows) << name;
    double worstPosition = 0, worstAngle = 0;
    for (std::size_t i = 0; i < kRows; ++i) {
      const double t = static_cast<double>(i) * 0.01;
      ASSERT_EQ(track.times()[i], t) << name << " row " << i;
      const Pose want = poseAt(t);
      worstPosition = std::max(worstPosition, (track.poses()[i].position - want.position).norm());
      worstAngle = std::max(worstAngle, track.poses()[i].rotation.angularDistance(want.rotation));
    }
    EXPECT_LT(worstPosition, 1e-9) << name;
    EXPECT_LT(worstAngle, 1e-9) << name;
  }

  ASSERT_EQ(read.trials.size(), 300u);
  for (int k = 0; k < 300; ++k) {
    const Trial& t = read.trials[static_cast<std::size_t>(k)];
    EXPECT_EQ(t.index, k);
    EXPECT_EQ(t.localizeStart, 12.0 * k + 2);
    EXPECT_EQ(t.actuateEnd, 12.0 * k + 9);
  }
  std::error_code ec;
  fs::remove_all(folder, ec);  // 650 MB
}

}  // namespace
}  // namespace actuate::test
