#pragma once
// The workbench's document: one open session with its model, the parameters, the point pairs,
// the current robot -> model transform (and how it was made) and the results of each stage.
// Views read it and never change it directly: every user edit goes through a command on its
// QUndoStack (app/gui/Commands.h), as Tiled's documents do.
//
// The work runs on one worker thread, one job at a time (the event detector and the
// registration engine keep caches that are not thread-safe), and results come back to the GUI
// thread as signals. Requests made while a job runs are coalesced: dragging a slider over
// twenty values re-detects for the last one, not twenty times.
//
// A session may come without a model (the format makes it optional): detection, the timeline
// and the heatmaps work, and registration, scoring and density wait until setModel() gives one.
// Results are never shown as current when their inputs changed: each stage records what it was
// computed from, and the *Stale() queries say when that is no longer what the document holds.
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
#include "model/NextTouches.h"
#include "model/Registration.h"
#include "model/RegistrationEvaluation.h"
#include "model/Session.h"
#include "model/TrialTimeline.h"

class QThreadPool;

namespace actuate {

struct Project;

// The tool's model as the document holds it: the cloud P that events register onto, the mesh it
// was sampled from (if any) and the file it came from (empty: none).
struct DocumentModel {
  PointCloud cloud;
  std::optional<Mesh> mesh;
  QString file;
};

class Document : public QObject {
  Q_OBJECT
 public:
  explicit Document(QObject* parent = nullptr);
  ~Document() override;

  // A freshly loaded session (clears the undo history). Starts detection; with
  // `registerWhenDetected` the first detection is followed by an automatic registration (when
  // there is a model).
  void setSession(std::shared_ptr<const Session> session, PointCloud model,
                  std::optional<Mesh> mesh, const QString& folder, const QString& modelFile,
                  bool registerWhenDetected = true);
  // Applies a project read for this session: parameters, pairs and the transform. A stored
  // transform (project version 2) is used as it is; otherwise the seed is registered from
  // (pairs: fit + ICP; a seed transform: ICP from it; none: SAC-IA + ICP), as actuate-cli
  // process does. `unsaved`: the project is an autosave, whose changes stay unsaved.
  void applyProject(const Project& project, bool unsaved);

  bool hasSession() const { return static_cast<bool>(session_); }
  const Session* session() const { return session_.get(); }
  // Registration and density need a model of at least 3 points.
  bool hasModel() const { return model_->cloud.size() >= 3; }
  const PointCloud& modelCloud() const { return model_->cloud; }
  const std::optional<Mesh>& modelMesh() const { return model_->mesh; }
  const QString& folder() const { return folder_; }
  const QString& modelFile() const { return model_->file; }
  // How a mesh model is sampled into the cloud (the project's model_sampling).
  const SamplingOptions& modelSampling() const { return sampling_; }
  // Replaces the model (one undoable step, "Open model"); the session, parameters, pairs and
  // transform stay. A registration made on the old model is then out of date; with no
  // registration yet (a session opened without a model), one runs.
  void setModel(PointCloud cloud, std::optional<Mesh> mesh, const QString& file);

  const PipelineParams& params() const { return params_; }
  const std::vector<PointPair>& pairs() const { return pairs_; }
  const Eigen::Matrix4d& transform() const { return transform_; }
  // How the transform was made, in the project file's words (StoredTransform::madeBy).
  const std::string& transformOrigin() const { return transformOrigin_; }

