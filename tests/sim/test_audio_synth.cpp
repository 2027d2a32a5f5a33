// The simulated microphone's building blocks, against the levels and durations they promise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/AudioSynth.h"

namespace actuate {
namespace {

double rms(const std::vector<float>& x, double from, double to, double rate) {
  const auto a = static_cast<std::size_t>(from * rate), b = static_cast<std::size_t>(to * rate);
  double sum = 0;
  for (std::size_t i = a; i < b; ++i) sum += static_cast<double>(x[i]) * x[i];
  return std::sqrt(sum / static_cast<double>(b - a));
}

// Seconds during which the 10 ms RMS stays within 20 dB of its loudest 10 ms.
double loudDuration(const std::vector<float>& x, double rate) {
  const auto window = static_cast<std::size_t>(0.01 * rate);
  std::vector<double> levels;
  for (std::size_t i = 0; i + window <= x.size(); i += window)
    levels.push_back(
        rms(x, static_cast<double>(i) / rate, static_cast<double>(i + window) / rate, rate));
  const double loudest = *std::max_element(levels.begin(), levels.end());
  return 0.01 * static_cast<double>(std::count_if(levels.begin(), levels.end(),
                                                  [&](double l) { return l > 0.1 * loudest; }));
}

TEST(AudioSynth, BackgroundAndMotorLevelsFollowTheParameters) {
  const AudioSynthParams params;
  AudioScene scene;
  scene.duration = 6.0;
  scene.motorRuns.push_back({3.0, 5.5, 1800.0, 2500.0, 3});
  const std::vector<float> x = AudioSynth(params).render(scene);
  ASSERT_EQ(x.size(), static_cast<std::size_t>(6.0 * params.sampleRate));
  const double background =
      std::sqrt(params.fanLevel * params.fanLevel + params.humLevel * params.humLevel +
                params.micNoiseLevel * params.micNoiseLevel);
  // The fan's pink noise varies slowly: 15 % over a couple of seconds.
  EXPECT_NEAR(rms(x, 0.5, 2.9, params.sampleRate), background, 0.15 * background);
  const double withMotor = std::hypot(background, params.motorLevel);
  EXPECT_NEAR(rms(x, 3.1, 5.4, params.sampleRate), withMotor, 0.15 * withMotor);
}

TEST(AudioSynth, ToolSoundsLastAsLongAsTheirKind) {
  const AudioSynth synth;
  const double rate = synth.params().sampleRate;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    // Drill: ~1 s of motor; click: >= 120 ms of click and ring; crunch: a 150-200 ms burst.
    const double drill = loudDuration(synth.toolSound(ToolSound::DrillMotor, 0.0, seed), rate);
    EXPECT_GE(drill, 0.8);
    EXPECT_LE(drill, 1.3);
    const double click = loudDuration(synth.toolSound(ToolSound::SwitchClick, 0.0, seed), rate);
    EXPECT_GE(click, 0.12);
    EXPECT_LE(click, 0.3);
    const double crunch = loudDuration(synth.toolSound(ToolSound::StapleCrunch, 0.0, seed), rate);
    EXPECT_GE(crunch, 0.13);
    EXPECT_LE(crunch, 0.3);
  }
}

TEST(AudioSynth, GainScalesTheToolSoundAndPeaksStayBelowClipping) {
  const AudioSynth synth;
  for (ToolSound kind : {ToolSound::DrillMotor, ToolSound::SwitchClick, ToolSound::StapleCrunch}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const std::vector<float> nominal = synth.toolSound(kind, 0.0, seed);
      const std::vector<float> loud = synth.toolSound(kind, 6.0, seed);
      ASSERT_EQ(nominal.size(), loud.size());
      const double ratio = rms(loud, 0, static_cast<double>(loud.size()) / 44100.0, 44100.0) /
                           rms(nominal, 0, static_cast<double>(nominal.size()) / 44100.0, 44100.0);
      EXPECT_NEAR(ratio, std::pow(10.0, 6.0 / 20.0), 1e-4);
      // Loudest trial (+6 dB) with room for the background: no 16-bit clipping.
      float peak = 0;
      for (float v : loud) peak = std::max(peak, std::abs(v));
      EXPECT_LT(peak, 0.8f) << "kind " << static_cast<int>(kind) << " seed " << seed;
    }
  }
}

TEST(AudioSynth, RendersTheSceneDeterministicallyWithEventsInPlace) {
  AudioScene scene;
  scene.duration = 3.0;
  scene.toolSound = ToolSound::SwitchClick;
  scene.toolEvents.push_back({1.5, 0.0, 11});
  const AudioSynth synth;
  const std::vector<float> a = synth.render(scene), b = synth.render(scene);
  EXPECT_EQ(a, b);
  const double rate = synth.params().sampleRate;
  // Silent (background only) before the click, far louder right after it.
  EXPECT_GT(rms(a, 1.5, 1.6, rate), 10.0 * rms(a, 1.0, 1.49, rate));
  scene.backgroundSeed = 2;
  EXPECT_NE(synth.render(scene), a);
}

}  // namespace
}  // namespace actuate
