#pragma once
// Facts about a loaded session, for `actuate-cli inspect` and the GUI's session panel.
#include <string>
#include <vector>

#include "Session.h"

namespace actuate {

struct ArraySummary {
  std::string name;
  int rows = 0, cols = 0;
  double pitchX = 0, pitchY = 0;
  std::size_t poseSamples = 0;
  double poseRate = 0;  // mean Hz over the track
};

struct SessionSummary {
  std::string object, behavior, model;
  std::size_t trials = 0;
  double duration = 0;  // s, the audio's length
  double audioRate = 0;
  int audioChannel = 0, audioChannels = 0;
  std::string audioEncoding;
  std::size_t audioSamples = 0;
  std::size_t tactileSamples = 0;
  double tactileRate = 0;  // mean Hz
  double tactileStart = 0, tactileEnd = 0;
  std::vector<ArraySummary> arrays;
  std::vector<std::string> localizationArrays;
  std::string actuationArray;
  double meanTrialLength = 0;  // localize_start to actuate_end, s
  bool hasGroundTruth = false;
  std::size_t groundTruthActuated = 0;
  std::vector<std::string> warnings;
};

SessionSummary summarize(const Session& session);

}  // namespace actuate
