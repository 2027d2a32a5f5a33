// actuate-cli batch (issue 18): many sessions and a parameter sweep through child `process`
// runs. Ground truth is `process` itself: each batch result must hold what `process` writes for
// the same session and parameters, and the summary what the reports say. Two small simulated
// drill sessions live in folders of the same name (a/drill, b/drill), so the naming rule is
// exercised by every test.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "CliTestSupport.h"

namespace actuate::test {
namespace {

using Json = nlohmann::json;
const std::string kSigma = "detection.audio.sigma";

fs::path simulate(const std::string& folder, int seed) {
  const fs::path s = workDir() / folder / "drill";
  if (fs::exists(s / "session.json")) return s;
  const CliRun run = runCli("simulate --object drill --trials 16 --seed " + std::to_string(seed) +
                            " --quiet --out " + quoted(s));
  if (run.exitCode != 0) throw std::runtime_error("simulate failed: " + run.err);
  return s;
}
fs::path sessionA() { return simulate("a", 2); }
fs::path sessionB() { return simulate("b", 3); }

std::string both() { return quoted(sessionA()) + " " + quoted(sessionB()); }

// The summary as rows of column -> text.
std::vector<std::map<std::string, std::string>> readCsv(const fs::path& file,
                                                        std::vector<std::string>* header = nullptr) {
  std::istringstream in(readText(file));
  std::string line;
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& l) {  // the summary quotes no field of these sessions
    std::vector<std::string> f;
    std::string cell;
    bool quote = false;
    for (char c : l) {
      if (c == '"') quote = !quote;
      else if (c == ',' && !quote) { f.push_back(cell); cell.clear(); }
      else cell += c;
    }
    f.push_back(cell);
    return f;
  };
  while (std::getline(in, line)) {
    if (columns.empty()) {
      columns = split(line);
      continue;
    }
    const auto f = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < columns.size() && i < f.size(); ++i) row[columns[i]] = f[i];
    rows.push_back(row);
  }
  if (header) *header = columns;
  return rows;
}

// report.json without what differs between two runs of the same work: how it was called, how
// long it took, where the outputs were written.
Json comparable(Json report) {
  report.erase("command_line");
  report.erase("timings_s");
  report.erase("outputs");
  report["registration"].erase("seconds");
  report["registration"].erase("field_seconds");
  return report;
}

std::set<std::string> resultFolders(const fs::path& out) {
  std::set<std::string> found;
  for (const auto& s : fs::directory_iterator(out))
    if (s.is_directory() && s.path().filename().string()[0] != '.')
      for (const auto& r : fs::directory_iterator(s.path()))
        if (r.is_directory())
          found.insert(s.path().filename().string() + "/" + r.path().filename().string());
  return found;
}

// The 2 sessions x 2 sigmas batch, run once per test process.
const fs::path& fullRun() {
  static const fs::path out = [] {
    const fs::path o = workDir() / "full";
    const CliRun run = runCli("batch " + both() + " --out " + quoted(o) + " --jobs 2 --no-snapshot --sweep " +
                              kSigma + "=2,12");
    if (run.exitCode != 0) throw std::runtime_error("batch failed: " + run.err);
    return o;
  }();
  return out;
}

