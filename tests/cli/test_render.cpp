// actuate-cli render and process --snapshot, end to end: a PNG of the asked size, the same bytes
// from both commands, a saved camera that renders the same picture again, and clear refusals.
#include <cstdlib>

#include "CliTestSupport.h"

namespace actuate::test {

namespace {

bool haveDisplay() { return std::getenv("DISPLAY") != nullptr; }

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> pngSize(const fs::path& file) {
  const std::string bytes = readText(file);
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0) return {0, 0};
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
  };
  return {static_cast<int>(be32(16)), static_cast<int>(be32(20))};
}

}  // namespace

TEST(Render, WritesAPngOfTheAskedSizeAndTheSameBytesAsProcessSnapshot) {
  if (!haveDisplay()) GTEST_SKIP() << "no X display (the suite runs under xvfb-run)";
  const fs::path dir = testFolder();
  const CliRun render = runCli("render " + quoted(processedFolder()) + " --size 320x240 --out " +
                               quoted(dir / "a.png") + " --save-camera " + quoted(dir / "cam.json"));
  ASSERT_EQ(render.exitCode, 0) << render.err;
  EXPECT_NE(render.out.find("320x240"), std::string::npos) << render.out;
  EXPECT_EQ(pngSize(dir / "a.png"), std::make_pair(320, 240));

  // process --snapshot renders from the files it has just written, as render does.
  const CliRun process = runCli("process " + quoted(simulatedSession()) + " --quiet --out " +
                                quoted(dir / "out") + " --snapshot " + quoted(dir / "b.png") +
                                " --snapshot-size 320x240");
  ASSERT_EQ(process.exitCode, 0) << process.err;
  EXPECT_NE(process.out.find("snapshot"), std::string::npos) << process.out;
  EXPECT_EQ(sha256sum(dir / "a.png"), sha256sum(dir / "b.png"));

  // The saved camera gives the same picture; another view does not.
  ASSERT_EQ(runCli("render " + quoted(processedFolder()) + " --size 320x240 --camera " +
                   quoted(dir / "cam.json") + " --out " + quoted(dir / "c.png")).exitCode, 0);
  EXPECT_EQ(sha256sum(dir / "a.png"), sha256sum(dir / "c.png"));
  ASSERT_EQ(runCli("render " + quoted(processedFolder()) + " --size 320x240 --view top --out " +
                   quoted(dir / "d.png")).exitCode, 0);
  EXPECT_NE(sha256sum(dir / "a.png"), sha256sum(dir / "d.png"));
  // The camera file is the documented JSON.
  const nlohmann::json cam = readJson(dir / "cam.json");
  EXPECT_EQ(cam.at("format"), "actuate-camera");
  EXPECT_EQ(cam.at("position").size(), 3u);
  EXPECT_DOUBLE_EQ(cam.at("view_angle").get<double>(), 30.0);
}

TEST(Render, RefusalsSayWhatIsWrong) {
  const fs::path dir = testFolder();
  const std::string result = quoted(processedFolder());
  const std::string out = " --out " + quoted(dir / "x.png");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {result + " --size 320" + out, "WIDTHxHEIGHT"},
      {result + " --size 0x240" + out, "between 1 and 16384"},
      {result + " --view sideways" + out, "unknown view 'sideways'"},
      {result + " --layers model,heat" + out, "unknown layer 'heat'"},
      {result + " --colormap rainbow" + out, "unknown colour map 'rainbow'"},
      {result + " --range 1,0" + out, "colour range"},
      {result + " --range lots" + out, "range 'lots'"},
      {result + " --background pink" + out, "background 'pink'"},
      {quoted(simulatedSession()) + "" + out, "no density.ply"},
  };
  for (const Case& c : cases) {
    const CliRun run = runCli("render " + c.args);
    EXPECT_EQ(run.exitCode, 1) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.args << "\n" << run.err;
  }
  // A broken camera file names the file and the key.
  writeText(dir / "cam.json", R"({"position": [0, 0], "focal_point": [0, 0, 0], "view_up": [0, 0, 1], "view_angle": 30})");
  const CliRun cam = runCli("render " + result + " --camera " + quoted(dir / "cam.json") + "" + out);
  EXPECT_EQ(cam.exitCode, 1);
  EXPECT_NE(cam.err.find("cam.json: position"), std::string::npos) << cam.err;
}

