#include "widgets/ModelView.h"

#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

namespace actuate {

struct ModelView::Internals {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkActor> cloudActor;
  std::size_t points = 0;
};

ModelView::ModelView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Internals>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->widget = new QVTKOpenGLNativeWidget(this);
  d_->window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  d_->widget->setRenderWindow(d_->window);
  d_->renderer = vtkSmartPointer<vtkRenderer>::New();
  d_->renderer->SetBackground(0.12, 0.13, 0.15);
  d_->renderer->SetBackground2(0.28, 0.30, 0.34);
  d_->renderer->GradientBackgroundOn();
  d_->window->AddRenderer(d_->renderer);
  layout->addWidget(d_->widget);
}

ModelView::~ModelView() = default;

void ModelView::setModelCloud(const PointCloud& cloud) {
  clear();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetNumberOfPoints(static_cast<vtkIdType>(cloud.size()));
  auto height = vtkSmartPointer<vtkFloatArray>::New();
  height->SetName("height");
  height->SetNumberOfValues(static_cast<vtkIdType>(cloud.size()));
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->AllocateEstimate(static_cast<vtkIdType>(cloud.size()), 1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x(), p.y(), p.z());
    height->SetValue(static_cast<vtkIdType>(i), static_cast<float>(p.z()));
    const vtkIdType id = static_cast<vtkIdType>(i);
    verts->InsertNextCell(1, &id);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(height);

  const Eigen::AlignedBox3d box = cloud.bounds();
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetHueRange(0.6, 0.5);
  lut->SetSaturationRange(0.35, 0.2);
  lut->SetValueRange(0.55, 0.95);
  lut->Build();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->SetLookupTable(lut);
  if (!box.isEmpty()) mapper->SetScalarRange(box.min().z(), box.max().z());
  d_->cloudActor = vtkSmartPointer<vtkActor>::New();
  d_->cloudActor->SetMapper(mapper);
  d_->cloudActor->GetProperty()->SetPointSize(3.0);
  d_->renderer->AddActor(d_->cloudActor);
  d_->points = cloud.size();

  // An oblique view from the front-right, as a researcher first looks at a tool on a table.
  vtkCamera* camera = d_->renderer->GetActiveCamera();
  camera->SetFocalPoint(0, 0, 0);
  camera->SetPosition(1.0, -1.2, 0.8);
  camera->SetViewUp(0, 0, 1);
  d_->renderer->ResetCamera();
  d_->window->Render();
}

void ModelView::clear() {
  if (d_->cloudActor) d_->renderer->RemoveActor(d_->cloudActor);
  d_->cloudActor = nullptr;
  d_->points = 0;
  d_->window->Render();
}

void ModelView::setPointSize(double pixels) {
  if (d_->cloudActor) d_->cloudActor->GetProperty()->SetPointSize(static_cast<float>(pixels));
  d_->window->Render();
}

std::size_t ModelView::shownPoints() const { return d_->points; }

}  // namespace actuate
