// actuate-cli inspect SESSION [--json]: validate a session and print its summary.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/cli/CliCommands.h"
#include "io/SessionReader.h"
#include "model/Error.h"
#include "model/SessionSummary.h"

namespace actuate {

namespace {

nlohmann::ordered_json toJson(const SessionSummary& s) {
  nlohmann::ordered_json j;
  j["valid"] = true;
  j["object"] = s.object;
  j["behavior"] = s.behavior;
  j["model"] = s.model;
  j["trials"] = s.trials;
  j["duration_s"] = s.duration;
  j["mean_trial_s"] = s.meanTrialLength;
  j["audio"] = {{"sample_rate", s.audioRate}, {"channel", s.audioChannel},
                {"channels", s.audioChannels}, {"encoding", s.audioEncoding},
                {"samples", s.audioSamples}};
  j["tactile"] = {{"samples", s.tactileSamples}, {"rate_hz", s.tactileRate},
                  {"start_s", s.tactileStart}, {"end_s", s.tactileEnd}};
  auto arrays = nlohmann::ordered_json::array();
  for (const auto& a : s.arrays)
    arrays.push_back({{"name", a.name}, {"rows", a.rows}, {"cols", a.cols},
                      {"pitch", {a.pitchX, a.pitchY}}, {"pose_samples", a.poseSamples},
                      {"pose_rate_hz", a.poseRate}});
  j["arrays"] = arrays;
  j["localization_arrays"] = s.localizationArrays;
  j["actuation_array"] = s.actuationArray;
  j["ground_truth"] = s.hasGroundTruth;
  if (s.hasGroundTruth) j["ground_truth_actuated"] = s.groundTruthActuated;
  j["warnings"] = s.warnings;
  return j;
}

void printText(const SessionSummary& s, std::ostream& out) {
  char line[256];
  out << "object      " << s.object << " (" << s.behavior << ")\n";
  if (!s.model.empty()) out << "model       " << s.model << "\n";
  std::snprintf(line, sizeof line, "duration    %.2f s, %zu trials (mean %.2f s)\n", s.duration,
                s.trials, s.meanTrialLength);
  out << line;
  std::snprintf(line, sizeof line, "audio       %.0f Hz, channel %d of %d, %s, %zu samples\n",
                s.audioRate, s.audioChannel, s.audioChannels, s.audioEncoding.c_str(),
                s.audioSamples);
  out << line;
  std::snprintf(line, sizeof line, "tactile     %zu samples, %.1f Hz, %.2f to %.2f s\n",
                s.tactileSamples, s.tactileRate, s.tactileStart, s.tactileEnd);
  out << line;
  out << "arrays\n";
  for (const auto& a : s.arrays) {
    std::snprintf(line, sizeof line, "  %-8s %dx%d, pitch %.4f x %.4f m, %zu poses at %.1f Hz\n",
                  a.name.c_str(), a.rows, a.cols, a.pitchX, a.pitchY, a.poseSamples, a.poseRate);
    out << line;
  }
  out << "localize    ";
  for (std::size_t i = 0; i < s.localizationArrays.size(); ++i)
    out << (i ? ", " : "") << s.localizationArrays[i];
  out << "\nactuation   " << s.actuationArray << "\n";
  if (s.hasGroundTruth)
    out << "truth       ground_truth.json: " << s.groundTruthActuated << " of " << s.trials
        << " trials actuated\n";
  out << "warnings    " << s.warnings.size() << "\n";
  for (const auto& w : s.warnings) out << "  warning: " << w << "\n";
}

}  // namespace

void addInspectCommand(CLI::App& app) {
  struct Options {
    std::string session;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("inspect", "Validate a recorded session and print a summary");
  cmd->add_option("SESSION", opt->session, "Session folder")->required();
  cmd->add_flag("--json", opt->json, "Print the summary as JSON");
  cmd->callback([opt] {
    Session session;
    try {
      session = readSession(opt->session);
    } catch (const FileError& e) {
      // With --json the refusal is machine-readable too; the message still goes to stderr.
      if (opt->json)
        std::cout << nlohmann::ordered_json{{"valid", false},
                                            {"error",
                                             {{"file", e.file()},
                                              {"line", e.line()},
                                              {"field", e.field()},
                                              {"problem", e.problem()},
                                              {"message", e.what()}}}}
                         .dump(2)
                  << "\n";
      throw;
    }
    const SessionSummary summary = summarize(session);
    if (opt->json)
      std::cout << toJson(summary).dump(2) << "\n";
    else
      printText(summary, std::cout);
  });
}

}  // namespace actuate
