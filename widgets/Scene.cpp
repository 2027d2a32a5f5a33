#include "widgets/Scene.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCallbackCommand.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLegendBoxActor.h>
#include <vtkMatrix4x4.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPropCollection.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkCoordinate.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "model/ColorMap.h"
#include "model/Error.h"

namespace actuate {

namespace {

template <typename T>
using Ptr = vtkSmartPointer<T>;

// Event colours: T blue, A+ green, A- red (the paper's convention for A+ and A-); the marker
// and the pairs in colours no colour map uses for its ends.
constexpr double kTColor[3] = {0.30, 0.60, 1.00};
constexpr double kAPlusColor[3] = {0.20, 0.85, 0.30};
constexpr double kAMinusColor[3] = {0.95, 0.20, 0.20};
constexpr double kFunctionalColor[3] = {1.00, 0.45, 0.95};
constexpr double kPairColor[3] = {1.00, 0.95, 0.30};
// The peak marker contrasts with the background: white on dark, black on light.
constexpr double kPeakOnDark[3] = {1.00, 1.00, 1.00};
constexpr double kPeakOnLight[3] = {0.05, 0.05, 0.05};
// The model before any density: a neutral tone that is not the no-evidence grey.
constexpr std::uint8_t kPlainModel[3] = {205, 190, 160};

// Points with one vertex cell each, built straight into the cell array's buffers (a million
// InsertNextCell calls cost more than the render).
Ptr<vtkPolyData> pointsPolyData(const std::vector<Eigen::Vector3d>& pts) {
  auto points = Ptr<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), pts[i].data());
  auto offsets = Ptr<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(pts.size() + 1));
  auto connectivity = Ptr<vtkIdTypeArray>::New();
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(pts.size()));
  for (vtkIdType i = 0; i <= static_cast<vtkIdType>(pts.size()); ++i) offsets->SetValue(i, i);
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(pts.size()); ++i) connectivity->SetValue(i, i);
  auto verts = Ptr<vtkCellArray>::New();
  verts->SetData(offsets, connectivity);
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetVerts(verts);
  return poly;
}

Ptr<vtkActor> actorFor(vtkPolyData* poly) {
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

void checkFinite(const std::vector<Eigen::Vector3d>& pts, const char* what) {
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (!pts[i].allFinite())
      throw Error(std::string("scene: ") + what + " point " + std::to_string(i) + " is not finite");
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The uncertainty layers (issue 16) in colours that neither the colour maps nor the event
// colours use: orange for what the touches leave free, cyan for where to touch next, pale grey
// for the other poses' events.
constexpr double kUnconstrainedColor[3] = {1.00, 0.55, 0.05};
constexpr double kNextTouchColor[3] = {0.10, 0.95, 1.00};
constexpr double kHypothesisColor[3] = {0.80, 0.80, 0.84};

// Shaded triangle geometry (tubes, cones, spheres) built by hand into one poly data per layer:
// the scene links no filter modules beyond the sources.
struct MeshBuilder {
  Ptr<vtkPoints> points = Ptr<vtkPoints>::New();
  Ptr<vtkFloatArray> normals = Ptr<vtkFloatArray>::New();
  Ptr<vtkCellArray> polys = Ptr<vtkCellArray>::New();
  static constexpr int kSides = 16;

  MeshBuilder() {
    points->SetDataTypeToDouble();
    normals->SetName("normals");
    normals->SetNumberOfComponents(3);
  }
  vtkIdType vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const Eigen::Vector3f nf = n.normalized().cast<float>();
    normals->InsertNextTypedTuple(nf.data());
    return points->InsertNextPoint(p.data());
  }
  void triangle(vtkIdType a, vtkIdType b, vtkIdType c) {
    const vtkIdType ids[3] = {a, b, c};
    polys->InsertNextCell(3, ids);
  }
  static Eigen::Vector3d perpendicular(const Eigen::Vector3d& t) {
    const Eigen::Vector3d other = std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    return t.cross(other).normalized();
  }
  // A tube of `radius` along the polyline `path` (open ends), its rings kept from twisting by
  // carrying the previous ring's frame along.
  void tube(const std::vector<Eigen::Vector3d>& path, double radius) {
    if (path.size() < 2) return;
    Eigen::Vector3d u = perpendicular((path[1] - path[0]).normalized());
    vtkIdType previous = -1;
    for (std::size_t i = 0; i < path.size(); ++i) {
      const Eigen::Vector3d t =
          (path[std::min(i + 1, path.size() - 1)] - path[i == 0 ? 0 : i - 1]).normalized();
      u = (u - u.dot(t) * t).normalized();
      const Eigen::Vector3d v = t.cross(u);
      const vtkIdType first = points->GetNumberOfPoints();
      for (int k = 0; k < kSides; ++k) {
        const double a = 2 * M_PI * k / kSides;
        const Eigen::Vector3d n = std::cos(a) * u + std::sin(a) * v;
        vertex(path[i] + radius * n, n);
      }
      if (previous >= 0)
        for (int k = 0; k < kSides; ++k) {
          const int k1 = (k + 1) % kSides;
          triangle(previous + k, previous + k1, first + k1);
          triangle(previous + k, first + k1, first + k);
        }
      previous = first;
    }
  }
  // A closed cone from a disc of `radius` at `base` to `tip`.
  void cone(const Eigen::Vector3d& base, const Eigen::Vector3d& tip, double radius) {
    const Eigen::Vector3d axis = (tip - base).normalized();
    const Eigen::Vector3d u = perpendicular(axis), v = axis.cross(u);
    const double slope = radius / std::max((tip - base).norm(), 1e-12);
    const vtkIdType apex = vertex(tip, axis), centre = vertex(base, -axis);
    const vtkIdType ring = points->GetNumberOfPoints();
    for (int k = 0; k < kSides; ++k) {
      const double a = 2 * M_PI * k / kSides;
      const Eigen::Vector3d r = std::cos(a) * u + std::sin(a) * v;
      vertex(base + radius * r, r + slope * axis);
    }
    const vtkIdType disc = points->GetNumberOfPoints();
    for (int k = 0; k < kSides; ++k) {
      const double a = 2 * M_PI * k / kSides;
      vertex(base + radius * (std::cos(a) * u + std::sin(a) * v), -axis);
    }
    for (int k = 0; k < kSides; ++k) {
      const int k1 = (k + 1) % kSides;
      triangle(ring + k, ring + k1, apex);
      triangle(disc + k1, disc + k, centre);
    }
  }
  void arrow(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double radius) {
    const double length = (to - from).norm();
    if (!(length > 0)) return;
    const Eigen::Vector3d dir = (to - from) / length;
    const double head = std::min(0.35 * length, 6.0 * radius);
    tube({from, to - head * dir}, radius);
    cone(to - head * dir, to, 2.6 * radius);
  }
  void sphere(const Eigen::Vector3d& centre, double radius) {
    constexpr int kRings = 10;
    const vtkIdType first = points->GetNumberOfPoints();
    for (int i = 0; i <= kRings; ++i) {
      const double phi = M_PI * i / kRings;
      for (int k = 0; k < kSides; ++k) {
        const double a = 2 * M_PI * k / kSides;
        const Eigen::Vector3d n(std::sin(phi) * std::cos(a), std::sin(phi) * std::sin(a), std::cos(phi));
        vertex(centre + radius * n, n);
      }
    }
    for (int i = 0; i < kRings; ++i)
      for (int k = 0; k < kSides; ++k) {
        const vtkIdType a = first + i * kSides + k, b = first + i * kSides + (k + 1) % kSides;
        triangle(a, b, b + kSides);
        triangle(a, b + kSides, a + kSides);
      }
  }
  Ptr<vtkPolyData> polyData() const {
    auto poly = Ptr<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetPolys(polys);
    poly->GetPointData()->SetNormals(normals);
    return poly;
  }
  bool empty() const { return points->GetNumberOfPoints() == 0; }
};

// "12 mm", "3.5 mm", "20°": what a range label says.
std::string formatRange(UnconstrainedDirection::Type type, double range) {
  char text[64];
  if (type == UnconstrainedDirection::Type::Rotation)
    std::snprintf(text, sizeof text, range < 10 ? "turn \xC2\xB1%.1f\xC2\xB0" : "turn \xC2\xB1%.0f\xC2\xB0", range);
  else
    std::snprintf(text, sizeof text, range * 1000 < 10 ? "slide \xC2\xB1%.1f mm" : "slide \xC2\xB1%.0f mm",
                  range * 1000);
  return text;
}

}  // namespace

