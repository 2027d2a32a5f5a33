#pragma once
// In-memory form of a recorded session (../shared/session-format.md, version 1).
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "Pose.h"

namespace actuate {

// One rows x cols tactile array. Cell (r, c) has index r * cols + c; its centre in the array's
// own frame is x = (c - (cols-1)/2) * pitchX, y = (r - (rows-1)/2) * pitchY, z = 0.
struct TactileArrayLayout {
  std::string name;
  int rows = 4;
  int cols = 6;
  double pitchX = 0.0045;
  double pitchY = 0.0045;

  int cellCount() const { return rows * cols; }
  Eigen::Vector3d cellCentre(int index) const;
};

// Tactile readings of all arrays: one row per sample, columns ordered array by array as in the
// manifest (array a's cell i is column columnOffset(a) + i).
struct TactileData {
  std::vector<double> times;  // strictly increasing
  std::vector<float> values;  // times.size() x totalCells, row-major
  int totalCells = 0;

  std::size_t sampleCount() const { return times.size(); }
  float value(std::size_t sample, int column) const {
    return values[sample * static_cast<std::size_t>(totalCells) + static_cast<std::size_t>(column)];
  }
};

// The chosen microphone channel of the WAV, as floats in [-1, 1].
struct AudioSignal {
  double sampleRate = 44100.0;
  int channel = 0;        // which channel of the file this is
  int channelCount = 1;   // channels in the file
  std::string encoding;   // "pcm16", "pcm24" or "float32"
  std::vector<float> samples;

  double duration() const { return sampleRate > 0 ? samples.size() / sampleRate : 0.0; }
};

struct Trial {
  int index = 0;
  double localizeStart = 0, localizeEnd = 0, actuateStart = 0, actuateEnd = 0;
};

struct GroundTruthTrial {
  int trial = 0;
  bool actuated = false;
  std::vector<std::string> touched;
  // Simulator extras (optional in the file): true contact points in the model frame per array,
  // and when the tool's sound started.
  std::map<std::string, Eigen::Vector3d> contacts;
  std::optional<double> actuationTime;
  std::optional<double> touchTime;
};

// How `actuate-cli simulate` made the session (optional in the file: "simulator"), so that
// `simulate --extend` can make it again with more probe trials.
struct SimulatorRecord {
  std::uint64_t seed = 1;
  int trials = 0;  // the random ones
  std::string object;  // --object (a built-in tool, or the name given to --model's)
  std::string model;   // --model's mesh file, absolute; empty for a built-in tool
  std::optional<Eigen::Vector3d> functionalPoint;  // --functional-point as given (model frame)
  double functionalRadius = 0, exploreRadius = 0;  // --functional-radius, --explore-radius
  std::string behavior;                             // --behavior; empty: the default
  double fkSigma = 0, fkRotationSigmaDeg = 0, tactileNoise = 0;
  struct Probe {
    Eigen::Vector3d point = Eigen::Vector3d::Zero(), approach = -Eigen::Vector3d::UnitZ();
    std::string array;
  };
  std::vector<Probe> probes;  // the probe trials, in order (robot frame)
};

struct GroundTruth {
  Eigen::Matrix4d modelFromRobot = Eigen::Matrix4d::Identity();
  Eigen::Vector3d functionalPoint = Eigen::Vector3d::Zero();
  double functionalRadius = 0.0;
  std::vector<GroundTruthTrial> trials;
  std::optional<SimulatorRecord> simulator;
};

// File names inside the session folder (relative paths, as the manifest gives them).
struct SessionFiles {
  std::string audio = "audio.wav";
  std::string tactile = "tactile.csv";
  std::string poses = "poses.csv";
  std::string trials = "trials.csv";
  std::string model;  // optional
};

struct Session {
  std::string object;
  std::string behavior;  // "squeeze" or "press"
  std::string notes;
  SessionFiles files;

  AudioSignal audio;
  std::vector<TactileArrayLayout> arrays;
  std::vector<std::string> localizationArrays;
  std::string actuationArray;
  TactileData tactile;
  std::map<std::string, PoseTrack> poses;  // by array name
  std::vector<Trial> trials;
  std::optional<GroundTruth> groundTruth;

  // Manifest keys this version does not know, kept verbatim (JSON text of an object) so that a
  // rewrite preserves them.
  std::string unknownManifestKeys;
  // Non-fatal findings of the reader (e.g. a background window cut short).
  std::vector<std::string> warnings;

  // Index of the array with this name in `arrays`, or -1.
  int arrayIndex(const std::string& name) const;
  // First tactile column of array `index`.
  int columnOffset(int index) const;
  // Duration of the recording: the audio's length.
  double duration() const { return audio.duration(); }
};

}  // namespace actuate
