// The session simulator: its sessions follow the recorded-session format, the ground truth agrees
// with what the tactile arrays, poses and microphone recorded, and a seed fixes everything.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "model/Error.h"
#include "sim/SessionSimulator.h"

namespace actuate {
namespace {

std::string testNameOf(const ::testing::TestParamInfo<std::string>& tool) { return tool.param; }

// Short sessions for the per-trial checks. With seed 2 each tool actuates in 6 to 8 of the 25
// trials, so that both kinds of trial are checked (the audio tests assert that there are some).
constexpr int kTrials = 25;
constexpr std::uint64_t kSeed = 2;

// Sessions are cached per (tool, trials, seed) so that tests in one process share them.
const Session& simulated(const std::string& tool, int trials, std::uint64_t seed) {
  static std::map<std::tuple<std::string, int, std::uint64_t>, Session> cache;
  const auto key = std::make_tuple(tool, trials, seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    SimulatorParams params;
    params.trials = trials;
    params.seed = seed;
    it = cache.emplace(key, simulateSession(builtinToolModel(tool), params)).first;
  }
  return it->second;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// First tactile sample at or after t.
std::size_t sampleAt(const TactileData& data, double t) {
  return static_cast<std::size_t>(std::lower_bound(data.times.begin(), data.times.end(), t) -
                                  data.times.begin());
}

// Median of one column over samples [begin, end).
double columnMedian(const TactileData& data, int column, std::size_t begin, std::size_t end) {
  std::vector<double> v;
  for (std::size_t k = begin; k < end && k < data.sampleCount(); ++k)
    v.push_back(data.value(k, column));
  return v.empty() ? 0.0 : median(v);
}

double rms(const std::vector<float>& x, double from, double to, double rate) {
  const std::size_t a = static_cast<std::size_t>(from * rate),
                    b = static_cast<std::size_t>(to * rate);
  double sum = 0;
  for (std::size_t i = a; i < b; ++i) sum += static_cast<double>(x[i]) * x[i];
  return std::sqrt(sum / static_cast<double>(b - a));
}

class SimulatedTool : public ::testing::TestWithParam<std::string> {};

TEST_P(SimulatedTool, FollowsTheSessionFormat) {
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  const bool squeeze = s.behavior == "squeeze";
  EXPECT_EQ(s.object, GetParam());
  EXPECT_EQ(s.behavior, GetParam() == "stapler" ? "press" : "squeeze");
  EXPECT_EQ(s.files.model, GetParam() + ".ply");

  // The hand: f1, f2, f3 (4 x 6, 4.5 mm) and the palm (4 x 6, 9 mm), in that order.
  ASSERT_EQ(s.arrays.size(), 4u);
  const std::vector<std::string> names{"f1", "f2", "f3", "palm"};
  for (std::size_t a = 0; a < 4; ++a) {
    EXPECT_EQ(s.arrays[a].name, names[a]);
    EXPECT_EQ(s.arrays[a].rows, 4);
    EXPECT_EQ(s.arrays[a].cols, 6);
    EXPECT_DOUBLE_EQ(s.arrays[a].pitchX, a == 3 ? 0.009 : 0.0045);
    EXPECT_DOUBLE_EQ(s.arrays[a].pitchY, a == 3 ? 0.009 : 0.0045);
  }
  EXPECT_EQ(s.localizationArrays, squeeze ? names : std::vector<std::string>{"palm"});
  EXPECT_EQ(s.actuationArray, squeeze ? "f3" : "palm");

  // Trials: localize_start < localize_end <= actuate_start < actuate_end, in order, all inside
  // the recording, with the backgrounds (1.0 s tactile, 0.5 s audio) inside the previous gap.
  ASSERT_EQ(s.trials.size(), static_cast<std::size_t>(kTrials));
  const double duration = s.duration();
  EXPECT_GE(s.trials.front().localizeStart, 1.5);
  double previousEnd = 0;
  for (const Trial& t : s.trials) {
    EXPECT_LT(t.localizeStart, t.localizeEnd);
    EXPECT_LE(t.localizeEnd, t.actuateStart);
    EXPECT_LT(t.actuateStart, t.actuateEnd);
    EXPECT_GE(t.localizeStart - previousEnd, 1.5) << "trial " << t.index;
    EXPECT_GE(t.actuateStart - t.localizeStart, 1.5);
    EXPECT_GE(t.actuateEnd - t.actuateStart, 1.5);
    EXPECT_LE(t.actuateEnd - t.actuateStart, 2.0);
    EXPECT_LE(t.actuateStart - t.localizeEnd, 0.1 + 1e-12);
    previousEnd = t.actuateEnd;
  }
  EXPECT_GE(duration - previousEnd, 1.0);

  // Audio: mono 44.1 kHz covering the trials, no clipping in 16-bit PCM.
  EXPECT_DOUBLE_EQ(s.audio.sampleRate, 44100.0);
  EXPECT_EQ(s.audio.channelCount, 1);
  EXPECT_EQ(s.audio.channel, 0);
  const float peak =
      std::abs(*std::max_element(s.audio.samples.begin(), s.audio.samples.end(),
                                 [](float a, float b) { return std::abs(a) < std::abs(b); }));
  // Below the synthesizer's safety clip (0.89), so that nothing was clipped.
  EXPECT_LT(peak, static_cast<float>(AudioSynthParams{}.peakLimit));
  EXPECT_GT(peak, 0.0f);

  // Tactile: strictly increasing times at about 100 Hz over the whole recording.
  const TactileData& tactile = s.tactile;
  EXPECT_EQ(tactile.totalCells, 96);
  ASSERT_EQ(tactile.values.size(), tactile.sampleCount() * 96u);
  EXPECT_GE(tactile.times.front(), 0.0);
  EXPECT_LE(tactile.times.back(), duration);
  EXPECT_GT(tactile.times.back(), duration - 0.05);
  for (std::size_t k = 1; k < tactile.sampleCount(); ++k) {
    ASSERT_GT(tactile.times[k], tactile.times[k - 1]) << "sample " << k;
    ASSERT_LT(tactile.times[k] - tactile.times[k - 1], 0.0125);
  }

  // Poses: every array, 100 Hz, increasing times, unit quaternions, near the robot.
  for (const auto& name : names) {
    ASSERT_EQ(s.poses.count(name), 1u) << name;
    const PoseTrack& track = s.poses.at(name);
    ASSERT_GT(track.size(), static_cast<std::size_t>(duration * 100.0 - 2));
    EXPECT_DOUBLE_EQ(track.times().front(), 0.0);
    EXPECT_GT(track.times().back(), duration - 0.011);
    for (std::size_t k = 0; k < track.size(); ++k) {
      if (k > 0) {
        ASSERT_GT(track.times()[k], track.times()[k - 1]);
      }
      ASSERT_NEAR(track.poses()[k].rotation.norm(), 1.0, 1e-12);
      ASSERT_LT(track.poses()[k].position.norm(), 1.5);
      if (k > 0) {  // an arm moves smoothly: no jumps between 10 ms samples
        ASSERT_LT((track.poses()[k].position - track.poses()[k - 1].position).norm(), 0.01);
        ASSERT_LT(track.poses()[k].rotation.angularDistance(track.poses()[k - 1].rotation),
                  5.0 * M_PI / 180.0);
      }
    }
  }

  // Ground truth for every trial, naming the arrays that really touched.
  ASSERT_TRUE(s.groundTruth.has_value());
  const GroundTruth& truth = *s.groundTruth;
  ASSERT_EQ(truth.trials.size(), s.trials.size());
  const ToolModel tool = builtinToolModel(GetParam());
  EXPECT_EQ(truth.functionalPoint, tool.functionalPoint);
  EXPECT_DOUBLE_EQ(truth.functionalRadius, tool.functionalRadius);
  for (std::size_t i = 0; i < truth.trials.size(); ++i) {
    const GroundTruthTrial& g = truth.trials[i];
    const Trial& t = s.trials[i];
    EXPECT_EQ(g.trial, t.index);
    const std::vector<std::string> expected =
        squeeze ? std::vector<std::string>{"f1", "f2", "f3"} : std::vector<std::string>{"palm"};
    EXPECT_EQ(g.touched, expected);
    ASSERT_EQ(g.contacts.size(), g.touched.size());
    for (const auto& [name, point] : g.contacts) {
      EXPECT_LT(distanceToSurface(tool.mesh, point), 1e-9) << name << " trial " << i;
    }
    ASSERT_TRUE(g.touchTime.has_value());
    // Touch at 60-85 % of the localization stage.
    const double fraction = (*g.touchTime - t.localizeStart) / (t.localizeEnd - t.localizeStart);
    EXPECT_GE(fraction, 0.6 - 1e-9);
    EXPECT_LE(fraction, 0.85 + 1e-9);
    EXPECT_EQ(g.actuationTime.has_value(), g.actuated);
    if (g.actuationTime) {
      EXPECT_GE(*g.actuationTime - t.actuateStart, 0.1 - 1e-9);
      EXPECT_LE(*g.actuationTime - t.actuateStart, 0.4 + 1e-9);
    }
  }
}

TEST_P(SimulatedTool, ModelFromRobotIsARigidPlacementOnTheTable) {
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  const Eigen::Matrix4d m = s.groundTruth->modelFromRobot;
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  // robot_from_model: 0.4-0.8 m in front, |y| <= 0.2 m, on a 0.1 m table, tilted a few degrees.
  const Eigen::Matrix4d robotFromModel = m.inverse();
  const Eigen::Vector3d origin = robotFromModel.topRightCorner<3, 1>();
  EXPECT_GE(origin.x(), 0.4);
  EXPECT_LE(origin.x(), 0.8);
  EXPECT_LE(std::abs(origin.y()), 0.2);
  EXPECT_NEAR(origin.z(), 0.1, 1e-12);
  const Eigen::Vector3d up = robotFromModel.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(up.z(), std::cos(6.0 * M_PI / 180.0));
}

// The cells that a touch really pressed: median over 9 samples around the middle of the actuation
// stage above the median of the 1.0 s before localize_start by a clear margin (the noise is
// 3 units; spurious flickers last at most 3 samples and so cannot move a 9-sample median).
constexpr double kPressedMargin = 25.0;

TEST_P(SimulatedTool, PressedCellsMappedByTheRecordedPosesLieOnTheModel) {
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  const ToolModel tool = builtinToolModel(GetParam());
  const Eigen::Isometry3d modelFromRobot(s.groundTruth->modelFromRobot);
  // Recorded poses carry the arm's bias (3 mm per axis) plus finger bias and jitter; the pads
  // sink in by 1 mm; a cell centroid lies within a pitch of the contact on a curved surface.
  const double bound = 4.0 * 0.003 + 0.0045;
  int checked = 0;
  for (std::size_t i = 0; i < s.trials.size(); ++i) {
    const Trial& trial = s.trials[i];
    const GroundTruthTrial& g = s.groundTruth->trials[i];
    const std::size_t bgBegin = sampleAt(s.tactile, trial.localizeStart - 1.0);
    const std::size_t bgEnd = sampleAt(s.tactile, trial.localizeStart);
    const double middle = 0.5 * (trial.actuateStart + trial.actuateEnd);
    const std::size_t mid = sampleAt(s.tactile, middle);
    for (std::size_t a = 0; a < s.arrays.size(); ++a) {
      const TactileArrayLayout& layout = s.arrays[a];
      const int offset = s.columnOffset(static_cast<int>(a));
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int pressed = 0;
      for (int c = 0; c < layout.cellCount(); ++c) {
        const double background = columnMedian(s.tactile, offset + c, bgBegin, bgEnd);
        const double now = columnMedian(s.tactile, offset + c, mid - 4, mid + 5);
        if (now - background > kPressedMargin) {
          sum += layout.cellCentre(c);
          ++pressed;
        }
      }
      const bool touched =
          std::find(g.touched.begin(), g.touched.end(), layout.name) != g.touched.end();
      if (!touched) {
        EXPECT_EQ(pressed, 0) << layout.name << " trial " << i;
        continue;
      }
      ASSERT_GE(pressed, 3) << layout.name << " trial " << i;
      const Pose pose = s.poses.at(layout.name).at(s.tactile.times[mid]);
      const Eigen::Vector3d robot = pose.apply(sum / pressed);
      const Eigen::Vector3d model = modelFromRobot * robot;
      EXPECT_LT(distanceToSurface(tool.mesh, model), bound) << layout.name << " trial " << i;
      // And near the true contact (the bias also moves it along the surface).
      EXPECT_LT((model - g.contacts.at(layout.name)).norm(), 0.025)
          << layout.name << " trial " << i;
      ++checked;
    }
  }
  EXPECT_GE(checked, kTrials);
}

TEST_P(SimulatedTool, TouchesCoverAtLeastEightCells) {
  // A touch is a patch of cells, not a flicker: at the actuation pressure most touches press 8
  // cells or more (a contact near the pad's edge may press fewer).
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  int touches = 0, large = 0;
  for (std::size_t i = 0; i < s.trials.size(); ++i) {
    const Trial& trial = s.trials[i];
    const std::size_t bgBegin = sampleAt(s.tactile, trial.localizeStart - 1.0);
    const std::size_t bgEnd = sampleAt(s.tactile, trial.localizeStart);
    const std::size_t mid = sampleAt(s.tactile, 0.5 * (trial.actuateStart + trial.actuateEnd));
    for (const auto& name : s.groundTruth->trials[i].touched) {
      const int a = s.arrayIndex(name);
      const int offset = s.columnOffset(a);
      int pressed = 0;
      for (int c = 0; c < s.arrays[static_cast<std::size_t>(a)].cellCount(); ++c) {
        // 5 sigma of the noise: what a detector's threshold would be.
        if (columnMedian(s.tactile, offset + c, mid - 4, mid + 5) -
                columnMedian(s.tactile, offset + c, bgBegin, bgEnd) >
            15.0)
          ++pressed;
      }
      ++touches;
      large += pressed >= 8;
    }
  }
  EXPECT_GE(large, 0.8 * touches) << large << " of " << touches;
}

TEST_P(SimulatedTool, HandIsStillAndUntouchedInTheTactileBackground) {
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  for (const Trial& trial : s.trials) {
    const std::size_t begin = sampleAt(s.tactile, trial.localizeStart - 1.0);
    const std::size_t end = sampleAt(s.tactile, trial.localizeStart);
    for (std::size_t a = 0; a < s.arrays.size(); ++a) {
      const int offset = s.columnOffset(static_cast<int>(a));
      const int cells = s.arrays[a].cellCount();
      std::vector<double> background(static_cast<std::size_t>(cells));
      for (int c = 0; c < cells; ++c)
        background[static_cast<std::size_t>(c)] = columnMedian(s.tactile, offset + c, begin, end);
      // No sample with more cells raised than a spurious flicker has (3).
      for (std::size_t k = begin; k < end; ++k) {
        int raised = 0;
        for (int c = 0; c < cells; ++c)
          raised += s.tactile.value(k, offset + c) - background[static_cast<std::size_t>(c)] > 20.0;
        ASSERT_LE(raised, 3) << s.arrays[a].name << " trial " << trial.index << " t "
                             << s.tactile.times[k];
      }
      // The recorded pose only jitters (0.3 mm): the hand does not move.
      const PoseTrack& track = s.poses.at(s.arrays[a].name);
      Eigen::Vector3d first = Eigen::Vector3d::Zero(), last = Eigen::Vector3d::Zero();
      for (int k = 0; k < 10; ++k) {
        first += track.at(trial.localizeStart - 1.0 + 0.01 * k).position / 10.0;
        last += track.at(trial.localizeStart - 0.1 + 0.01 * k).position / 10.0;
      }
      EXPECT_LT((first - last).norm(), 0.001) << s.arrays[a].name << " trial " << trial.index;
    }
  }
}

// --- Audio: what the event detector downstream relies on ---

void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> step = std::polar(1.0, -2.0 * M_PI / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0);
      for (std::size_t j = 0; j < len / 2; ++j) {
        const auto u = a[i + j], v = a[i + j + len / 2] * w;
        a[i + j] = u + v;
        a[i + j + len / 2] = u - v;
        w *= step;
      }
    }
  }
}

