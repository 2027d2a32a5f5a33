#include "sim/AudioSynth.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "model/Random.h"

namespace actuate {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// White noise with unit variance from one uniform draw: uniform noise is as white as Gaussian
// noise, costs no logarithm, and its bounded crest factor (sqrt 3) keeps the peaks predictable.
inline double white(Random& rng) { return std::sqrt(3.0) * (2.0 * rng.uniform() - 1.0); }

// One period of a periodic waveform, read with linear interpolation at a phase in [0, 1).
class Wavetable {
 public:
  // Harmonic k (1-based) has amplitude amplitudes[k-1] and phase phases[k-1]; the table is scaled
  // to unit RMS.
  Wavetable(const std::vector<double>& amplitudes, const std::vector<double>& phases,
            int size = 4096)
      : table_(static_cast<std::size_t>(size) + 1) {
    double power = 0;
    for (double a : amplitudes) power += 0.5 * a * a;
    const double scale = power > 0 ? 1.0 / std::sqrt(power) : 0.0;
    for (int n = 0; n < size; ++n) {
      double v = 0;
      for (std::size_t k = 0; k < amplitudes.size(); ++k)
        v += amplitudes[k] * std::sin(kTwoPi * static_cast<double>(k + 1) * n / size +
                                      (k < phases.size() ? phases[k] : 0.0));
      table_[static_cast<std::size_t>(n)] = static_cast<float>(scale * v);
    }
    table_.back() = table_.front();  // guard sample for the interpolation
  }

  double at(double phase) const {
    const double x = phase * static_cast<double>(table_.size() - 1);
    const std::size_t i = static_cast<std::size_t>(x);
    const double f = x - static_cast<double>(i);
    return table_[i] + f * (table_[i + 1] - table_[i]);
  }

 private:
  std::vector<float> table_;
};

const Wavetable& sineTable() {
  static const Wavetable table({1.0}, {0.0});
  return table;
}
// sin(2 pi phase) scaled to unit RMS (so amplitude sqrt 2).
inline double unitSine(double phase) { return sineTable().at(phase - std::floor(phase)); }

// Phase increments are below one cycle per sample (frequencies below the sample rate).
inline void advance(double& phase, double increment) {
  phase += increment;
  if (phase >= 1.0) phase -= 1.0;
}

// RBJ band-pass (0 dB peak), transposed direct form II.
class BandPass {
 public:
  BandPass(double centreHz, double q, double rate) {
    const double w0 = kTwoPi * centreHz / rate;
    const double alpha = std::sin(w0) / (2.0 * q);
    const double a0 = 1.0 + alpha;
    b0_ = alpha / a0;
    b2_ = -alpha / a0;
    a1_ = -2.0 * std::cos(w0) / a0;
    a2_ = (1.0 - alpha) / a0;
    // Power gain for white input = energy of the impulse response; dividing by its root makes the
    // output's RMS equal the input's.
    BandPass probe = *this;
    double energy = 0;
    for (int n = 0; n < 16384; ++n) {
      const double h = probe.step(n == 0 ? 1.0 : 0.0);
      energy += h * h;
    }
    norm_ = energy > 0 ? 1.0 / std::sqrt(energy) : 0.0;
    z1_ = z2_ = 0;
  }
  // Unit-variance output for unit-variance white input.
  double normalised(double x) { return norm_ * step(x); }

 private:
  double step(double x) {
    const double y = b0_ * x + z1_;
    z1_ = -a1_ * y + z2_;
    z2_ = b2_ * x - a2_ * y;
    return y;
  }
  double b0_ = 0, b2_ = 0, a1_ = 0, a2_ = 0, z1_ = 0, z2_ = 0, norm_ = 1;
};

// One-pole low-pass y += alpha (x - y); `normalised` gives unit variance for unit white input.
class OnePoleLowPass {
 public:
  OnePoleLowPass(double cornerHz, double rate)
      : alpha_(1.0 - std::exp(-kTwoPi * cornerHz / rate)),
        norm_(1.0 / std::sqrt(alpha_ / (2.0 - alpha_))) {}
  double step(double x) { return y_ += alpha_ * (x - y_); }
  double normalised(double x) { return norm_ * step(x); }

