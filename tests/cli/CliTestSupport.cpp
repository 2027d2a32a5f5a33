#include "CliTestSupport.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace actuate::test {

namespace {

// Removes the scratch folder after a fully passing run; keeps it for inspection otherwise.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!created_) return;
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ec;
      fs::remove_all(workDir(), ec);
    } else {
      std::fprintf(stderr, "CLI test files kept in %s\n", workDir().c_str());
    }
  }
  static bool created_;
};
bool ScratchCleanup::created_ = false;

[[maybe_unused]] ::testing::Environment* const cleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace

std::string quoted(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

CliRun runCli(const std::string& args) {
  const fs::path errFile = workDir() / "stderr.txt";
  const std::string command = quoted(ACTUATE_CLI) + " " + args + " 2>" + quoted(errFile);
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed: " + command);
  std::array<char, 4096> buffer;
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    run.out.append(buffer.data(), got);
  const int status = pclose(pipe);
  run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = readText(errFile);
  return run;
}

const fs::path& workDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(ACTUATE_TEST_WORK_DIR) / ("cli-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    ScratchCleanup::created_ = true;
    return d;
  }();
  return dir;
}

fs::path testFolder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path folder = workDir() / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

const fs::path& simulatedSession() {
  static const fs::path session = [] {
    const fs::path s = workDir() / "drill-session";
    const CliRun run =
        runCli("simulate --object drill --trials 30 --seed 2 --quiet --out " + quoted(s));
    if (run.exitCode != 0) throw std::runtime_error("simulate failed: " + run.err);
    return s;
  }();
  return session;
}

fs::path processedProject() { return workDir() / "project.actuate.json"; }

const CliRun& processedRun() {
  static const CliRun run = [] {
    CliRun r =
        runCli("process " + quoted(simulatedSession()) + " --quiet --out " +
               quoted(workDir() / "processed") + " --save-project " + quoted(processedProject()));
    if (r.exitCode != 0) throw std::runtime_error("process failed: " + r.err);
    return r;
  }();
  return run;
}

const fs::path& processedFolder() {
  static const fs::path out = [] {
    processedRun();
    return workDir() / "processed";
  }();
  return out;
}

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

nlohmann::json readJson(const fs::path& file) { return nlohmann::json::parse(readText(file)); }

std::string plyHeader(const fs::path& file) {
  const std::string text = readText(file);
  const std::size_t end = text.find("end_header\n");
  return end == std::string::npos ? std::string() : text.substr(0, end + 11);
}

std::string sha256sum(const fs::path& file) {
  FILE* pipe = popen(("sha256sum " + quoted(file)).c_str(), "r");
  if (!pipe) return {};
  std::array<char, 65> digest{};
  const std::size_t got = std::fread(digest.data(), 1, 64, pipe);
  pclose(pipe);
  return std::string(digest.data(), got);
}

Eigen::Matrix4d matrixFromJson(const nlohmann::json& rows) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      m(r, c) = rows.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
  return m;
}

}  // namespace actuate::test
