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

#include "widgets/OffscreenRenderer.h"

namespace actuate {

struct ModelView::Internals {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  Scene scene;
  QPoint pressAt;
  bool pressed = false;
  vtkSmartPointer<vtkBoxWidget2> gizmo;
  vtkSmartPointer<vtkBoxRepresentation> gizmoRep;
  vtkSmartPointer<vtkCallbackCommand> gizmoDone;
};

ModelView::ModelView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Internals>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->widget = new QVTKOpenGLNativeWidget(this);
  d_->window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  d_->widget->setRenderWindow(d_->window);
  // The same scene the offscreen renderer draws (widgets/Scene.h).
  d_->window->SetNumberOfLayers(2);
  d_->window->AddRenderer(d_->scene.renderer());
  d_->window->AddRenderer(d_->scene.overlay());
  layout->addWidget(d_->widget);
  d_->widget->installEventFilter(this);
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

void ModelView::render() { d_->window->Render(); }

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
  Scene copy;
  copy.setContent(d_->scene.content());
  copy.setStyle(d_->scene.style());
  copy.setSelection({});
  copy.setCamera(d_->scene.camera());
  OffscreenRenderer renderer(width, height);
  writePng(renderer.render(copy), file.toStdString());
}

ModelView::~ModelView() = default;

double ModelView::aspect() const {
  return height() > 0 ? static_cast<double>(width()) / height() : 4.0 / 3.0;
}

void ModelView::setModelCloud(const PointCloud& cloud) {
  SceneContent content;
  content.model = cloud;
  setContent(std::move(content));
}

void ModelView::setContent(SceneContent content) {
  d_->scene.setContent(std::move(content));
  d_->scene.resetCamera("iso", aspect());
  d_->window->Render();
}

void ModelView::setStyle(const SceneStyle& style) {
  d_->scene.setStyle(style);
  d_->window->Render();
}

void ModelView::setView(const std::string& name) {
  d_->scene.resetCamera(name, aspect());
  d_->window->Render();
}

void ModelView::clear() {
  d_->scene.setContent({});
  d_->window->Render();
}

void ModelView::setPointSize(double pixels) {
  SceneStyle style = d_->scene.style();
  style.pointSize = pixels;
  setStyle(style);
}

std::size_t ModelView::shownPoints() const { return d_->scene.shownPoints(SceneLayer::Model); }

Scene& ModelView::scene() { return d_->scene; }

}  // namespace actuate
