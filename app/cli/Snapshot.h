#pragma once
// Snapshots of a result folder: `actuate-cli render` and `actuate-cli process --snapshot` both
// come here, so a snapshot taken at the end of a run equals one rendered from its folder later.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>
#include <string>

#include "widgets/Scene.h"

namespace actuate {

struct ResultFolder;

struct SnapshotOptions {
  int width = 1600, height = 1200;
  std::string view = "iso";
  std::string cameraFile;        // an explicit camera (io/CameraFile.h); overrides the view
  std::string saveCamera;        // write the camera used here
  std::string colorMap;          // empty: the report's, else viridis
  std::optional<double> pointSize, eventPointSize;
  std::string layers;            // empty: the default layers
  std::string background = "dark";
  std::string range = "auto";    // "auto" or "LO,HI": the F values at the colour map's ends
  std::string colorBy = "F";     // F, evidence or spread (colorByFromString)
  double surfaceOpacity = 0.35;

  // The flags of `render` (with `prefix` "snapshot-" for those of `process`: --snapshot-size ...).
  void add(CLI::App& cmd, const std::string& prefix = "");
  // Parses the size ("1600x1200") given to add()'s --size flag; throws Error when malformed.
  static std::pair<int, int> parseSize(const std::string& text);
  std::string sizeText = "1600x1200";
};

// The scene of a result folder as the options ask (the surface read from the model file only
// when that layer is on). transform.json, when the folder has one, gives the unconstrained
// directions, the next touches and the other hypotheses (their event clouds: H_k inverse(H_0)
// applied to the registered T, A+ and A-); density.ply's evidence (else n+ + n-) and F_spread
// the other colourings.
void buildResultScene(const ResultFolder& result, const SnapshotOptions& options, Scene& scene);
// Renders the folder offscreen to `png`; returns a one-line summary.
std::string renderResultSnapshot(const std::filesystem::path& resultFolder,
                                 const SnapshotOptions& options, const std::filesystem::path& png);

}  // namespace actuate
