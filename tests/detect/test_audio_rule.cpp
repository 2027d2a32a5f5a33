// The audio rules (docs/detection.md, "Short sounds"): the paper's n consecutive frames, the
// default, and the transient rule's n of m frames for short clicks. Exact frame patterns on the
// synthetic session, the parameters through JSON (params files, project files, the command
// line's route), and the measured recall and precision on simulated short clicks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "SyntheticSession.h"
#include "io/ParamsJson.h"
#include "io/ProjectFile.h"
#include "model/Error.h"
#include "model/EventDetector.h"
#include "sim/ClickSession.h"

using namespace actuate;
using namespace actuate::testing;

namespace {

constexpr int H = kExactHop;

DetectionParams exactParams(AudioRule rule = AudioRule::Paper, int n = 1, int m = 1) {
  DetectionParams p;
  p.spectrogram.frameSeconds = kExactFrame / kExactRate;
  p.spectrogram.hopSeconds = H / kExactRate;
  p.spectrogram.window = WindowKind::Rectangular;
  p.audioRule = rule;
  p.transient.n = n;
  p.transient.m = m;
  return p;
}

// All bands raised so that exactly frames f0 .. f0 + frames - 1 deviate (frames >= 2: with
// frames overlapping by half, every sample lies in two of them). Frame f covers samples
// [f H, f H + 2 H): the burst starts a quarter hop after frame f0 - 1 ends and ends a quarter hop
// before frame f0 + frames begins.
void addBurst(Session& s, std::size_t f0, int frames) {
  const std::size_t begin = (f0 + 1) * H + H / 4;
  const std::size_t end = (f0 + static_cast<std::size_t>(frames)) * H - H / 4;
  raiseBands(s, bandRange(1, 254), 20.0, begin, end);
}

constexpr std::size_t kF0 = 230;  // frame centre at 2.31 s, inside the actuation stage

}  // namespace

TEST(AudioRule, DefaultsAreThePapersRule) {
  const DetectionParams p;
  EXPECT_EQ(p.audioRule, AudioRule::Paper);
  EXPECT_EQ(p.audio.n, 5);
  EXPECT_EQ(p.audio.k, -1);
  EXPECT_EQ(effectiveK(p.audio, 256), 86);
  EXPECT_DOUBLE_EQ(p.audio.sigma, 2.5);
  EXPECT_DOUBLE_EQ(p.audio.backgroundSeconds, 0.5);
  EXPECT_DOUBLE_EQ(p.audio.stdFloor, 0.5);
  EXPECT_TRUE(p.audio.twoSided);
  EXPECT_DOUBLE_EQ(p.spectrogram.frameSeconds, 0.0266);
  EXPECT_DOUBLE_EQ(p.spectrogram.hopSeconds, 0.0133);
  EXPECT_EQ(p.spectrogram.bins, 256);
  EXPECT_EQ(p.transient.n, 1);
  EXPECT_EQ(p.transient.m, 1);
  // A parameters file that does not name the rule keeps the paper's.
  DetectionParams q;
  detectionParamsFromJson(R"({"audio": {"sigma": 3}})", "test", q);
  EXPECT_EQ(q.audioRule, AudioRule::Paper);
}

TEST(AudioRule, TransientRuleFindsShortBurstsThePapersRuleMisses) {
  for (int frames : {2, 3, 4}) {
    Session s = oneTrial();
    addBurst(s, kF0, frames);
    EventDetector detector(s);
    const DetectionResult paper = detector.detect(exactParams());
    EXPECT_FALSE(paper.trials[0].actuated) << frames;
    EXPECT_EQ(paper.trials[0].audioRule, AudioRule::Paper);
    const DetectionResult onset = detector.detect(exactParams(AudioRule::Transient, 1, 1));
    const TrialDetection& t = onset.trials[0];
    ASSERT_TRUE(t.actuated) << frames;
    EXPECT_EQ(t.audioRule, AudioRule::Transient);
    EXPECT_NEAR(t.actuationTime, detector.spectrogram().frameTime(kF0), 1e-9);
    EXPECT_NEAR(t.actuationEndTime, detector.spectrogram().frameTime(kF0), 1e-9);
    EXPECT_EQ(t.actuationDeviatingFrames, 1);
    // 3 of 3 needs three frames.
    EXPECT_EQ(detector.detect(exactParams(AudioRule::Transient, 3, 3)).trials[0].actuated,
              frames >= 3)
        << frames;
  }
}

