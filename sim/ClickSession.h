#pragma once
// Sessions for measuring the audio detector on short actuation sounds (a flashlight's click):
// only the audio is realistic (the lab's background, the finger motors running through each
// trial, the arm moving between trials, every squeeze's handling sound, and a click of a chosen
// length and level in the actuated trials); the tactile data is one constant, noisy array and the
// pose a fixed one. ground_truth.json gives each trial's truth and its click's onset.
// Deterministic for a seed.
#include <cstdint>
#include <vector>

#include "model/Session.h"
#include "sim/AudioSynth.h"

namespace actuate {

struct ClickSessionParams {
  int trials = 120;
  std::uint64_t seed = 1;
  double clickSeconds = 0.02;                       // how long each click sounds
  std::vector<double> clickGainsDb{-24, -18, -12};  // relative to toolLevel, cycled over the
                                                    // actuated trials in order
  int unactuatedEvery = 4;      // trial i is not actuated when i % this == this - 1 (0: all are)
  double handlingGainDb = -24;  // every trial's squeeze (relative to toolLevel), +- 3 dB
  double audioRate = 44100;
  AudioSynthParams audio;  // sampleRate is overridden by audioRate
};

// Timeline per trial (s from its start t0 = 1.0 + 2.6 * i): localization [t0, t0+0.8), actuation
// [t0+0.8, t0+1.8); motors from t0 to t0+1.9, the arm from t0+1.9 to t0+2.5; the handling sound
// 20-100 ms into the actuation stage; the click 300-800 ms into it.
Session makeClickSession(const ClickSessionParams& params);

}  // namespace actuate
