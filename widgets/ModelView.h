#pragma once
// A 3D view of a model cloud (and, later, the event clouds and the density colouring).
// The header carries no VTK: VTK stays inside the implementation.
#include <QWidget>
#include <memory>

#include "model/Mesh.h"

namespace actuate {

class ModelView : public QWidget {
  Q_OBJECT
 public:
  explicit ModelView(QWidget* parent = nullptr);
  ~ModelView() override;

  // Shows the cloud (coloured by height, so the shape reads without lighting) and fits the camera.
  void setModelCloud(const PointCloud& cloud);
  void clear();
  void setPointSize(double pixels);
  std::size_t shownPoints() const;

 private:
  struct Internals;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