TEST(AudioRule, NOfMCountsDeviatingFramesWithinTheWindow) {
  // Two bursts of two frames with a gap of two: frames f0, f0+1, f0+4, f0+5 deviate.
  Session s = oneTrial();
  addBurst(s, kF0, 2);
  addBurst(s, kF0 + 4, 2);
  EventDetector detector(s);
  const Spectrogram& S = detector.spectrogram();
  auto run = [&](int n, int m) {
    return detector.detect(exactParams(AudioRule::Transient, n, m)).trials[0];
  };
  detector.prepare(exactParams());
  // 3 deviating frames: f0, f0+1, f0+4 span 5 frames.
  EXPECT_FALSE(run(3, 4).actuated);
  const TrialDetection t = run(3, 5);
  ASSERT_TRUE(t.actuated);
  EXPECT_NEAR(t.actuationTime, S.frameTime(kF0), 1e-9);
  EXPECT_NEAR(t.actuationEndTime, S.frameTime(kF0 + 4), 1e-9);
  EXPECT_EQ(t.actuationDeviatingFrames, 3);
  // 4 of 6: f0 .. f0+5.
  const TrialDetection four = run(4, 6);
  ASSERT_TRUE(four.actuated);
  EXPECT_NEAR(four.actuationEndTime, S.frameTime(kF0 + 5), 1e-9);
  EXPECT_FALSE(run(5, 6).actuated);
  // 2 of 2 is the first burst; m below n counts as n.
  EXPECT_NEAR(run(2, 2).actuationEndTime, S.frameTime(kF0 + 1), 1e-9);
  EXPECT_NEAR(run(2, 1).actuationEndTime, S.frameTime(kF0 + 1), 1e-9);
  // The paper's rule with n = 2 fires on the first burst; its window is n frames.
  DetectionParams paper = exactParams();
  paper.audio.n = 2;
  const TrialDetection p = detector.detect(paper).trials[0];
  ASSERT_TRUE(p.actuated);
  EXPECT_NEAR(p.actuationTime, S.frameTime(kF0), 1e-9);
  EXPECT_NEAR(p.actuationEndTime, S.frameTime(kF0 + 1), 1e-9);
  // Changing the rule re-thresholds only: no new spectrogram or background tables.
  EXPECT_EQ(detector.counters().spectrograms, 1);
  EXPECT_EQ(detector.counters().audioTables, 1);
}

