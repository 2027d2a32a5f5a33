#pragma once
// The workbench's 3D view: a Qt widget around the shared Scene (widgets/Scene.h), so that it
// shows exactly what `actuate-cli render` writes. The header carries no VTK.
#include <QWidget>
#include <Eigen/Core>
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
  // Shows a whole result and fits the camera (iso view). To keep the camera, change
  // scene() and call render().
  void setContent(SceneContent content);
  void setStyle(const SceneStyle& style);
  void setView(const std::string& name);
  void clear();
  void setPointSize(double pixels);
  std::size_t shownPoints() const;
  Scene& scene();
  // Redraws after the scene was changed directly (through scene()).
  void render();
  // The view as it is now (content, style, camera), rendered offscreen at width x height and
  // written as PNG. Throws Error / FileError.
  void saveSnapshot(const QString& file, int width, int height);
  // A rigid gizmo (a box round the event points T, A+, A-, without scaling): drag its faces to
  // move the events along an axis, its centre to move them freely, turn it by its edges. Each
  // drag emits gizmoMoved with the rigid motion it made (model frame); the box is then placed
  // anew round the events where they are.
  void setGizmoEnabled(bool on);
  bool gizmoEnabled() const;
  // Places the box round the scene's event points again (after they moved).
  void placeGizmo();

 signals:
  // A click (press and release without a drag) at VTK display coordinates (origin bottom left).
  void clicked(double x, double y);
  void gizmoMoved(const Eigen::Matrix4d& motion);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  double aspect() const;
  struct Internals;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