 private:
  double alpha_;
  double norm_;
  double y_ = 0;
};

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Gain 0 -> 1 -> 0 with raised-cosine ramps of `ramp` seconds at both ends of [start, end).
double ramped(double t, double start, double end, double ramp) {
  if (t < start || t >= end) return 0.0;
  return smoothstep((t - start) / ramp) * smoothstep((end - t) / ramp);
}

std::size_t sampleIndex(double t, double rate) {
  return static_cast<std::size_t>(std::max(0.0, std::round(t * rate)));
}

std::vector<float> drillSound(double rate, double level, Random& rng) {
  const double f0 = rng.uniform(300.0, 400.0);
  const double attack = 0.04, hold = rng.uniform(0.85, 1.1), release = 0.15;
  const double length = attack + hold + release;
  // As many harmonics as stay below 0.45 * rate even after the spin-up overshoot: the brushed
  // motor's whine is rich, falling off slowly with the harmonic number.
  std::vector<double> amplitudes, phases;
  for (int k = 1; k * f0 * 1.05 < 0.45 * rate; ++k) {
    amplitudes.push_back(std::pow(k, -0.8));
    phases.push_back(rng.uniform(0.0, kTwoPi));
  }
  const Wavetable whine(amplitudes, phases);
  OnePoleLowPass brushes(7000.0, rate);
  const double gearHz = f0 / 4.0;  // brush/gear noise is modulated at a sub-multiple of the speed

  std::vector<float> out(static_cast<std::size_t>(length * rate));
  double phase = 0, gearPhase = 0;
  for (std::size_t n = 0; n < out.size(); ++n) {
    const double t = static_cast<double>(n) / rate;
    // Spin-up, then spin-down during the release.
    double f = f0 * (1.0 - 0.45 * std::exp(-t / 0.07));
    double env = smoothstep(t / attack);
    if (t > attack + hold) {
      const double r = (t - attack - hold) / release;
      f *= 1.0 - 0.4 * r;
      env *= std::exp(-4.0 * r) * (1.0 - r);
    }
    advance(phase, f / rate);
    advance(gearPhase, gearHz / rate);
    // Two independent draws: a low-passed part and a white part, unit variance together.
    const double broadband =
        (0.7 * brushes.normalised(white(rng)) + 0.7 * white(rng)) / std::sqrt(0.98);
    const double noise = broadband * (1.0 + 0.3 * unitSine(gearPhase) / std::sqrt(2.0));
    out[n] = static_cast<float>(level * env * (0.5 * whine.at(phase) + 0.85 * noise));
  }
  return out;
}

std::vector<float> clickSound(double rate, double level, Random& rng) {
  const double length = 0.35;
  const double hold = rng.uniform(0.02, 0.035);          // the spring's buzz before it decays
  const double noiseDecay = rng.uniform(0.07, 0.1);      // s
  const double secondClick = rng.uniform(0.006, 0.015);  // the switch's two-stage mechanism
  struct Mode {
    double hz, amplitude, decay, phase;
  };
  std::array<Mode, 3> modes{{{rng.uniform(1800, 2600), 0.7, rng.uniform(0.025, 0.045), 0},
                             {rng.uniform(3500, 4500), 0.5, rng.uniform(0.02, 0.035), 0},
                             {rng.uniform(6000, 8000), 0.4, rng.uniform(0.015, 0.03), 0}}};
  for (auto& m : modes) m.phase = rng.uniform();

  std::vector<float> out(static_cast<std::size_t>(length * rate));
  for (std::size_t n = 0; n < out.size(); ++n) {
    const double t = static_cast<double>(n) / rate;
    const double w = white(rng);
    double v = 1.5 * std::exp(-t / 0.0008) * w;  // the click itself: a sub-millisecond transient
    if (t >= secondClick) v += 0.8 * std::exp(-(t - secondClick) / 0.0006) * w;
    for (auto& m : modes) {
      advance(m.phase, m.hz / rate);
      v += m.amplitude * std::exp(-t / m.decay) * unitSine(m.phase);
    }
    const double tail = t < hold ? 1.0 : std::exp(-(t - hold) / noiseDecay);
    v += tail * white(rng);
    out[n] = static_cast<float>(level * v);
  }
  return out;
}

std::vector<float> crunchSound(double rate, double level, Random& rng) {
  const double duration = rng.uniform(0.15, 0.2);
  const double length = duration + 0.12;
  const double snap = duration - 0.012;  // the staple's legs fold over
  OnePoleLowPass roughness(40.0, rate);  // slow irregularity of the crunch's body

  std::vector<float> out(static_cast<std::size_t>(length * rate));
  double nextGrain = rng.uniform(0.0, 0.006);
  double grainStart = -1.0, grainAmplitude = 0.0;
  double thumbPhase = 0.0;
  for (std::size_t n = 0; n < out.size(); ++n) {
    const double t = static_cast<double>(n) / rate;
    const double w = white(rng);
    const double body = ramped(t, 0.0, duration, 0.006) *
                        std::clamp(1.0 + 0.5 * roughness.normalised(white(rng)), 0.2, 2.0);
    double v = 0.7 * body * w;
    // Grains: the paper stack and the staple tearing through it, about 180 per second.
    if (t >= nextGrain && t < duration) {
      grainStart = t;
      grainAmplitude = rng.uniform(0.5, 1.2);
      nextGrain = t - std::log(1.0 - rng.uniform()) / 180.0;
    }
    if (grainStart >= 0) v += grainAmplitude * std::exp(-(t - grainStart) / 0.0015) * w;
    if (t >= snap) {
      const double s = t - snap;
      advance(thumbPhase, 140.0 / rate);
      v += 1.2 * std::exp(-s / 0.004) * w + 0.6 * std::exp(-s / 0.03) * unitSine(thumbPhase);
    }
    out[n] = static_cast<float>(level * v);
  }
  return out;
}

// Variance of Paul Kellet's economy pink filter for white input of unit variance: the sum over
// all pairs of its parallel one-pole sections (same input) of g_i g_j / (1 - a_i a_j).
constexpr std::array<double, 4> kPinkPole{0.99765, 0.96300, 0.57000, 0.0};
constexpr std::array<double, 4> kPinkGain{0.0990460, 0.2965164, 1.0526913, 0.1848};
double pinkVariance() {
  double v = 0;
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 4; ++j)
      v += kPinkGain[i] * kPinkGain[j] / (1.0 - kPinkPole[i] * kPinkPole[j]);
  return v;
}

}  // namespace

