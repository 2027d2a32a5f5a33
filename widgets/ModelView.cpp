#include "widgets/ModelView.h"

#include <QMouseEvent>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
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
