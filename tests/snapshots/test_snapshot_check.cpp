// snapshot_check end to end: its exit status, messages and files, with `cmake -E copy` standing
// in for the renderer (it copies a prepared picture to --output).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ImageCompare.h"
#include "SnapshotTestSupport.h"
#include "SyntheticScene.h"

extern char** environ;

using namespace actuate::snapshot;
using actuate::snapshot::test::testFolder;
namespace fs = std::filesystem;

namespace {

struct CheckRun {
  int exitCode = -1;
  std::string text;  // stdout and stderr together
};

// Runs a command (no shell), its output captured in a file in `folder`.
CheckRun runCommand(const fs::path& folder, std::vector<std::string> words) {
  const fs::path log = folder / "command.log";
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  CheckRun run;
  if (spawned != 0) {
    run.text = "cannot start " + words[0];
    return run;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  run.text = ss.str();
  return run;
}

// Runs snapshot_check with `args`.
CheckRun snapshotCheck(const fs::path& folder, const std::vector<std::string>& args) {
  std::vector<std::string> words = {ACTUATE_SNAPSHOT_CHECK};
  words.insert(words.end(), args.begin(), args.end());
  return runCommand(folder, words);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A folder with a baseline and a "render" to compare with it, and the arguments that check it.
struct Case {
  fs::path folder = testFolder();
  fs::path baseline = folder / "baselines" / "scene.png";
  fs::path rendered = folder / "rendered.png";  // what the command copies to the output
  fs::path output = folder / "output" / "scene.png";
  fs::path diff = folder / "output" / "scene.diff.png";
  fs::path marker = folder / "output" / "scene.failed";

  std::vector<std::string> args(const std::vector<std::string>& command = {},
                                const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> a = {
        "--name",        "scene",       "--baseline", baseline.string(),  "--output",
        output.string(), "--threshold", "0.97",       "--tile-threshold", "0.90"};
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("--");
    if (command.empty()) {
      a.insert(a.end(), {ACTUATE_CMAKE_COMMAND, "-E", "copy", rendered.string(), output.string()});
    } else {
      a.insert(a.end(), command.begin(), command.end());
    }
    return a;
  }
};

SyntheticScene scene(double noise = 0.0) {
  SyntheticScene s;
  s.noiseSigma = noise;
  return s;
}

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SnapshotCheck, MatchingRenderPasses) {
  Case t;
  writeImage(t.baseline, drawSyntheticScene(scene()));
  writeImage(t.rendered, drawSyntheticScene(scene(1.0)));
  const CheckRun run = snapshotCheck(t.folder, t.args());
  EXPECT_EQ(run.exitCode, 0) << run.text;
  EXPECT_TRUE(contains(run.text, "snapshot scene: pass")) << run.text;
  EXPECT_TRUE(contains(run.text, "mean SSIM")) << run.text;
  EXPECT_TRUE(contains(run.text, "worst tile")) << run.text;
  EXPECT_FALSE(fs::exists(t.diff));
  EXPECT_FALSE(fs::exists(t.marker));
}

TEST(SnapshotCheck, MissingBaselineFailsAndKeepsTheOutput) {
  Case t;
  writeImage(t.rendered, drawSyntheticScene(scene()));
  const CheckRun run = snapshotCheck(t.folder, t.args());
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(fs::exists(t.output));
  EXPECT_TRUE(contains(run.text, "no baseline at " + t.baseline.string())) << run.text;
  EXPECT_TRUE(contains(run.text, "output: " + t.output.string())) << run.text;
  EXPECT_TRUE(contains(run.text, "cp " + t.output.string() + " " + t.baseline.string()))
      << run.text;
  EXPECT_EQ(readText(t.marker), "missing-baseline\n");
}

TEST(SnapshotCheck, MismatchFailsAndWritesTheDifference) {
  Case t;
  SyntheticScene recoloured = scene();
  recoloured.changedDisc = 1;
  recoloured.recolour = true;
  writeImage(t.baseline, drawSyntheticScene(scene()));
  writeImage(t.rendered, drawSyntheticScene(recoloured));
  const CheckRun run = snapshotCheck(t.folder, t.args());
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "MISMATCH")) << run.text;
  EXPECT_TRUE(contains(run.text, "(threshold 0.97)")) << run.text;
  EXPECT_TRUE(contains(run.text, "(tile threshold 0.90)")) << run.text;
  EXPECT_TRUE(contains(run.text, "difference: " + t.diff.string())) << run.text;
  EXPECT_TRUE(contains(run.text, "cp " + t.output.string())) << run.text;
  EXPECT_TRUE(fs::exists(t.output));
  ASSERT_TRUE(fs::exists(t.diff));
  EXPECT_EQ(readImage(t.diff).size(), cv::Size(640, 480));
  EXPECT_EQ(readText(t.marker), "mismatch\n");
}