  // Results; null until the stage has run.
  const DetectionResult* detection() const { return detection_ ? &*detection_ : nullptr; }
  // The last registration run (its own figures: SAC-IA, ICP, time).
  const RegistrationResult* registration() const { return registration_ ? &*registration_ : nullptr; }
  // Fitness, inlier RMSE and inliers of the transform shown, for the current events and model
  // (recomputed after every edit of the transform); null while it is being computed.
  const RegistrationResult* transformScore() const { return score_ ? &*score_ : nullptr; }
  const DensityResult* density() const { return density_ ? &*density_ : nullptr; }
  // Where to touch next to settle the shown transform's score (Registration::suggestTouches);
  // empty while the score is computing, when it is confident, or when nothing reachable helps.
  const std::vector<NextTouch>& nextTouches() const { return nextTouches_; }
  // The shown transform's score against the session's ground truth (simulated sessions);
  // null without ground truth or while the score is computing.
  const RegistrationEvaluation* evaluation() const { return evaluation_ ? &*evaluation_ : nullptr; }
  // The detection shown was made with other parameters (the one for the current ones failed,
  // was stopped, or is still running).
  bool detectionStale() const;
  // Why the last detection for the current parameters did not finish (empty: it did).
  const QString& detectionProblem() const { return detectionProblem_; }
  // The last registration ran on other event clouds or another model than those shown.
  bool registrationStale() const;
  bool busy() const { return running_ != Job::None; }

  // Edits, each an undoable command. `what` names it in the Edit menu ("Audio sigma").
  void setParams(const PipelineParams& params, const QString& what, int mergeId = -1);
  // `origin`: how the new transform was made (StoredTransform::madeBy).
  void setTransform(const Eigen::Matrix4d& transform, const QString& what,
                    const std::string& origin = "manual");
  // The researcher's labels (model/Annotations.h), by trial id. Each change is one undo step
  // ("Annotate trial 7: not actuated") and re-detects with the current parameters (thresholds
  // only: the precomputed tables stay), so the clouds, the score and the density follow; the
  // transform stays, as after a threshold change. A parameter change keeps every annotation.
  const Annotations& annotations() const { return annotations_; }
  // Replaces the trial's annotation (an empty one removes it). No-op when nothing changes.
  void setAnnotation(const TrialAnnotation& annotation, const QString& what);
  void addPair(const PointPair& pair);
  void removePair(std::size_t index);
  // Fits the transform to the pairs (Umeyama); throws Error for degenerate pairs. Undoable.
  PairFit fitFromPairs();

  // Registration in the background: SAC-IA + ICP, or ICP from the current transform (refine).
  void requestRegistration(bool refineFromCurrent);
  // Stops a running or queued registration; a detection, score or density goes on.
  void cancel();
  // The timeline of one trial (position in Session::trials), or of the whole session with that
  // trial chosen; delivered by timelineReady. Built on the worker (it reads the detector).
  void requestTimeline(std::size_t trial, bool wholeSession);

  QUndoStack* undoStack() { return &undo_; }
  bool isModified() const { return !undo_.isClean(); }
  void markSaved() { undo_.setClean(); }
  // The project file's content for this document (paths absolute; the session's own model is
  // left implicit), and back (applyProject).
  Project toProject(const QString& output = {}) const;

  // Used by the commands (no undo entry of their own).
  void applyParams(const PipelineParams& params);
  void applyTransform(const Eigen::Matrix4d& transform, const std::string& origin);
  void applyPairs(std::vector<PointPair> pairs);
  void applyAnnotations(Annotations annotations);
  void applyModel(std::shared_ptr<const DocumentModel> model);
  std::shared_ptr<const DocumentModel> currentModel() const { return model_; }

  // How often each stage has run since the document was made (what a change recomputed).
  struct Counters {
    int detections = 0, registrations = 0, densities = 0, timelines = 0, scores = 0;
  };
  Counters counters() const { return counters_; }

  // Stops whatever runs and waits for it (closing the window).
  void shutdown();
  // Waits for the running and queued jobs (tests).
  void waitForIdle();

