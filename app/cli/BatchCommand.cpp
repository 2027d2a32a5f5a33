// actuate-cli batch (SESSION|PROJECT)... --out DIR [--model FILE] [--params FILE] [--jobs N]
//                   [--sweep KEY=V1,V2,...]... [--task-index N] [--list] [--no-snapshot]
// actuate-cli batch --collect DIR
// Every input times every point of the sweep grid, each one `actuate-cli process` run as a child
// process of this same executable (N at a time), into DIR/<session>/<label>/ (docs/batch.md).
// A job writes into a hidden temporary folder that is renamed into place only when the job
// succeeded, so a killed run never leaves a half result that counts as done; a finished result
// is skipped while the hashes its report.json recorded match the inputs and its parameters
// match the job's. Child processes rather than threads: a crash or a runaway allocation in one
// session costs that job, not the run, and the results are byte for byte what `process` writes.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "app/cli/BatchSummary.h"
#include "app/cli/CliCommands.h"
#include "app/cli/Sha256.h"
#ifdef ACTUATE_HAVE_RENDER
#include "widgets/OffscreenRenderer.h"
#endif
#include "io/ParamsJson.h"
#include "io/ProjectFile.h"
#include "io/ResultWriter.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

struct BatchOptions {
  std::vector<std::string> inputs, sweeps;
  std::string out, model, params;
  std::optional<int> jobs;
  std::optional<long> taskIndex;
  bool collect = false, list = false, quiet = false, noSnapshot = false;
};

fs::path absoluteNormal(const fs::path& p) { return fs::absolute(p).lexically_normal(); }

std::string readFileText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file.string(), 0, "", "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFileAtomically(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(tmp.string(), 0, "", "cannot write");
    out << text;
    if (!out) throw FileError(tmp.string(), 0, "", "cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw FileError(file.string(), 0, "", "cannot rename into place: " + ec.message());
}

// One swept parameter: its key path and the values, each already in the JSON type of the
// parameter (checked against the defaults' structure and by the parameters reader).
struct Sweep {
  std::string key;
  std::vector<std::string> texts;
  std::vector<Json> values;
};

// The parameters schema: the JSON of the defaults, whose leaves are the keys that can be swept.
const Json& defaultParamsJson() {
  static const Json j = Json::parse(pipelineParamsToJson(PipelineParams{}));
  return j;
}

std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(key);
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

// Sets `value` at the dotted `key` of `j`, creating the objects on the way.
void setAt(Json& j, const std::string& key, const Json& value) {
  Json* at = &j;
  for (const std::string& part : splitKey(key)) at = &(*at)[part];
  *at = value;
}

Sweep parseSweep(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw Error("--sweep '" + text + "': expected KEY=V1,V2,... (e.g. detection.audio.sigma=2,2.5,3)");
  Sweep s;
  s.key = text.substr(0, eq);
  // The key must name a leaf of the parameters' JSON (the same paths as a --params file).
  const Json* at = &defaultParamsJson();
  std::string known;
  for (const std::string& part : splitKey(s.key)) {
    if (!at->is_object() || !at->contains(part)) {
      std::string keys;
      if (at->is_object())
        for (auto it = at->begin(); it != at->end(); ++it) keys += (keys.empty() ? "" : ", ") + it.key();
      throw Error("--sweep: '" + s.key + "' is not a parameter" +
                  (keys.empty() ? std::string()
                                : " (" + (known.empty() ? std::string("top level") : known) +
                                      " has: " + keys + ")") +
                  "; keys are paths in the parameters JSON, e.g. detection.audio.sigma");
    }
    known += (known.empty() ? "" : ".") + part;
    at = &(*at)[part];
  }
  if (at->is_object() || at->is_array())
    throw Error("--sweep: '" + s.key + "' is not a single value (" +
                (at->is_object() ? "a group" : "a list") + "); sweep one of its keys");
  std::istringstream items(text.substr(eq + 1));
  std::string item;
  std::set<std::string> seen;
  while (std::getline(items, item, ',')) {
    if (item.empty()) throw Error("--sweep '" + text + "': an empty value");
    if (item.find('/') != std::string::npos)
      throw Error("--sweep " + s.key + ": '" + item + "' holds a '/' (values name folders)");
    if (!seen.insert(item).second)
      throw Error("--sweep " + s.key + ": the value '" + item + "' is given twice");
    Json value;
    if (at->is_string()) {
      value = item;
    } else {
      try {
        value = Json::parse(item);
      } catch (const Json::exception&) {
        value = item;  // the reader says what it expected
      }
    }
    // Validate with the parameters reader: its message names the key and the problem.
    Json overlay = Json::object();
    setAt(overlay, s.key, value);
    PipelineParams check;
    pipelineParamsFromJson(overlay.dump(), "--sweep " + s.key + "=" + item, check);
    s.texts.push_back(item);
    s.values.push_back(value);
  }
  return s;
}