// The mean passes, the worst tile does not: still a mismatch.
TEST(SnapshotCheck, SmallLocalChangeFailsOnTheTile) {
  Case t;
  SyntheticScene large = scene();
  large.size = {1600, 1200};
  const cv::Mat image = drawSyntheticScene(large);
  cv::Mat changed = image.clone();
  cv::rectangle(changed, cv::Rect(700, 900, 40, 40), cv::Scalar(40, 40, 220), cv::FILLED);
  writeImage(t.baseline, image);
  writeImage(t.rendered, changed);
  const CheckRun run = snapshotCheck(t.folder, t.args());
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "(tile threshold 0.90)  BELOW")) << run.text;
  EXPECT_FALSE(contains(run.text, "(threshold 0.97)  BELOW")) << run.text;
}

// --mask leaves a rectangle out: the same 40x40 change passes when it is masked, fails when the
// mask lies beside it (off by its own width), and a bad rectangle is bad usage.
TEST(SnapshotCheck, MaskedRegionIsNotCompared) {
  Case t;
  SyntheticScene large = scene();
  large.size = {1600, 1200};
  const cv::Mat image = drawSyntheticScene(large);
  cv::Mat changed = image.clone();
  cv::rectangle(changed, cv::Rect(700, 900, 40, 40), cv::Scalar(40, 40, 220), cv::FILLED);
  writeImage(t.baseline, image);
  writeImage(t.rendered, changed);
  CheckRun run = snapshotCheck(t.folder, t.args({}, {"--mask", "700,900,40,40"}));
  EXPECT_EQ(run.exitCode, 0) << run.text;
  EXPECT_TRUE(contains(run.text, "masked (not compared): x 700..739, y 900..939")) << run.text;
  EXPECT_TRUE(contains(run.text, "snapshot scene: pass")) << run.text;
  run = snapshotCheck(t.folder, t.args({}, {"--mask", "740,900,40,40"}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "(tile threshold 0.90)  BELOW")) << run.text;
  // Two masks, one beyond the image's edge (clipped): the change is masked by the first.
  run = snapshotCheck(t.folder, t.args({}, {"--mask", "1590,1190,50,50", "--mask", "690,890,60,60"}));
  EXPECT_EQ(run.exitCode, 0) << run.text;
  for (const char* bad : {"700,900,40", "700,900,0,40", "-1,900,40,40", "a,b,c,d", "1,2,3,4,5"}) {
    run = snapshotCheck(t.folder, t.args({}, {"--mask", bad}));
    EXPECT_EQ(run.exitCode, 2) << bad << "\n" << run.text;
    EXPECT_TRUE(contains(run.text, "--mask: ")) << run.text;
  }
}

TEST(SnapshotCheck, SizeMismatchFailsWithBothSizes) {
  Case t;
  SyntheticScene small = scene();
  small.size = {320, 240};
  writeImage(t.baseline, drawSyntheticScene(small));
  writeImage(t.rendered, drawSyntheticScene(scene()));
  const CheckRun run = snapshotCheck(t.folder, t.args());
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "the baseline is 320x240, the output is 640x480")) << run.text;
  EXPECT_EQ(readText(t.marker), "mismatch\n");
}

TEST(SnapshotCheck, FailingCommandFailsWithItsStatus) {
  Case t;
  writeImage(t.baseline, drawSyntheticScene(scene()));
  const CheckRun run = snapshotCheck(t.folder, t.args({ACTUATE_CMAKE_COMMAND, "-E", "false"}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "the command failed with exit status 1")) << run.text;
  EXPECT_FALSE(fs::exists(t.marker));
}

TEST(SnapshotCheck, CommandThatCannotStartFails) {
  Case t;
  const CheckRun run = snapshotCheck(t.folder, t.args({(t.folder / "no-such-renderer").string()}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "cannot run")) << run.text;
  EXPECT_TRUE(contains(run.text, "no-such-renderer")) << run.text;
}

// An output left by an earlier run is removed first, so it is never judged in place of this one.
TEST(SnapshotCheck, CommandThatWritesNothingFailsEvenWithAnOldOutput) {
  Case t;
  writeImage(t.baseline, drawSyntheticScene(scene()));
  writeImage(t.output, drawSyntheticScene(scene()));
  const CheckRun run = snapshotCheck(t.folder, t.args({ACTUATE_CMAKE_COMMAND, "-E", "true"}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "did not write " + t.output.string())) << run.text;
}

TEST(SnapshotCheck, UnreadableOutputFailsNamingIt) {
  Case t;
  writeImage(t.baseline, drawSyntheticScene(scene()));
  std::ofstream(t.rendered) << "not a PNG\n";
  const CheckRun run = snapshotCheck(t.folder, t.args());
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, t.output.string() + ": cannot be read as an image")) << run.text;
}

