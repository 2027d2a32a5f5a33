// actuate-cli register SOURCE TARGET [--method global|sac-ia+icp|fpcs+icp|icp]
//                      [--no-normals] [--seed-transform FILE |
//                      --seed-pairs FILE] [--params FILE] [registration flags] --out FILE
// Registers any two clouds (PCD, PLY, or meshes sampled to clouds): the same engine as the
// pipeline's event-cloud registration, for checking it on known data or aligning scans.
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/cli/CliCommands.h"
#include "app/cli/ProgressReporter.h"
#include "app/cli/RegistrationOptions.h"
#include "app/cli/Sha256.h"
#include "io/ModelIO.h"
#include "io/TransformFile.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

LoadedModel loadCloud(const std::string& file, const SamplingOptions& sampling, const char* role) {
  ModelLoadOptions options;
  options.sampling = sampling;
  LoadedModel m = loadModel(file, options);
  for (const auto& w : m.warnings) std::cerr << "warning: " << w << "\n";
  std::cout << role << "  " << file << ": " << m.cloud.size() << " points"
            << (m.mesh ? " sampled from the mesh" : "") << "\n";
  return m;
}

}  // namespace

void addRegisterCommand(CLI::App& app) {
  struct Options {
    std::string source, target, out;
    SamplingOptions sampling;
    bool quiet = false;
    RegistrationOptions registration;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "register", "Register a source cloud onto a target cloud; write the transform as JSON");
  cmd->add_option("SOURCE", opt->source, "Source cloud or mesh (PCD, PLY, OBJ, STL, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("TARGET", opt->target, "Target cloud or mesh")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", opt->out, "Transform file to write (JSON)")->required();
  cmd->add_option("--sample-points", opt->sampling.count, "Points sampled from a mesh")
      ->capture_default_str()
      ->check(CLI::Range(3, 10000000));
  cmd->add_option("--sample-seed", opt->sampling.seed, "Seed of the mesh sampling")
      ->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "No progress on stderr");
  opt->registration.add(*cmd, false);
  cmd->callback([opt] {
    const RegistrationParams params = opt->registration.resolveRegistration();
    const ManualSeed seed = opt->registration.seed().value_or(ManualSeed{});
    const LoadedModel source = loadCloud(opt->source, opt->sampling, "source");
    const LoadedModel target = loadCloud(opt->target, opt->sampling, "target");

    Registration registration;
    try {
      registration.setTarget(target.cloud);
    } catch (const Error& e) {
      throw FileError(opt->target, 0, "", e.what());
    }
    TransformRecord record;
    record.params = params;
    record.initialFrom = initialFrom(seed, params);
    ProgressReporter progress("register", opt->quiet);
    Eigen::Matrix4d start;
    if (!seed.pairs.empty())
      start = fitRigidFromPairs(seed.pairs).transform;
    else if (seed.transform)
      start = *seed.transform;
    const bool global = seed.empty() && params.method == RegistrationParams::Method::Global;
    if (global) {
      // Two clouds carry no poses: the global search scores the points, and the source's
      // normals when its file has them (as contact normals), but never free space.
      RegistrationInput input;
      input.contacts = source.cloud;
      record.result = registration.align(input, params, nullptr, std::ref(progress));
      const std::string note = source.cloud.hasNormals()
                                   ? "global: points and the source's normals, no free space (no poses)"
                                   : "global: points only, no free space (no poses)";
      record.result.message += record.result.message.empty() ? note : " (" + note + ")";
    } else {
      record.result = registration.align(source.cloud, params, seed.empty() ? nullptr : &start,
                                         std::ref(progress));
    }
    record.madeBy = madeBy(seed, record.result);
    record.inputs = {{"source", fs::absolute(opt->source).lexically_normal().string()},
                     {"source_sha256", sha256File(opt->source)},
                     {"target", fs::absolute(opt->target).lexically_normal().string()},
                     {"target_sha256", sha256File(opt->target)}};
    if (!seed.empty())
      record.inputs["seed_" + opt->registration.seedKind()] = opt->registration.seedFile();

    const fs::path out(opt->out);
    if (out.has_parent_path()) {
      std::error_code ec;
      fs::create_directories(out.parent_path(), ec);
      if (ec)
        throw FileError(out.parent_path().string(), 0, "",
                        "cannot create the folder: " + ec.message());
    }
    writeTransformFile(record, out);
    printRegistration(record, std::cout);
    std::cout << "written      " << out.string() << "\n";
  });
}

}  // namespace actuate