TEST(Batch, SweepGivesWhatProcessWritesForEachPoint) {
  const fs::path out = fullRun();
  // Two sessions named "drill": the second input's results go to drill-2 (docs/batch.md).
  EXPECT_EQ(resultFolders(out),
            (std::set<std::string>{"drill/" + kSigma + "=2", "drill/" + kSigma + "=12",
                                   "drill-2/" + kSigma + "=2", "drill-2/" + kSigma + "=12"}));
  const fs::path dir = testFolder();
  for (const auto& [name, session] : {std::pair{"drill", sessionA()}, std::pair{"drill-2", sessionB()}}) {
    for (const char* sigma : {"2", "12"}) {
      const fs::path params = dir / (std::string(name) + sigma + ".json");
      writeText(params, "{\"detection\": {\"audio\": {\"sigma\": " + std::string(sigma) + "}}}");
      const fs::path mine = dir / (std::string(name) + sigma);
      const CliRun run = runCli("process " + quoted(session) + " --quiet --params " +
                                quoted(params) + " --out " + quoted(mine));
      ASSERT_EQ(run.exitCode, 0) << run.err;
      const fs::path theirs = out / name / (kSigma + "=" + sigma);
      for (const char* file :
           {"events.csv", "T.ply", "A_plus.ply", "A_minus.ply", "density.ply", "density.pcd"})
        EXPECT_EQ(readText(theirs / file), readText(mine / file)) << theirs / file;
      Json transform = readJson(theirs / "transform.json"), direct = readJson(mine / "transform.json");
      for (Json* t : {&transform, &direct}) {
        t->erase("seconds");
        t->erase("field_seconds");
      }
      EXPECT_EQ(transform, direct) << theirs;
      EXPECT_EQ(comparable(readJson(theirs / "report.json")), comparable(readJson(mine / "report.json")))
          << theirs;
      EXPECT_DOUBLE_EQ(readJson(theirs / "report.json")["parameters"]["detection"]["audio"]["sigma"]
                           .get<double>(),
                       std::stod(sigma));
      // The report's outputs name the final folder, not the temporary one it was written in.
      // Held in a variable: a range-for over a member of a temporary reads freed memory.
      const Json report = readJson(theirs / "report.json");
      for (const auto& o : report["outputs"])
        EXPECT_EQ(fs::path(o["path"].get<std::string>()).parent_path(), theirs);
      // The ground-truth figures are evaluate's.
      const CliRun ev = runCli("evaluate " + quoted(mine) + " --json");
      ASSERT_EQ(ev.exitCode, 0) << ev.err;
      Json expected = Json::parse(ev.out), got = readJson(theirs / "evaluation.json");
      expected.erase("dir");
      got.erase("dir");
      EXPECT_EQ(got, expected);
    }
  }
  // At sigma 12 no actuation is found in these sessions: the sweep is not a no-op.
  EXPECT_NE(readText(out / "drill" / (kSigma + "=2") / "events.csv"),
            readText(out / "drill" / (kSigma + "=12") / "events.csv"));
}

TEST(Batch, SummaryRowsAreTheReports) {
  const fs::path out = fullRun();
  std::vector<std::string> header;
  const auto rows = readCsv(out / "summary.csv", &header);
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string> first = {"session", "sweep", kSigma, "trials", "actuated",
                                          "touches", "method", "confident", "hypotheses",
                                          "peak_x", "peak_y", "peak_z"};
  ASSERT_GE(header.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(header.begin(), header.begin() + first.size()), first);
  // In job order: input by input, the sweep's values in the order given.
  EXPECT_EQ(rows[0].at("session"), "drill");
  EXPECT_EQ(rows[0].at(kSigma), "2");
  EXPECT_EQ(rows[1].at(kSigma), "12");
  EXPECT_EQ(rows[2].at("session"), "drill-2");
  for (const auto& row : rows) {
    const fs::path folder = out / row.at("session") / row.at("sweep");
    const Json report = readJson(folder / "report.json");
    EXPECT_EQ(row.at("trials"), std::to_string(report["counts"]["trials"].get<int>()));
    EXPECT_EQ(row.at("actuated"), std::to_string(report["counts"]["actuated"].get<int>()));
    int touches = 0;
    for (const auto& t : report["counts"]["touches"]) touches += t.get<int>();
    EXPECT_EQ(row.at("touches"), std::to_string(touches));
    EXPECT_EQ(row.at("method"), report["registration"]["method"].get<std::string>());
    EXPECT_EQ(row.at("confident"), report["registration"]["confident"].get<bool>() ? "true" : "false");
    EXPECT_EQ(row.at("hypotheses"), std::to_string(report["registration"]["hypotheses"].size()));
    const Json& peak = report["density"]["peak"];
    EXPECT_EQ(peak.is_null(), row.at("sweep") == kSigma + "=12");  // nothing actuated there
    for (int k = 0; k < 3; ++k) {
      const std::string cell = row.at(std::string("peak_") + "xyz"[k]);
      if (peak.is_null())
        EXPECT_EQ(cell, "");
      else
        EXPECT_DOUBLE_EQ(std::stod(cell), peak["point"][k].get<double>());
    }
    const Json ev = readJson(folder / "evaluation.json");
    EXPECT_DOUBLE_EQ(std::stod(row.at("registration.rotation_error_deg")),
                     ev["registration"]["rotation_error_deg"].get<double>());
    EXPECT_DOUBLE_EQ(std::stod(row.at("detection.actuation.recall")),
                     ev["detection"]["actuation"]["recall"].get<double>());
    EXPECT_EQ(row.at("detection.touch.arrays.f1.true_positive"),
              std::to_string(ev["detection"]["touch"]["arrays"]["f1"]["true_positive"].get<int>()));
  }
  const std::string html = readText(out / "summary.html");
  EXPECT_NE(html.find("<td class=\"t\">" + kSigma + "=12</td>"), std::string::npos);
}