std::string unconstrainedLabel(const UnconstrainedDirection& d) {
  const bool rotation = d.type == UnconstrainedDirection::Type::Rotation;
  if (!d.range) return rotation ? "free turn" : "free slide";
  return formatRange(d.type, *d.range);
}

const std::vector<SceneLayer>& allLayers() {
  static const std::vector<SceneLayer> all = {
      SceneLayer::Model,      SceneLayer::Surface, SceneLayer::T,
      SceneLayer::APlus,      SceneLayer::AMinus,  SceneLayer::Functional,
      SceneLayer::Peak,       SceneLayer::Pairs,      SceneLayer::ScalarBar, SceneLayer::Axes, SceneLayer::Legend,
      SceneLayer::Unconstrained, SceneLayer::NextTouches, SceneLayer::Hypotheses};
  return all;
}

const char* layerName(SceneLayer layer) {
  switch (layer) {
    case SceneLayer::Model: return "model";
    case SceneLayer::Surface: return "surface";
    case SceneLayer::T: return "T";
    case SceneLayer::APlus: return "A+";
    case SceneLayer::AMinus: return "A-";
    case SceneLayer::Functional: return "functional";
    case SceneLayer::Peak: return "peak";
    case SceneLayer::Pairs: return "pairs";
    case SceneLayer::ScalarBar: return "scalarbar";
    case SceneLayer::Axes: return "axes";
    case SceneLayer::Legend: return "legend";
    case SceneLayer::Unconstrained: return "unconstrained";
    case SceneLayer::NextTouches: return "next-touches";
    case SceneLayer::Hypotheses: return "hypotheses";
  }
  return "?";
}

std::set<SceneLayer> defaultLayers() {
  return {SceneLayer::Model, SceneLayer::T,     SceneLayer::APlus,    SceneLayer::AMinus,
          SceneLayer::Functional, SceneLayer::Peak, SceneLayer::Pairs, SceneLayer::ScalarBar,
          SceneLayer::Legend,
          // What registration is unsure of is shown by default; a confident result has none.
          SceneLayer::Unconstrained, SceneLayer::NextTouches, SceneLayer::Hypotheses};
}

std::set<SceneLayer> parseLayers(const std::string& list) {
  std::set<SceneLayer> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    std::string word = list.substr(start, comma - start);
    word.erase(0, word.find_first_not_of(" \t"));
    word.erase(word.find_last_not_of(" \t") + 1);
    start = comma + 1;
    if (word.empty()) continue;
    if (lower(word) == "all") {
      out.insert(allLayers().begin(), allLayers().end());
      continue;
    }
    bool found = false;
    for (SceneLayer l : allLayers())
      if (lower(word) == lower(layerName(l))) {
        out.insert(l);
        found = true;
      }
    if (!found) {
      std::string known;
      for (SceneLayer l : allLayers()) known += std::string(known.empty() ? "" : ", ") + layerName(l);
      throw Error("unknown layer '" + word + "' (known: " + known + ", all)");
    }
  }
  return out;
}

const char* toString(ColorBy c) {
  switch (c) {
    case ColorBy::F: return "F";
    case ColorBy::Evidence: return "evidence";
    case ColorBy::Spread: return "spread";
  }
  return "?";
}

ColorBy colorByFromString(const std::string& s) {
  for (ColorBy c : {ColorBy::F, ColorBy::Evidence, ColorBy::Spread})
    if (lower(s) == lower(toString(c))) return c;
  throw Error("colour by '" + s + "': expected F, evidence or spread");
}

void SceneStyle::validate() const {
  ColorMap::byName(colorMap);  // throws for an unknown name
  if (!(pointSize > 0) || !(eventPointSize > 0) || !std::isfinite(pointSize) ||
      !std::isfinite(eventPointSize))
    throw Error("point sizes must be positive");
  if (!(surfaceOpacity >= 0 && surfaceOpacity <= 1))
    throw Error("the surface opacity must be between 0 and 1");
  if (range && !(std::isfinite(range->first) && std::isfinite(range->second) &&
                 range->first < range->second))
    throw Error("the colour range must be two finite numbers, the first below the second");
}

struct Scene::Internals {
  SceneContent content;
  SceneStyle style;
  Ptr<vtkRenderer> renderer = Ptr<vtkRenderer>::New();
  Ptr<vtkRenderer> overlay = Ptr<vtkRenderer>::New();
  Ptr<vtkPolyData> modelPoly;
  Ptr<vtkActor> model, surface, t, aPlus, aMinus, functional, peak, pairs;
  Ptr<vtkScalarBarActor> scalarBar;
  Ptr<vtkAxesActor> axes;
  Ptr<vtkLegendBoxActor> legend;
  Ptr<vtkActor> selection;
  // The uncertainty layers: one mesh or point actor each, and their labels (2D text in the
  // overlay, placed at a world point of the main renderer, so points never cover a label).
  Ptr<vtkActor> unconstrained, nextTouches, hypotheses;
  // The same meshes again in the overlay, half transparent: where the cloud hides an arrow
  // (a slide runs through the model) it still shows through, faint.
  Ptr<vtkActor> unconstrainedGhost, nextTouchesGhost;
  std::vector<Ptr<vtkTextActor>> unconstrainedLabels, touchLabels;
  std::vector<Eigen::Vector3d> selectionPoints;
  Ptr<vtkLookupTable> lut = Ptr<vtkLookupTable>::New();
  std::string coloredWith;  // colour map and range of the model's current colours
  std::pair<double, double> coloredRange{0, 0};

