#include "widgets/ModelView.h"

#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

namespace actuate {

struct ModelView::Internals {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  Scene scene;
};

ModelView::ModelView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Internals>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->widget = new QVTKOpenGLNativeWidget(this);
  d_->window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  d_->widget->setRenderWindow(d_->window);
  // The same scene the offscreen renderer draws (widgets/Scene.h).
  d_->window->AddRenderer(d_->scene.renderer());
  layout->addWidget(d_->widget);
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