std::map<std::string, fs::file_time_type> mtimes(const fs::path& out) {
  std::map<std::string, fs::file_time_type> m;
  for (const auto& f : fs::recursive_directory_iterator(out))
    if (f.is_regular_file() && f.path().filename() == "report.json")
      m[fs::relative(f.path(), out).string()] = f.last_write_time();
  return m;
}

TEST(Batch, ResumeSkipsFinishedAndRedoesChanged) {
  const fs::path dir = testFolder();
  const fs::path out = dir / "out";
  const std::string cmd = "batch " + both() + " --out " + quoted(out) + " --no-snapshot --sweep " + kSigma;
  CliRun run = runCli(cmd + "=2,12");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const auto before = mtimes(out);
  ASSERT_EQ(before.size(), 4u);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // mtimes would differ
  run = runCli(cmd + "=2,12");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("4 job(s): 4 up to date, 0 to run"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("skipped drill-2/" + kSigma + "=12 (up to date)"), std::string::npos);
  EXPECT_EQ(mtimes(out), before);

  // Other parameters for sigma=2 only: that one is redone, sigma=3 (not in this run) stays.
  const fs::path params = dir / "params.json";
  writeText(params, "{\"detection\": {\"tactile\": {\"sigma\": 3.0}}}");
  run = runCli("batch " + quoted(sessionA()) + " --out " + quoted(out) + " --no-snapshot --params " +
               quoted(params) + " --sweep " + kSigma + "=2");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("redo drill/" + kSigma + "=2: the parameters changed"), std::string::npos)
      << run.err;
  auto after = mtimes(out);
  EXPECT_NE(after.at("drill/" + kSigma + "=2/report.json"), before.at("drill/" + kSigma + "=2/report.json"));
  EXPECT_EQ(after.at("drill/" + kSigma + "=12/report.json"), before.at("drill/" + kSigma + "=12/report.json"));
  EXPECT_EQ(after.at("drill-2/" + kSigma + "=2/report.json"),
            before.at("drill-2/" + kSigma + "=2/report.json"));
  EXPECT_DOUBLE_EQ(readJson(out / "drill" / (kSigma + "=2") / "report.json")["parameters"]["detection"]
                       ["tactile"]["sigma"].get<double>(), 3.0);

  // A changed input file (the manifest's notes: the hash differs) redoes that session only.
  const fs::path copy = dir / "c" / "drill";
  fs::create_directories(copy.parent_path());
  fs::copy(sessionA(), copy, fs::copy_options::recursive);
  run = runCli("batch " + quoted(copy) + " --out " + quoted(dir / "out2") + " --no-snapshot");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  Json manifest = readJson(copy / "session.json");
  manifest["notes"] = "edited after the run";
  writeText(copy / "session.json", manifest.dump(2));
  run = runCli("batch " + quoted(copy) + " --out " + quoted(dir / "out2") + " --no-snapshot");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("redo drill/default: " + (copy / "session.json").string() + " changed"),
            std::string::npos)
      << run.err;
}

