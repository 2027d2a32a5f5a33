// actuate-cli detect SESSION [detection flags] [--annotations FILE] --out DIR
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/CliCommands.h"
#include "app/cli/DetectionOptions.h"
#include "app/cli/ProgressReporter.h"
#include "io/EventsWriter.h"
#include "io/ParamsJson.h"
#include "io/SessionReader.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

void addDetectCommand(CLI::App& app) {
  struct Options {
    std::string session, out, annotations;
    bool quiet = false;
    DetectionOptions detection;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "detect", "Find touch and actuation events; write events.csv and the clouds T, A+, A-");
  cmd->add_option("SESSION", opt->session, "Session folder")->required();
  cmd->add_option("--out", opt->out, "Output folder")->required();
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  addAnnotationsOption(*cmd, opt->annotations);
  opt->detection.add(*cmd);
  cmd->callback([opt] {
    const DetectionParams params = opt->detection.resolve();
    const auto t0 = std::chrono::steady_clock::now();
    const Session session = readSession(opt->session);
    for (const auto& w : session.warnings) std::cerr << "warning: " << w << "\n";
    // Checked against the session before the work, so that a wrong trial or array costs nothing.
    const Annotations annotations =
        opt->annotations.empty() ? Annotations{} : readAnnotationsFor(opt->annotations, session);
    const auto t1 = std::chrono::steady_clock::now();
    EventDetectorOptions oneShot;  // one detection: no sorted rows kept (EventDetector.h)
    oneShot.keepSortedRows = false;
    EventDetector detector(session, oneShot);
    ProgressReporter progress("detect", opt->quiet);
    const DetectionResult result = detector.detect(params, annotations, std::ref(progress));
    for (const auto& w : result.warnings) std::cerr << "warning: " << w << "\n";
    const auto t2 = std::chrono::steady_clock::now();

    const fs::path out(opt->out);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw FileError(out.string(), 0, "", "cannot create the output folder: " + ec.message());
    writeEventsCsv(session, result, out / "events.csv");
    writeEventCloudPly(result.clouds.tactile, session, out / "T.ply");
    writeEventCloudPly(result.clouds.positive, session, out / "A_plus.ply");
    writeEventCloudPly(result.clouds.negative, session, out / "A_minus.ply");

    std::size_t actuated = 0, shortBg = 0;
    std::vector<std::size_t> touches(session.arrays.size(), 0);
    for (const auto& t : result.trials) {
      actuated += t.actuated ? 1 : 0;
      shortBg += t.backgroundShort ? 1 : 0;
      for (std::size_t a = 0; a < t.touches.size(); ++a) touches[a] += t.touches[a].touched ? 1 : 0;
    }
    using secs = std::chrono::duration<double>;
    std::cout << "trials      " << result.trials.size() << "\n";
    std::cout << "actuated    " << actuated << " (A+ " << result.clouds.positive.size() << ", A- "
              << result.clouds.negative.size() << ")\n";
    std::cout << "touches    ";
    for (std::size_t a = 0; a < touches.size(); ++a)
      std::cout << " " << session.arrays[a].name << " " << touches[a];
    std::cout << "\nT           " << result.clouds.tactile.size() << " points\n";
    if (!opt->annotations.empty()) {
      const AnnotationCounts& n = result.annotationCounts;
      std::cout << "annotations " << n.trials << " trial(s): " << n.actuated << " actuation, "
                << n.touches << " touch, " << n.excluded << " excluded, " << n.disagreements
                << " disagreeing with the detector\n";
    }
    if (shortBg) std::cout << "short bg    " << shortBg << " trial(s) with a background window cut short\n";
    std::cout << "audio k     " << result.audioK << "\n";
    std::cout << "time        load " << secs(t1 - t0).count() << " s, detect "
              << secs(t2 - t1).count() << " s (spectrogram "
              << detector.lastTimings().spectrogramSeconds << " s)\n";
    std::cout << "written     " << (out / "events.csv").string() << ", T.ply, A_plus.ply, A_minus.ply\n";
  });
}

}  // namespace actuate