TEST(AudioRuleJson, AProjectFileKeepsTheRule) {
  const auto dir =
      std::filesystem::path(ACTUATE_TEST_WORK_DIR) / ("audio_rule." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Project project;
  project.session = dir / "session";
  project.parameters.detection.audioRule = AudioRule::Transient;
  project.parameters.detection.transient = {2, 3};
  writeProject(project, dir / "p.actuate.json");
  const Project back = readProject(dir / "p.actuate.json");
  EXPECT_EQ(back.parameters.detection.audioRule, AudioRule::Transient);
  EXPECT_EQ(back.parameters.detection.transient, (TransientRuleParams{2, 3}));
  // A project with the defaults reads back the paper's rule.
  project.parameters = {};
  writeProject(project, dir / "q.actuate.json");
  EXPECT_EQ(readProject(dir / "q.actuate.json").parameters.detection.audioRule, AudioRule::Paper);
  std::filesystem::remove_all(dir);
}

TEST(AudioRuleJson, RoundTripsAndRefusesBadValuesNamingTheKey) {
  PipelineParams p;
  p.detection.audioRule = AudioRule::Transient;
  p.detection.transient = {2, 4};
  PipelineParams back;
  pipelineParamsFromJson(pipelineParamsToJson(p), "test", back);
  EXPECT_EQ(back.detection.audioRule, AudioRule::Transient);
  EXPECT_EQ(back.detection.transient.n, 2);
  EXPECT_EQ(back.detection.transient.m, 4);
  // An m below n (the panel's spin boxes can hold one) is written as n, so the file reads back.
  p.detection.transient = {3, 1};
  pipelineParamsFromJson(pipelineParamsToJson(p), "test", back);
  EXPECT_EQ(back.detection.transient.m, 3);
  auto error = [](const std::string& json) {
    DetectionParams d;
    try {
      detectionParamsFromJson(json, "p.json", d);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      error(R"({"detection": {"audio_rule": "clicky"}})")
          .find("p.json: detection.audio_rule: unknown audio rule 'clicky' (paper, transient)"),
      std::string::npos)
      << error(R"({"detection": {"audio_rule": "clicky"}})");
  EXPECT_NE(
      error(R"({"detection": {"audio_rule": 1}})").find("detection.audio_rule: expected a string"),
      std::string::npos);
  EXPECT_NE(error(R"({"detection": {"transient": {"n": 0}}})")
                .find("detection.transient.n: must be at least 1"),
            std::string::npos);
  EXPECT_NE(error(R"({"detection": {"transient": {"n": 3, "m": 2}}})")
                .find("detection.transient.m: must be at least n (3)"),
            std::string::npos);
  EXPECT_NE(error(R"({"detection": {"transient": {"w": 3}}})")
                .find("detection.transient.w: unknown parameter"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"detection": {"transient": 3}})").find("detection.transient: expected an object"),
      std::string::npos);
}

// The measurement of docs/detection.md ("Short sounds"), at the test's size: clicks of 10 to
// 80 ms at three levels, 45 actuated trials per length (15 per level), 15 trials with only the
// squeeze's handling sound. Ground truth from the simulator.
TEST(AudioRuleOnClicks, TransientRuleFindsShortClicksAtThePapersPrecision) {
  struct Counts {
    int actuated = 0, found = 0, unactuated = 0, falseAlarms = 0;
  };
  for (double ms : {10.0, 20.0, 30.0, 50.0, 80.0}) {
    ClickSessionParams cp;
    cp.trials = 60;
    cp.seed = 100 + static_cast<std::uint64_t>(ms);
    cp.clickSeconds = ms / 1000.0;
    cp.clickGainsDb = {-18, -12, -6};
    const Session s = makeClickSession(cp);
    EventDetector detector(s);
    std::map<AudioRule, Counts> counts;
    for (AudioRule rule : {AudioRule::Paper, AudioRule::Transient}) {
      DetectionParams params;
      params.audioRule = rule;
      const DetectionResult r = detector.detect(params);
      Counts& c = counts[rule];
      for (std::size_t t = 0; t < r.trials.size(); ++t) {
        const bool truth = s.groundTruth->trials[t].actuated;
        (truth ? c.actuated : c.unactuated) += 1;
        if (truth) c.found += r.trials[t].actuated;
        if (!truth) c.falseAlarms += r.trials[t].actuated;
        if (truth && r.trials[t].actuated) {
          // The event lies at the click: within a frame before its onset and its end.
          const double onset = *s.groundTruth->trials[t].actuationTime;
          EXPECT_GT(r.trials[t].actuationTime, onset - 0.0266) << ms << " ms, trial " << t;
          EXPECT_LT(r.trials[t].actuationTime, onset + ms / 1000.0 + 0.0133)
              << ms << " ms, trial " << t;
        }
      }
      ASSERT_EQ(c.actuated, 45);
      ASSERT_EQ(c.unactuated, 15);
    }
    const Counts& paper = counts[AudioRule::Paper];
    const Counts& transient = counts[AudioRule::Transient];
    const double paperRecall = double(paper.found) / paper.actuated;
    const double recall = double(transient.found) / transient.actuated;
    // The transient rule: at least 95 % at every length, no false alarm, as the paper's rule.
    EXPECT_GE(recall, 0.95) << ms << " ms";
    EXPECT_EQ(transient.falseAlarms, 0) << ms << " ms";
    EXPECT_EQ(paper.falseAlarms, 0) << ms << " ms";
    // The paper's rule as measured (docs/detection.md): a click shorter than about 40 ms sounds
    // in fewer than 5 frames and is missed; 80 ms clicks are found.
    if (ms <= 30) {
      EXPECT_LE(paperRecall, 0.05) << ms << " ms";
    }
    if (ms >= 80) {
      EXPECT_GE(paperRecall, 0.95) << ms << " ms";
    }
  }
}
