#pragma once
// The workbench's 3D view: a Qt widget around the shared Scene (widgets/Scene.h), so that it
// shows exactly what `actuate-cli render` writes. The header carries no VTK.
#include <QWidget>
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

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
  // Shows a whole result and fits the camera (iso view), before returning (built on the worker
  // as showContent does, the GUI thread waiting). Throws Error as Scene::setContent.
  void setContent(SceneContent content);

  // Without blocking the GUI thread (issue 16): the VTK data of a new content is built on a
  // worker thread into a detached Scene, which the GUI thread then swaps in (Scene::adopt) and
  // renders once, at the next event loop turn. Requests are numbered: a build that a newer
  // request overtakes is dropped, so the view never shows an older content after a newer one,
  // nor a mix of two.
  // Shows `content`; `fitCamera`: the iso view fitted to it once shown.
  void showContent(SceneContent content, bool fitCamera = false);
  // Edits the content last asked for (shown or still to be built) and shows the result: new
  // events, a new density or uncertainty for the same model. `edit` runs on the worker and may
  // only touch its argument.
  void editContent(std::function<void(SceneContent&)> edit);
  // The highlighted points (Scene::setSelection): drawn on the shown scene at once (they are
  // few) and carried into the builds still to come; render() or requestRender() shows it.
  void setSelection(const std::vector<Eigen::Vector3d>& points);
  // A build asked for and not yet shown.
  bool building() const;
  // Waits for the build in flight, if any, and shows it now.
  void finishBuilding();
  // What is shown now, without waiting for a build (scene() waits).
  const SceneContent& shownContent() const;
  // One render at the next turn of the event loop, however many changes ask for one before.
  void requestRender();
  void setStyle(const SceneStyle& style);
  void setView(const std::string& name);
  void clear();
  void setPointSize(double pixels);
  std::size_t shownPoints() const;  // waits for a build in flight, as scene() does
  // The scene as last asked for: waits for a build in flight first, so that a change made to it
  // directly is not overwritten by an older build.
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
  // A build was swapped in (its frame follows at the next event loop turn).
  void contentShown();
  // A build was refused (Scene::setContent's Error); the view keeps what it showed.
  void buildFailed(const QString& message);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  double aspect() const;
  void request(std::shared_ptr<SceneContent> replacement, std::function<void(SceneContent&)> edit,
               bool fitCamera);
  // Shows the finished build if it is the newest request; returns its error (empty: none).
  std::string takeBuilt(bool reportError);
  struct Internals;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
