#pragma once
// A long synthetic session for benchmarks: 44.1 kHz mono audio (a tone in noise, with a
// broadband burst 0.5 s into each actuation stage), 100 Hz tactile with 96 cells, 100 Hz poses
// of four arrays, one trial every 7 s.
#include <cmath>
#include <cstddef>
#include <cstdlib>

#include "model/Random.h"
#include "model/Session.h"

namespace actuate::bench {

inline Session makeLongSession(double seconds) {
  Session s;
  s.object = "drill";
  s.behavior = "squeeze";
  for (const char* name : {"f1", "f2", "f3", "palm"}) {
    TactileArrayLayout a;
    a.name = name;
    a.pitchX = a.pitchY = std::string(name) == "palm" ? 0.009 : 0.0045;
    s.arrays.push_back(a);
  }
  s.localizationArrays = {"f1", "f2", "f3", "palm"};
  s.actuationArray = "f3";
  Random rng(7);

  s.audio.sampleRate = 44100;
  s.audio.encoding = "pcm16";
  const std::size_t nAudio = static_cast<std::size_t>(seconds * s.audio.sampleRate);
  s.audio.samples.resize(nAudio);
  for (std::size_t i = 0; i < nAudio; ++i)
    s.audio.samples[i] = static_cast<float>(0.05 * std::sin(i * 0.0712) + 0.01 * (rng.uniform() - 0.5));

  const std::size_t nTactile = static_cast<std::size_t>(seconds * 100);
  s.tactile.totalCells = 96;
  s.tactile.times.resize(nTactile);
  s.tactile.values.resize(nTactile * 96);
  for (std::size_t i = 0; i < nTactile; ++i) {
    s.tactile.times[i] = i * 0.01;
    for (int c = 0; c < 96; ++c)
      s.tactile.values[i * 96 + static_cast<std::size_t>(c)] =
          static_cast<float>(std::round(500 + 3 * rng.normal()));
  }
  for (const auto& a : s.arrays) {
    PoseTrack& track = s.poses[a.name];
    track.reserve(nTactile);
    for (std::size_t i = 0; i < nTactile; ++i) {
      Pose p;
      p.position = {0.5 + 0.01 * std::sin(i * 0.001), 0.02 * a.name.size(), 0.2};
      p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(i * 1e-4, Eigen::Vector3d::UnitZ()));
      track.append(i * 0.01, p);
    }
  }
  for (int t = 0; 7.0 * t + 7.0 < seconds; ++t) {
    const double b = 7.0 * t + 1.5;
    s.trials.push_back({t, b, b + 2.0, b + 2.0, b + 4.0});
  }
  // Events: every other trial actuates (a broadband burst); f3 touches in every trial.
  for (const Trial& t : s.trials) {
    if (t.index % 2 == 0) {
      const auto a0 = static_cast<std::size_t>((t.actuateStart + 0.5) * s.audio.sampleRate);
      for (std::size_t i = a0; i < a0 + 22050 && i < nAudio; ++i)
        s.audio.samples[i] += static_cast<float>(0.3 * (rng.uniform() - 0.5));
    }
    const auto t0 = static_cast<std::size_t>((t.localizeStart + 1.5) * 100);
    const auto t1 = static_cast<std::size_t>(t.actuateEnd * 100);
    for (std::size_t i = t0; i < t1 && i < nTactile; ++i)
      for (std::size_t c = 48 + 7; c < 48 + 17; ++c) s.tactile.values[i * 96 + c] += 60.0f;
  }
  return s;
}

// Hours of the long session: ACTUATE_BENCH_HOURS, default 1.
inline double hoursFromEnv() {
  const char* h = std::getenv("ACTUATE_BENCH_HOURS");
  return h ? std::atof(h) : 1.0;
}

// What a loaded session holds: its samples, tactile values and times, and its poses (the data size
// that bench_session_load and bench_memory report peak memory against).
inline std::size_t sessionBytes(const Session& s) {
  std::size_t bytes = s.audio.samples.size() * sizeof(float) +
                      s.tactile.values.size() * sizeof(float) +
                      s.tactile.times.size() * sizeof(double);
  for (const auto& [name, track] : s.poses) bytes += track.size() * (sizeof(double) + sizeof(Pose));
  return bytes;
}

}  // namespace actuate::bench
