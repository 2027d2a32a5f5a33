#pragma once
// The simulated microphone: the lab's background (fan, mains hum, microphone noise), the hand's
// finger motors, the arm moving between trials, and the tools' own sounds. Everything is cheap per
// sample (IIR filters, one-period tables) so that a quarter of an hour at 44.1 kHz takes well under
// a second or two. Randomness comes only from actuate::Random with the seeds the scene gives.
#include <cstdint>
#include <functional>
#include <vector>

namespace actuate {

// The kind of sound a tool makes when it actuates.
enum class ToolSound {
  DrillMotor,    // motor whine (300-400 Hz fundamental, many harmonics) and broadband noise, ~1 s
  SwitchClick,   // broadband click, body resonances and a decaying noise tail, ~0.2 s
  StapleCrunch,  // broadband crunch of grains ending in a snap, 0.15-0.2 s
};

struct AudioSynthParams {
  double sampleRate = 44100.0;    // Hz
  double fanLevel = 0.0015;       // RMS of the fan's pink noise
  double humLevel = 0.0008;       // RMS of the mains hum (fundamental and harmonics)
  double mainsFrequency = 50.0;   // Hz
  double micNoiseLevel = 0.0002;  // RMS of the microphone's white self-noise
  double motorLevel = 0.0025;     // RMS of the finger motors (whine plus band noise)
  double armLevel = 0.0015;       // RMS of the arm's joint noise while it moves between trials
  double toolLevel = 0.08;        // RMS of a tool's sound while it is loudest, at 0 dB trial gain
  double peakLimit = 0.89;        // hard clip, a safety net only (never reached at the defaults)
};

// The finger motors run from the start of localization until the fingers are open again.
struct MotorRun {
  double start = 0, end = 0;  // s
  double whineHz = 1800;      // whine fundamental
  double noiseHz = 2500;      // centre of the gear/band noise
  std::uint64_t seed = 1;
};

// The arm moving the hand between trials.
struct ArmMove {
  double start = 0, end = 0;  // s
  std::uint64_t seed = 1;
};

struct ToolSoundEvent {
  double start = 0;   // s, when the tool's sound begins
  double gainDb = 0;  // loudness of this actuation relative to toolLevel
  std::uint64_t seed = 1;
};

struct AudioScene {
  double duration = 0;  // s
  ToolSound toolSound = ToolSound::SwitchClick;
  std::vector<MotorRun> motorRuns;
  std::vector<ArmMove> armMoves;
  std::vector<ToolSoundEvent> toolEvents;
  std::uint64_t backgroundSeed = 1;
};

class AudioSynth {
 public:
  explicit AudioSynth(const AudioSynthParams& params = {}) : params_(params) {}

  // The mono microphone signal of the scene, ceil(duration * rate) samples in [-1, 1].
  // `progress` (optional) receives fractions 0..1.
  std::vector<float> render(const AudioScene& scene,
                            const std::function<void(double)>& progress = {}) const;

  // One tool sound on its own (sample 0 = its start), as render() mixes it in.
  std::vector<float> toolSound(ToolSound kind, double gainDb, std::uint64_t seed) const;

  // A short switch click that lasts `seconds` (a flashlight's, 5 to 100 ms): a sub-millisecond
  // snap, then broadband noise and three body modes at full level until 2 ms before the end,
  // faded out with a raised cosine over those 2 ms; nothing after. RMS toolLevel at 0 dB while it
  // sounds. For measuring the detector at the edge of the paper's n = 5 frames.
  std::vector<float> shortClick(double seconds, double gainDb, std::uint64_t seed) const;
  // What a hand squeezing a tool sounds like when nothing actuates: the pad's thump (a damped
  // 80-200 Hz tone, ~30 ms) and the skin's rustle on the housing (band noise around 0.6-1.5 kHz,
  // Q ~1, 60-150 ms). Both stay below ~3 kHz, so they raise at most a few tens of the 256
  // bands. RMS toolLevel at 0 dB at its loudest.
  std::vector<float> handlingSound(double gainDb, std::uint64_t seed) const;

  const AudioSynthParams& params() const { return params_; }

 private:
  void addBackground(std::vector<float>& out, std::uint64_t seed,
                     const std::function<void(double)>& progress) const;
  void addMotor(std::vector<float>& out, const MotorRun& run) const;
  void addArm(std::vector<float>& out, const ArmMove& move) const;

  AudioSynthParams params_;
};

}  // namespace actuate
