#pragma once
// Simulates what the robot records while it explores a tool: the object placed on a table in
// front of the robot, trials that touch it (three fingers squeezing, or the palm pressing), the
// tactile arrays' readings, their poses from forward kinematics (with its errors), the microphone
// (background, motors, the tool's own sound when it actuates), and the ground truth.
// Returns the Session in memory; io/ writes it. Deterministic for a seed.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/AudioSynth.h"
#include "model/Session.h"
#include "sim/ToolModel.h"

namespace actuate {

// A touch the robot is told to make (issue 15's closed loop): one array approaches `point`
// along `approach` and touches whatever the true object presents on that line, or nothing.
struct ProbeTouch {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();           // robot frame, m
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();      // unit: from the hand towards the surface
  std::string array;                                         // a tactile array's name
};

struct SimulatorParams {
  int trials = 120;        // behaviour executions
  // Probe trials appended after the `trials` random ones, in order. The object's pose and the
  // earlier trials stay the same for the same seed, so a session can be extended later.
  std::vector<ProbeTouch> probes;
  std::uint64_t seed = 1;  // the whole session follows from it

  // --- Object placement (robot base frame: +x forward, +z up) ---
  double tableHeight = 0.10;        // m, z of the table top
  double objectDistanceMin = 0.40;  // m, x of the model origin
  double objectDistanceMax = 0.80;  // m
  double objectLateral = 0.20;      // m, the model origin's |y| is at most this
  double objectTiltDeg = 2.0;       // deg, sigma of roll and pitch (clamped at 2 sigma): a mat
                                    // or an uneven table; yaw is uniform

  // --- Forward-kinematics error of the recorded poses ---
  double fkPositionSigma = 0.003;     // m per axis, the arm's bias in a trial
  double fkRotationSigmaDeg = 0.5;    // deg per axis, the arm's rotation bias (about the hand)
  double fkBiasCorrelation = 0.8;     // AR(1) coefficient of the bias from one trial to the next
  double fkFingerSigma = 0.0005;      // m per axis, each finger's own bias in a trial
  double fkJitterSigma = 0.0003;      // m per axis, independent per pose sample
  double fkJitterRotationDeg = 0.03;  // deg per axis, independent per pose sample

  // --- Sampling ---
  double audioRate = 44100;        // Hz
  double tactileRate = 100;        // Hz
  double poseRate = 100;           // Hz
  double tactileTimeJitter = 0.1;  // tactile timestamps jitter by up to this fraction of a period

  // --- Timeline (s) ---
  double startQuiet = 2.0;   // before the first localize_start
  double endQuiet = 1.0;     // after the hand is back at rest after the last trial
  double localizeMin = 1.5;  // localization stage duration
  double localizeMax = 2.5;
  double touchFractionMin = 0.60;  // contact happens at this fraction of the stage
  double touchFractionMax = 0.85;
  double stageGapChance = 0.5;  // chance that actuate_start comes after localize_end ...
  double stageGapMax = 0.1;     // ... by up to this much (else they are equal)
  double actuateMin = 1.5;      // actuation stage duration
  double actuateMax = 2.0;
  double retractMin = 0.5;  // after actuate_end: release and back to the approach pose
  double retractMax = 0.8;
  double transitMin = 0.8;  // the arm moves the hand to the next trial's approach pose
  double transitMax = 1.2;
  double restMin = 1.2;       // the hand rests at the approach pose before localize_start:
  double restMax = 1.6;       // longer than the 1.0 s tactile background
  double approachMin = 0.03;  // m, the approach pose is this far back along the normal
  double approachMax = 0.06;
  double transitLift = 0.06;     // m, the arm lifts the hand this much between trials
  double squeezeTravel = 0.001;  // m, the pads sink in this much at the actuation pressure

