// actuate-cli render (RESULT_DIR | --project FILE) --out snapshot.png [--size WxH] [--view NAME |
//                    --camera FILE] [--colormap NAME] [--color-by F|evidence|spread] [--point-size N]
//                    [--layers a,b,...]
// An offscreen snapshot of what `process` wrote, drawn by the workbench's own scene builder.
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/CliCommands.h"
#include "app/cli/Snapshot.h"
#include "io/ProjectFile.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

struct RenderOptions {
  std::string results, project, out;
  SnapshotOptions snapshot;
};

void run(const RenderOptions& opt) {
  fs::path folder = opt.results;
  if (folder.empty()) {
    if (opt.project.empty()) throw Error("give a RESULT_DIR or --project FILE");
    const Project project = readProject(opt.project);
    if (project.output.empty())
      throw FileError(opt.project, 0, "output", "the project names no output folder to render");
    folder = project.output;
    std::error_code ec;
    if (!fs::exists(folder / "density.ply", ec))
      throw Error(folder.string() + " holds no results yet: run `actuate-cli process --project " +
                  opt.project + "` first");
  }
  std::cout << renderResultSnapshot(folder, opt.snapshot, opt.out) << "\n";
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto opt = std::make_shared<RenderOptions>();
  auto* cmd = app.add_subcommand(
      "render", "Render a result folder offscreen to a PNG (needs X: use xvfb-run without a display)");
  auto* results = cmd->add_option("RESULT_DIR", opt->results, "Output folder of actuate-cli process")
                      ->check(CLI::ExistingDirectory);
  cmd->add_option("--project", opt->project, "Render the project's output folder")
      ->check(CLI::ExistingFile)
      ->excludes(results);
  cmd->add_option("--out", opt->out, "PNG to write")->required();
  opt->snapshot.add(*cmd);
  cmd->callback([opt] { run(*opt); });
}

}  // namespace actuate