struct Input {
  fs::path path;        // as given, absolute
  bool project = false;
  fs::path sessionDir;  // absolute
  std::string name;     // the results' folder DIR/<name>/
  PipelineParams base;  // the project's parameters, or the defaults
  fs::path model;       // the model a job uses (absolute); empty: none found
  bool modelFlag = false;  // from batch --model (passed on to process as --model)
};

struct Job {
  std::size_t index = 0;
  const Input* input = nullptr;
  std::string label;  // "default" without a sweep, else "KEY=V,KEY=V"
  Json sweep = Json::object();
  Json params;  // the whole parameters of the run
  fs::path dir;  // DIR/<name>/<label>
  fs::path tmp() const { return dir.parent_path() / ("." + label + ".tmp"); }
  fs::path paramsFile() const { return dir.parent_path() / ("." + label + ".params.json"); }
  fs::path log() const { return dir.parent_path() / ("." + label + ".log"); }
  std::string title() const { return input->name + "/" + label; }
};

// Folder names: a session's folder name, a project's file name without .actuate.json / .json;
// a name taken by an earlier input gets -2, -3, ... in the order of the command line.
std::string baseName(const Input& in) {
  std::string name = in.path.filename().string();
  if (in.project) {
    for (const char* ext : {".actuate.json", ".json"})
      if (name.size() > std::strlen(ext) &&
          name.compare(name.size() - std::strlen(ext), std::string::npos, ext) == 0) {
        name.resize(name.size() - std::strlen(ext));
        break;
      }
  }
  if (name.empty() || name[0] == '.') name = "_" + name;  // hidden names are never collected
  return name;
}

std::vector<Input> readInputs(const BatchOptions& opt) {
  std::vector<Input> inputs;
  std::set<fs::path> seenPaths;
  std::set<std::string> names;
  PipelineParams fileParams;
  for (const std::string& text : opt.inputs) {
    Input in;
    in.path = absoluteNormal(text);
    if (!in.path.has_filename()) in.path = in.path.parent_path();  // a trailing '/'
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(in.path, ec);
    if (!seenPaths.insert(ec ? in.path : canonical).second) {
      std::cerr << "batch: note: " << text << " is given twice; it runs once\n";
      continue;
    }
    if (fs::is_directory(in.path)) {
      if (!fs::exists(in.path / "session.json"))
        throw FileError(in.path.string(), 0, "", "not a session folder (no session.json)");
      in.sessionDir = in.path;
    } else if (fs::is_regular_file(in.path)) {
      const Project project = readProject(in.path);
      in.project = true;
      in.sessionDir = absoluteNormal(project.session);
      in.base = project.parameters;
      in.model = project.model.empty() ? fs::path() : absoluteNormal(project.model);
      if (!fs::exists(in.sessionDir / "session.json"))
        throw FileError(in.path.string(), 0, "session",
                        in.sessionDir.string() + " is not a session folder (no session.json)");
    } else {
      throw FileError(in.path.string(), 0, "", "neither a session folder nor a project file");
    }
    if (!opt.params.empty())
      pipelineParamsFromJson(readFileText(opt.params), opt.params, in.base);
    // The model, as `process` picks it: --model, the project's, the session manifest's.
    if (!opt.model.empty()) {
      in.model = absoluteNormal(opt.model);
      in.modelFlag = true;
    } else if (in.model.empty()) {
      const fs::path manifest = in.sessionDir / "session.json";
      Json m;
      try {
        m = Json::parse(readFileText(manifest));
      } catch (const Json::exception& e) {
        throw FileError(manifest.string(), 0, "", std::string("invalid JSON: ") + e.what());
      }
      if (m.is_object() && m.contains("model") && m["model"].is_string() &&
          !m["model"].get<std::string>().empty())
        in.model = absoluteNormal(in.sessionDir / m["model"].get<std::string>());
      else
        throw Error("no model for " + in.path.string() +
                    ": give --model FILE (the session's manifest names none)");
    }
    in.name = baseName(in);
    for (int k = 2; names.count(in.name); ++k) in.name = baseName(in) + "-" + std::to_string(k);
    names.insert(in.name);
    inputs.push_back(std::move(in));
  }
  return inputs;
}