  // The values the model is coloured by; empty when that colouring is not known.
  const std::vector<float>& colorValues() const {
    switch (style.colorBy) {
      case ColorBy::Evidence: return content.evidence;
      case ColorBy::Spread: return content.spread;
      case ColorBy::F: break;
    }
    return content.F;
  }
  // A colouring other than F with no data: every point grey and the bar says so.
  bool colorUnavailable() const { return style.colorBy != ColorBy::F && colorValues().empty(); }

  std::pair<double, double> range() const {
    if (style.colorBy != ColorBy::F) {
      // Evidence and spread start at zero (nothing known, no change) and end at the largest
      // value, so the least- and most-affected points take the map's ends; 0..1 when all are 0.
      double hi = 0;
      for (float v : colorValues())
        if (!std::isnan(v)) hi = std::max(hi, static_cast<double>(v));
      return {0.0, hi > 0 ? hi : 1.0};
    }
    if (style.range) return *style.range;
    double hi = 0;
    for (float f : content.F)
      if (!std::isnan(f)) hi = std::max(hi, static_cast<double>(f));
    // Rounded up to a tenth (and never below one): the bar's labels stay round numbers.
    hi = std::max(0.1, std::ceil(hi * 10.0 - 1e-9) / 10.0);
    return {0.0, std::min(hi, 1.0)};
  }

  void clearActors() {
    // Only what the scene added: a view's own props (an interaction widget) stay.
    for (vtkProp* prop : {static_cast<vtkProp*>(model), static_cast<vtkProp*>(surface),
                          static_cast<vtkProp*>(t), static_cast<vtkProp*>(aPlus),
                          static_cast<vtkProp*>(aMinus), static_cast<vtkProp*>(functional),
                          static_cast<vtkProp*>(peak), static_cast<vtkProp*>(pairs),
                          static_cast<vtkProp*>(axes), static_cast<vtkProp*>(selection)})
      if (prop) renderer->RemoveViewProp(prop);
    for (vtkProp* prop : {static_cast<vtkProp*>(scalarBar), static_cast<vtkProp*>(legend)})
      if (prop) overlay->RemoveViewProp(prop);
    clearUncertainty();
    model = surface = t = aPlus = aMinus = functional = peak = pairs = nullptr;
    scalarBar = nullptr;
    axes = nullptr;
    legend = nullptr;
    selection = nullptr;
    modelPoly = nullptr;
  }

  // Per-point RGB through model/ColorMap, exactly the colours of the exported density cloud.
  void colorModel() {
    if (!modelPoly) return;
    const ColorMap map = ColorMap::byName(style.colorMap);
    auto rgb = Ptr<vtkUnsignedCharArray>::New();
    rgb->SetName("colors");
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples(static_cast<vtkIdType>(content.model.size()));
    // F not yet computed: the plain model. Evidence or spread not known: all no-evidence grey.
    const std::vector<float>& values = colorValues();
    const bool plain = style.colorBy == ColorBy::F && values.empty();
    const bool unavailable = colorUnavailable();
    const auto [lo, hi] = range();
    for (std::size_t i = 0; i < content.model.size(); ++i) {
      const Rgb c = plain         ? Rgb{kPlainModel[0], kPlainModel[1], kPlainModel[2]}
                    : unavailable ? ColorMap::kNoEvidence
                                  : map.at((values[i] - lo) / (hi - lo));  // NaN stays NaN: grey
      rgb->SetTypedTuple(static_cast<vtkIdType>(i), c.data());
    }
    modelPoly->GetPointData()->SetScalars(rgb);
    coloredWith = colorKey();
    coloredRange = {lo, hi};
    // The scalar bar's table: the same map sampled at 256 steps over the same range.
    lut->SetNumberOfTableValues(256);
    lut->SetTableRange(lo, hi);
    for (int i = 0; i < 256; ++i) {
      const Rgb c = map.at(i / 255.0);
      lut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
    }
    lut->SetNanColor(ColorMap::kNoEvidence[0] / 255.0, ColorMap::kNoEvidence[1] / 255.0,
                     ColorMap::kNoEvidence[2] / 255.0, 1.0);
    lut->Modified();
  }

  std::string colorKey() const { return style.colorMap + "/" + toString(style.colorBy); }

  Ptr<vtkActor> eventActor(const std::vector<Eigen::Vector3d>& pts, const double color[3]) {
    if (pts.empty()) return nullptr;
    auto actor = actorFor(pointsPolyData(pts));
    actor->GetProperty()->SetColor(color[0], color[1], color[2]);
    actor->GetProperty()->SetRenderPointsAsSpheres(true);
    actor->GetProperty()->SetAmbient(0.35);
    actor->GetProperty()->SetDiffuse(0.75);
    renderer->AddActor(actor);
    return actor;
  }

  // Markers: wireframe spheres, so the density under them stays visible.
  Ptr<vtkActor> marker(const Eigen::Vector3d& at, double radius, const double* color) {
    auto sphere = Ptr<vtkSphereSource>::New();
    sphere->SetCenter(at.data());
    sphere->SetRadius(radius);
    sphere->SetThetaResolution(24);
    sphere->SetPhiResolution(16);
    sphere->Update();
    auto actor = actorFor(sphere->GetOutput());
    actor->GetProperty()->SetColor(color[0], color[1], color[2]);
    actor->GetProperty()->SetRepresentationToWireframe();
    actor->GetProperty()->SetLineWidth(1.5);
    actor->GetProperty()->SetLighting(false);
    renderer->AddActor(actor);
    return actor;
  }
  double markerRadius() const {
    return content.functionalRadius > 0 ? content.functionalRadius : 0.012 * modelSize();
  }

  double modelSize() const {
    const Eigen::AlignedBox3d box = content.model.bounds();
    return box.isEmpty() ? 0.1 : std::max(box.diagonal().norm(), 1e-6);
  }