 signals:
  void sessionChanged();
  void modelChanged();
  void paramsChanged();
  void detectionChanged();
  void registrationChanged();
  void transformChanged();
  void scoreChanged();
  void densityChanged();
  // nextTouches() changed (computed for a new score, or cleared).
  void nextTouchesChanged();
  void pairsChanged();
  // annotations() changed (the detection that applies them follows as detectionChanged).
  void annotationsChanged();
  // A stage's result went out of date, or back in date (views grey it out).
  void staleChanged();
  void busyChanged(bool busy);
  // stage: "detect", "register", "density", "score"; fraction in [0, 1].
  void progress(const QString& stage, double fraction);
  void failed(const QString& stage, const QString& message);
  // A registration run ended and its transform is applied: `summary` says what it found.
  void registrationFinished(const QString& summary);
  void timelineReady(const actuate::TrialTimeline& timeline);

 private:
  enum class Job { None, Detect, Register, Score, Density, Timeline, Suggest, Spread };
  struct DetectorEngine;      // the session's detector, used on the worker only
  struct RegistrationEngine;  // the model's registration engine, used on the worker only
  void schedule();
  void startDetect();
  void startRegister();
  void startScore();
  void startDensity();
  void startTimeline();
  void startSuggest();
  void startSpread();
  // Queues the spread of F over the score's hypotheses once the density and the score are both
  // those of the shown transform.
  void queueSpread();
  // Runs `work` (returning T) on the worker; `apply(T)` takes its result on the GUI thread, an
  // exception becomes failed(stage, message) and onError(message). Either way the next queued
  // job starts.
  template <typename T, typename Work, typename Apply, typename OnError>
  void runJob(Job job, Work work, Apply apply, OnError onError);
  void finished();
  void inputsOfScoreChanged();

  std::shared_ptr<const Session> session_;
  std::shared_ptr<const DocumentModel> model_;
  QString folder_;
  PipelineParams params_;
  std::vector<PointPair> pairs_;
  Annotations annotations_;
  Annotations detectionAnnotations_;  // what detection_ applied
  Eigen::Matrix4d transform_ = Eigen::Matrix4d::Identity();
  std::string transformOrigin_ = "none";
  SamplingOptions sampling_;  // how a mesh model became the cloud (kept for the project file)
  std::optional<DetectionResult> detection_;
  std::optional<DetectionParams> detectionParams_;  // what detection_ was made with
  QString detectionProblem_;
  std::optional<RegistrationResult> registration_;
  // What registration_ was computed from: a detection serial, and the model itself (a model
  // brought back by undo is the same model again).
  int registeredDetection_ = -1;
  std::weak_ptr<const DocumentModel> registeredModel_;
  std::optional<RegistrationResult> score_;
  std::optional<DensityResult> density_;
  Eigen::Matrix4d densityTransform_ = Eigen::Matrix4d::Identity();  // what density_ was made with
  std::vector<NextTouch> nextTouches_;
  std::optional<RegistrationEvaluation> evaluation_;
  int detectionSerial_ = 0;
  QUndoStack undo_;

  std::shared_ptr<DetectorEngine> detector_;
  std::shared_ptr<RegistrationEngine> registrar_;
  QThreadPool* pool_ = nullptr;
  int generation_ = 0;  // a new session makes results of older jobs stale
  Job running_ = Job::None;
  bool detectPending_ = false, densityPending_ = false, registerPending_ = false;
  bool scorePending_ = false;
  bool suggestPending_ = false, spreadPending_ = false;
  bool registerAfterDetect_ = false, automaticRegistration_ = false;
  // The next registration's start: none (SAC-IA + ICP), the current transform (refine), or a
  // seed from a project; with the transform origin its result gets.
  enum class Start { Scratch, Current, Seed } registerStart_ = Start::Scratch;
  Eigen::Matrix4d registerSeed_ = Eigen::Matrix4d::Identity();
  std::string registerOrigin_ = "registration";
  std::optional<std::pair<std::size_t, bool>> timelinePending_;
  std::shared_ptr<std::atomic<bool>> detectCancel_, registerCancel_;
  Counters counters_;
};

// Whether two detection parameter sets detect the same events (what re-detection depends on).
bool sameDetection(const DetectionParams& a, const DetectionParams& b);

}  // namespace actuate
