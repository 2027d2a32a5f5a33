// actuate-cli import-bag BAG --map MAP.json --out SESSION: a session folder from a ROS 1 bag
// (docs/rosbag.md); import-bag BAG --list [--template FILE]: what the bag holds and a map
// template to start from.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/CliCommands.h"
#include "app/cli/ProgressReporter.h"
#include "io/BagImport.h"
#include "io/ResultWriter.h"
#include "io/RosBag.h"
#include "io/SessionWriter.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

void printTopics(const RosBag& bag, std::ostream& out) {
  const std::vector<BagTopicInfo> topics = bag.topics();
  const double length = static_cast<double>(bag.endNs() - bag.beginNs()) / 1e9;
  out << "bag      " << bag.path().string() << "\n";
  out << "start    " << formatRosTime(bag.beginNs()) << ", " << length << " s, " << topics.size()
      << " topic(s)\n";
  for (const BagTopicInfo& t : topics) {
    char line[512];
    std::snprintf(line, sizeof line, "%-28s %-36s %8zu msgs  %10.3f - %10.3f s%s\n",
                  t.topic.c_str(), t.type.c_str(), t.count,
                  static_cast<double>(t.firstNs - bag.beginNs()) / 1e9,
                  static_cast<double>(t.lastNs - bag.beginNs()) / 1e9,
                  t.hasHeader ? "  header" : "");
    out << line;
    out << "    first " << formatRosTime(t.firstNs) << ", last " << formatRosTime(t.lastNs)
        << "\n";
    const auto list = [&](const char* what, const std::vector<std::string>& fields) {
      if (fields.empty()) return;
      out << "    " << what;
      for (std::size_t i = 0; i < fields.size(); ++i) out << (i ? ", " : " ") << fields[i];
      out << "\n";
    };
    list("numeric:", t.numericFields);
    list("strings:", t.stringFields);
  }
}

fs::path defaultTemplatePath(const fs::path& bag) {
  fs::path p = bag;
  if (p.extension() == ".bag") p.replace_extension();
  return p.string() + ".map.json";
}

}  // namespace

void addImportBagCommand(CLI::App& app) {
  struct Options {
    std::string bag, map, out, templateFile;
    bool list = false, force = false, quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("import-bag", "Write a session folder from a ROS 1 bag and a map");
  cmd->add_option("BAG", opt->bag, "ROS 1 bag")->required();
  auto* list = cmd->add_flag("--list", opt->list,
                             "Print the bag's topics, types, counts and time ranges and write a "
                             "map template");
  cmd->add_option("--template", opt->templateFile,
                  "With --list: where the map template goes (default: BAG's name with .map.json)")
      ->needs(list);
  auto* map = cmd->add_option("--map", opt->map, "Map: a session manifest with a ros section")
                  ->excludes(list);
  auto* out = cmd->add_option("--out", opt->out, "Session folder to write")->excludes(list);
  map->needs(out);
  out->needs(map);
  cmd->add_flag("--force", opt->force,
                "Overwrite a session already in --out (with --list: a map template already there)");
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  cmd->callback([opt] {
    if (opt->list) {
      const RosBag bag(opt->bag);
      printTopics(bag, std::cout);
      const fs::path file =
          opt->templateFile.empty() ? defaultTemplatePath(opt->bag) : fs::path(opt->templateFile);
      // A file there may be the map the user filled in from an earlier template: kept.
      if (fs::exists(file) && !opt->force) {
        std::cout << "map template not written: " << file.string()
                  << " exists (--force replaces it, --template FILE writes elsewhere)\n";
        return;
      }
      writeTextFile(bagMapTemplate(bag), file);
      std::cout << "map template written to " << file.string()
                << " (fill in the ? placeholders)\n";
      return;
    }
    if (opt->map.empty())
      throw CLI::RequiredError("--map and --out (or --list)");
    const fs::path folder = opt->out;
    if (fs::exists(folder / "session.json") && !opt->force)
      throw Error(folder.string() + " already holds a session; use --force to overwrite it");
    const BagImportMap mapFile = readBagMap(opt->map);
    const RosBag bag(opt->bag);
    ProgressReporter report("import-bag", opt->quiet);
    const Session session = importBag(bag, mapFile, [&](std::uint64_t done, std::uint64_t total) {
      return report(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
    });
    for (const std::string& w : session.warnings) std::cerr << "warning: " << w << "\n";
    SessionWriteOptions options;
    options.audioEncoding = session.audio.encoding;
    writeSession(session, folder, options);
    std::cout << "wrote " << folder.string() << ": " << session.trials.size() << " trials, "
              << session.duration() << " s of audio, " << session.tactile.sampleCount()
              << " tactile rows\n";
  });
}

}  // namespace actuate
