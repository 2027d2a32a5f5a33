// snapshot_fake_render: stands in for `actuate-cli render` in the snapshot infrastructure's own
// tests (snapshot.selftest.*), so that the CMake functions, fixtures and snapshot_check are
// exercised end to end without a renderer. It draws the synthetic scene (SyntheticScene.h).
//
//   snapshot_fake_render render [--size WxH] [--noise SIGMA] [--seed N]
//                               [--change-disc I [--recolour] [--shift DX,DY]] --out FILE.png
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "ImageCompare.h"
#include "SyntheticScene.h"

namespace {

[[noreturn]] void usage(const std::string& problem) {
  std::fprintf(stderr,
               "snapshot_fake_render: %s\n"
               "usage: snapshot_fake_render render [--size WxH] [--noise SIGMA] [--seed N]\n"
               "       [--change-disc I [--recolour] [--shift DX,DY]] --out FILE.png\n",
               problem.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "render") usage("the first argument must be 'render'");
  actuate::snapshot::SyntheticScene scene;
  std::string out;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--out") {
      out = value();
    } else if (a == "--size") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &scene.size.width, &scene.size.height) != 2 ||
          scene.size.width <= 0 || scene.size.height <= 0)
        usage("--size: expected WxH, got '" + v + "'");
    } else if (a == "--noise") {
      scene.noiseSigma = std::atof(value().c_str());
    } else if (a == "--seed") {
      scene.noiseSeed = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--change-disc") {
      scene.changedDisc = std::atoi(value().c_str());
    } else if (a == "--recolour") {
      scene.recolour = true;
    } else if (a == "--shift") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%d,%d", &scene.shift.x, &scene.shift.y) != 2)
        usage("--shift: expected DX,DY, got '" + v + "'");
    } else {
      usage("unknown argument '" + a + "'");
    }
  }
  if (out.empty()) usage("--out is required");
  try {
    actuate::snapshot::writeImage(out, actuate::snapshot::drawSyntheticScene(scene));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "snapshot_fake_render: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
