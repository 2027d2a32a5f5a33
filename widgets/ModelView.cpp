#include "widgets/ModelView.h"

#include <QMouseEvent>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkBoxRepresentation.h>
#include <vtkBoxWidget2.h>
#include <vtkCallbackCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkMatrix4x4.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkTransform.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <QThreadPool>
#include <QTimer>
#include <atomic>
#include <mutex>
#include <optional>

#include "model/Error.h"
#include "widgets/OffscreenRenderer.h"

namespace actuate {

namespace {

// What the GUI thread and the build worker share. Requests are numbered (`latest`); the worker
// alone keeps `chain`, the content as the requests so far make it, and builds only the newest
// request it sees; the GUI thread takes `built` and shows it only if no newer request came.
struct BuildState {
  std::atomic<int> latest{0};
  std::shared_ptr<const SceneContent> chain = std::make_shared<SceneContent>();
  std::mutex mutex;
  struct Built {
    int serial = 0;
    std::unique_ptr<Scene> scene;
    std::string error;
    int styles = 0;  // ModelView's setStyle count when it was asked for
  };
  std::optional<Built> built;  // under mutex; a newer one replaces an untaken older one
};

}  // namespace

struct ModelView::Internals {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  Scene scene;
  QPoint pressAt;
  bool pressed = false;
  vtkSmartPointer<vtkBoxWidget2> gizmo;
  vtkSmartPointer<vtkBoxRepresentation> gizmoRep;
  vtkSmartPointer<vtkCallbackCommand> gizmoDone;
  std::shared_ptr<BuildState> build = std::make_shared<BuildState>();
  int shown = 0;             // the request shown (or refused) last
  bool fitPending = false;   // a request since then asked to fit the camera
  std::vector<Eigen::Vector3d> selection;
  bool renderQueued = false;
  int styles = 0;            // setStyle calls so far: a build made with an older style gets the new one
  QThreadPool pool;          // one thread: requests are applied in the order they were made
};

ModelView::ModelView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Internals>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->widget = new QVTKOpenGLNativeWidget(this);
  d_->window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  // No multisampling, as the offscreen snapshot (the same pixels as `render` writes); under
  // software OpenGL the default 8 samples cost most of a frame.
  d_->window->SetMultiSamples(0);
  d_->widget->setRenderWindow(d_->window);
  // The same scene the offscreen renderer draws (widgets/Scene.h).
  d_->window->SetNumberOfLayers(2);
  d_->window->AddRenderer(d_->scene.renderer());
  d_->window->AddRenderer(d_->scene.overlay());
  layout->addWidget(d_->widget);
  d_->widget->installEventFilter(this);
  d_->pool.setMaxThreadCount(1);
  d_->pool.setExpiryTimeout(-1);
}

bool ModelView::eventFilter(QObject* watched, QEvent* event) {
  if (watched == d_->widget) {
    if (event->type() == QEvent::MouseButtonPress) {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->button() == Qt::LeftButton) {
        d_->pressed = true;
        d_->pressAt = e->pos();
      }
    } else if (event->type() == QEvent::MouseButtonRelease) {
      auto* e = static_cast<QMouseEvent*>(event);
      if (e->button() == Qt::LeftButton && d_->pressed) {
        d_->pressed = false;
        // A click, not the end of a rotation: the mouse moved no more than a few pixels.
        if ((e->pos() - d_->pressAt).manhattanLength() <= 3) {
          const double ratio = d_->widget->devicePixelRatioF();
          emit clicked(e->pos().x() * ratio, (d_->widget->height() - 1 - e->pos().y()) * ratio);
        }
      }
    }
  }
  return QWidget::eventFilter(watched, event);
}

void ModelView::render() {
  d_->renderQueued = false;
  d_->window->Render();
}

void ModelView::requestRender() {
  if (d_->renderQueued) return;
  d_->renderQueued = true;
  QTimer::singleShot(0, this, [this] {
    if (d_->renderQueued) render();  // not when a render came first
  });
}