// The jobs in their fixed order: input by input (command-line order), and for each the sweep
// grid with the first --sweep varying slowest. --task-index N is the N-th (from 0).
std::vector<Job> planJobs(const std::vector<Input>& inputs, const std::vector<Sweep>& sweeps,
                          const fs::path& out) {
  std::size_t points = 1;
  for (const Sweep& s : sweeps) points *= s.values.size();
  std::vector<Job> jobs;
  for (const Input& in : inputs) {
    for (std::size_t p = 0; p < points; ++p) {
      Job job;
      job.index = jobs.size();
      job.input = &in;
      Json overlay = Json::object();
      std::size_t rest = p;
      std::vector<std::size_t> at(sweeps.size());
      for (std::size_t k = sweeps.size(); k-- > 0;) {
        at[k] = rest % sweeps[k].values.size();
        rest /= sweeps[k].values.size();
      }
      for (std::size_t k = 0; k < sweeps.size(); ++k) {
        job.label += (k ? "," : "") + sweeps[k].key + "=" + sweeps[k].texts[at[k]];
        job.sweep[sweeps[k].key] = sweeps[k].values[at[k]];
        setAt(overlay, sweeps[k].key, sweeps[k].values[at[k]]);
      }
      if (job.label.empty()) job.label = "default";
      PipelineParams params = in.base;
      pipelineParamsFromJson(overlay.dump(), "--sweep", params);
      job.params = Json::parse(pipelineParamsToJson(params));
      job.dir = out / in.name / job.label;
      jobs.push_back(std::move(job));
    }
  }
  return jobs;
}

bool hasGroundTruth(const Job& job) { return fs::exists(job.input->sessionDir / "ground_truth.json"); }

