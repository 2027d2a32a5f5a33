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
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cctype>
#include <cmath>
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

}  // namespace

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
          SceneLayer::Legend};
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
  std::vector<Eigen::Vector3d> selectionPoints;
  Ptr<vtkLookupTable> lut = Ptr<vtkLookupTable>::New();
  std::string coloredWith;  // colour map and range of the model's current colours
  std::pair<double, double> coloredRange{0, 0};

  std::pair<double, double> range() const {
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
    const bool density = !content.F.empty();
    const auto [lo, hi] = range();
    for (std::size_t i = 0; i < content.model.size(); ++i) {
      const Rgb c = density ? map.at((content.F[i] - lo) / (hi - lo))  // NaN stays NaN: grey
                            : Rgb{kPlainModel[0], kPlainModel[1], kPlainModel[2]};
      rgb->SetTypedTuple(static_cast<vtkIdType>(i), c.data());
    }
    modelPoly->GetPointData()->SetScalars(rgb);
    coloredWith = style.colorMap;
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
    buildSelection();
    applyStyle();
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
    std::size_t noEvidence = 0;
    for (float f : c.F) noEvidence += std::isnan(f) ? 1 : 0;
    if (noEvidence > 0) {
      const double grey[3] = {ColorMap::kNoEvidence[0] / 255.0, ColorMap::kNoEvidence[1] / 255.0,
                              ColorMap::kNoEvidence[2] / 255.0};
      add("no evidence (" + std::to_string(noEvidence) + " points)", grey, SceneLayer::Model);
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
    if (modelPoly && (coloredWith != s.colorMap || coloredRange != range())) colorModel();
    const bool density = !content.F.empty();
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
    if (scalarBar) {
      // A colour scale with nothing coloured by it would mislead.
      scalarBar->SetVisibility(density && model && s.layers.count(SceneLayer::ScalarBar) > 0);
      scalarBar->SetTitle(s.scalarBarTitle.empty() ? "P(actuation)" : s.scalarBarTitle.c_str());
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
  auto place = vtkSmartPointer<vtkCallbackCommand>::New();
  place->SetClientData(d_.get());
  place->SetCallback([](vtkObject*, unsigned long, void* data, void*) {
    static_cast<Internals*>(data)->placeLegend();
  });
  d_->renderer->AddObserver(vtkCommand::StartEvent, place);
  d_->applyStyle();
}

Scene::~Scene() = default;

void Scene::setContent(SceneContent content) {
  if (!content.F.empty() && content.F.size() != content.model.size())
    throw Error("scene: " + std::to_string(content.F.size()) + " values of F for " +
                std::to_string(content.model.size()) + " model points");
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
  SceneContent& c = d_->content;
  if (!F.empty() && F.size() != c.model.size())
    throw Error("scene: " + std::to_string(F.size()) + " values of F for " +
                std::to_string(c.model.size()) + " model points");
  if (peak && !peak->allFinite()) throw Error("scene: the peak is not finite");
  c.F = std::move(F);
  c.peak = peak;
  d_->colorModel();
  if (d_->modelPoly) d_->modelPoly->Modified();
  if (d_->peak) d_->renderer->RemoveActor(d_->peak);
  d_->peak = nullptr;
  if (c.peak) d_->peak = d_->marker(*c.peak, d_->markerRadius() * 1.5, d_->peakColor());
  d_->applyStyle();  // visibility, the peak's colour, the legend's counts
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
    default: return 0;
  }
}

std::pair<double, double> Scene::colorRange() const { return d_->range(); }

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

}  // namespace actuate