  // --- Grasp geometry ---
  double fingerSpread = 0.024;         // m, f1 and f2 sit this far apart (squeeze)
  double maxThickness = 0.10;          // m, thicker places cannot be squeezed
  double contactOffsetFraction = 0.7;  // the contact lies within this fraction of the cell extent
  double padTolerance = 0.0015;        // m, surface may rise this much above a pad's plane
  double fingerPadRadius = 0.025;      // m, curvature of a fingertip pad: the surface may rise
  double palmPadRadius = 0.25;         // m, towards its rim by d^2 / (2 radius); palm: nearly flat
  double palmClearanceMin = 0.01;      // m, gap between the palm and the object (squeeze)
  double palmClearanceMax = 0.025;
  double tableClearance = 0.004;  // m, contacts and pads stay this far above the table
  int candidatePoints = 60000;    // surface samples the trial places are drawn from

  // --- Tactile signal (raw units) ---
  double cellOffsetMin = 400;  // per-cell zero-load reading
  double cellOffsetMax = 600;
  double tactileNoise = 3.0;         // sigma of the white noise per reading
  double driftAmplitude = 4.0;       // units, largest slow drift of a cell
  double driftPeriodMin = 120;       // s
  double driftPeriodMax = 480;       // s
  double motionNoise = 1.5;          // sigma of extra noise while the hand moves (vibration)
  double contactAmplitudeMin = 100;  // peak pressure of a touch (localization)
  double contactAmplitudeMax = 180;
  double actuationGainMin = 1.4;  // squeezing harder multiplies it by this
  double actuationGainMax = 1.7;
  double fingerContactRadius = 0.009;  // m, where the pressure profile ends on a finger pad at
                                       // the touch pressure (it grows with the load); a touch
                                       // presses about 10 cells of the 4.5 mm grid
  double palmContactRadius = 0.02;     // m, the same on the palm (9 mm grid)
  double contactRiseMin = 0.03;        // s, pressure rises over this when a pad touches
  double contactRiseMax = 0.06;
  double actuationRamp = 0.3;  // s, pressure rises to the actuation level over this
  double releaseMin = 0.05;    // s, pressure falls to zero over this after actuate_end
  double releaseMax = 0.12;
  double spuriousRate = 0.05;        // per array per second: a few cells flicker ...
  double spuriousAmplitudeMin = 20;  // ... by this much ...
  double spuriousAmplitudeMax = 80;
  int spuriousCellsMax = 3;    // ... on at most this many cells ...
  int spuriousSamplesMax = 3;  // ... for at most this many samples

  // --- When the tool actuates ---
  double drillTriggerRadius = 0.015;      // m, f3's contact this close to the trigger pulls it
  double flashlightSwitchRadius = 0.015;  // m, f3 or its inner link this close presses the switch
  double innerLinkDistance = 0.03;        // m, from f3's contact towards the palm
  double innerLinkReach = 0.005;  // m, the inner link touches where the surface is this near
  double staplerMidpoint = 0.55;  // along the arm (0 centre, 1 functional point): 50 % chance
  double staplerWidth = 0.1;      // logistic width, same normalised units
  // Other tools: the actuation array's contact within the tool's functionalRadius.

  // --- Audio ---
  AudioSynthParams audio;        // levels of background, motors and tool (sampleRate is
                                 // overridden by audioRate)
  double loudnessRangeDb = 6.0;  // the tool's loudness varies uniformly by +- this per trial
  double toolOnsetMin = 0.1;     // s into the actuation stage when the tool's sound starts
  double toolOnsetMax = 0.4;
  double motorWhineMinHz = 1200;  // the finger motors' whine, drawn per trial
  double motorWhineMaxHz = 2500;
};

class SessionSimulator {
 public:
  explicit SessionSimulator(const SimulatorParams& params = {}) : params_(params) {}

  // Simulates one session of `tool` (its behavior decides squeeze or press). Throws
  // actuate::Error when the parameters are invalid or the tool offers no place to touch.
  // `progress` (optional) receives fractions 0..1.
  Session run(const ToolModel& tool, const std::function<void(double)>& progress = {}) const;

  const SimulatorParams& params() const { return params_; }

 private:
  SimulatorParams params_;
};

// Convenience: SessionSimulator(params).run(tool, progress).
Session simulateSession(const ToolModel& tool, const SimulatorParams& params,
                        const std::function<void(double)>& progress = {});

}  // namespace actuate