  void build() {
    clearActors();
    const SceneContent& c = content;
    if (!c.model.empty()) {
      modelPoly = pointsPolyData(c.model.points);
      if (c.model.hasNormals()) {
        auto normals = Ptr<vtkFloatArray>::New();
        normals->SetName("normals");
        normals->SetNumberOfComponents(3);
        normals->SetNumberOfTuples(static_cast<vtkIdType>(c.model.size()));
        for (std::size_t i = 0; i < c.model.size(); ++i) {
          const Eigen::Vector3f n = c.model.normals[i].cast<float>();
          normals->SetTypedTuple(static_cast<vtkIdType>(i), n.data());
        }
        modelPoly->GetPointData()->SetNormals(normals);
      }
      colorModel();
      model = actorFor(modelPoly);
      auto* mapper = vtkPolyDataMapper::SafeDownCast(model->GetMapper());
      mapper->SetColorModeToDirectScalars();
      mapper->ScalarVisibilityOn();
      // Mostly ambient: the normals give the shape away, but a colour still reads as its F. The
      // two sum to one, so a point facing the (camera) light shows its colour map colour exactly.
      model->GetProperty()->SetAmbient(0.55);
      model->GetProperty()->SetDiffuse(0.45);
      model->GetProperty()->SetSpecular(0.0);
      renderer->AddActor(model);
    }
    if (c.surface && !c.surface->empty()) {
      auto points = Ptr<vtkPoints>::New();
      points->SetDataTypeToDouble();
      for (const auto& v : c.surface->vertices) points->InsertNextPoint(v.data());
      auto polys = Ptr<vtkCellArray>::New();
      for (const auto& tri : c.surface->triangles) {
        const vtkIdType ids[3] = {tri[0], tri[1], tri[2]};
        polys->InsertNextCell(3, ids);
      }
      auto poly = Ptr<vtkPolyData>::New();
      poly->SetPoints(points);
      poly->SetPolys(polys);
      surface = actorFor(poly);
      surface->GetProperty()->SetColor(0.85, 0.85, 0.88);
      surface->GetProperty()->SetSpecular(0.2);
      renderer->AddActor(surface);
    }
    t = eventActor(c.T, kTColor);
    aPlus = eventActor(c.aPlus, kAPlusColor);
    aMinus = eventActor(c.aMinus, kAMinusColor);
    if (c.functionalPoint) functional = marker(*c.functionalPoint, markerRadius(), kFunctionalColor);
    if (c.peak) peak = marker(*c.peak, markerRadius() * 1.5, peakColor());
    buildPairs();
    scalarBar = Ptr<vtkScalarBarActor>::New();
    scalarBar->SetLookupTable(lut);
    scalarBar->SetNumberOfLabels(6);
    scalarBar->SetLabelFormat("%.2f");
    scalarBar->SetMaximumWidthInPixels(110);
    scalarBar->SetBarRatio(0.3);
    scalarBar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    scalarBar->GetPositionCoordinate()->SetValue(0.85, 0.12);
    scalarBar->SetWidth(0.11);
    scalarBar->SetHeight(0.76);
    scalarBar->UnconstrainedFontSizeOn();
    for (vtkTextProperty* text : {scalarBar->GetTitleTextProperty(), scalarBar->GetLabelTextProperty(),
                                  scalarBar->GetAnnotationTextProperty()}) {
      text->SetFontFamilyToArial();
      text->SetShadow(false);
      text->SetBold(false);
      text->SetItalic(false);
    }
    scalarBar->GetTitleTextProperty()->SetFontSize(15);
    scalarBar->GetLabelTextProperty()->SetFontSize(14);
    scalarBar->GetAnnotationTextProperty()->SetFontSize(14);
    overlay->AddViewProp(scalarBar);
    axes = Ptr<vtkAxesActor>::New();
    const Eigen::AlignedBox3d box = c.model.bounds();
    const double length = 0.25 * modelSize();
    axes->SetTotalLength(length, length, length);
    axes->SetShaftTypeToLine();
    axes->SetConeRadius(0.3);
    if (!box.isEmpty()) axes->SetPosition(box.min().x(), box.min().y(), box.min().z());
    for (vtkCaptionActor2D* cap : {axes->GetXAxisCaptionActor2D(), axes->GetYAxisCaptionActor2D(),
                                   axes->GetZAxisCaptionActor2D()}) {
      cap->GetCaptionTextProperty()->SetFontSize(14);
      cap->GetCaptionTextProperty()->SetShadow(false);
      cap->GetCaptionTextProperty()->SetItalic(false);
      cap->GetTextActor()->SetTextScaleModeToNone();
    }
    renderer->AddActor(axes);
    buildUncertainty();
    buildSelection();
    applyStyle();
  }

  void clearUncertainty() {
    for (vtkActor* a : {unconstrained.Get(), nextTouches.Get(), hypotheses.Get()})
      if (a) renderer->RemoveActor(a);
    for (auto* labels : {&unconstrainedLabels, &touchLabels}) {
      for (const auto& label : *labels) overlay->RemoveViewProp(label);
      labels->clear();
    }
    for (vtkActor* a : {unconstrainedGhost.Get(), nextTouchesGhost.Get()})
      if (a) overlay->RemoveActor(a);
    unconstrained = nextTouches = hypotheses = unconstrainedGhost = nextTouchesGhost = nullptr;
  }

  Ptr<vtkActor> meshActor(const MeshBuilder& mesh, const double* color) {
    if (mesh.empty()) return nullptr;
    auto actor = actorFor(mesh.polyData());
    actor->GetProperty()->SetColor(color[0], color[1], color[2]);
    actor->GetProperty()->SetAmbient(0.45);
    actor->GetProperty()->SetDiffuse(0.65);
    actor->GetProperty()->SetSpecular(0.15);
    renderer->AddActor(actor);
    return actor;
  }

  // The overlay clears the depth buffer and shares the camera: drawn there, the mesh is never
  // hidden.
  Ptr<vtkActor> ghostOf(vtkActor* actor) {
    if (!actor) return nullptr;
    auto ghost = Ptr<vtkActor>::New();
    ghost->SetMapper(actor->GetMapper());
    ghost->GetProperty()->DeepCopy(actor->GetProperty());
    ghost->GetProperty()->SetOpacity(0.4);
    overlay->AddActor(ghost);
    return ghost;
  }

  // A label at a model-frame point: bold text on a dark backdrop, a fixed pixel size whatever
  // the viewport, in the overlay so that the cloud cannot cover it.
  Ptr<vtkTextActor> label(const std::string& text, const Eigen::Vector3d& at, const double* color,
                          int fontSize) {
    auto actor = Ptr<vtkTextActor>::New();
    actor->SetInput(text.c_str());
    actor->SetTextScaleModeToNone();
    actor->GetPositionCoordinate()->SetCoordinateSystemToWorld();
    actor->GetPositionCoordinate()->SetViewport(renderer);
    actor->GetPositionCoordinate()->SetValue(at.x(), at.y(), at.z());
    vtkTextProperty* p = actor->GetTextProperty();
    p->SetFontFamilyToArial();
    p->SetFontSize(fontSize);
    p->SetBold(true);
    p->SetShadow(false);
    p->SetColor(color[0], color[1], color[2]);
    p->SetBackgroundColor(0.05, 0.05, 0.06);
    p->SetBackgroundOpacity(0.75);
    p->SetJustificationToCentered();
    p->SetVerticalJustificationToCentered();
    overlay->AddViewProp(actor);
    return actor;
  }