TEST(SnapshotCheck, ExpectMismatchPassesOnlyOnADifference) {
  Case t;
  SyntheticScene shifted = scene();
  shifted.changedDisc = 3;
  shifted.shift = {10, 0};
  writeImage(t.baseline, drawSyntheticScene(scene()));

  writeImage(t.rendered, drawSyntheticScene(shifted));
  CheckRun run = snapshotCheck(t.folder, t.args({}, {"--expect-mismatch"}));
  EXPECT_EQ(run.exitCode, 0) << run.text;
  EXPECT_TRUE(contains(run.text, "as expected")) << run.text;
  EXPECT_TRUE(fs::exists(t.diff));
  EXPECT_FALSE(fs::exists(t.marker));

  writeImage(t.rendered, drawSyntheticScene(scene(1.0)));
  run = snapshotCheck(t.folder, t.args({}, {"--expect-mismatch"}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "expected to differ")) << run.text;

  // A crash is not the expected difference.
  run = snapshotCheck(t.folder,
                      t.args({ACTUATE_CMAKE_COMMAND, "-E", "false"}, {"--expect-mismatch"}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
}

TEST(SnapshotCheck, ExpectMismatchWithoutBaselineFails) {
  Case t;
  writeImage(t.rendered, drawSyntheticScene(scene()));
  const CheckRun run = snapshotCheck(t.folder, t.args({}, {"--expect-mismatch"}));
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "no baseline at")) << run.text;
  EXPECT_FALSE(fs::exists(t.marker));
}

TEST(SnapshotCheck, BadUsageExitsWithTwo) {
  Case t;
  std::vector<std::string> noName = t.args();
  noName.erase(noName.begin(), noName.begin() + 2);
  CheckRun run = snapshotCheck(t.folder, noName);
  EXPECT_EQ(run.exitCode, 2) << run.text;
  EXPECT_TRUE(contains(run.text, "--name is required")) << run.text;

  std::vector<std::string> noCommand = t.args();
  noCommand.resize(10);  // up to and without "--"
  run = snapshotCheck(t.folder, noCommand);
  EXPECT_EQ(run.exitCode, 2) << run.text;

  std::vector<std::string> badThreshold = t.args();
  badThreshold[7] = "97";
  run = snapshotCheck(t.folder, badThreshold);
  EXPECT_EQ(run.exitCode, 2) << run.text;
  EXPECT_TRUE(contains(run.text, "--threshold: expected an SSIM in (0, 1]")) << run.text;
}

// update-baselines.sh on a hand-made manifest: by default it takes the outputs of failed
// snapshots only; by name, those named; it refuses names that own no baseline.
TEST(UpdateBaselines, CopiesFailedOutputsOrTheNamedOnes) {
  const fs::path folder = testFolder();
  const fs::path out = folder / "output", base = folder / "baselines";
  fs::create_directories(out);
  const fs::path manifest = folder / "snapshots.manifest";
  std::ofstream(manifest) << "# snapshot test\toutput\tbaseline\n"
                          << "failed\t" << (out / "failed.png").string() << "\t"
                          << (base / "failed.png").string() << "\n"
                          << "passed\t" << (out / "passed.png").string() << "\t"
                          << (base / "passed.png").string() << "\n";
  writeImage(out / "failed.png", drawSyntheticScene(scene()));
  writeImage(out / "passed.png", drawSyntheticScene(scene()));
  std::ofstream(out / "failed.failed") << "mismatch\n";
  const std::string script =
      std::string(ACTUATE_SOURCE_DIR) + "/tests/snapshots/update-baselines.sh";

  CheckRun run = runCommand(folder, {"/bin/bash", script, "--manifest", manifest.string()});
  EXPECT_EQ(run.exitCode, 0) << run.text;
  EXPECT_TRUE(fs::exists(base / "failed.png"));
  EXPECT_FALSE(fs::exists(base / "passed.png"));
  EXPECT_FALSE(fs::exists(out / "failed.failed"));
  EXPECT_TRUE(contains(run.text, "Look at every one before committing it")) << run.text;

  run = runCommand(folder, {"/bin/bash", script, "--manifest", manifest.string(), "passed"});
  EXPECT_EQ(run.exitCode, 0) << run.text;
  EXPECT_TRUE(fs::exists(base / "passed.png"));

  run = runCommand(folder, {"/bin/bash", script, "--manifest", manifest.string(), "recoloured"});
  EXPECT_EQ(run.exitCode, 1) << run.text;
  EXPECT_TRUE(contains(run.text, "no snapshot test named recoloured")) << run.text;
}