std::vector<float> AudioSynth::toolSound(ToolSound kind, double gainDb, std::uint64_t seed) const {
  Random rng(seed);
  const double level = params_.toolLevel * std::pow(10.0, gainDb / 20.0);
  switch (kind) {
    case ToolSound::DrillMotor:
      return drillSound(params_.sampleRate, level, rng);
    case ToolSound::SwitchClick:
      return clickSound(params_.sampleRate, level, rng);
    case ToolSound::StapleCrunch:
      return crunchSound(params_.sampleRate, level, rng);
  }
  return {};
}

std::vector<float> AudioSynth::shortClick(double seconds, double gainDb, std::uint64_t seed) const {
  Random rng(seed);
  const double rate = params_.sampleRate;
  const double level = params_.toolLevel * std::pow(10.0, gainDb / 20.0);
  const double length = std::max(seconds, 0.0025);
  const double fade = 0.002;
  struct Mode {
    double hz, amplitude, phase;
  };
  std::array<Mode, 3> modes{{{rng.uniform(1800, 2600), 0.5, rng.uniform()},
                             {rng.uniform(3500, 4500), 0.4, rng.uniform()},
                             {rng.uniform(6000, 8000), 0.3, rng.uniform()}}};
  // Unit RMS overall: white (variance 1) plus the modes' powers (each amplitude^2, unit-RMS sines).
  double power = 1.0;
  for (const auto& m : modes) power += m.amplitude * m.amplitude;
  const double norm = 1.0 / std::sqrt(power);
  std::vector<float> out(static_cast<std::size_t>(std::ceil(length * rate)));
  for (std::size_t n = 0; n < out.size(); ++n) {
    const double t = static_cast<double>(n) / rate;
    const double w = white(rng);
    double v = w + 1.5 * std::exp(-t / 0.0005) * w;  // the snap itself
    for (auto& m : modes) {
      advance(m.phase, m.hz / rate);
      v += m.amplitude * unitSine(m.phase);
    }
    const double taper = t < length - fade ? 1.0 : 0.5 + 0.5 * std::cos(M_PI * (t - (length - fade)) / fade);
    out[n] = static_cast<float>(level * norm * taper * v);
  }
  return out;
}