  // Arrows for free translations, arcs for free rotations, numbered approach arrows for the next
  // touches, and the other poses' events: sized from the model, so they read at any scale.
  void buildUncertainty() {
    clearUncertainty();
    const SceneContent& c = content;
    const double size = modelSize();
    const Eigen::AlignedBox3d box = c.model.bounds();
    const Eigen::Vector3d centre = box.isEmpty() ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : Eigen::Vector3d(box.center());
    MeshBuilder free;
    for (const UnconstrainedDirection& d : c.unconstrained) {
      const Eigen::Vector3d axis = d.axis.normalized();
      if (!axis.allFinite()) continue;
      const double shaft = 0.007 * size;
      if (d.type == UnconstrainedDirection::Type::Translation) {
        // Free either way: a double arrow through the model's centre.
        const double half = 0.38 * size;
        free.arrow(centre, centre + half * axis, shaft);
        free.arrow(centre, centre - half * axis, shaft);
        unconstrainedLabels.push_back(label(unconstrainedLabel(d), centre + (half + 0.06 * size) * axis,
                                            kUnconstrainedColor, 18));
      } else {
        // Three quarters of a circle about the axis, with a head showing the sense.
        const double radius = 0.3 * size;
        const Eigen::Vector3d u = MeshBuilder::perpendicular(axis), v = axis.cross(u);
        std::vector<Eigen::Vector3d> arc;
        constexpr int kSteps = 54;
        for (int i = 0; i <= kSteps; ++i) {
          const double a = 1.5 * M_PI * i / kSteps;
          arc.push_back(d.point + radius * (std::cos(a) * u + std::sin(a) * v));
        }
        const Eigen::Vector3d end = arc.back(), tangent = (arc.back() - arc[kSteps - 1]).normalized();
        const double head = 6.0 * shaft;
        arc.back() = end - 0.5 * head * tangent;
        free.tube(arc, shaft);
        free.cone(end - 0.5 * head * tangent, end + 0.5 * head * tangent, 2.6 * shaft);
        unconstrainedLabels.push_back(
            label(unconstrainedLabel(d), d.point + 1.15 * radius * u, kUnconstrainedColor, 18));
      }
    }
    unconstrained = meshActor(free, kUnconstrainedColor);
    unconstrainedGhost = ghostOf(unconstrained);
    MeshBuilder touches;
    // The approach is drawn over a fifth of the model's size (the robot's standoff is several
    // centimetres, too long for a small tool and invisible on a large one).
    const double approach = 0.2 * size;
    for (std::size_t i = 0; i < c.nextTouches.size(); ++i) {
      const NextTouch& t = c.nextTouches[i];
      const Eigen::Vector3d n = t.modelNormal.normalized();
      if (!t.modelPoint.allFinite() || !n.allFinite()) continue;
      touches.sphere(t.modelPoint, 0.012 * size);
      const Eigen::Vector3d start = t.modelPoint + approach * n;
      touches.arrow(start, t.modelPoint + 0.012 * size * n, 0.005 * size);
      touchLabels.push_back(label(std::to_string(i + 1), start + 0.035 * size * n, kNextTouchColor, 20));
    }
    nextTouches = meshActor(touches, kNextTouchColor);
    nextTouchesGhost = ghostOf(nextTouches);
    std::vector<Eigen::Vector3d> others;
    for (const auto& cloud : c.hypothesisEvents) others.insert(others.end(), cloud.begin(), cloud.end());
    if (!others.empty()) {
      hypotheses = actorFor(pointsPolyData(others));
      hypotheses->GetProperty()->SetColor(kHypothesisColor[0], kHypothesisColor[1], kHypothesisColor[2]);
      hypotheses->GetProperty()->SetRenderPointsAsSpheres(true);
      hypotheses->GetProperty()->SetOpacity(0.45);
      hypotheses->GetProperty()->SetLighting(false);
      renderer->AddActor(hypotheses);
    }
  }

  void buildPairs() {
    if (pairs) renderer->RemoveActor(pairs);
    pairs = nullptr;
    if (content.pairs.empty()) return;
    auto points = Ptr<vtkPoints>::New();
    auto lines = Ptr<vtkCellArray>::New();
    for (const auto& p : content.pairs) {
      const vtkIdType ids[2] = {points->InsertNextPoint(p.source.data()),
                                points->InsertNextPoint(p.target.data())};
      lines->InsertNextCell(2, ids);
    }
    auto poly = Ptr<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetLines(lines);
    pairs = actorFor(poly);
    pairs->GetProperty()->SetColor(kPairColor[0], kPairColor[1], kPairColor[2]);
    pairs->GetProperty()->SetLineWidth(2.5);
    pairs->GetProperty()->SetLighting(false);
    renderer->AddActor(pairs);
  }

  // Yellow rings round the selected events: wireframe spheres, sized from the model.
  void buildSelection() {
    if (selection) renderer->RemoveActor(selection);
    selection = nullptr;
    if (selectionPoints.empty()) return;
    auto poly = pointsPolyData(selectionPoints);
    selection = actorFor(poly);
    selection->GetProperty()->SetColor(1.0, 0.9, 0.1);
    selection->GetProperty()->SetRenderPointsAsSpheres(true);
    selection->GetProperty()->SetPointSize(static_cast<float>(style.eventPointSize * 1.9));
    selection->GetProperty()->SetOpacity(0.55);
    selection->GetProperty()->SetLighting(false);
    renderer->AddActor(selection);
  }

  // The legend keeps about 20 pixels an entry whatever the viewport's size (VTK would scale
  // its text with the viewport): placed again before every render.
  std::size_t legendEntries = 0;
  void placeLegend() {
    // The labels' world points go through the main renderer's camera (it may have been swapped
    // in since they were made).
    for (auto* labels : {&unconstrainedLabels, &touchLabels})
      for (const auto& l : *labels) l->GetPositionCoordinate()->SetViewport(renderer);
    if (!legend) return;
    const int* size = renderer->GetSize();
    const double h = size[1] > 0 ? size[1] : 600.0, w = size[0] > 0 ? size[0] : 800.0;
    const double entryH = std::clamp(0.033 * h, 14.0, 22.0) / h;
    const double width = std::min(0.5, 15.0 * std::clamp(0.033 * h, 14.0, 22.0) / w);
    legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    legend->GetPositionCoordinate()->SetValue(0.01, 0.985 - entryH * legendEntries);
    legend->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
    legend->GetPosition2Coordinate()->SetValue(width, entryH * legendEntries);
  }

  std::string scalarBarTitle() const {
    std::string title = style.scalarBarTitle;
    if (title.empty()) {
      switch (style.colorBy) {
        case ColorBy::F: title = "P(actuation)"; break;
        case ColorBy::Evidence: title = "evidence n+ + n-"; break;
        case ColorBy::Spread: title = "F range over hypotheses"; break;
      }
    }
    if (colorUnavailable()) title += " (not available)";
    return title;
  }

  const double* peakColor() const {
    return style.background == SceneBackground::Dark ? kPeakOnDark : kPeakOnLight;
  }