void ModelView::request(std::shared_ptr<SceneContent> replacement,
                        std::function<void(SceneContent&)> edit, bool fitCamera) {
  const int serial = ++d_->build->latest;
  d_->fitPending = d_->fitPending || fitCamera;
  std::shared_ptr<BuildState> state = d_->build;
  // The style as it is now; takeBuilt applies the one of that moment (cheap: no geometry).
  const SceneStyle style = d_->scene.style();
  const int styles = d_->styles;
  d_->pool.start([this, state, serial, style, styles, replacement, edit = std::move(edit)] {
    const std::shared_ptr<const SceneContent> previous = state->chain;
    std::shared_ptr<SceneContent> next = replacement ? replacement : std::make_shared<SceneContent>(*previous);
    BuildState::Built built;
    built.serial = serial;
    built.styles = styles;
    try {
      if (edit) edit(*next);
      state->chain = next;
      if (serial != state->latest.load()) return;  // overtaken: the newer request builds
      auto scene = std::make_unique<Scene>();
      scene->setStyle(style);
      scene->setContent(*next);
      built.scene = std::move(scene);
    } catch (const std::exception& e) {
      state->chain = previous;  // the next edit starts from what was valid
      built.error = e.what();
    }
    {
      std::lock_guard<std::mutex> lock(state->mutex);
      state->built = std::move(built);
    }
    // The destructor waits for this job, so `this` outlives it; a call still queued when the
    // view goes is discarded with it.
    QMetaObject::invokeMethod(this, [this] { takeBuilt(true); }, Qt::QueuedConnection);
  });
}

std::string ModelView::takeBuilt(bool reportError) {
  std::optional<BuildState::Built> built;
  {
    std::lock_guard<std::mutex> lock(d_->build->mutex);
    built.swap(d_->build->built);
  }
  // Nothing, or an older content than the newest asked for: that one is on its way.
  if (!built || built->serial != d_->build->latest.load()) return {};
  d_->shown = built->serial;
  if (!built->error.empty()) {
    if (reportError) emit buildFailed(QString::fromStdString(built->error));
    return built->error;
  }
  const SceneStyle style = d_->scene.style();
  d_->scene.adopt(*built->scene);
  if (built->styles != d_->styles) d_->scene.setStyle(style);  // changed while it was built
  d_->scene.setSelection(d_->selection);
  if (d_->fitPending) d_->scene.resetCamera("iso", aspect());
  d_->fitPending = false;
  if (gizmoEnabled()) placeGizmo();
  // The frame at the next turn: the swap and the upload of the new data are two short blocks
  // instead of one, and other changes made meanwhile share the frame.
  requestRender();
  emit contentShown();
  return {};
}

void ModelView::showContent(SceneContent content, bool fitCamera) {
  request(std::make_shared<SceneContent>(std::move(content)), nullptr, fitCamera);
}

void ModelView::editContent(std::function<void(SceneContent&)> edit) {
  request(nullptr, std::move(edit), false);
}

void ModelView::setSelection(const std::vector<Eigen::Vector3d>& points) {
  d_->scene.setSelection(points);  // throws for non-finite points, before keeping them
  d_->selection = points;
}

bool ModelView::building() const { return d_->shown != d_->build->latest.load(); }

void ModelView::finishBuilding() {
  if (!building()) return;
  d_->pool.waitForDone();
  takeBuilt(true);
}

const SceneContent& ModelView::shownContent() const { return d_->scene.content(); }