std::vector<float> AudioSynth::handlingSound(double gainDb, std::uint64_t seed) const {
  Random rng(seed);
  const double rate = params_.sampleRate;
  const double level = params_.toolLevel * std::pow(10.0, gainDb / 20.0);
  const double thumpHz = rng.uniform(80.0, 200.0), thumpDecay = rng.uniform(0.008, 0.015);
  const double rustle = rng.uniform(0.06, 0.15);
  const double rustleDelay = rng.uniform(0.0, 0.02);
  const double skinHz = rng.uniform(600.0, 1500.0);
  BandPass skin(skinHz, 1.0, rate), skin2(skinHz, 1.0, rate);  // fourth order: steep skirts
  OnePoleLowPass flutter(30.0, rate);  // the rustle's slow irregularity
  double phase = rng.uniform();
  const double length = rustleDelay + rustle + 0.01;
  std::vector<float> out(static_cast<std::size_t>(std::ceil(length * rate)));
  for (std::size_t n = 0; n < out.size(); ++n) {
    const double t = static_cast<double>(n) / rate;
    advance(phase, thumpHz / rate);
    double v = std::exp(-t / thumpDecay) * unitSine(phase);
    const double body = ramped(t, rustleDelay, rustleDelay + rustle, 0.01) *
                        std::clamp(1.0 + 0.6 * flutter.normalised(white(rng)), 0.0, 2.5);
    v += 0.7 * body * skin2.normalised(skin.normalised(white(rng)));
    out[n] = static_cast<float>(level * v);
  }
  return out;
}

void AudioSynth::addBackground(std::vector<float>& out, std::uint64_t seed,
                               const std::function<void(double)>& progress) const {
  const double rate = params_.sampleRate;
  Random rng(seed);
  const double pinkScale = params_.fanLevel / std::sqrt(pinkVariance());
  // Transformers and supplies hum at the mains frequency and its harmonics (odd ones stronger).
  const Wavetable hum({1.0, 0.45, 0.5, 0.2, 0.25, 0.1, 0.12},
                      {0.0, rng.uniform(0, kTwoPi), rng.uniform(0, kTwoPi), rng.uniform(0, kTwoPi),
                       rng.uniform(0, kTwoPi), rng.uniform(0, kTwoPi), rng.uniform(0, kTwoPi)});
  const double humIncrement = params_.mainsFrequency / rate;
  double humPhase = rng.uniform();
  std::array<double, 3> pink{0, 0, 0};
  const std::size_t chunk = 1 << 20;
  for (std::size_t n = 0; n < out.size(); ++n) {
    const double w = white(rng);
    pink[0] = kPinkPole[0] * pink[0] + kPinkGain[0] * w;
    pink[1] = kPinkPole[1] * pink[1] + kPinkGain[1] * w;
    pink[2] = kPinkPole[2] * pink[2] + kPinkGain[2] * w;
    const double fan = pinkScale * (pink[0] + pink[1] + pink[2] + kPinkGain[3] * w);
    advance(humPhase, humIncrement);
    // The same white draw serves as the microphone's floor: it only adds a flat part to the
    // spectrum, and halves the random numbers per sample.
    out[n] +=
        static_cast<float>(fan + params_.humLevel * hum.at(humPhase) + params_.micNoiseLevel * w);
    if (progress && n % chunk == 0)
      progress(static_cast<double>(n) / static_cast<double>(out.size()));
  }
}