  // What the colours and symbols mean, with counts: the reader of a snapshot has no GUI to ask.
  void buildLegend() {
    struct Entry {
      std::string text;
      double color[3];
      SceneLayer layer;
    };
    std::vector<Entry> entries;
    if (legend) overlay->RemoveViewProp(legend);
    legend = nullptr;
    if (!style.layers.count(SceneLayer::Legend)) return;
    auto add = [&](const std::string& text, const double* c, SceneLayer layer) {
      if (style.layers.count(layer)) entries.push_back({text, {c[0], c[1], c[2]}, layer});
    };
    const SceneContent& c = content;
    if (!c.T.empty()) add("T  touches (" + std::to_string(c.T.size()) + ")", kTColor, SceneLayer::T);
    if (!c.aPlus.empty())
      add("A+ actuated (" + std::to_string(c.aPlus.size()) + ")", kAPlusColor, SceneLayer::APlus);
    if (!c.aMinus.empty())
      add("A- not actuated (" + std::to_string(c.aMinus.size()) + ")", kAMinusColor, SceneLayer::AMinus);
    if (c.functionalPoint) add("functional point (truth)", kFunctionalColor, SceneLayer::Functional);
    if (c.peak) add("density peak (estimate)", peakColor(), SceneLayer::Peak);
    if (!c.pairs.empty())
      add("point pairs (" + std::to_string(c.pairs.size()) + ")", kPairColor, SceneLayer::Pairs);
    if (!c.unconstrained.empty())
      add("free motion (" + std::to_string(c.unconstrained.size()) + ")", kUnconstrainedColor,
          SceneLayer::Unconstrained);
    if (!c.nextTouches.empty())
      add("next touches (" + std::to_string(c.nextTouches.size()) + ")", kNextTouchColor,
          SceneLayer::NextTouches);
    if (!c.hypothesisEvents.empty())
      add("other poses' events (" + std::to_string(c.hypothesisEvents.size()) + ")", kHypothesisColor,
          SceneLayer::Hypotheses);
    // The grey points of the colouring shown: no evidence for F, undefined for the spread.
    std::size_t grey = 0;
    if (colorUnavailable())
      grey = c.model.size();
    else
      for (float f : colorValues()) grey += std::isnan(f) ? 1 : 0;
    if (grey > 0) {
      const double g[3] = {ColorMap::kNoEvidence[0] / 255.0, ColorMap::kNoEvidence[1] / 255.0,
                           ColorMap::kNoEvidence[2] / 255.0};
      const char* what = colorUnavailable()                 ? "not available"
                         : style.colorBy == ColorBy::Spread ? "spread undefined"
                                                            : "no evidence";
      add(std::string(what) + " (" + std::to_string(grey) + " points)", g, SceneLayer::Model);
    }
    if (entries.empty()) return;
    legend = Ptr<vtkLegendBoxActor>::New();
    legend->SetNumberOfEntries(static_cast<int>(entries.size()));
    auto symbol = Ptr<vtkSphereSource>::New();
    symbol->SetThetaResolution(16);
    symbol->SetPhiResolution(8);
    symbol->Update();
    for (std::size_t i = 0; i < entries.size(); ++i) {
      legend->SetEntry(static_cast<int>(i), symbol->GetOutput(), entries[i].text.c_str(),
                       entries[i].color);
    }
    legendEntries = entries.size();
    placeLegend();
    legend->BorderOff();
    // A backdrop: the entries are written in their own colours, which the cloud behind them
    // may share (the no-evidence grey over grey points).
    legend->UseBackgroundOn();
    legend->SetBackgroundOpacity(0.75);
    if (style.background == SceneBackground::Dark)
      legend->SetBackgroundColor(0.08, 0.09, 0.10);
    else
      legend->SetBackgroundColor(1.0, 1.0, 1.0);
    legend->SetPadding(4);
    legend->GetEntryTextProperty()->SetFontFamilyToArial();
    legend->GetEntryTextProperty()->SetShadow(false);
    legend->GetEntryTextProperty()->SetFontSize(14);
    legend->ScalarVisibilityOff();
    overlay->AddViewProp(legend);
  }

  void applyStyle() {
    const SceneStyle& s = style;
    if (modelPoly && (coloredWith != colorKey() || coloredRange != range())) colorModel();
    // Evidence and spread always show a bar: their values, or that they are not available.
    const bool density = !content.F.empty() || s.colorBy != ColorBy::F;
    auto show = [&](vtkProp* prop, SceneLayer layer) {
      if (prop) prop->SetVisibility(s.layers.count(layer) > 0);
    };
    show(model, SceneLayer::Model);
    show(surface, SceneLayer::Surface);
    show(t, SceneLayer::T);
    show(aPlus, SceneLayer::APlus);
    show(aMinus, SceneLayer::AMinus);
    show(functional, SceneLayer::Functional);
    show(peak, SceneLayer::Peak);
    if (peak) peak->GetProperty()->SetColor(peakColor()[0], peakColor()[1], peakColor()[2]);
    show(pairs, SceneLayer::Pairs);
    show(axes, SceneLayer::Axes);
    show(unconstrained, SceneLayer::Unconstrained);
    show(unconstrainedGhost, SceneLayer::Unconstrained);
    show(nextTouchesGhost, SceneLayer::NextTouches);
    for (const auto& l : unconstrainedLabels) show(l, SceneLayer::Unconstrained);
    show(nextTouches, SceneLayer::NextTouches);
    for (const auto& l : touchLabels) show(l, SceneLayer::NextTouches);
    show(hypotheses, SceneLayer::Hypotheses);
    if (hypotheses) hypotheses->GetProperty()->SetPointSize(static_cast<float>(0.7 * s.eventPointSize));
    if (scalarBar) {
      // A colour scale with nothing coloured by it would mislead.
      scalarBar->SetVisibility(density && model && s.layers.count(SceneLayer::ScalarBar) > 0);
      scalarBar->SetTitle(scalarBarTitle().c_str());
      // Evidence counts events: whole numbers once the range allows.
      scalarBar->SetLabelFormat(s.colorBy == ColorBy::Evidence && range().second >= 5 ? "%.0f" : "%.2f");
    }
    if (model) model->GetProperty()->SetPointSize(static_cast<float>(s.pointSize));
    for (vtkActor* a : {t.Get(), aPlus.Get(), aMinus.Get()})
      if (a) a->GetProperty()->SetPointSize(static_cast<float>(s.eventPointSize));
    if (surface) {
      surface->GetProperty()->SetOpacity(s.surfaceOpacity);
      // An opaque surface would hide the cloud drawn on it; pull the points towards the camera.
      if (model) vtkPolyDataMapper::SafeDownCast(model->GetMapper())->SetRelativeCoincidentTopologyPointOffsetParameter(-2);
    }
    double text = 0.95;
    switch (s.background) {
      case SceneBackground::Dark:
        renderer->GradientBackgroundOn();
        renderer->SetBackground(0.11, 0.12, 0.14);
        renderer->SetBackground2(0.27, 0.29, 0.33);
        break;
      case SceneBackground::Light:
        renderer->GradientBackgroundOn();
        renderer->SetBackground(0.80, 0.82, 0.85);
        renderer->SetBackground2(0.97, 0.97, 0.98);
        text = 0.1;
        break;
      case SceneBackground::White:
        renderer->GradientBackgroundOff();
        renderer->SetBackground(1, 1, 1);
        text = 0.1;
        break;
    }
    if (scalarBar)
      for (vtkTextProperty* p : {scalarBar->GetTitleTextProperty(), scalarBar->GetLabelTextProperty(),
                                 scalarBar->GetAnnotationTextProperty()})
        p->SetColor(text, text, text);
    buildLegend();
    if (legend) legend->GetEntryTextProperty()->SetColor(text, text, text);
    if (axes)
      for (vtkCaptionActor2D* cap : {axes->GetXAxisCaptionActor2D(), axes->GetYAxisCaptionActor2D(),
                                     axes->GetZAxisCaptionActor2D()})
        cap->GetCaptionTextProperty()->SetColor(text, text, text);
  }
};