void ModelView::setGizmoEnabled(bool on) {
  if (on && !d_->gizmo) {
    d_->gizmoRep = vtkSmartPointer<vtkBoxRepresentation>::New();
    d_->gizmoRep->SetPlaceFactor(1.15);
    d_->gizmoRep->GetOutlineProperty()->SetColor(1.0, 0.85, 0.2);
    d_->gizmoRep->GetOutlineProperty()->SetLineWidth(2);
    d_->gizmo = vtkSmartPointer<vtkBoxWidget2>::New();
    d_->gizmo->SetInteractor(d_->widget->interactor());
    d_->gizmo->SetRepresentation(d_->gizmoRep);
    d_->gizmo->SetScalingEnabled(false);  // rigid: move and turn only
    d_->gizmo->SetCurrentRenderer(d_->scene.renderer());
    d_->gizmoDone = vtkSmartPointer<vtkCallbackCommand>::New();
    d_->gizmoDone->SetClientData(this);
    d_->gizmoDone->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
      auto* view = static_cast<ModelView*>(self);
      auto t = vtkSmartPointer<vtkTransform>::New();
      view->d_->gizmoRep->GetTransform(t);
      Eigen::Matrix4d m;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = t->GetMatrix()->GetElement(r, c);
      if (!m.isIdentity(1e-12)) emit view->gizmoMoved(m);
    });
    d_->gizmo->AddObserver(vtkCommand::EndInteractionEvent, d_->gizmoDone);
  }
  if (!d_->gizmo) return;
  if (on) placeGizmo();
  d_->gizmo->SetEnabled(on ? 1 : 0);
  d_->window->Render();
}

bool ModelView::gizmoEnabled() const { return d_->gizmo && d_->gizmo->GetEnabled(); }

void ModelView::placeGizmo() {
  if (!d_->gizmoRep) return;
  const SceneContent& c = d_->scene.content();
  Eigen::AlignedBox3d box;
  for (const auto* pts : {&c.T, &c.aPlus, &c.aMinus})
    for (const auto& p : *pts) box.extend(p);
  if (box.isEmpty()) return;
  // A flat cloud still gets a box that can be grabbed.
  const double pad = std::max(0.005, 0.02 * box.diagonal().norm());
  double bounds[6] = {box.min().x() - pad, box.max().x() + pad, box.min().y() - pad,
                      box.max().y() + pad, box.min().z() - pad, box.max().z() + pad};
  d_->gizmoRep->PlaceWidget(bounds);
  d_->window->Render();
}

void ModelView::saveSnapshot(const QString& file, int width, int height) {
  Scene& shown = scene();  // the content last asked for
  Scene copy;
  copy.setContent(shown.content());
  copy.setStyle(shown.style());
  copy.setSelection({});
  copy.setCamera(shown.camera());
  OffscreenRenderer renderer(width, height);
  writePng(renderer.render(copy), file.toStdString());
}

ModelView::~ModelView() {
  // A build posts to this view: let it end first (its queued call then goes with the view).
  d_->pool.waitForDone();
}

double ModelView::aspect() const {
  return height() > 0 ? static_cast<double>(width()) / height() : 4.0 / 3.0;
}

void ModelView::setModelCloud(const PointCloud& cloud) {
  SceneContent content;
  content.model = cloud;
  setContent(std::move(content));
}

void ModelView::setContent(SceneContent content) {
  showContent(std::move(content), true);
  d_->pool.waitForDone();
  const std::string error = takeBuilt(false);
  if (!error.empty()) throw Error(error);
}

void ModelView::setStyle(const SceneStyle& style) {
  d_->scene.setStyle(style);
  ++d_->styles;
  render();
}

void ModelView::setView(const std::string& name) {
  d_->scene.resetCamera(name, aspect());
  d_->window->Render();
}

void ModelView::clear() {
  showContent({}, false);
  finishBuilding();
}

void ModelView::setPointSize(double pixels) {
  SceneStyle style = d_->scene.style();
  style.pointSize = pixels;
  setStyle(style);
}

std::size_t ModelView::shownPoints() const {
  const_cast<ModelView*>(this)->finishBuilding();
  return d_->scene.shownPoints(SceneLayer::Model);
}

Scene& ModelView::scene() {
  finishBuilding();
  return d_->scene;
}

}  // namespace actuate