TEST(Render, ColorByRefusesAnUnknownQuantity) {
  const fs::path dir = testFolder();
  const CliRun run = runCli("render " + quoted(processedFolder()) + " --color-by density --out " +
                            quoted(dir / "x.png"));
  EXPECT_EQ(run.exitCode, 1) << run.err;
  EXPECT_NE(run.err.find("colour by 'density'"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("F, evidence or spread"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// A result folder written before issue 16: density.ply with x y z F n_plus n_minus only.
TEST(Render, ColorBySpreadOnAnOldResultDrawsGreyAndSaysSo) {
  if (!haveDisplay()) GTEST_SKIP() << "no X display (the suite runs under xvfb-run)";
  const fs::path dir = testFolder();
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
                    "property float z\nproperty float F\nproperty int n_plus\nproperty int n_minus\n"
                    "end_header\n";
  for (int i = 0; i < 100; ++i)
    ply += std::to_string(0.01 * (i % 10)) + " " + std::to_string(0.01 * (i / 10)) + " 0 " +
           std::to_string(0.01 * i) + " " + std::to_string(i % 3) + " " + std::to_string(i % 5) + "\n";
  fs::create_directories(dir / "old");
  writeText(dir / "old" / "density.ply", ply);
  const std::string base = "render " + quoted(dir / "old") + " --size 160x120 --out ";
  const CliRun spread = runCli(base + quoted(dir / "spread.png") + " --color-by spread");
  ASSERT_EQ(spread.exitCode, 0) << spread.err;
  EXPECT_NE(spread.err.find("F_spread"), std::string::npos) << spread.err;
  EXPECT_NE(spread.err.find("spread is not available"), std::string::npos) << spread.err;
  EXPECT_NE(spread.out.find("by spread"), std::string::npos) << spread.out;
  // Evidence comes from n+ + n- even in an old file: no warning, and a picture unlike spread's.
  const CliRun evidence = runCli(base + quoted(dir / "evidence.png") + " --color-by evidence");
  ASSERT_EQ(evidence.exitCode, 0) << evidence.err;
  EXPECT_EQ(evidence.err.find("not available"), std::string::npos) << evidence.err;
  EXPECT_NE(sha256sum(dir / "spread.png"), sha256sum(dir / "evidence.png"));
}

TEST(Render, WithoutADisplayItSaysToUseXvfbAndProcessFailsBeforeTheWork) {
  const fs::path dir = testFolder();
  // env -u removes DISPLAY for the one command.
  const CliRun run = [&] {
    const std::string cmd = std::string("env -u DISPLAY ") + ACTUATE_CLI + " render " +
                            quoted(processedFolder()) + " --out " + quoted(dir / "y.png") + " 2>&1";
    CliRun r;
    FILE* pipe = popen(cmd.c_str(), "r");
    char buf[4096];
    std::size_t n;
    while (pipe && (n = fread(buf, 1, sizeof buf, pipe)) > 0) r.err.append(buf, n);
    r.exitCode = pipe ? WEXITSTATUS(pclose(pipe)) : -1;
    return r;
  }();
  EXPECT_EQ(run.exitCode, 1) << run.err;
  EXPECT_NE(run.err.find("xvfb-run"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "y.png"));

  // process --snapshot checks the display first: no output folder is written at all.
  const std::string cmd = std::string("env -u DISPLAY ") + ACTUATE_CLI + " process " +
                          quoted(simulatedSession()) + " --quiet --out " + quoted(dir / "out") +
                          " --snapshot " + quoted(dir / "z.png") + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string text;
  char buf[4096];
  std::size_t n;
  while (pipe && (n = fread(buf, 1, sizeof buf, pipe)) > 0) text.append(buf, n);
  const int code = pipe ? WEXITSTATUS(pclose(pipe)) : -1;
  EXPECT_EQ(code, 1) << text;
  EXPECT_NE(text.find("xvfb-run"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace actuate::test