Scene::Scene() : d_(std::make_unique<Internals>()) {
  d_->renderer->SetUseFXAA(false);  // deterministic pixels: no post-process smoothing
  d_->overlay->SetLayer(1);
  d_->overlay->InteractiveOff();
  d_->overlay->SetUseFXAA(false);
  // The overlay's 3D props (the uncertainty layers' ghosts) are seen through the main camera.
  d_->overlay->SetActiveCamera(d_->renderer->GetActiveCamera());
  auto place = vtkSmartPointer<vtkCallbackCommand>::New();
  // The Scene, not its Internals: adopt() hands the Internals to another Scene.
  place->SetClientData(this);
  place->SetCallback([](vtkObject*, unsigned long, void* data, void*) {
    static_cast<Scene*>(data)->d_->placeLegend();
  });
  d_->renderer->AddObserver(vtkCommand::StartEvent, place);
  d_->applyStyle();
}

Scene::~Scene() = default;

namespace {

void checkPerPoint(const std::vector<float>& values, std::size_t points, const char* what) {
  if (!values.empty() && values.size() != points)
    throw Error("scene: " + std::to_string(values.size()) + " values of " + what + " for " +
                std::to_string(points) + " model points");
}

void checkUncertainty(const std::vector<UnconstrainedDirection>& unconstrained,
                      const std::vector<NextTouch>& touches,
                      const std::vector<std::vector<Eigen::Vector3d>>& hypothesisEvents) {
  for (std::size_t i = 0; i < unconstrained.size(); ++i)
    if (!unconstrained[i].axis.allFinite() || !(unconstrained[i].axis.norm() > 0) ||
        !unconstrained[i].point.allFinite())
      throw Error("scene: unconstrained direction " + std::to_string(i) +
                  " needs a finite, non-zero axis and a finite point");
  for (std::size_t i = 0; i < touches.size(); ++i)
    if (!touches[i].modelPoint.allFinite() || !touches[i].modelNormal.allFinite() ||
        !(touches[i].modelNormal.norm() > 0))
      throw Error("scene: next touch " + std::to_string(i + 1) +
                  " needs a finite point and a finite, non-zero normal");
  for (const auto& cloud : hypothesisEvents) checkFinite(cloud, "hypothesis event");
}

}  // namespace

void Scene::setContent(SceneContent content) {
  checkPerPoint(content.F, content.model.size(), "F");
  checkPerPoint(content.evidence, content.model.size(), "evidence");
  checkPerPoint(content.spread, content.model.size(), "spread");
  checkUncertainty(content.unconstrained, content.nextTouches, content.hypothesisEvents);
  checkFinite(content.model.points, "model");
  checkFinite(content.T, "T");
  checkFinite(content.aPlus, "A+");
  checkFinite(content.aMinus, "A-");
  if (content.functionalPoint && !content.functionalPoint->allFinite())
    throw Error("scene: the functional point is not finite");
  if (content.peak && !content.peak->allFinite()) throw Error("scene: the peak is not finite");
  d_->content = std::move(content);
  d_->build();
}

void Scene::setEvents(std::vector<Eigen::Vector3d> T, std::vector<Eigen::Vector3d> aPlus,
                      std::vector<Eigen::Vector3d> aMinus, std::vector<PointPair> pairs) {
  checkFinite(T, "T");
  checkFinite(aPlus, "A+");
  checkFinite(aMinus, "A-");
  SceneContent& c = d_->content;
  c.T = std::move(T);
  c.aPlus = std::move(aPlus);
  c.aMinus = std::move(aMinus);
  c.pairs = std::move(pairs);
  for (vtkActor* a : {d_->t.Get(), d_->aPlus.Get(), d_->aMinus.Get()})
    if (a) d_->renderer->RemoveActor(a);
  d_->t = d_->eventActor(c.T, kTColor);
  d_->aPlus = d_->eventActor(c.aPlus, kAPlusColor);
  d_->aMinus = d_->eventActor(c.aMinus, kAMinusColor);
  d_->buildPairs();
  d_->applyStyle();
}

void Scene::setDensity(std::vector<float> F, std::optional<Eigen::Vector3d> peak) {
  setDensity(std::move(F), peak, {}, {});
}

void Scene::setDensity(std::vector<float> F, std::optional<Eigen::Vector3d> peak,
                       std::vector<float> evidence, std::vector<float> spread) {
  SceneContent& c = d_->content;
  checkPerPoint(F, c.model.size(), "F");
  checkPerPoint(evidence, c.model.size(), "evidence");
  checkPerPoint(spread, c.model.size(), "spread");
  if (peak && !peak->allFinite()) throw Error("scene: the peak is not finite");
  c.F = std::move(F);
  c.evidence = std::move(evidence);
  c.spread = std::move(spread);
  c.peak = peak;
  d_->colorModel();
  if (d_->modelPoly) d_->modelPoly->Modified();
  if (d_->peak) d_->renderer->RemoveActor(d_->peak);
  d_->peak = nullptr;
  if (c.peak) d_->peak = d_->marker(*c.peak, d_->markerRadius() * 1.5, d_->peakColor());
  d_->applyStyle();  // visibility, the peak's colour, the legend's counts
}

void Scene::setUncertainty(std::vector<UnconstrainedDirection> unconstrained,
                           std::vector<NextTouch> nextTouches,
                           std::vector<std::vector<Eigen::Vector3d>> hypothesisEvents) {
  checkUncertainty(unconstrained, nextTouches, hypothesisEvents);
  SceneContent& c = d_->content;
  c.unconstrained = std::move(unconstrained);
  c.nextTouches = std::move(nextTouches);
  c.hypothesisEvents = std::move(hypothesisEvents);
  d_->buildUncertainty();
  d_->applyStyle();  // visibility, the legend's entries
}

void Scene::setStyle(const SceneStyle& style) {
  style.validate();
  d_->style = style;
  d_->applyStyle();
}

const SceneContent& Scene::content() const { return d_->content; }
const SceneStyle& Scene::style() const { return d_->style; }

Eigen::AlignedBox3d Scene::bounds() const {
  const SceneContent& c = d_->content;
  const auto& layers = d_->style.layers;
  Eigen::AlignedBox3d box;
  auto extend = [&](const std::vector<Eigen::Vector3d>& pts, SceneLayer layer) {
    if (layers.count(layer))
      for (const auto& p : pts) box.extend(p);
  };
  extend(c.model.points, SceneLayer::Model);
  if (c.surface && layers.count(SceneLayer::Surface))
    for (const auto& v : c.surface->vertices) box.extend(v);
  extend(c.T, SceneLayer::T);
  extend(c.aPlus, SceneLayer::APlus);
  extend(c.aMinus, SceneLayer::AMinus);
  if (c.functionalPoint && layers.count(SceneLayer::Functional)) box.extend(*c.functionalPoint);
  if (c.peak && layers.count(SceneLayer::Peak)) box.extend(*c.peak);
  if (layers.count(SceneLayer::Pairs))
    for (const auto& p : c.pairs) {
      box.extend(p.source);
      box.extend(p.target);
    }
  if (layers.count(SceneLayer::Hypotheses))
    for (const auto& cloud : c.hypothesisEvents) extend(cloud, SceneLayer::Hypotheses);
  // The approach arrows stand off the surface (buildUncertainty: a fifth of the model's size).
  if (layers.count(SceneLayer::NextTouches))
    for (const auto& t : c.nextTouches) {
      box.extend(t.modelPoint);
      box.extend(t.modelPoint + 0.2 * d_->modelSize() * t.modelNormal.normalized());
    }
  // Nothing visible: frame the model anyway, so that toggling layers never loses the camera.
  if (box.isEmpty()) box = c.model.bounds();
  return box;
}