// Empty when the finished result in job.dir matches the job's inputs; else why it does not.
std::string staleReason(const Job& job) {
  const fs::path reportFile = job.dir / "report.json";
  if (!fs::exists(reportFile)) return "not done";
  if (!fs::exists(job.dir / "batch.json")) return "not a batch result";
  Json report;
  try {
    report = Json::parse(readFileText(reportFile));
    const Json& inputs = report.at("inputs");
    if (report.at("parameters") != job.params) return "the parameters changed";
    if (inputs.at("session").at("path").get<std::string>() != job.input->sessionDir.string())
      return "another session";
    bool truthListed = false;
    for (const Json& f : inputs.at("session").at("files")) {
      const fs::path path = f.at("path").get<std::string>();
      truthListed = truthListed || f.at("file") == "ground_truth.json";
      if (!fs::exists(path)) return path.string() + " is gone";
      if (sha256File(path) != f.at("sha256").get<std::string>()) return path.string() + " changed";
    }
    if (truthListed != hasGroundTruth(job)) return "the ground truth appeared or went";
    if (hasGroundTruth(job) && !fs::exists(job.dir / "evaluation.json")) return "no evaluation";
    const Json& model = inputs.at("model");
    if (model.at("path").get<std::string>() != job.input->model.string()) return "another model";
    if (!fs::exists(job.input->model)) return "the model is gone";
    if (sha256File(job.input->model) != model.at("sha256").get<std::string>())
      return "the model changed";
    const Json& project = inputs.at("project");
    if (job.input->project) {
      if (project.is_null()) return "not run from the project";
      if (sha256File(job.input->path) != project.at("sha256").get<std::string>())
        return "the project changed";
    } else if (!project.is_null()) {
      return "run from a project";
    }
  } catch (const Json::exception& e) {
    return std::string("unreadable report.json (") + e.what() + ")";
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

// SIGINT/SIGTERM: stop starting jobs; the loop terminates and awaits the running ones.
volatile std::sig_atomic_t stopSignal = 0;
void onStopSignal(int sig) { stopSignal = sig; }

fs::path selfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the actuate-cli executable (/proc/self/exe): " + ec.message());
  return self;
}

// Starts `exe args...` with stdout to `stdoutFile` and stderr appended to `log`.
pid_t spawn(const fs::path& exe, const std::vector<std::string>& args, const fs::path& stdoutFile,
            const fs::path& log) {
  std::vector<std::string> all{exe.string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("cannot start a job: fork: ") + std::strerror(errno));
  if (pid == 0) {
    const int out = open(stdoutFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (out >= 0) dup2(out, 1);
    if (err >= 0) dup2(err, 2);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execv(all[0].c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

std::string lastLines(const fs::path& file, std::size_t n) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  std::string text;
  for (std::size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i)
    text += "\n    " + lines[i];
  return text;
}

std::string clockText(double seconds) {
  const long s = std::lround(seconds);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return text;
}

// Runs the jobs, `parallel` at a time, until all ran or a stop signal came.
class JobRunner {
 public:
  JobRunner(std::vector<const Job*> jobs, std::size_t parallel, bool snapshots, bool quiet,
            std::size_t total, std::size_t skipped)
      : jobs_(std::move(jobs)), parallel_(std::max<std::size_t>(1, parallel)),
        snapshots_(snapshots), quiet_(quiet), total_(total), done_(skipped),
        exe_(selfExecutable()) {}

  // Returns the number of jobs that failed.
  std::size_t run() {
    start_ = std::chrono::steady_clock::now();
    bool terminated = false;
    while ((next_ < jobs_.size() && !stopSignal) || !running_.empty()) {
      while (!stopSignal && running_.size() < parallel_ && next_ < jobs_.size()) start(*jobs_[next_++]);
      if (stopSignal && !terminated) {
        for (const auto& [pid, slot] : running_) kill(pid, SIGTERM);
        terminated = true;
      }
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid == 0 || (pid < 0 && errno == EINTR)) {
        usleep(20000);
        continue;
      }
      if (pid < 0) break;  // ECHILD: nothing left
      const auto it = running_.find(pid);
      if (it == running_.end()) continue;
      const Slot slot = it->second;
      running_.erase(it);
      finished(slot, WIFEXITED(status) && WEXITSTATUS(status) == 0, status);
    }
    return failed_;
  }

 private:
  enum class Stage { Process, Evaluate };
  struct Slot {
    const Job* job;
    Stage stage;
    std::chrono::steady_clock::time_point started;
  };

  void start(const Job& job) {
    std::error_code ec;
    fs::remove_all(job.tmp(), ec);  // what a killed run left
    fs::create_directories(job.tmp(), ec);
    if (ec) throw FileError(job.tmp().string(), 0, "", "cannot create: " + ec.message());
    writeFileAtomically(job.paramsFile(), job.params.dump(2) + "\n");
    fs::remove(job.log(), ec);
    std::vector<std::string> args{"process"};
    if (job.input->project) {
      args.push_back("--project");
      args.push_back(job.input->path.string());
    } else {
      args.push_back(job.input->sessionDir.string());
    }
    args.insert(args.end(), {"--out", job.tmp().string(), "--params", job.paramsFile().string(),
                             "--quiet"});
    if (job.input->modelFlag) args.insert(args.end(), {"--model", job.input->model.string()});
    if (snapshots_)
      args.insert(args.end(), {"--snapshot", (job.tmp() / "snapshot.png").string(),
                               "--snapshot-size", "480x360"});
    const pid_t pid = spawn(exe_, args, job.tmp() / ".process.out", job.log());
    running_[pid] = {&job, Stage::Process, std::chrono::steady_clock::now()};
  }

  void finished(const Slot& slot, bool ok, int status) {
    const Job& job = *slot.job;
    std::error_code ec;
    if (ok && slot.stage == Stage::Process && hasGroundTruth(job) && !stopSignal) {
      // The ground-truth figures, as `evaluate --json` gives them, beside the result.
      const pid_t pid = spawn(exe_, {"evaluate", job.tmp().string(), "--json"},
                              job.tmp() / "evaluation.json", job.log());
      running_[pid] = {&job, Stage::Evaluate, slot.started};
      return;
    }
    if (ok && (slot.stage == Stage::Evaluate || !hasGroundTruth(job))) {
      try {
        commit(job);
      } catch (const Error& e) {
        ok = false;
        std::cerr << "batch: failed " << job.title() << ": " << e.what() << "\n";
      }
    } else {
      ok = false;
      if (!stopSignal) {
        const std::string how = WIFSIGNALED(status)
                                    ? "killed by signal " + std::to_string(WTERMSIG(status))
                                    : "exit " + std::to_string(WEXITSTATUS(status));
        std::cerr << "batch: failed " << job.title() << " ("
                  << (slot.stage == Stage::Process ? "process" : "evaluate") << ", " << how
                  << "; log " << job.log().string() << "):" << lastLines(job.log(), 3) << "\n";
      }
    }
    if (!ok) {
      fs::remove_all(job.tmp(), ec);
      if (!stopSignal) ++failed_;
      return;
    }
    ++done_;
    ++ran_;
    if (quiet_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - slot.started).count();
    const std::size_t left = jobs_.size() - ran_ - failed_;
    char line[96];
    std::snprintf(line, sizeof line, " (%.1f s); ETA %s", took,
                  clockText(elapsed / static_cast<double>(ran_) * static_cast<double>(left)).c_str());
    std::cerr << "batch: [" << done_ << "/" << total_ << "] done " << job.title() << line << "\n";
  }

  // The finished temporary folder becomes the result: batch.json added, report.json's output
  // paths made to name the final folder, then one rename (an old result is moved aside first).
  void commit(const Job& job) const {
    std::error_code ec;
    fs::remove(job.tmp() / ".process.out", ec);
    Json meta = {{"format", "actuate-batch-result"},
                 {"version", 1},
                 {"session", job.input->name},
                 {"input", job.input->path.string()},
                 {"input_kind", job.input->project ? "project" : "session"},
                 {"label", job.label},
                 {"index", job.index},
                 {"sweep", job.sweep}};
    writeFileAtomically(job.tmp() / "batch.json", meta.dump(2) + "\n");
    const fs::path reportFile = job.tmp() / "report.json";
    Json report = Json::parse(readFileText(reportFile));
    const std::string from = absoluteNormal(job.tmp()).string(), to = job.dir.string();
    for (Json& o : report["outputs"]) {
      std::string p = o["path"].get<std::string>();
      if (p.compare(0, from.size(), from) == 0) o["path"] = to + p.substr(from.size());
    }
    writeJsonFile(report.dump(), reportFile);
    if (fs::exists(job.tmp() / "evaluation.json")) {
      Json ev = Json::parse(readFileText(job.tmp() / "evaluation.json"));
      ev["dir"] = to;
      writeFileAtomically(job.tmp() / "evaluation.json", ev.dump(2) + "\n");
    }
    const fs::path old = job.dir.parent_path() / ("." + job.label + ".old");
    fs::remove_all(old, ec);
    if (fs::exists(job.dir)) {
      fs::rename(job.dir, old, ec);
      if (ec) throw FileError(job.dir.string(), 0, "", "cannot move the old result aside: " + ec.message());
    }
    fs::rename(job.tmp(), job.dir, ec);
    if (ec) throw FileError(job.dir.string(), 0, "", "cannot rename the result into place: " + ec.message());
    fs::remove_all(old, ec);
    fs::remove(job.paramsFile(), ec);
  }

  std::vector<const Job*> jobs_;
  std::size_t parallel_;
  bool snapshots_, quiet_;
  std::size_t total_, done_, ran_ = 0, failed_ = 0, next_ = 0;
  fs::path exe_;
  std::map<pid_t, Slot> running_;
  std::chrono::steady_clock::time_point start_;
};

bool snapshotsAvailable(const BatchOptions& opt) {
#ifdef ACTUATE_HAVE_RENDER
  if (opt.noSnapshot) return false;
  try {
    requireDisplay();
    return true;
  } catch (const Error& e) {
    if (!opt.quiet) std::cerr << "batch: note: no snapshots or plots: " << e.what() << "\n";
    return false;
  }
#else
  (void)opt;
  return false;
#endif
}

void run(const BatchOptions& opt) {
  if (opt.collect) {
    std::string dir = opt.out;
    if (dir.empty() && opt.inputs.size() == 1) dir = opt.inputs[0];
    if (dir.empty() || (!opt.out.empty() && !opt.inputs.empty()))
      throw Error("--collect: give the batch's output folder (batch --collect DIR)");
    if (!fs::is_directory(dir)) throw FileError(dir, 0, "", "not a folder");
    const SummaryFiles s = writeBatchSummary(dir, snapshotsAvailable(opt));
    std::cout << "summary      " << (fs::path(dir) / "summary.csv").string() << ", summary.html: "
              << s.rows << " result(s)" << (s.plots ? ", " + std::to_string(s.plots) + " plot(s)" : "")
              << "\n";
    return;
  }
  if (opt.inputs.empty()) throw Error("no input: give SESSION folders or PROJECT files");
  if (opt.out.empty()) throw Error("no output folder: give --out DIR");
  // Everything is checked before any work: the sweeps, the inputs, the parameters of each job.
  std::vector<Sweep> sweeps;
  std::set<std::string> sweptKeys;
  for (const std::string& text : opt.sweeps) {
    sweeps.push_back(parseSweep(text));
    if (!sweptKeys.insert(sweeps.back().key).second)
      throw Error("--sweep: '" + sweeps.back().key + "' is swept twice");
  }
  const std::vector<Input> inputs = readInputs(opt);
  const fs::path out = absoluteNormal(opt.out);
  const std::vector<Job> jobs = planJobs(inputs, sweeps, out);
  if (opt.list) {
    for (const Job& job : jobs)
      std::cout << job.index << "\t" << job.input->name << "\t" << job.label << "\t"
                << job.input->path.string() << "\n";
    return;
  }
  // The task of a job array: --task-index, else Slurm's SLURM_ARRAY_TASK_ID.
  std::optional<long> task = opt.taskIndex;
  if (!task) {
    if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID"); id && *id) {
      char* end = nullptr;
      const long v = std::strtol(id, &end, 10);
      if (*end || v < 0) throw Error(std::string("SLURM_ARRAY_TASK_ID '") + id + "' is not a task index");
      task = v;
    }
  }
  if (task && static_cast<std::size_t>(*task) >= jobs.size())
    throw Error("task index " + std::to_string(*task) + " is out of range: the batch has " +
                std::to_string(jobs.size()) + " job(s), 0 to " + std::to_string(jobs.size() - 1));

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw FileError(out.string(), 0, "", "cannot create the output folder: " + ec.message());
  // One whole run per folder at a time (array tasks each own one job and take no lock).
  int lockFd = -1;
  if (!task) {
    lockFd = open((out / ".batch.lock").c_str(), O_RDWR | O_CREAT, 0644);
    if (lockFd < 0 || flock(lockFd, LOCK_EX | LOCK_NB) != 0)
      throw FileError(out.string(), 0, "", "another batch run is writing into this folder");
  }
  std::vector<const Job*> todo;
  std::size_t skipped = 0;
  for (const Job& job : jobs) {
    if (task && job.index != static_cast<std::size_t>(*task)) continue;
    fs::create_directories(job.dir.parent_path(), ec);
    const std::string why = staleReason(job);
    if (why.empty()) {
      ++skipped;
      if (!opt.quiet) std::cerr << "batch: skipped " << job.title() << " (up to date)\n";
    } else {
      if (!opt.quiet && why != "not done") std::cerr << "batch: redo " << job.title() << ": " << why << "\n";
      todo.push_back(&job);
    }
  }
  const bool snapshots = snapshotsAvailable(opt);
  const std::size_t total = task ? 1 : jobs.size();
  const std::size_t parallel =
      task ? 1 : opt.jobs ? static_cast<std::size_t>(*opt.jobs)
                          : std::max(1u, std::thread::hardware_concurrency());
  if (!opt.quiet)
    std::cerr << "batch: " << total << " job(s): " << skipped << " up to date, " << todo.size()
              << " to run, " << std::min(parallel, std::max<std::size_t>(todo.size(), 1))
              << " at a time\n";

  struct sigaction action {}, oldInt{}, oldTerm{};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &oldInt);
  sigaction(SIGTERM, &action, &oldTerm);
  stopSignal = 0;
  JobRunner runner(todo, parallel, snapshots, opt.quiet, total, skipped);
  const std::size_t failed = runner.run();
  sigaction(SIGINT, &oldInt, nullptr);
  sigaction(SIGTERM, &oldTerm, nullptr);
  const int stoppedBy = stopSignal;

  if (!task) {
    const SummaryFiles s = writeBatchSummary(out, snapshots);
    std::cout << "summary      " << (out / "summary.csv").string() << ", summary.html: " << s.rows
              << " result(s)" << (s.plots ? ", " + std::to_string(s.plots) + " plot(s)" : "") << "\n";
  }
  if (lockFd >= 0) close(lockFd);
  if (stoppedBy)
    throw Error(std::string("interrupted (") + (stoppedBy == SIGINT ? "SIGINT" : "SIGTERM") +
                "): finished results are kept and the summary lists them; run the same command "
                "again to do the rest");
  if (failed) throw Error(std::to_string(failed) + " job(s) failed (see the messages above)");
}

}  // namespace