TEST(Batch, HalfWrittenResultIsNotCounted) {
  const fs::path dir = testFolder();
  const fs::path out = dir / "out";
  // What a killed run leaves: the temporary folder with part of the files, and a result folder
  // whose job never committed (no batch.json).
  const fs::path tmp = out / "drill" / ".default.tmp";
  fs::create_directories(tmp);
  writeText(tmp / "report.json", "{\"format\": \"actuate-report\", ");
  CliRun run = runCli("batch --collect " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_EQ(readCsv(out / "summary.csv").size(), 0u);
  run = runCli("batch " + quoted(sessionA()) + " --out " + quoted(out) + " --no-snapshot");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("0 up to date, 1 to run"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(readCsv(out / "summary.csv").size(), 1u);
  // A result folder without its batch.json (not committed by batch) is redone, not trusted.
  fs::remove(out / "drill" / "default" / "batch.json");
  run = runCli("batch " + quoted(sessionA()) + " --out " + quoted(out) + " --no-snapshot");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("redo drill/default: not a batch result"), std::string::npos) << run.err;
  EXPECT_TRUE(fs::exists(out / "drill" / "default" / "batch.json"));
}

TEST(Batch, BadSweepIsRefusedBeforeAnyWork) {
  const fs::path out = testFolder() / "out";
  CliRun run = runCli("batch " + quoted(sessionA()) + " --out " + quoted(out) +
                      " --sweep detection.audio.sigmaa=1,2");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("'detection.audio.sigmaa' is not a parameter"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("sigma"), std::string::npos);  // the keys the group has
  EXPECT_FALSE(fs::exists(out));
  run = runCli("batch " + quoted(sessionA()) + " --out " + quoted(out) + " --sweep detection.audio=1");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("'detection.audio' is not a single value"), std::string::npos) << run.err;
  run = runCli("batch " + quoted(sessionA()) + " --out " + quoted(out) + " --sweep " + kSigma + "=2,abc");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("detection.audio.sigma"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("abc"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Batch, TaskIndexRunsOneJobAndCollectMatchesTheFullRun) {
  const fs::path out = testFolder() / "out";
  const std::string cmd = "batch " + both() + " --out " + quoted(out) + " --no-snapshot --sweep " + kSigma + "=2,12";
  const CliRun list = runCli(cmd + " --list");
  ASSERT_EQ(list.exitCode, 0) << list.err;
  std::vector<std::string> folders;  // job i's result folder, from the list
  std::istringstream lines(list.out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream f(line);
    std::string index, name, label;
    std::getline(f, index, '\t');
    std::getline(f, name, '\t');
    std::getline(f, label, '\t');
    EXPECT_EQ(index, std::to_string(folders.size()));
    folders.push_back(name + "/" + label);
  }
  ASSERT_EQ(folders, (std::vector<std::string>{"drill/" + kSigma + "=2", "drill/" + kSigma + "=12",
                                               "drill-2/" + kSigma + "=2", "drill-2/" + kSigma + "=12"}));
  CliRun run = runCli(cmd + " --task-index 2");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_EQ(resultFolders(out), std::set<std::string>{folders[2]});
  EXPECT_FALSE(fs::exists(out / "summary.csv"));  // the collect job writes it
  // As Slurm runs an array task.
  setenv("SLURM_ARRAY_TASK_ID", "1", 1);
  run = runCli(cmd);
  unsetenv("SLURM_ARRAY_TASK_ID");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_EQ(resultFolders(out), (std::set<std::string>{folders[1], folders[2]}));
  setenv("SLURM_ARRAY_TASK_ID", "4", 1);
  run = runCli(cmd);
  unsetenv("SLURM_ARRAY_TASK_ID");
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("task index 4 is out of range: the batch has 4 job(s)"), std::string::npos)
      << run.err;
  for (const char* i : {"0", "3"}) ASSERT_EQ(runCli(cmd + " --task-index " + i).exitCode, 0);
  run = runCli("batch --collect " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_EQ(readText(out / "summary.csv"), readText(fullRun() / "summary.csv"));
}

TEST(Batch, ProjectAnnotationsApply) {
  const fs::path dir = testFolder();
  // A project on session A that marks trial 0 as not actuated and excludes trial 1.
  const Json project = {{"format", "actuate-project"},
                        {"version", 2},
                        {"session", sessionA().string()},
                        {"annotations",
                         {{{"trial", 0}, {"actuated", false}},
                          {{"trial", 1}, {"exclude", true}}}}};
  const fs::path file = dir / "labelled.actuate.json";
  writeText(file, project.dump(2));
  const fs::path out = dir / "out";
  CliRun run = runCli("batch " + quoted(file) + " " + quoted(sessionA()) + " --out " + quoted(out) +
                      " --no-snapshot");
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const fs::path result = out / "labelled" / "default";
  const CliRun direct = runCli("process --project " + quoted(file) + " --quiet --out " + quoted(dir / "direct"));
  ASSERT_EQ(direct.exitCode, 0) << direct.err;
  EXPECT_EQ(readText(result / "events.csv"), readText(dir / "direct" / "events.csv"));
  const Json report = readJson(result / "report.json");
  EXPECT_EQ(report["annotations"]["from"], "project");
  EXPECT_EQ(report["annotations"]["trials"], 2);
  EXPECT_EQ(report["annotations"]["excluded"], 1);
  EXPECT_EQ(comparable(report), comparable(readJson(dir / "direct" / "report.json")));
  // The session itself, beside it, has no annotations: trial 0 differs between the two.
  EXPECT_EQ(readJson(out / "drill" / "default" / "report.json")["annotations"]["from"], "none");
  EXPECT_NE(readText(result / "events.csv"), readText(out / "drill" / "default" / "events.csv"));
}

TEST(Batch, SigintKeepsFinishedResultsAndASummaryOfThem) {
  const fs::path dir = testFolder();
  const fs::path out = dir / "out";
  const std::string a = sessionA().string(), b = sessionB().string();
  const std::string sweep = kSigma + "=2,12";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string err = (dir / "stderr.txt").string();
    freopen(err.c_str(), "w", stderr);
    freopen((dir / "stdout.txt").c_str(), "w", stdout);
    execl(ACTUATE_CLI, ACTUATE_CLI, "batch", a.c_str(), b.c_str(), "--out", out.c_str(), "--jobs",
          "1", "--no-snapshot", "--sweep", sweep.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the first result to be committed, then interrupt the run while the next one runs.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  bool first = false;
  while (!first && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    first = fs::exists(out / "drill" / (kSigma + "=2") / "batch.json");
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(first) << readText(dir / "stderr.txt");
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(readText(dir / "stderr.txt").find("interrupted (SIGINT)"), std::string::npos)
      << readText(dir / "stderr.txt");
  // The summary lists exactly the finished results; nothing half written is left.
  const auto finished = resultFolders(out);
  EXPECT_GE(finished.size(), 1u);
  EXPECT_LT(finished.size(), 4u);
  const auto rows = readCsv(out / "summary.csv");
  std::set<std::string> listed;
  for (const auto& r : rows) listed.insert(r.at("session") + "/" + r.at("sweep"));
  EXPECT_EQ(listed, finished);
  for (const auto& f : finished)
    for (const char* file : {"report.json", "events.csv", "density.ply", "batch.json", "evaluation.json"})
      EXPECT_TRUE(fs::exists(out / f / file)) << f << "/" << file;
  for (const auto& s : fs::directory_iterator(out)) {
    if (!s.is_directory()) continue;
    for (const auto& e : fs::directory_iterator(s.path()))
      EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
  // Running it again does the rest and keeps what was finished.
  const CliRun again = runCli("batch " + both() + " --out " + quoted(out) + " --no-snapshot --sweep " + sweep);
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_NE(again.err.find(std::to_string(finished.size()) + " up to date"), std::string::npos) << again.err;
  EXPECT_EQ(readCsv(out / "summary.csv").size(), 4u);
}

// With rendering built and a display: a snapshot per result as the table's thumbnail, and the
// figures plotted against the swept value. Without a display: said once, and the run goes on.
TEST(Batch, SnapshotsAndPlotsWhenRenderingIsThere) {
  if (runCli("render --help").exitCode != 0) GTEST_SKIP() << "actuate-cli built without rendering";
  const fs::path dir = testFolder();
  const std::string args = quoted(sessionA()) + " --sweep " + kSigma + "=2,12 --out ";
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  unsetenv("DISPLAY");
  CliRun run = runCli("batch " + args + quoted(dir / "headless"));
  if (display) setenv("DISPLAY", saved.c_str(), 1);
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_NE(run.err.find("no snapshots or plots: rendering needs an X display"), std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(dir / "headless" / "drill" / (kSigma + "=2") / "snapshot.png"));
  EXPECT_FALSE(fs::exists(dir / "headless" / "plots"));
  if (!display) GTEST_SKIP() << "no X display (the suite runs under xvfb-run)";
  const fs::path out = dir / "out";
  run = runCli("batch " + args + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const std::string html = readText(out / "summary.html");
  for (const char* sigma : {"2", "12"}) {
    const std::string png = "drill/" + kSigma + "=" + sigma + "/snapshot.png";
    EXPECT_EQ(readText(out / png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
    EXPECT_NE(html.find("<img class=\"thumb\" src=\"" + png + "\""), std::string::npos) << png;
  }
  for (const char* figure : {"actuated", "registration.rotation_error_deg", "detection.touch.recall"}) {
    const std::string png = "plots/" + kSigma + "--" + figure + ".png";
    EXPECT_EQ(readText(out / png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
    EXPECT_NE(html.find("<img src=\"" + png + "\""), std::string::npos) << png;
  }
}

// A sweep whose values are not numbers (here the audio rule) is plotted by category, its values
// in the sweep's order on the axis.
TEST(Batch, ASweepOfNamesIsPlottedByCategory) {
  if (runCli("render --help").exitCode != 0) GTEST_SKIP() << "actuate-cli built without rendering";
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (the suite runs under xvfb-run)";
  const fs::path out = testFolder() / "out";
  const CliRun run = runCli("batch " + quoted(sessionA()) +
                            " --sweep detection.audio_rule=transient,paper --out " + quoted(out));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const std::string html = readText(out / "summary.html");
  for (const char* figure : {"actuated", "touches", "detection.actuation.recall"}) {
    const std::string png = std::string("plots/detection.audio_rule--") + figure + ".png";
    EXPECT_EQ(readText(out / png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
    EXPECT_NE(html.find("<img src=\"" + png + "\""), std::string::npos) << png;
    EXPECT_NE(html.find(std::string(figure) + " against detection.audio_rule (transient, paper)</figcaption>"),
              std::string::npos)
        << figure;
  }
}

}  // namespace
}  // namespace actuate::test