void Scene::resetCamera(const std::string& view, double aspect) {
  Eigen::AlignedBox3d box = bounds();
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.1), Eigen::Vector3d::Constant(0.1));
  setCamera(namedView(view, box, aspect));
}

void Scene::setCamera(const CameraSpec& camera) {
  camera.validate();
  vtkCamera* c = d_->renderer->GetActiveCamera();
  c->SetPosition(camera.position.data());
  c->SetFocalPoint(camera.focalPoint.data());
  c->SetViewUp(camera.viewUp.data());
  c->SetViewAngle(camera.viewAngle);
  c->OrthogonalizeViewUp();
  d_->renderer->ResetCameraClippingRange();
}

CameraSpec Scene::camera() const {
  vtkCamera* c = d_->renderer->GetActiveCamera();
  CameraSpec s;
  c->GetPosition(s.position.data());
  c->GetFocalPoint(s.focalPoint.data());
  c->GetViewUp(s.viewUp.data());
  s.viewAngle = c->GetViewAngle();
  return s;
}

std::size_t Scene::shownPoints(SceneLayer layer) const {
  const SceneContent& c = d_->content;
  if (!d_->style.layers.count(layer)) return 0;
  switch (layer) {
    case SceneLayer::Model: return c.model.size();
    case SceneLayer::T: return c.T.size();
    case SceneLayer::APlus: return c.aPlus.size();
    case SceneLayer::AMinus: return c.aMinus.size();
    case SceneLayer::Functional: return c.functionalPoint ? 1 : 0;
    case SceneLayer::Peak: return c.peak ? 1 : 0;
    case SceneLayer::Pairs: return 2 * c.pairs.size();
    case SceneLayer::Surface: return c.surface ? c.surface->vertices.size() : 0;
    // The uncertainty layers count what they draw: directions, touches, hypothesis points.
    case SceneLayer::Unconstrained: return c.unconstrained.size();
    case SceneLayer::NextTouches: return c.nextTouches.size();
    case SceneLayer::Hypotheses: {
      std::size_t n = 0;
      for (const auto& cloud : c.hypothesisEvents) n += cloud.size();
      return n;
    }
    default: return 0;
  }
}

std::pair<double, double> Scene::colorRange() const { return d_->range(); }
std::string Scene::scalarBarTitle() const { return d_->scalarBarTitle(); }

void Scene::setSelection(const std::vector<Eigen::Vector3d>& points) {
  checkFinite(points, "selected");
  d_->selectionPoints = points;
  d_->buildSelection();
}

std::size_t Scene::selectionSize() const { return d_->selectionPoints.size(); }

std::optional<Scene::Pick> Scene::pickEvent(double x, double y, double tolerance) const {
  vtkRenderer* ren = d_->renderer;
  if (!ren->GetRenderWindow()) return std::nullopt;
  std::optional<Pick> best;
  double bestDistance = tolerance * tolerance, bestDepth = 2.0;
  const std::pair<SceneLayer, const std::vector<Eigen::Vector3d>*> layers[] = {
      {SceneLayer::T, &d_->content.T},
      {SceneLayer::APlus, &d_->content.aPlus},
      {SceneLayer::AMinus, &d_->content.aMinus}};
  for (const auto& [layer, points] : layers) {
    if (!d_->style.layers.count(layer)) continue;
    for (std::size_t i = 0; i < points->size(); ++i) {
      const Eigen::Vector3d& p = (*points)[i];
      ren->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
      ren->WorldToDisplay();
      double d[3];
      ren->GetDisplayPoint(d);
      const double dist = (d[0] - x) * (d[0] - x) + (d[1] - y) * (d[1] - y);
      // The nearest on screen; among points on the same pixel, the one in front.
      if (dist < bestDistance - 1e-9 || (std::abs(dist - bestDistance) <= 1e-9 && d[2] < bestDepth)) {
        bestDistance = dist;
        bestDepth = d[2];
        best = Pick{layer, i};
      }
    }
  }
  return best;
}

std::optional<std::size_t> Scene::pickModel(double x, double y, double tolerance) const {
  vtkRenderer* ren = d_->renderer;
  if (!ren->GetRenderWindow() || !d_->style.layers.count(SceneLayer::Model)) return std::nullopt;
  // One matrix for all points: world -> normalised device coordinates -> display.
  vtkCamera* cam = ren->GetActiveCamera();
  const double aspect = ren->GetTiledAspectRatio();
  vtkMatrix4x4* m = cam->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  int* size = ren->GetSize();
  int* origin = ren->GetOrigin();
  std::optional<std::size_t> best;
  double bestDepth = 2.0;
  const auto& pts = d_->content.model.points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d& p = pts[i];
    double v[4] = {p.x(), p.y(), p.z(), 1.0}, out[4];
    m->MultiplyPoint(v, out);
    if (out[3] <= 0) continue;
    const double nx = out[0] / out[3], ny = out[1] / out[3], nz = out[2] / out[3];
    const double dx = origin[0] + (nx + 1) * 0.5 * size[0] - x;
    const double dy = origin[1] + (ny + 1) * 0.5 * size[1] - y;
    if (dx * dx + dy * dy > tolerance * tolerance) continue;
    if (nz < bestDepth) {
      bestDepth = nz;
      best = i;
    }
  }
  return best;
}

vtkRenderer* Scene::renderer() const { return d_->renderer; }
vtkRenderer* Scene::overlay() const { return d_->overlay; }

void Scene::adopt(Scene& built) {
  if (&built == this) return;
  // Our props out (a view's own, such as a gizmo, stay), the built ones in: they were never
  // rendered, so the next render uploads them once.
  d_->clearActors();
  for (auto [from, to] : {std::pair{built.d_->renderer.Get(), d_->renderer.Get()},
                          std::pair{built.d_->overlay.Get(), d_->overlay.Get()}}) {
    vtkPropCollection* props = from->GetViewProps();
    vtkCollectionSimpleIterator it;
    props->InitTraversal(it);
    std::vector<vtkProp*> moved;
    while (vtkProp* prop = props->GetNextProp(it)) moved.push_back(prop);
    for (vtkProp* prop : moved) {
      to->AddViewProp(prop);
      from->RemoveViewProp(prop);
    }
  }
  // Keep our renderers (the window, camera and observers hold them) and take the rest.
  std::swap(d_->renderer, built.d_->renderer);
  std::swap(d_->overlay, built.d_->overlay);
  std::swap(d_, built.d_);
}

}  // namespace actuate