void addBatchCommand(CLI::App& app) {
  auto opt = std::make_shared<BatchOptions>();
  auto* cmd = app.add_subcommand(
      "batch", "Process many sessions or projects, over a parameter sweep, and summarise them");
  cmd->add_option("INPUT", opt->inputs, "Session folders and project files");
  cmd->add_option("--out", opt->out, "Output folder: DIR/<session>/<sweep label>/");
  cmd->add_option("--model", opt->model, "Model for every input (default: each one's own)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--params", opt->params, "Parameters file (JSON) over each input's parameters")
      ->check(CLI::ExistingFile);
  cmd->add_option("--jobs", opt->jobs, "Jobs at a time (default: the cores)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--sweep", opt->sweeps,
                  "KEY=V1,V2,...: a parameter (path in the parameters JSON) over values; several "
                  "form a grid")
      ->take_all()
      ->allow_extra_args(false);
  cmd->add_option("--task-index", opt->taskIndex,
                  "Run only job N of the list (from 0; default: $SLURM_ARRAY_TASK_ID when set)")
      ->check(CLI::Range(0L, 100000000L));
  cmd->add_flag("--collect", opt->collect,
                "Write summary.csv and summary.html from the results in the folder");
  cmd->add_flag("--list", opt->list, "Print the jobs (index, session, label, input) and stop");
  cmd->add_flag("--no-snapshot", opt->noSnapshot, "No snapshots (thumbnails) nor plots");
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  cmd->callback([opt] { run(*opt); });
}

}  // namespace actuate