// Power in dB of 256 equal bands over 0-22050 Hz, one 26.6 ms Hann frame from `start`.
std::vector<double> bandPowers(const std::vector<float>& x, std::size_t start) {
  const std::size_t length = 1173;  // 26.6 ms at 44.1 kHz
  std::vector<std::complex<double>> a(2048);
  for (std::size_t i = 0; i < length && start + i < x.size(); ++i)
    a[i] =
        x[start + i] * (0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / (length - 1)));
  fft(a);
  std::vector<double> bands(256, 0.0);
  for (std::size_t k = 0; k < 1024; ++k) bands[k / 4] += std::norm(a[k]);
  for (auto& b : bands) b = 10.0 * std::log10(b + 1e-30);
  return bands;
}

// Over the actuation stage, the largest run of consecutive 13.3 ms frames in which at least a
// third of the bands exceed the background's mean + 2.5 sigma + `extraDb` (background: the
// frames of the 0.5 s before actuate_start).
int longestBroadbandRun(const Session& s, const Trial& trial, double extraDb) {
  const double rate = s.audio.sampleRate;
  const std::size_t length = 1173, hop = 587;
  std::vector<std::vector<double>> background;
  for (auto k = static_cast<std::size_t>((trial.actuateStart - 0.5) * rate);
       k + length <= static_cast<std::size_t>(trial.actuateStart * rate); k += hop)
    background.push_back(bandPowers(s.audio.samples, k));
  std::vector<double> mean(256, 0.0), sigma(256, 0.0);
  for (const auto& f : background)
    for (std::size_t b = 0; b < 256; ++b) mean[b] += f[b] / static_cast<double>(background.size());
  for (const auto& f : background)
    for (std::size_t b = 0; b < 256; ++b)
      sigma[b] += (f[b] - mean[b]) * (f[b] - mean[b]) / static_cast<double>(background.size() - 1);
  int run = 0, longest = 0;
  for (auto k = static_cast<std::size_t>(trial.actuateStart * rate);
       k + length <= static_cast<std::size_t>(trial.actuateEnd * rate); k += hop) {
    const auto f = bandPowers(s.audio.samples, k);
    int raised = 0;
    for (std::size_t b = 0; b < 256; ++b)
      raised += f[b] > mean[b] + 2.5 * std::sqrt(sigma[b]) + extraDb;
    run = raised * 3 >= 256 ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return longest;
}

TEST_P(SimulatedTool, ToolSoundRaisesBroadbandLevelOnlyWhenItActuates) {
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  const double rate = s.audio.sampleRate;
  int actuated = 0, silent = 0;
  for (std::size_t i = 0; i < s.trials.size(); ++i) {
    const Trial& t = s.trials[i];
    const GroundTruthTrial& g = s.groundTruth->trials[i];
    const double background = rms(s.audio.samples, t.actuateStart - 0.5, t.actuateStart, rate);
    const double from = g.actuated ? *g.actuationTime : t.actuateStart + 0.25;
    const double rise =
        20.0 * std::log10(rms(s.audio.samples, from, from + 0.3, rate) / background);
    if (g.actuated) {
      ++actuated;
      EXPECT_GT(rise, 10.0) << "trial " << i;
    } else {
      ++silent;
      EXPECT_LT(std::abs(rise), 3.0) << "trial " << i;
    }
  }
  EXPECT_GE(actuated, 3);
  EXPECT_GE(silent, 3);
}

TEST_P(SimulatedTool, ToolSoundRaisesAThirdOfTheBandsForFiveFrames) {
  const Session& s = simulated(GetParam(), kTrials, kSeed);
  for (std::size_t i = 0; i < s.trials.size(); ++i) {
    if (s.groundTruth->trials[i].actuated) {
      // Well over the threshold: 6 dB above mean + 2.5 sigma.
      EXPECT_GE(longestBroadbandRun(s, s.trials[i], 6.0), 5) << "trial " << i;
    } else {
      // The finger motors and the lab alone never reach it, not even once.
      EXPECT_EQ(longestBroadbandRun(s, s.trials[i], 0.0), 0) << "trial " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Tools, SimulatedTool, ::testing::Values("drill", "flashlight", "stapler"),
                         testNameOf);

// --- Actuation over a full session ---

class ActuationShare : public ::testing::TestWithParam<std::string> {};

TEST_P(ActuationShare, IsSensibleAndFollowsTheToolsRule) {
  const std::string name = GetParam();
  const Session& s = simulated(name, 120, 1);
  const ToolModel tool = builtinToolModel(name);
  const SimulatorParams defaults;
  int actuated = 0;
  double nearActuated = 0, nearSilent = 0;
  for (const GroundTruthTrial& g : s.groundTruth->trials) {
    actuated += g.actuated;
    const double d = (g.contacts.at(s.actuationArray) - tool.functionalPoint).norm();
    (g.actuated ? nearActuated : nearSilent) += d;
    if (name == "drill") {  // the trigger is pulled exactly when f3 is on it
      EXPECT_EQ(g.actuated, d <= defaults.drillTriggerRadius) << "trial " << g.trial << " d " << d;
    }
  }
  const float peak =
      std::abs(*std::max_element(s.audio.samples.begin(), s.audio.samples.end(),
                                 [](float a, float b) { return std::abs(a) < std::abs(b); }));
  EXPECT_LT(peak, static_cast<float>(AudioSynthParams{}.peakLimit)) << "clipped";
  const double share = actuated / 120.0;
  EXPECT_GE(share, 0.10) << name;
  EXPECT_LE(share, 0.45) << name;
  // Actuating trials touch nearer the functional part than the others, on average.
  ASSERT_GT(actuated, 0);
  EXPECT_LT(nearActuated / actuated, 0.7 * nearSilent / (120 - actuated)) << name;
}

INSTANTIATE_TEST_SUITE_P(Tools, ActuationShare, ::testing::Values("drill", "flashlight", "stapler"),
                         testNameOf);

// --- Determinism and parameters ---

void expectIdentical(const Session& a, const Session& b) {
  EXPECT_EQ(a.audio.samples, b.audio.samples);
  EXPECT_EQ(a.tactile.times, b.tactile.times);
  EXPECT_EQ(a.tactile.values, b.tactile.values);
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(a.trials[i].localizeStart, b.trials[i].localizeStart);
    EXPECT_EQ(a.trials[i].localizeEnd, b.trials[i].localizeEnd);
    EXPECT_EQ(a.trials[i].actuateStart, b.trials[i].actuateStart);
    EXPECT_EQ(a.trials[i].actuateEnd, b.trials[i].actuateEnd);
    const auto& ga = a.groundTruth->trials[i];
    const auto& gb = b.groundTruth->trials[i];
    EXPECT_EQ(ga.actuated, gb.actuated);
    EXPECT_EQ(ga.touched, gb.touched);
    EXPECT_EQ(ga.actuationTime, gb.actuationTime);
    EXPECT_EQ(ga.touchTime, gb.touchTime);
    ASSERT_EQ(ga.contacts.size(), gb.contacts.size());
    for (const auto& [name, point] : ga.contacts) EXPECT_EQ(point, gb.contacts.at(name));
  }
  EXPECT_EQ(a.groundTruth->modelFromRobot, b.groundTruth->modelFromRobot);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (const auto& [name, track] : a.poses) {
    const PoseTrack& other = b.poses.at(name);
    ASSERT_EQ(track.times(), other.times());
    for (std::size_t k = 0; k < track.size(); ++k) {
      ASSERT_EQ(track.poses()[k].position, other.poses()[k].position);
      ASSERT_EQ(track.poses()[k].rotation.coeffs(), other.poses()[k].rotation.coeffs());
    }
  }
}

TEST(SessionSimulator, SameSeedGivesTheSameSessionAnotherSeedAnother) {
  SimulatorParams params;
  params.trials = 8;
  params.seed = 7;
  const ToolModel drill = makeDrill();
  const Session a = simulateSession(drill, params);
  const Session b = SessionSimulator(params).run(drill);
  expectIdentical(a, b);

  params.seed = 8;
  const Session c = simulateSession(drill, params);
  EXPECT_NE(a.audio.samples, c.audio.samples);
  EXPECT_NE(a.tactile.values, c.tactile.values);
  EXPECT_NE(a.trials.front().localizeEnd, c.trials.front().localizeEnd);
  EXPECT_NE(a.groundTruth->modelFromRobot, c.groundTruth->modelFromRobot);
}

TEST(SessionSimulator, ReportsProgressUpToOne) {
  SimulatorParams params;
  params.trials = 3;
  std::vector<double> reported;
  simulateSession(makeStapler(), params, [&](double f) { reported.push_back(f); });
  ASSERT_FALSE(reported.empty());
  EXPECT_TRUE(std::is_sorted(reported.begin(), reported.end()));
  EXPECT_GE(reported.front(), 0.0);
  EXPECT_DOUBLE_EQ(reported.back(), 1.0);
}

TEST(SessionSimulator, RejectsInvalidParametersAndTools) {
  SimulatorParams params;
  params.trials = 0;
  EXPECT_THROW(simulateSession(makeDrill(), params), Error);
  params = SimulatorParams{};
  params.localizeMin = 3.0;  // above localizeMax
  EXPECT_THROW(simulateSession(makeDrill(), params), Error);
  // Found by the fuzz harness: at 4 kHz the tools' band filters sit above Nyquist, turn
  // unstable and the recording fills with non-finite samples. Refused; 8 kHz is finite.
  params = SimulatorParams{};
  params.trials = 2;
  params.audioRate = 4000;
  try {
    simulateSession(makeDrill(), params);
    ADD_FAILURE() << "4 kHz accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at least 8000 Hz"), std::string::npos) << e.what();
  }
  params.audioRate = 8000;
  const Session low = simulateSession(makeDrill(), params);
  EXPECT_TRUE(std::all_of(low.audio.samples.begin(), low.audio.samples.end(),
                          [](float x) { return std::isfinite(x); }));
  ToolModel odd = makeDrill();
  odd.behavior = "shake";
  EXPECT_THROW(simulateSession(odd, SimulatorParams{}), Error);
  ToolModel nowhere = makeDrill();
  nowhere.exploreCentre = Eigen::Vector3d(5, 5, 5);  // nothing within exploreRadius
  EXPECT_THROW(simulateSession(nowhere, SimulatorParams{}), Error);
}

TEST(SessionSimulator, SimulatesOtherToolsByTheGenericRule) {
  // A tool that is not built in actuates when the actuation array touches within its
  // functionalRadius of the functional point.
  ToolModel box = makeStapler();
  box.name = "custom";
  box.functionalRadius = 0.03;
  SimulatorParams params;
  params.trials = 12;
  const Session s = simulateSession(box, params);
  for (const GroundTruthTrial& g : s.groundTruth->trials)
    EXPECT_EQ(g.actuated, (g.contacts.at("palm") - box.functionalPoint).norm() <= 0.03);
}

}  // namespace
}  // namespace actuate
