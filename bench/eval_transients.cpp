// eval_transients: the audio detector on short clicks (a flashlight's switch), the paper's rule
// against the transient rule, per click length and level, on sessions from sim/ClickSession.
//
//   build/bench/eval_transients [--trials N] [--seed S] [--lengths MS,MS,...] [--gains DB,DB,...]
//                               [--handling-db DB] [--rate HZ] [--write DIR] [--decisions FILE]
//
// --write DIR also writes each session (DIR/click-<ms>ms) so that tests/data/reference_detector.py
// can run on the same files. Prints one table row per click length and level.
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>

#include "io/SessionWriter.h"
#include "model/EventDetector.h"
#include "sim/ClickSession.h"

using namespace actuate;

int main(int argc, char** argv) {
  int trials = 160;
  std::uint64_t seed = 11;
  std::string write, decisionsFile;
  ClickSessionParams base;
  std::vector<double> lengthsMs{10, 20, 30, 50, 80};
  auto list = [](char* text) {
    std::vector<double> out;
    for (char* t = std::strtok(text, ","); t; t = std::strtok(nullptr, ","))
      out.push_back(std::atof(t));
    return out;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--trials" && i + 1 < argc)
      trials = std::atoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--write" && i + 1 < argc)
      write = argv[++i];
    else if (a == "--handling-db" && i + 1 < argc)
      base.handlingGainDb = std::atof(argv[++i]);
    else if (a == "--gains" && i + 1 < argc)
      base.clickGainsDb = list(argv[++i]);
    else if (a == "--lengths" && i + 1 < argc)
      lengthsMs = list(argv[++i]);
    else if (a == "--decisions" && i + 1 < argc)
      decisionsFile = argv[++i];
    else if (a == "--rate" && i + 1 < argc)
      base.audioRate = std::atof(argv[++i]);
    else {
      std::cerr
          << "usage: eval_transients [--trials N] [--seed S] [--gains DB,...] "
             "[--lengths MS,...] [--handling-db DB] [--rate HZ] [--write DIR] [--decisions FILE]\n";
      return 2;
    }
  }
  // --decisions: one row per session, rule and trial, to compare with reference_detector.py.
  std::ofstream decisions;
  if (!decisionsFile.empty()) {
    decisions.open(decisionsFile);
    decisions << "length_ms,rule,trial,truth,decision,time\n";
  }
  base.trials = trials;
  std::cout << "length_ms,gain_db,rule,actuated,found,recall,unactuated,false_alarms\n";
  for (double ms : lengthsMs) {
    ClickSessionParams p = base;
    p.clickSeconds = ms / 1000.0;
    p.seed = seed + static_cast<std::uint64_t>(ms);
    const Session s = makeClickSession(p);
    if (!write.empty())
      writeSession(s, std::filesystem::path(write) / ("click-" + std::to_string(int(ms)) + "ms"));
    EventDetector detector(s);
    for (AudioRule rule : {AudioRule::Paper, AudioRule::Transient}) {
      DetectionParams params;
      params.audioRule = rule;
      const DetectionResult r = detector.detect(params);
      std::map<double, std::pair<int, int>> perGain;  // gain -> (actuated, found)
      int unactuated = 0, falseAlarms = 0, actuatedSoFar = 0;
      for (std::size_t t = 0; t < r.trials.size(); ++t) {
        const bool truth = s.groundTruth->trials[t].actuated;
        if (decisions.is_open()) {
          decisions << ms << "," << toString(rule) << "," << t << "," << truth << ","
                    << r.trials[t].actuated << ",";
          if (r.trials[t].actuated)
            decisions << std::fixed << std::setprecision(4) << r.trials[t].actuationTime
                      << std::defaultfloat;
          decisions << "\n";
        }
        if (!truth) {
          ++unactuated;
          falseAlarms += r.trials[t].actuated;
          continue;
        }
        const double gain =
            p.clickGainsDb[static_cast<std::size_t>(actuatedSoFar++) % p.clickGainsDb.size()];
        auto& g = perGain[gain];
        ++g.first;
        g.second += r.trials[t].actuated;
      }
      for (const auto& [gain, g] : perGain)
        std::cout << ms << "," << gain << "," << toString(rule) << "," << g.first << "," << g.second
                  << "," << std::fixed << std::setprecision(3) << double(g.second) / g.first
                  << std::defaultfloat << "," << unactuated << "," << falseAlarms << "\n";
    }
  }
  return 0;
}
