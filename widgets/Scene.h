#pragma once
// The 3D scene of a result: the model (cloud coloured by F, optional surface), the event clouds
// T, A+ and A-, the functional point of a simulated session, picked point pairs, a scalar bar and
// axes. One builder feeds the workbench's view and the offscreen renderer, so a snapshot shows
// what the user sees.
//
// The header carries no VTK (as F3D's public headers): the renderer is handed out as a forward-
// declared pointer for the view that hosts it. No QWidget either: tests and the CLI render it
// without Qt.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "model/Camera.h"
#include "model/Mesh.h"
#include "model/NextTouches.h"
#include "model/Registration.h"

class vtkRenderer;

namespace actuate {

enum class SceneLayer {
  Model, Surface, T, APlus, AMinus, Functional, Peak, Pairs, ScalarBar, Axes, Legend,
  Unconstrained,  // an arrow per free translation, an arc about the axis per free rotation, labelled with the range
  NextTouches,    // numbered markers on the model with the approach direction
  Hypotheses      // the other hypotheses' event clouds, faint
};

// "model", "surface", "T", "A+", "A-", "functional", "peak", "pairs", "scalarbar", "axes",
// "legend", "unconstrained", "next-touches", "hypotheses".
const char* layerName(SceneLayer layer);
const std::vector<SceneLayer>& allLayers();
// A comma-separated list of names (case-insensitive; "all" for every layer). Throws Error naming
// an unknown layer and listing the known ones.
std::set<SceneLayer> parseLayers(const std::string& list);
// Everything but the surface and the axes: the uncertainty layers included (empty, so invisible,
// for a confident result).
std::set<SceneLayer> defaultLayers();
// The label of a free direction: "slide ±12 mm", "free slide" (range unset), "turn ±20°", "free turn".
std::string unconstrainedLabel(const UnconstrainedDirection& direction);

// What the scene shows, in the model frame (metres).
struct SceneContent {
  PointCloud model;                        // P; normals, when present, shade the points
  std::vector<float> F;                    // per model point, NaN: no evidence; empty: no density
  std::optional<Mesh> surface;             // the tool's mesh, when the model came from one
  std::vector<Eigen::Vector3d> T, aPlus, aMinus;
  std::optional<Eigen::Vector3d> functionalPoint;
  double functionalRadius = 0;             // the marker's radius; 0: sized from the model
  std::optional<Eigen::Vector3d> peak;     // the pipeline's estimate of it (DensityPeak)
  std::vector<PointPair> pairs;            // source and target both in the model frame
  // What registration is unsure of (issue 16), all in the model frame.
  std::vector<UnconstrainedDirection> unconstrained;
  std::vector<NextTouch> nextTouches;      // modelPoint, modelNormal; numbered 1.. in this order
  // The event cloud C as each hypothesis other than the best places it (hypotheses[1..]).
  std::vector<std::vector<Eigen::Vector3d>> hypothesisEvents;
  // Per model point, for the other colourings; empty: not known (that colouring shows every
  // point in the no-evidence grey and the scalar bar says "(not available)").
  std::vector<float> evidence;             // n+ + n- within d
  std::vector<float> spread;               // max - min of F over the hypotheses; NaN: undefined
};

// What colours the model points: F, the evidence n+ + n-, or the spread of F over hypotheses.
enum class ColorBy { F, Evidence, Spread };
const char* toString(ColorBy c);          // "F", "evidence", "spread"
ColorBy colorByFromString(const std::string& s);  // case-insensitive; throws Error naming the choices

enum class SceneBackground { Dark, Light, White };

struct SceneStyle {
  std::string colorMap = "viridis";        // model/ColorMap names
  double pointSize = 3.0;                  // model points, pixels
  double eventPointSize = 9.0;             // T, A+, A-, pixels
  double surfaceOpacity = 0.35;
  std::set<SceneLayer> layers = defaultLayers();
  ColorBy colorBy = ColorBy::F;
  // Empty: named after colorBy ("P(actuation)", "evidence n+ + n-", "F range over hypotheses");
  // either way " (not available)" is added when the colouring has no data.
  std::string scalarBarTitle;
  // F values mapped to the ends of the colour map. Unset: 0 to the largest F rounded up to a
  // tenth, so that a session whose F peaks at 0.4 still shows its hot region; the scalar bar
  // always labels the range in use. {0, 1} shows F as an absolute probability. Only for F:
  // evidence and spread always span 0 to their largest value (0 to 1 when that is 0).
  std::optional<std::pair<double, double>> range;
  SceneBackground background = SceneBackground::Dark;
  // Throws Error for an unknown colour map or sizes that are not positive.
  void validate() const;
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Replaces what is shown. Throws Error when F's size differs from the model's, or a point is not
  // finite. The camera is kept (call resetCamera to fit the new content).
  void setContent(SceneContent content);
  // New event clouds and pairs for the same model (a re-detection, a moved transform): rebuilds
  // only their actors. Throws Error for non-finite points.
  void setEvents(std::vector<Eigen::Vector3d> T, std::vector<Eigen::Vector3d> aPlus,
                 std::vector<Eigen::Vector3d> aMinus, std::vector<PointPair> pairs);
  // A new density for the same model (a new d, or the events moved): recolours the points and
  // moves the peak marker without rebuilding the rest. Throws Error when F's size differs.
  void setDensity(std::vector<float> F, std::optional<Eigen::Vector3d> peak);
  // The same with the evidence and spread colourings (SceneContent::evidence, spread); the
  // overload above clears them (they belong to the density they came with).
  void setDensity(std::vector<float> F, std::optional<Eigen::Vector3d> peak,
                  std::vector<float> evidence, std::vector<float> spread);
  // New unconstrained directions, next touches and hypothesis clouds: rebuilds only their actors.
  // Throws Error for a non-finite point or a zero axis or normal.
  void setUncertainty(std::vector<UnconstrainedDirection> unconstrained,
                      std::vector<NextTouch> nextTouches,
                      std::vector<std::vector<Eigen::Vector3d>> hypothesisEvents);
  // Colours, sizes and visibility; cheap (no geometry is rebuilt unless the colour map changed).
  void setStyle(const SceneStyle& style);
  const SceneContent& content() const;
  const SceneStyle& style() const;

