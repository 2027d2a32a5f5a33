#pragma once
// The workbench's 3D view: a Qt widget around the shared Scene (widgets/Scene.h), so that it
// shows exactly what `actuate-cli render` writes. The header carries no VTK.
#include <QWidget>
#include <memory>
#include <string>

#include "model/Mesh.h"
#include "widgets/Scene.h"

namespace actuate {

class ModelView : public QWidget {
  Q_OBJECT
 public:
  explicit ModelView(QWidget* parent = nullptr);
  ~ModelView() override;

  // Shows the model cloud alone (before any density) and fits the camera.
  void setModelCloud(const PointCloud& cloud);
  // Shows a whole result and fits the camera (iso view).
  void setContent(SceneContent content);
  void setStyle(const SceneStyle& style);
  void setView(const std::string& name);
  void clear();
  void setPointSize(double pixels);
  std::size_t shownPoints() const;
  Scene& scene();

 private:
  double aspect() const;
  struct Internals;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
