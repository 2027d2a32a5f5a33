#pragma once
// Sessions built in code with exactly known content, for detector tests.
#include <cmath>
#include <numeric>
#include <vector>

#include "model/Random.h"
#include "model/Session.h"

namespace actuate::testing {

// Frequency-exact audio set-up: at 25.6 kHz a 20 ms frame is 512 samples, which is also the FFT
// size for 256 bands, so each band is one FFT bin and a tone at j * 50 Hz falls in band j alone
// (rectangular window, no leakage). A background made of such tones repeats every 512 samples
// and the hop is 256, so every frame has the same magnitude spectrum: a std of zero, floored.
constexpr double kExactRate = 25600.0;
constexpr int kExactFrame = 512;
constexpr int kExactHop = 256;

inline double exactBinHz(int band) { return band * kExactRate / kExactFrame; }

// Session with one 4x6 array "f3" (also the actuation array), constant tactile values and a
// fixed pose, `seconds` long, with the given trials. Audio: a comb of equal tones in bands
// 1..254 with fixed pseudo-random phases.
inline Session exactSession(double seconds, std::vector<Trial> trials, double rate = kExactRate) {
  Session s;
  s.object = "synthetic";
  s.behavior = "squeeze";
  TactileArrayLayout a;
  a.name = "f3";
  s.arrays = {a};
  s.localizationArrays = {"f3"};
  s.actuationArray = "f3";
  s.audio.sampleRate = rate;
  s.audio.encoding = "float32";
  const std::size_t n = static_cast<std::size_t>(seconds * rate);
  s.audio.samples.assign(n, 0.0f);
  Random rng(3);
  std::vector<double> phase(256);
  for (auto& p : phase) p = rng.uniform(0, 2 * M_PI);
  // Every tone repeats after kExactFrame samples at the exact rate: synthesise one period.
  std::vector<float> period(kExactFrame);
  for (int i = 0; i < kExactFrame; ++i) {
    double v = 0;
    for (int b = 1; b < 255; ++b) v += std::cos(2 * M_PI * exactBinHz(b) * i / rate + phase[static_cast<std::size_t>(b)]);
    period[static_cast<std::size_t>(i)] = static_cast<float>(0.001 * v);
  }
  for (std::size_t i = 0; i < n; ++i) s.audio.samples[i] = period[i % kExactFrame];
  const std::size_t nt = static_cast<std::size_t>(seconds * 100);
  s.tactile.totalCells = 24;
  for (std::size_t i = 0; i < nt; ++i) s.tactile.times.push_back(i * 0.01);
  s.tactile.values.assign(nt * 24, 500.0f);
  Pose pose;
  pose.position = {0.5, 0.1, 0.2};
  pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  s.poses["f3"].append(0.0, pose);
  s.trials = std::move(trials);
  return s;
}

// Bands first .. first + count - 1.
inline std::vector<int> bandRange(int first, int count) {
  std::vector<int> b(static_cast<std::size_t>(count));
  std::iota(b.begin(), b.end(), first);
  return b;
}

// One trial: localization [1, 2), actuation [2, 4); 4 s of recording.
inline Session oneTrial() { return exactSession(4.0, {{0, 1.0, 2.0, 2.0, 4.0}}); }

// Adds tones in phase with the background in `bands`, raising each by `gainDb`, over samples
// [begin, end).
inline void raiseBands(Session& s, const std::vector<int>& bands, double gainDb, std::size_t begin,
                       std::size_t end, std::uint64_t seed = 3) {
  Random rng(seed);
  std::vector<double> phase(256);
  for (auto& p : phase) p = rng.uniform(0, 2 * M_PI);
  const double extra = 0.001 * (std::pow(10.0, gainDb / 20.0) - 1.0);
  std::vector<double> period(kExactFrame, 0.0);
  for (int i = 0; i < kExactFrame; ++i)
    for (int b : bands)
      period[static_cast<std::size_t>(i)] +=
          std::cos(2 * M_PI * exactBinHz(b) * i / s.audio.sampleRate + phase[static_cast<std::size_t>(b)]);
  for (std::size_t i = begin; i < end && i < s.audio.samples.size(); ++i)
    s.audio.samples[i] += static_cast<float>(extra * period[i % kExactFrame]);
}

}  // namespace actuate::testing