  // What the visible layers span (the model, events, marker and pairs); empty when nothing is.
  Eigen::AlignedBox3d bounds() const;
  // A named view (model/Camera.h) fitted to bounds() for a viewport of `aspect`.
  void resetCamera(const std::string& view = "iso", double aspect = 4.0 / 3.0);
  void setCamera(const CameraSpec& camera);
  CameraSpec camera() const;

  // Number of points drawn per layer (0 for hidden or empty layers): what a test can check
  // without reading pixels. Unconstrained: directions; NextTouches: touches; Hypotheses: the
  // points of all the other hypotheses' event clouds.
  std::size_t shownPoints(SceneLayer layer) const;
  // The scalar bar's title as drawn (SceneStyle::scalarBarTitle or the colouring's name, with
  // " (not available)" when the colouring has no data).
  std::string scalarBarTitle() const;
  // The range the colours span now, of the current colouring (for F: SceneStyle::range or the
  // automatic one; evidence and spread: 0 to their largest value, or 0..1).
  std::pair<double, double> colorRange() const;

  // Points drawn highlighted over the rest (the selected trial's events); cheap to change.
  void setSelection(const std::vector<Eigen::Vector3d>& points);
  std::size_t selectionSize() const;

  // The visible event point (T, A+, A-) nearest to display pixel (x, y) (VTK display
  // coordinates: origin at the bottom left) within `tolerance` pixels, if any. Needs the scene
  // to have been rendered once (the viewport size comes from the window).
  struct Pick {
    SceneLayer layer;
    std::size_t index;  // into SceneContent::T, aPlus or aMinus
  };
  std::optional<Pick> pickEvent(double x, double y, double tolerance = 8.0) const;
  // The visible model point under (x, y): among those within `tolerance` pixels, the one
  // nearest the camera. Returns its index into SceneContent::model.
  std::optional<std::size_t> pickModel(double x, double y, double tolerance = 4.0) const;

  // For the view or the offscreen window that renders the scene. A renderer belongs to one
  // render window at a time.
  vtkRenderer* renderer() const;
  // The legend and the scalar bar, in a second layer drawn over the first (in one renderer,
  // points drawn after them can cover them). Its window needs two layers.
  vtkRenderer* overlay() const;

  // Takes what `built` shows (content, style, selection, its VTK data and actors) into this
  // scene's renderers, keeping this scene's renderers, camera and the props it did not add;
  // `built` is left with this scene's old state. `built` may have been made and filled on
  // another thread, as long as it was never rendered: how a view builds its data off the GUI
  // thread and swaps it in with one cheap step (widgets/ModelView.h).
  void adopt(Scene& built);

 private:
  struct Internals;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