void AudioSynth::addMotor(std::vector<float>& out, const MotorRun& run) const {
  const double rate = params_.sampleRate;
  Random rng(run.seed);
  // Whine with two harmonics (the PWM drive and the gear mesh), vibrato and tremolo as the load
  // varies; band noise from the gears. Both are stationary over the run, so the stage before
  // actuation (the audio background) sounds like the actuation stage itself.
  const Wavetable whine({1.0, 0.35, 0.15}, {0.0, rng.uniform(0, kTwoPi), rng.uniform(0, kTwoPi)});
  BandPass gears(run.noiseHz, 1.2, rate);
  const double vibratoHz = rng.uniform(3.0, 8.0), tremoloHz = rng.uniform(5.0, 12.0);
  double phase = rng.uniform(), vibrato = rng.uniform(), tremolo = rng.uniform();
  const std::size_t begin = std::min(out.size(), sampleIndex(run.start, rate));
  const std::size_t end = std::min(out.size(), sampleIndex(run.end, rate));
  // Vibrato and tremolo (below 12 Hz) and the on/off ramps change slowly: update them once per
  // block of samples.
  const std::size_t block = 32;
  double increment = 0, whineGain = 0, noiseGain = 0;
  for (std::size_t n = begin; n < end; ++n) {
    if ((n - begin) % block == 0) {
      const double t = static_cast<double>(n) / rate;
      const double slow = static_cast<double>(block) / rate;
      advance(vibrato, vibratoHz * slow);
      advance(tremolo, tremoloHz * slow);
      increment = run.whineHz * (1.0 + 0.01 * unitSine(vibrato)) / rate;
      const double gain = params_.motorLevel * ramped(t, run.start, run.end, 0.03);
      whineGain = gain * 0.6 * (1.0 + 0.1 * unitSine(tremolo));
      noiseGain = gain * 0.8;
    }
    advance(phase, increment);
    out[n] +=
        static_cast<float>(whineGain * whine.at(phase) + noiseGain * gears.normalised(white(rng)));
  }
}

void AudioSynth::addArm(std::vector<float>& out, const ArmMove& move) const {
  const double rate = params_.sampleRate;
  Random rng(move.seed);
  BandPass joints(rng.uniform(250.0, 450.0), 0.7, rate);
  const std::size_t begin = std::min(out.size(), sampleIndex(move.start, rate));
  const std::size_t end = std::min(out.size(), sampleIndex(move.end, rate));
  for (std::size_t n = begin; n < end; ++n) {
    const double t = static_cast<double>(n) / rate;
    const double gain = params_.armLevel * ramped(t, move.start, move.end, 0.08);
    out[n] += static_cast<float>(gain * joints.normalised(white(rng)));
  }
}

std::vector<float> AudioSynth::render(const AudioScene& scene,
                                      const std::function<void(double)>& progress) const {
  const double rate = params_.sampleRate;
  std::vector<float> out(static_cast<std::size_t>(std::ceil(scene.duration * rate)), 0.0f);
  // The background is most of the work: report it as the first 70 %.
  addBackground(out, scene.backgroundSeed, [&](double f) {
    if (progress) progress(0.7 * f);
  });
  for (const auto& run : scene.motorRuns) addMotor(out, run);
  for (const auto& move : scene.armMoves) addArm(out, move);
  if (progress) progress(0.85);
  for (const auto& event : scene.toolEvents) {
    const std::vector<float> sound = toolSound(scene.toolSound, event.gainDb, event.seed);
    const std::size_t begin = sampleIndex(event.start, rate);
    for (std::size_t i = 0; i < sound.size() && begin + i < out.size(); ++i)
      out[begin + i] += sound[i];
  }
  const float limit = static_cast<float>(params_.peakLimit);
  for (auto& s : out) s = std::clamp(s, -limit, limit);
  if (progress) progress(1.0);
  return out;
}

}  // namespace actuate
