#include "sim/ClickSession.h"

#include <algorithm>
#include <cmath>

#include "model/Error.h"
#include "model/Random.h"

namespace actuate {

namespace {

void mix(std::vector<float>& out, const std::vector<float>& sound, double start, double rate) {
  const auto begin = static_cast<std::size_t>(std::max(0.0, std::round(start * rate)));
  for (std::size_t i = 0; i < sound.size() && begin + i < out.size(); ++i)
    out[begin + i] += sound[i];
}

}  // namespace

Session makeClickSession(const ClickSessionParams& p) {
  if (p.trials < 1) throw Error("click session: trials must be at least 1");
  if (!(p.clickSeconds > 0)) throw Error("click session: the click must last a positive time");
  if (p.clickGainsDb.empty()) throw Error("click session: give at least one click level");
  if (!(p.audioRate >= 8000)) throw Error("click session: the audio rate must be at least 8000 Hz");
  constexpr double kLead = 1.0, kPeriod = 2.6;
  Random rng(p.seed);
  AudioSynthParams audioParams = p.audio;
  audioParams.sampleRate = p.audioRate;
  const AudioSynth synth(audioParams);

  Session s;
  s.object = "flashlight";
  s.behavior = "squeeze";
  s.notes = "click session: " + std::to_string(p.clickSeconds * 1000) + " ms clicks";
  TactileArrayLayout array;
  array.name = "f3";
  s.arrays = {array};
  s.localizationArrays = {"f3"};
  s.actuationArray = "f3";
  GroundTruth truth;
  truth.functionalRadius = 0.015;

  AudioScene scene;
  scene.duration = kLead + kPeriod * p.trials + 0.5;
  scene.backgroundSeed = rng.next();
  struct Sound {
    double start;
    std::vector<float> samples;
  };
  std::vector<Sound> sounds;
  int actuatedSoFar = 0;
  for (int i = 0; i < p.trials; ++i) {
    const double t0 = kLead + kPeriod * i;
    Trial trial{i, t0, t0 + 0.8, t0 + 0.8, t0 + 1.8};
    s.trials.push_back(trial);
    MotorRun run;
    run.start = t0;
    run.end = t0 + 1.9;
    run.whineHz = rng.uniform(1200.0, 2500.0);
    run.noiseHz = rng.uniform(2000.0, 3500.0);
    run.seed = rng.next();
    scene.motorRuns.push_back(run);
    scene.armMoves.push_back({t0 + 1.9, t0 + 2.5, rng.next()});
    const double handlingAt = trial.actuateStart + rng.uniform(0.02, 0.1);
    sounds.push_back(
        {handlingAt, synth.handlingSound(p.handlingGainDb + rng.uniform(-3, 3), rng.next())});
    GroundTruthTrial gt;
    gt.trial = i;
    gt.touched = {"f3"};
    gt.actuated = !(p.unactuatedEvery > 0 && i % p.unactuatedEvery == p.unactuatedEvery - 1);
    const double clickAt = trial.actuateStart + rng.uniform(0.3, 0.8);
    const std::uint64_t clickSeed = rng.next();
    if (gt.actuated) {
      const double gain =
          p.clickGainsDb[static_cast<std::size_t>(actuatedSoFar++) % p.clickGainsDb.size()];
      sounds.push_back({clickAt, synth.shortClick(p.clickSeconds, gain, clickSeed)});
      gt.actuationTime = clickAt;
    }
    truth.trials.push_back(gt);
  }
  std::vector<float> audio = synth.render(scene);
  for (const auto& sound : sounds) mix(audio, sound.samples, sound.start, p.audioRate);
  const float limit = static_cast<float>(audioParams.peakLimit);
  for (auto& v : audio) v = std::clamp(v, -limit, limit);
  s.audio.sampleRate = p.audioRate;
  s.audio.encoding = "pcm16";
  s.audio.samples = std::move(audio);

  // One array, constant but noisy, at 100 Hz; a fixed pose.
  const auto samples = static_cast<std::size_t>(scene.duration * 100);
  s.tactile.totalCells = array.cellCount();
  for (std::size_t k = 0; k < samples; ++k)
    s.tactile.times.push_back(0.01 * static_cast<double>(k));
  s.tactile.values.resize(samples * static_cast<std::size_t>(array.cellCount()));
  for (auto& v : s.tactile.values) v = static_cast<float>(500.0 + rng.normal(0.0, 3.0));
  Pose pose;
  pose.position = {0.5, 0.0, 0.2};
  s.poses["f3"].append(0.0, pose);
  s.groundTruth = truth;
  return s;
}

}  // namespace actuate
