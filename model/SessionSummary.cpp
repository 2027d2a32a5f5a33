#include "SessionSummary.h"

namespace actuate {

namespace {
double meanRate(const std::vector<double>& times) {
  if (times.size() < 2) return 0;
  const double span = times.back() - times.front();
  return span > 0 ? (times.size() - 1) / span : 0;
}
}  // namespace

SessionSummary summarize(const Session& s) {
  SessionSummary out;
  out.object = s.object;
  out.behavior = s.behavior;
  out.model = s.files.model;
  out.trials = s.trials.size();
  out.duration = s.duration();
  out.audioRate = s.audio.sampleRate;
  out.audioChannel = s.audio.channel;
  out.audioChannels = s.audio.channelCount;
  out.audioEncoding = s.audio.encoding;
  out.audioSamples = s.audio.samples.size();
  out.tactileSamples = s.tactile.sampleCount();
  out.tactileRate = meanRate(s.tactile.times);
  if (!s.tactile.times.empty()) {
    out.tactileStart = s.tactile.times.front();
    out.tactileEnd = s.tactile.times.back();
  }
  for (const auto& a : s.arrays) {
    ArraySummary as{a.name, a.rows, a.cols, a.pitchX, a.pitchY, 0, 0};
    if (auto it = s.poses.find(a.name); it != s.poses.end()) {
      as.poseSamples = it->second.size();
      as.poseRate = meanRate(it->second.times());
    }
    out.arrays.push_back(as);
  }
  out.localizationArrays = s.localizationArrays;
  out.actuationArray = s.actuationArray;
  double total = 0;
  for (const auto& t : s.trials) total += t.actuateEnd - t.localizeStart;
  out.meanTrialLength = s.trials.empty() ? 0 : total / s.trials.size();
  if (s.groundTruth) {
    out.hasGroundTruth = true;
    for (const auto& t : s.groundTruth->trials) out.groundTruthActuated += t.actuated ? 1 : 0;
  }
  out.warnings = s.warnings;
  return out;
}

}  // namespace actuate
