#include "app/cli/Snapshot.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "io/CameraFile.h"
#include "io/ModelIO.h"
#include "io/ResultFolder.h"
#include "io/TransformFile.h"
#include "model/ColorMap.h"
#include "model/Error.h"
#include "widgets/OffscreenRenderer.h"

namespace actuate {

namespace fs = std::filesystem;

void SnapshotOptions::add(CLI::App& cmd, const std::string& prefix) {
  const std::string p = "--" + prefix;
  cmd.add_option(p + "size", sizeText, "Image size, WIDTHxHEIGHT pixels")->capture_default_str();
  std::string views;
  for (const auto& v : viewNames()) views += (views.empty() ? "" : ", ") + v;
  cmd.add_option(p + "view", view, "Named view: " + views)->capture_default_str();
  cmd.add_option(p + "camera", cameraFile, "Camera file (JSON: position, focal_point, view_up, "
                                           "view_angle); overrides the view")
      ->check(CLI::ExistingFile);
  cmd.add_option(p + "save-camera", saveCamera, "Write the camera used to this JSON file");
  if (prefix.empty()) {
    std::string maps;
    for (const auto& m : ColorMap::names()) maps += (maps.empty() ? "" : ", ") + m;
    cmd.add_option("--colormap,--color-map", colorMap,
                   "Colour map of F: " + maps + " (default: the run's, else viridis)");
  }
  cmd.add_option(p + "point-size", pointSize, "Model point size, pixels (3)");
  cmd.add_option(p + "event-point-size", eventPointSize, "T, A+, A- point size, pixels (9)");
  std::string layerList;
  for (SceneLayer l : allLayers()) layerList += std::string(layerList.empty() ? "" : ",") + layerName(l);
  cmd.add_option(p + "layers", layers,
                 "Comma-separated layers to show, of " + layerList +
                     ", or all (default: all but surface and axes)");
  cmd.add_option(p + "background", background, "dark, light or white")->capture_default_str();
  cmd.add_option(p + "range", range,
                 "F at the colour map's ends: LO,HI (0,1: absolute probability) or auto "
                 "(0 to the largest F, rounded up to a tenth)")
      ->capture_default_str();
  cmd.add_option(p + "color-by", colorBy,
                 "What colours the model: F (the density), evidence (n+ + n- per point) or spread "
                 "(F's range over the registration's hypotheses)")
      ->capture_default_str();
  cmd.add_option(p + "surface-opacity", surfaceOpacity, "Opacity of the model surface layer")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

std::pair<int, int> SnapshotOptions::parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X'))
    throw Error("size '" + text + "': expected WIDTHxHEIGHT, such as 1600x1200");
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw Error("size '" + text + "': each side must be between 1 and 16384 pixels");
  return {w, h};
}

namespace {

SceneBackground backgroundByName(const std::string& name) {
  if (name == "dark") return SceneBackground::Dark;
  if (name == "light") return SceneBackground::Light;
  if (name == "white") return SceneBackground::White;
  throw Error("background '" + name + "': expected dark, light or white");
}

}  // namespace

void buildResultScene(const ResultFolder& result, const SnapshotOptions& options, Scene& scene) {
  SceneStyle style;
  style.colorMap = !options.colorMap.empty() ? options.colorMap
                   : !result.colorMap.empty() ? result.colorMap
                                              : "viridis";
  if (options.pointSize) style.pointSize = *options.pointSize;
  if (options.eventPointSize) style.eventPointSize = *options.eventPointSize;
  if (!options.layers.empty()) style.layers = parseLayers(options.layers);
  style.background = backgroundByName(options.background);
  style.surfaceOpacity = options.surfaceOpacity;
  if (options.range != "auto") {
    double lo = 0, hi = 0;
    char comma = 0, rest = 0;
    if (std::sscanf(options.range.c_str(), "%lf%c%lf%c", &lo, &comma, &hi, &rest) != 3 || comma != ',')
      throw Error("range '" + options.range + "': expected LO,HI (such as 0,1) or auto");
    style.range = std::make_pair(lo, hi);
  }
  style.colorBy = colorByFromString(options.colorBy);
  style.validate();

  SceneContent content;
  content.model.points = result.density.points;
  // Normals shade the points; a model without them was written with NaN normals.
  bool finiteNormals = !result.density.normals.empty();
  for (const auto& n : result.density.normals) finiteNormals = finiteNormals && n.allFinite();
  if (finiteNormals) content.model.normals = result.density.normals;
  content.F.reserve(result.density.F.size());
  for (double f : result.density.F) content.F.push_back(static_cast<float>(f));
  content.T = result.T.points;
  content.aPlus = result.aPlus.points;
  content.aMinus = result.aMinus.points;
  content.functionalPoint = result.functionalPoint;
  content.peak = result.peak;
  content.pairs = result.pairs;
  // Evidence is n+ + n- (density.ply's own column when it has one); the spread only exists in
  // results written since issue 16, else that colouring says it is not available.
  const DensityCloud& density = result.density;
  if (density.evidence.size() == density.points.size() && !density.evidence.empty())
    for (int e : density.evidence) content.evidence.push_back(static_cast<float>(e));
  else if (density.nPlus.size() == density.points.size() && density.nMinus.size() == density.points.size())
    for (std::size_t i = 0; i < density.points.size(); ++i)
      content.evidence.push_back(static_cast<float>(density.nPlus[i] + density.nMinus[i]));
  if (density.spread.size() == density.points.size())
    for (double s : density.spread) content.spread.push_back(static_cast<float>(s));
  const fs::path transformFile = result.folder / "transform.json";
  std::error_code ec;
  if (fs::exists(transformFile, ec)) {
    const TransformRecord record = readTransformRecord(transformFile);
    content.unconstrained = record.result.unconstrained;
    content.nextTouches = record.nextTouches;
    const auto& hypotheses = record.result.hypotheses;
    if (hypotheses.size() > 1) {
      // The events are registered by hypotheses[0]: H_k inverse(H_0) moves them to where
      // hypothesis k puts them.
      const Eigen::Matrix4d toBest = hypotheses[0].transform.inverse();
      for (std::size_t k = 1; k < hypotheses.size(); ++k) {
        const Eigen::Matrix4d m = hypotheses[k].transform * toBest;
        std::vector<Eigen::Vector3d> moved;
        for (const auto* cloud : {&content.T, &content.aPlus, &content.aMinus})
          for (const auto& p : *cloud) moved.push_back(m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>());
        content.hypothesisEvents.push_back(std::move(moved));
      }
    }
  }
  if (style.layers.count(SceneLayer::Surface)) {
    if (result.modelFile.empty())
      throw Error(result.folder.string() + ": the surface layer needs the model file, and "
                  "report.json does not name it");
    ModelLoadOptions load;
    load.scale = result.modelScale;
    load.sampling.count = 3;  // only the triangles are wanted here
    LoadedModel model = loadModel(result.modelFile, load);
    if (!model.mesh)
      throw Error(result.modelFile.string() + ": the surface layer needs a mesh, and the model "
                  "is a point cloud");
    content.surface = std::move(model.mesh);
  }
  scene.setContent(std::move(content));
  scene.setStyle(style);
}

std::string renderResultSnapshot(const fs::path& resultFolder, const SnapshotOptions& options,
                                 const fs::path& png) {
  const auto start = std::chrono::steady_clock::now();
  const auto [width, height] = SnapshotOptions::parseSize(options.sizeText);
  const ResultFolder result = readResultFolder(resultFolder);
  for (const auto& w : result.warnings) std::cerr << "warning: " << w << "\n";
  Scene scene;
  buildResultScene(result, options, scene);
  const SceneContent& shown = scene.content();
  if (scene.style().colorBy != ColorBy::F &&
      (scene.style().colorBy == ColorBy::Evidence ? shown.evidence : shown.spread).empty())
    std::cerr << "warning: " << (resultFolder / "density.ply").string() << " has no "
              << (scene.style().colorBy == ColorBy::Evidence ? "n_plus, n_minus or evidence" : "F_spread")
              << " (written before issue 16?): " << toString(scene.style().colorBy)
              << " is not available, every point is drawn grey\n";
  if (!options.cameraFile.empty())
    scene.setCamera(readCameraFile(options.cameraFile));
  else
    scene.resetCamera(options.view, static_cast<double>(width) / height);
  // The renderer checks for a display before anything else can fail in VTK.
  OffscreenRenderer renderer(width, height);
  const Image image = renderer.render(scene);
  if (png.has_parent_path()) fs::create_directories(png.parent_path());
  writePng(image, png);
  if (!options.saveCamera.empty()) writeCameraFile(scene.camera(), options.saveCamera);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char line[512];
  std::snprintf(line, sizeof line, "snapshot     %s (%dx%d, %zu model points, %s%s%s, %.2f s)",
                png.string().c_str(), width, height, result.density.points.size(),
                scene.style().colorMap.c_str(),
                scene.style().colorBy == ColorBy::F ? "" : " by ",
                scene.style().colorBy == ColorBy::F ? "" : toString(scene.style().colorBy), seconds);
  return line;
}

}  // namespace actuate
