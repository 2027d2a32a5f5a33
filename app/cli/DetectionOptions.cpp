#include "app/cli/DetectionOptions.h"

#include <nlohmann/json.hpp>

#include "io/AnnotationsFile.h"
#include "io/ParamsJson.h"

namespace actuate {

void addAnnotationsOption(CLI::App& cmd, std::string& file) {
  cmd.add_option("--annotations", file,
                 "Annotations file (actuate-annotations JSON): manual labels that win over the "
                 "detectors")
      ->check(CLI::ExistingFile);
}

Annotations readAnnotationsFor(const std::filesystem::path& file, const Session& session) {
  Annotations annotations = readAnnotationsFile(file);
  validateAnnotations(session, annotations, file.string());
  return annotations;
}

void DetectionOptions::add(CLI::App& cmd) {
  cmd.add_option("--params", paramsFile_, "Parameters file (JSON)")->check(CLI::ExistingFile);
  cmd.add_option("--audio-sigma", audioSigma_, "Audio: deviation threshold in sigmas (2.5)");
  cmd.add_option("--audio-k", audioK_, "Audio: bands that must deviate (86 of 256)");
  cmd.add_option("--audio-n", audioN_, "Audio: consecutive deviating frames (5)");
  cmd.add_option("--audio-background", audioBackground_, "Audio: background window, s (0.5)");
  cmd.add_flag("--audio-one-sided", audioOneSided_, "Audio: only louder counts as deviating");
  cmd.add_option("--audio-rule", audioRule_,
                 "Audio: paper (n consecutive deviating frames, the default) or transient (n of m)");
  cmd.add_option("--transient-n", transientN_, "Audio, transient rule: deviating frames (1)");
  cmd.add_option("--transient-m", transientM_, "Audio, transient rule: within this many frames (1)");
  cmd.add_option("--tactile-sigma", tactileSigma_, "Tactile: deviation threshold in sigmas (2.5)");
  cmd.add_option("--tactile-k", tactileK_, "Tactile: cells that must deviate (8 of 24)");
  cmd.add_option("--tactile-n", tactileN_, "Tactile: consecutive deviating samples (5)");
  cmd.add_option("--tactile-background", tactileBackground_, "Tactile: background window, s (1.0)");
  cmd.add_flag("--tactile-one-sided", tactileOneSided_, "Tactile: only higher counts as deviating");
  cmd.add_option("--bins", bins_, "Spectrogram bands (256)");
  cmd.add_option("--frame", frame_, "Spectrogram frame, s (0.0266)");
  cmd.add_option("--hop", hop_, "Spectrogram hop, s (0.0133)");
  cmd.add_option("--window", window_, "Spectrogram window: hann, hamming, rectangular");
  cmd.add_flag("--dense-tactile", dense_, "T gets one point per deviating cell");
  cmd.add_flag("--actuation-point-without-touch", actuationPointWithoutTouch_,
               "A+/A-: a point at the actuation array's centre in trials where it touched nothing");
}

DetectionParams DetectionOptions::resolve(const DetectionParams& base) const {
  DetectionParams p = paramsFile_.empty() ? base : readDetectionParams(paramsFile_, base);
  // Route the flags through the same JSON validation as a file, so the checks live in one place.
  nlohmann::json j = nlohmann::json::object();
  auto set = [&](const char* group, const char* key, auto value) { j[group][key] = value; };
  if (audioSigma_) set("audio", "sigma", *audioSigma_);
  if (audioK_) set("audio", "k", *audioK_);
  if (audioN_) set("audio", "n", *audioN_);
  if (audioBackground_) set("audio", "background_s", *audioBackground_);
  if (audioOneSided_) set("audio", "two_sided", false);
  if (audioRule_) j["audio_rule"] = *audioRule_;
  if (transientN_) set("transient", "n", *transientN_);
  if (transientM_) set("transient", "m", *transientM_);
  if (tactileSigma_) set("tactile", "sigma", *tactileSigma_);
  if (tactileK_) set("tactile", "k", *tactileK_);
  if (tactileN_) set("tactile", "n", *tactileN_);
  if (tactileBackground_) set("tactile", "background_s", *tactileBackground_);
  if (tactileOneSided_) set("tactile", "two_sided", false);
  if (bins_) set("spectrogram", "bins", *bins_);
  if (frame_) set("spectrogram", "frame_s", *frame_);
  if (hop_) set("spectrogram", "hop_s", *hop_);
  if (window_) set("spectrogram", "window", *window_);
  if (dense_) j["dense_tactile_cloud"] = true;
  if (actuationPointWithoutTouch_) j["actuation_point_without_touch"] = true;
  detectionParamsFromJson(j.dump(), "command line", p);
  return p;
}

}  // namespace actuate
