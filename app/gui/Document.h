#pragma once
// The workbench's document: one open session with its model, the parameters, the manual seed
// (point pairs), the current robot -> model transform and the results of each stage. Views
// read it and never change it directly: every user edit goes through a command on its
// QUndoStack (app/Commands.h), as Tiled's documents do.
//
// The work runs on one worker thread, one job at a time (the event detector and the
// registration engine keep caches that are not thread-safe), and results come back to the GUI
// thread as signals. Requests made while a job runs are coalesced: dragging a slider over
// twenty values re-detects for the last one, not twenty times.
#include <QObject>
#include <QString>
#include <QUndoStack>
#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <optional>
#include <vector>

#include "model/DensityEstimator.h"
#include "model/EventDetector.h"
#include "model/Mesh.h"
#include "model/Pipeline.h"
#include "model/Registration.h"
#include "model/Session.h"
#include "model/TrialTimeline.h"

class QThreadPool;

namespace actuate {

struct Project;

class Document : public QObject {
  Q_OBJECT
 public:
  explicit Document(QObject* parent = nullptr);
  ~Document() override;

  // A freshly loaded session (clears the undo history). Starts detection; with
  // `registerWhenDetected` the first detection is followed by an automatic registration.
  void setSession(std::shared_ptr<const Session> session, PointCloud model,
                  std::optional<Mesh> mesh, const QString& folder, const QString& modelFile,
                  bool registerWhenDetected = true);
  bool hasSession() const { return static_cast<bool>(session_); }
  const Session* session() const { return session_.get(); }
  const PointCloud& modelCloud() const { return model_; }
  const std::optional<Mesh>& modelMesh() const { return mesh_; }
  const QString& folder() const { return folder_; }
  const QString& modelFile() const { return modelFile_; }

  const PipelineParams& params() const { return params_; }
  const std::vector<PointPair>& pairs() const { return pairs_; }
  const Eigen::Matrix4d& transform() const { return transform_; }

  // Results; null until the stage has run for the current inputs.
  const DetectionResult* detection() const { return detection_ ? &*detection_ : nullptr; }
  const RegistrationResult* registration() const { return registration_ ? &*registration_ : nullptr; }
  const DensityResult* density() const { return density_ ? &*density_ : nullptr; }
  // The F values the density was computed with (to tell a stale density from a fresh one).
  bool busy() const { return running_ != Job::None; }

  // Edits, each an undoable command. `what` names it in the Edit menu ("Audio sigma").
  void setParams(const PipelineParams& params, const QString& what, int mergeId = -1);
  void setTransform(const Eigen::Matrix4d& transform, const QString& what);
  void addPair(const PointPair& pair);
  void removePair(std::size_t index);
  // Fits the transform to the pairs (Umeyama); throws Error for degenerate pairs. Undoable.
  PairFit fitFromPairs();

  // Registration in the background: SAC-IA + ICP, or ICP from the current transform (refine).
  void requestRegistration(bool refineFromCurrent);
  void cancel();  // stops a running registration (detection and density are short)
  // The timeline of one trial (position in Session::trials), or of the whole session with that
  // trial chosen; delivered by timelineReady. Built on the worker (it reads the detector).
  void requestTimeline(std::size_t trial, bool wholeSession);

  QUndoStack* undoStack() { return &undo_; }
  bool isModified() const { return !undo_.isClean(); }
  void markSaved() { undo_.setClean(); }
  // The project file's content for this document (paths absolute), and back.
  Project toProject(const QString& output = {}) const;

  // Used by the commands (no undo entry of their own).
  void applyParams(const PipelineParams& params);
  void applyTransform(const Eigen::Matrix4d& transform);
  void applyPairs(std::vector<PointPair> pairs);

  // How often each stage has run since the document was made (what a change recomputed).
  struct Counters {
    int detections = 0, registrations = 0, densities = 0, timelines = 0;
  };
  Counters counters() const { return counters_; }

  // Waits for the running and queued jobs (tests, and closing the window).
  void waitForIdle();

 signals:
  void sessionChanged();
  void paramsChanged();
  void detectionChanged();
  void registrationChanged();
  void transformChanged();
  void densityChanged();
  void pairsChanged();
  void busyChanged(bool busy);
  // stage: "detect", "register", "density"; fraction in [0, 1].
  void progress(const QString& stage, double fraction);
  void failed(const QString& stage, const QString& message);
  void timelineReady(const actuate::TrialTimeline& timeline);

 private:
  enum class Job { None, Detect, Register, Density, Timeline };
  struct Engine;  // the session's detector and registration engine, used on the worker only
  void schedule();
  void startDetect();
  void startRegister();
  void startDensity();
  void startTimeline();
  // Runs `work` (returning T) on the worker; `apply(T)` takes its result on the GUI thread, an
  // exception becomes failed(stage, message). Either way the next queued job starts.
  template <typename T, typename Work, typename Apply>
  void runJob(Job job, Work work, Apply apply);
  void finished();

  std::shared_ptr<const Session> session_;
  PointCloud model_;
  std::optional<Mesh> mesh_;
  QString folder_, modelFile_;
  PipelineParams params_;
  std::vector<PointPair> pairs_;
  Eigen::Matrix4d transform_ = Eigen::Matrix4d::Identity();
  std::optional<DetectionResult> detection_;
  std::optional<RegistrationResult> registration_;
  std::optional<DensityResult> density_;
  QUndoStack undo_;

  std::shared_ptr<Engine> engine_;
  QThreadPool* pool_ = nullptr;
  int generation_ = 0;  // a new session makes results of older jobs stale
  Job running_ = Job::None;
  bool detectPending_ = false, densityPending_ = false, registerPending_ = false;
  bool registerRefine_ = false, registerAfterDetect_ = false, automaticRegistration_ = false;
  std::optional<std::pair<std::size_t, bool>> timelinePending_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  Counters counters_;
};

}  // namespace actuate
