#include "app/gui/Document.h"

#include <QCoreApplication>
#include <QFutureWatcher>
#include <QMetaObject>
#include <QThreadPool>
#include <QtConcurrent/QtConcurrent>
#include <filesystem>

#include "app/gui/Commands.h"
#include "io/ProjectFile.h"
#include "model/Error.h"
#include "model/PoseAnalysis.h"

namespace actuate {

struct Document::DetectorEngine {
  std::shared_ptr<const Session> session;
  EventDetector detector;
  explicit DetectorEngine(std::shared_ptr<const Session> s) : session(std::move(s)), detector(*session) {}
};

struct Document::RegistrationEngine {
  std::shared_ptr<const DocumentModel> model;
  Registration registration;
  bool targetSet = false;
  explicit RegistrationEngine(std::shared_ptr<const DocumentModel> m) : model(std::move(m)) {}
  Registration& ready() {
    if (!targetSet) {
      registration.setTarget(model->cloud);  // throws for fewer than 3 points
      targetSet = true;
    }
    return registration;
  }
};

bool sameDetection(const DetectionParams& a, const DetectionParams& b) {
  auto same = [](const ChannelDetectorParams& x, const ChannelDetectorParams& y) {
    return x.sigma == y.sigma && x.k == y.k && x.n == y.n && x.sameBackground(y);
  };
  return same(a.audio, b.audio) && same(a.tactile, b.tactile) && a.densePerCell == b.densePerCell &&
         a.actuationPointWithoutTouch == b.actuationPointWithoutTouch &&
         a.audioRule == b.audioRule && a.transient == b.transient && a.freeSpace == b.freeSpace &&
         a.spectrogram.bins == b.spectrogram.bins &&
         a.spectrogram.frameSeconds == b.spectrogram.frameSeconds &&
         a.spectrogram.hopSeconds == b.spectrogram.hopSeconds &&
         a.spectrogram.window == b.spectrogram.window &&
         a.spectrogram.backend == b.spectrogram.backend;
}

namespace {

template <typename T>
struct Outcome {
  std::optional<T> value;
  QString error;
};

// A progress callback for the worker: forwards fractions to the GUI thread as progress(stage)
// and tells the job to stop once `cancel` is set. The document outlives its jobs (its
// destructor waits for them), so posting to it from the worker is safe; nothing on the worker
// reads a QPointer.
std::function<bool(double)> progressReporter(Document* doc, const QString& stage,
                                             std::shared_ptr<std::atomic<bool>> cancel) {
  return [doc, stage, cancel](double f) {
    QMetaObject::invokeMethod(doc, [doc, stage, f] { emit doc->progress(stage, f); },
                              Qt::QueuedConnection);
    return !cancel->load();
  };
}

// Scoring one transform finds no other poses (it has no candidates); the last registration's
// hypotheses are the alternatives to it while it ran on the events shown. They follow the pose
// shown (always first), less those within the inlier distance of it (the rule that makes
// hypotheses distinct), so a chosen hypothesis still lists the others.
void addRegistrationHypotheses(RegistrationResult& score, const std::vector<PoseHypothesis>& registration,
                               const std::vector<Eigen::Vector3d>& contacts, double inlierDistance) {
  if (registration.size() < 2 || score.hypotheses.empty()) return;
  const Eigen::Matrix4d shown = score.hypotheses.front().transform;
  for (const PoseHypothesis& h : registration)
    if (displacement(contacts, shown, h.transform) > inlierDistance) score.hypotheses.push_back(h);
  if (score.hypotheses.size() > 1) score.confident = false;
}

QString registrationSummary(const RegistrationResult& r, const QString& what) {
  return QString("%1 done in %2 s: inlier RMSE %3 mm, %4 % of the events within the inlier "
                 "distance")
      .arg(what)
      .arg(r.seconds, 0, 'f', 2)
      .arg(r.inlierRmse * 1000, 0, 'f', 2)
      .arg(r.inlierFraction * 100, 0, 'f', 1);
}

}  // namespace

template <typename T, typename Work, typename Apply, typename OnError>
void Document::runJob(Job job, Work work, Apply apply, OnError onError) {
  running_ = job;
  const int generation = generation_;
  static const char* const stages[] = {"", "detect", "register", "score", "density", "timeline",
                                       "suggest", "spread"};
  const QString stage = stages[static_cast<int>(job)];
  auto* watcher = new QFutureWatcher<Outcome<T>>(this);
  connect(watcher, &QFutureWatcher<Outcome<T>>::finished, this, [=] {
    Outcome<T> r = watcher->result();
    watcher->deleteLater();
    if (generation == generation_) {  // a result for a session since replaced is dropped
      if (r.value) {
        apply(std::move(*r.value));
      } else {
        onError(r.error);
        emit failed(stage, r.error);
      }
    }
    finished();
  });
  watcher->setFuture(QtConcurrent::run(pool_, [work]() -> Outcome<T> {
    Outcome<T> out;
    try {
      out.value = work();
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    } catch (...) {
      out.error = "an unknown error";
    }
    return out;
  }));
}

Document::Document(QObject* parent)
    : QObject(parent), model_(std::make_shared<const DocumentModel>()), pool_(new QThreadPool(this)) {
  pool_->setMaxThreadCount(1);  // one job at a time: the engines' caches are not thread-safe
}

Document::~Document() { shutdown(); }

void Document::shutdown() {
  for (const auto& c : {detectCancel_, registerCancel_})
    if (c) c->store(true);
  detectPending_ = densityPending_ = registerPending_ = scorePending_ = false;
  suggestPending_ = spreadPending_ = false;
  timelinePending_.reset();
  pool_->waitForDone();
}

void Document::setSession(std::shared_ptr<const Session> session, PointCloud model,
                          std::optional<Mesh> mesh, const QString& folder, const QString& modelFile,
                          bool registerWhenDetected) {
  for (const auto& c : {detectCancel_, registerCancel_})
    if (c) c->store(true);
  ++generation_;
  session_ = std::move(session);
  model_ = std::make_shared<const DocumentModel>(DocumentModel{std::move(model), std::move(mesh), modelFile});
  folder_ = folder;
  pairs_.clear();
  annotations_.clear();
  detectionAnnotations_.clear();
  transform_ = Eigen::Matrix4d::Identity();
  transformOrigin_ = "none";
  detection_.reset();
  detectionParams_.reset();
  detectionProblem_.clear();
  registration_.reset();
  score_.reset();
  density_.reset();
  nextTouches_.clear();
  evaluation_.reset();
  undo_.clear();
  detector_ = std::make_shared<DetectorEngine>(session_);
  registrar_ = std::make_shared<RegistrationEngine>(model_);
  detectPending_ = true;
  densityPending_ = registerPending_ = scorePending_ = false;
  suggestPending_ = spreadPending_ = false;
  timelinePending_.reset();
  registerStart_ = Start::Scratch;
  registerAfterDetect_ = registerWhenDetected && hasModel();
  emit sessionChanged();
  emit modelChanged();
  emit transformChanged();
  emit pairsChanged();
  emit staleChanged();
  schedule();
}

void Document::applyProject(const Project& project, bool unsaved) {
  sampling_ = project.modelSampling;
  applyParams(project.parameters);
  applyPairs(project.seed.pairs);
  // The project's labels must fit this session (trial ids, array names); ones that do not are
  // refused with the reason, and the rest of the project still applies.
  Annotations annotations = project.annotations;
  try {
    if (session_) validateAnnotations(*session_, annotations, "project");
  } catch (const std::exception& e) {
    annotations.clear();
    emit failed("project", QString("its annotations were not applied: ") + e.what());
  }
  if (annotations != annotations_) applyAnnotations(annotations);
  registerAfterDetect_ = false;
  if (project.transform) {
    // The result as it was saved: no registration replaces it.
    applyTransform(project.transform->matrix, project.transform->madeBy);
  } else if (!project.seed.pairs.empty() || project.seed.transform) {
    const bool pairs = !project.seed.pairs.empty();
    registerSeed_ = pairs ? fitRigidFromPairs(project.seed.pairs).transform : *project.seed.transform;
    registerStart_ = Start::Seed;
    registerOrigin_ = pairs ? "pairs+icp" : "seed+icp";
    applyTransform(registerSeed_, pairs ? "pairs" : "manual");
    registerAfterDetect_ = hasModel();
  } else {
    registerStart_ = Start::Scratch;
    registerAfterDetect_ = hasModel();
  }
  if (registerAfterDetect_ && detection_) {
    registerAfterDetect_ = false;
    registerPending_ = automaticRegistration_ = true;
  }
  if (unsaved) {
    // One undoable step holds what was kept, the recovered labels with it.
    undo_.beginMacro("Recovered unsaved changes");
    setParams(params_, "Recovered unsaved changes");
    if (!annotations_.empty())
      undo_.push(new ChangeAnnotations(this, {}, annotations_, "Recovered annotations"));
    undo_.endMacro();
  } else
    markSaved();
  schedule();
}

bool Document::detectionStale() const {
  return detection_ && ((detectionParams_ && !sameDetection(*detectionParams_, params_.detection)) ||
                        detectionAnnotations_ != annotations_);
}

bool Document::registrationStale() const {
  return registration_ &&
         (registeredDetection_ != detectionSerial_ || registeredModel_.lock() != model_);
}

void Document::setParams(const PipelineParams& params, const QString& what, int mergeId) {
  undo_.push(new ChangeParameters(this, params_, params, what, mergeId));
}

void Document::setTransform(const Eigen::Matrix4d& transform, const QString& what,
                            const std::string& origin) {
  undo_.push(new SetTransform(this, {transform_, transformOrigin_}, {transform, origin}, what));
}

void Document::setAnnotation(const TrialAnnotation& annotation, const QString& what) {
  Annotations after = annotations_;
  actuate::setAnnotation(after, annotation);
  if (after == annotations_) return;
  undo_.push(new ChangeAnnotations(this, annotations_, std::move(after),
                                   QString("Annotate trial %1: %2").arg(annotation.trial).arg(what)));
}

void Document::setModel(PointCloud cloud, std::optional<Mesh> mesh, const QString& file) {
  auto after = std::make_shared<const DocumentModel>(DocumentModel{std::move(cloud), std::move(mesh), file});
  const QString name = QString::fromStdString(std::filesystem::path(file.toStdString()).filename().string());
  undo_.push(new ChangeModel(this, model_, std::move(after), "Open model " + name));
}

void Document::addPair(const PointPair& pair) {
  std::vector<PointPair> after = pairs_;
  after.push_back(pair);
  undo_.push(new ChangePointPairs(this, pairs_, after, "Add point pair"));
}

void Document::removePair(std::size_t index) {
  if (index >= pairs_.size()) return;
  std::vector<PointPair> after = pairs_;
  after.erase(after.begin() + static_cast<std::ptrdiff_t>(index));
  undo_.push(new ChangePointPairs(this, pairs_, after, "Remove point pair"));
}

PairFit Document::fitFromPairs() {
  const PairFit fit = fitRigidFromPairs(pairs_);  // throws Error for degenerate pairs
  setTransform(fit.transform, "Fit from pairs", "pairs");
  return fit;
}

void Document::inputsOfScoreChanged() {
  score_.reset();
  evaluation_.reset();
  scorePending_ = hasSession() && hasModel() && detection_.has_value();
  densityPending_ = scorePending_;
  // The suggestions and the spread belong to the score: they follow the new one.
  suggestPending_ = spreadPending_ = false;
  if (!nextTouches_.empty()) {
    nextTouches_.clear();
    emit nextTouchesChanged();
  }
}

void Document::applyParams(const PipelineParams& params) {
  const PipelineParams old = params_;
  params_ = params;
  // Detection parameters re-detect (the density follows); density ones recompute it alone.
  const bool densityChanged = old.density.radius != params.density.radius ||
                              old.density.minEvidence != params.density.minEvidence ||
                              old.density.peakMinEvidence != params.density.peakMinEvidence;
  const bool registrationChanged =
      old.registration.inlierDistance != params.registration.inlierDistance;
  if (hasSession()) {
    if (!sameDetection(old.detection, params.detection)) {
      detectPending_ = true;
      detectionProblem_.clear();
    } else {
      if (densityChanged) densityPending_ = hasModel() && detection_.has_value();
      if (registrationChanged) {  // the score's inlier figures depend on it
        const bool density = densityPending_;
        inputsOfScoreChanged();
        densityPending_ = density;  // F does not depend on it
      }
    }
  }
  emit paramsChanged();
  emit staleChanged();
  schedule();
}

void Document::applyTransform(const Eigen::Matrix4d& transform, const std::string& origin) {
  transform_ = transform;
  transformOrigin_ = origin;
  inputsOfScoreChanged();
  emit transformChanged();
  emit scoreChanged();
  schedule();
}

void Document::applyPairs(std::vector<PointPair> pairs) {
  pairs_ = std::move(pairs);
  emit pairsChanged();
}

void Document::applyAnnotations(Annotations annotations) {
  annotations_ = std::move(annotations);
  // Re-detection with the labels: thresholds only (the detector's tables stay), then the
  // registration's report goes out of date and the score and density follow, as after a
  // threshold change; the transform stays.
  if (hasSession()) {
    detectPending_ = true;
    detectionProblem_.clear();
  }
  emit annotationsChanged();
  emit staleChanged();
  schedule();
}

void Document::applyModel(std::shared_ptr<const DocumentModel> model) {
  if (registerCancel_) registerCancel_->store(true);  // it registers onto the old model
  registerPending_ = false;
  model_ = std::move(model);
  registrar_ = std::make_shared<RegistrationEngine>(model_);
  density_.reset();
  inputsOfScoreChanged();
  // Nothing was registered yet (the session came without a model): register now.
  if (hasModel() && transformOrigin_ == "none" && !registration_) {
    registerStart_ = Start::Scratch;
    if (detection_)
      registerPending_ = automaticRegistration_ = true;
    else
      registerAfterDetect_ = true;
  }
  emit modelChanged();
  emit densityChanged();
  emit scoreChanged();
  emit staleChanged();
  schedule();
}

void Document::requestRegistration(bool refineFromCurrent) {
  if (!hasSession() || !hasModel()) {
    if (hasSession()) emit failed("register", "no model: open the tool's model first (File > Open Model)");
    return;
  }
  registerPending_ = true;
  automaticRegistration_ = false;
  registerStart_ = refineFromCurrent ? Start::Current : Start::Scratch;
  registerOrigin_ = refineFromCurrent ? "refinement" : "registration";
  schedule();
}

void Document::cancel() {
  registerPending_ = false;
  registerAfterDetect_ = false;
  if (running_ == Job::Register && registerCancel_) registerCancel_->store(true);
}

void Document::waitForIdle() {
  // Jobs deliver through the event loop: spin it until nothing runs or waits.
  while (busy() || (hasSession() && (detectPending_ || densityPending_ || registerPending_ ||
                                     scorePending_ || suggestPending_ || spreadPending_ ||
                                     timelinePending_))) {
    pool_->waitForDone(20);
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  }
}

void Document::schedule() {
  if (running_ != Job::None || !detector_) return;
  const bool canRegister = detection_ && hasModel();
  if (detectPending_) {
    startDetect();
  } else if (timelinePending_ && detection_) {
    startTimeline();  // interactive and short: before the long jobs
  } else if (registerPending_ && canRegister) {
    startRegister();
  } else if (densityPending_ && canRegister) {
    startDensity();
  } else if (scorePending_ && canRegister) {
    startScore();
  } else if (spreadPending_ && canRegister && score_ && density_) {
    startSpread();
  } else if (suggestPending_ && canRegister && score_) {
    startSuggest();
  } else {
    return;
  }
  emit busyChanged(true);
}

void Document::finished() {
  running_ = Job::None;
  schedule();
  if (running_ == Job::None) emit busyChanged(false);
}

void Document::startDetect() {
  detectPending_ = false;
  detectCancel_ = std::make_shared<std::atomic<bool>>(false);
  auto engine = detector_;
  const DetectionParams params = params_.detection;
  const Annotations annotations = annotations_;
  auto progress = progressReporter(this, "detect", detectCancel_);
  runJob<DetectionResult>(
      Job::Detect, [=] { return engine->detector.detect(params, annotations, progress); },
      [this, params, annotations](DetectionResult result) {
        ++counters_.detections;
        ++detectionSerial_;
        detection_ = std::move(result);
        detectionParams_ = params;
        detectionAnnotations_ = annotations;
        detectionProblem_.clear();
        // New clouds: the registration's report describes the old ones (it is now shown as out
        // of date; the transform stays: a manual correction survives a threshold change).
        inputsOfScoreChanged();
        if (registerAfterDetect_ && hasModel()) {
          registerAfterDetect_ = false;
          registerPending_ = true;
          automaticRegistration_ = true;
        }
        emit detectionChanged();
        emit scoreChanged();
        emit staleChanged();
      },
      [this](const QString& message) {
        // The detection shown stays, labelled as made with the previous parameters.
        detectionProblem_ = message == "cancelled" ? QString("stopped") : message;
        emit staleChanged();
      });
}

void Document::startRegister() {
  registerPending_ = false;
  registerCancel_ = std::make_shared<std::atomic<bool>>(false);
  auto engine = registrar_;
  const RegistrationParams params = params_.registration;
  // The input Pipeline gives registration (contacts with normals, free space): the GUI and the
  // CLI register the same data.
  RegistrationInput source = registrationInput(detection_->clouds);
  std::optional<Eigen::Matrix4d> seed;
  if (registerStart_ == Start::Current) seed = transform_;
  if (registerStart_ == Start::Seed) seed = registerSeed_;
  // A seeded refinement keeps the user's pairs as constraints (unseeded registration ignores them).
  if (seed) source.pairs = pairs_;
  const std::string origin = registerStart_ == Start::Scratch ? "registration" : registerOrigin_;
  const QString what = registerStart_ == Start::Current ? "Refine with ICP"
                       : registerStart_ == Start::Seed
                           ? QString("ICP from the project's seed")
                           : QString("Register (SAC-IA + ICP)");
  registerStart_ = Start::Scratch;
  const bool automatic = automaticRegistration_;
  automaticRegistration_ = false;
  const int detectionSerial = detectionSerial_;
  const std::weak_ptr<const DocumentModel> model = model_;
  auto progress = progressReporter(this, "register", registerCancel_);
  runJob<RegistrationResult>(
      Job::Register,
      [=] { return engine->ready().align(source, params, seed ? &*seed : nullptr, progress); },
      [this, what, origin, automatic, detectionSerial, model](RegistrationResult result) {
        ++counters_.registrations;
        if (model.lock() != model_) {
          emit failed("register", "the model changed while registering: Register again");
          return;
        }
        registration_ = result;
        registeredDetection_ = detectionSerial;
        registeredModel_ = model;
        emit registrationChanged();
        emit staleChanged();
        if (result.pairsRefused) {
          // The refinement would have left a pair farther off than it allows: the transform
          // stays as it is, and the user is told which pair.
          emit failed("register", what + " refused: " +
                                      (result.message.empty()
                                           ? QString("it moved a point pair beyond its tolerance")
                                           : QString::fromStdString(result.message)));
          return;
        }
        const bool wasClean = undo_.isClean();
        setTransform(result.transform, what, origin);
        // The registration made on opening follows from the files and the defaults alone: it
        // is no unsaved work (undo still takes it back).
        if (automatic && wasClean) undo_.setClean();
        emit registrationFinished(registrationSummary(result, what));
      },
      [](const QString&) {});
}

void Document::startScore() {
  scorePending_ = false;
  auto engine = registrar_;
  const RegistrationParams params = params_.registration;
  const RegistrationInput source = registrationInput(detection_->clouds);
  const Eigen::Matrix4d transform = transform_;
  std::optional<GroundTruth> truth;
  if (session_->groundTruth) truth = *session_->groundTruth;
  auto model = model_;
  std::vector<PoseHypothesis> alternatives;
  if (registration_ && !registrationStale()) alternatives = registration_->hypotheses;
  const int detectionSerial = detectionSerial_;
  using Scored = std::pair<RegistrationResult, std::optional<RegistrationEvaluation>>;
  runJob<Scored>(
      Job::Score,
      [=] {
        Scored out{engine->ready().score(source, transform, params), std::nullopt};
        addRegistrationHypotheses(out.first, alternatives, source.contacts.points, params.inlierDistance);
        // Against the truth on the worker: ADD-S walks the whole model.
        if (truth)
          out.second = evaluateRegistration(out.first, truth->modelFromRobot, model->cloud,
                                            truth->functionalPoint);
        return out;
      },
      [this, transform, model, detectionSerial](Scored result) {
        ++counters_.scores;
        // Moved again meanwhile, new events or another model: a new score is queued.
        if (transform != transform_ || model != model_ || detectionSerial != detectionSerial_) return;
        score_ = std::move(result.first);
        evaluation_ = std::move(result.second);
        suggestPending_ = !score_->confident && params_.suggest.count > 0;
        queueSpread();
        emit scoreChanged();
      },
      [](const QString&) {});
}

void Document::queueSpread() {
  spreadPending_ = score_ && density_ && densityTransform_ == transform_ && density_->spread.empty() &&
                   !score_->hypotheses.empty();
}

void Document::startSuggest() {
  suggestPending_ = false;
  auto engine = registrar_;
  const RegistrationParams params = params_.registration;
  const SuggestParams suggest = params_.suggest;
  const RegistrationInput source = registrationInput(detection_->clouds);
  const RegistrationResult score = *score_;
  const Eigen::Matrix4d transform = transform_;
  const int detectionSerial = detectionSerial_;
  const std::weak_ptr<const DocumentModel> model = model_;
  auto session = session_;
  runJob<std::vector<NextTouch>>(
      Job::Suggest,
      [=] {
        return engine->ready().suggestTouches(source, score, params, suggestionArrays(*session), suggest);
      },
      [this, transform, detectionSerial, model](std::vector<NextTouch> touches) {
        // Only for the score shown now: the same transform, events and model, still scored.
        if (!score_ || transform != transform_ || detectionSerial != detectionSerial_ ||
            model.lock() != model_)
          return;
        nextTouches_ = std::move(touches);
        emit nextTouchesChanged();
      },
      [](const QString&) {});
}

void Document::startSpread() {
  spreadPending_ = false;
  auto model = model_;
  const DensityParams params = params_.density;
  std::vector<Eigen::Vector3d> positives, negatives;
  for (const auto& p : detection_->clouds.positive) positives.push_back(p.position);
  for (const auto& p : detection_->clouds.negative) negatives.push_back(p.position);
  std::vector<Eigen::Matrix4d> transforms;
  for (const PoseHypothesis& h : score_->hypotheses) transforms.push_back(h.transform);
  const Eigen::Matrix4d transform = transform_;
  const int detectionSerial = detectionSerial_;
  runJob<std::vector<float>>(
      Job::Spread,
      [=] { return densitySpread(model->cloud.points, positives, negatives, transforms, params); },
      [this, model, transform, detectionSerial](std::vector<float> spread) {
        if (!density_ || model != model_ || transform != transform_ || densityTransform_ != transform ||
            detectionSerial != detectionSerial_ || spread.size() != density_->F.size())
          return;
        density_->spread = std::move(spread);
        emit densityChanged();
      },
      [](const QString&) {});
}

void Document::startDensity() {
  densityPending_ = false;
  auto model = model_;
  const DensityParams params = params_.density;
  const auto positives = transformPoints(detection_->clouds.positive, transform_);
  const auto negatives = transformPoints(detection_->clouds.negative, transform_);
  const Eigen::Matrix4d transform = transform_;
  runJob<DensityResult>(
      Job::Density, [=] { return estimateDensity(model->cloud.points, positives, negatives, params); },
      [this, model, transform](DensityResult result) {
        ++counters_.densities;
        if (model != model_) return;  // for a model since replaced
        density_ = std::move(result);
        densityTransform_ = transform;
        queueSpread();  // when the score of this transform came first
        emit densityChanged();
      },
      [](const QString&) {});
}

void Document::requestTimeline(std::size_t trial, bool wholeSession) {
  if (!hasSession() || trial >= session_->trials.size()) return;
  timelinePending_ = std::make_pair(trial, wholeSession);
  schedule();
}

void Document::startTimeline() {
  const auto [trial, whole] = *timelinePending_;
  timelinePending_.reset();
  auto engine = detector_;
  const DetectionParams params = detectionParams_.value_or(params_.detection);
  auto detection = std::make_shared<const DetectionResult>(*detection_);
  runJob<TrialTimeline>(
      Job::Timeline,
      [=, trial = trial, whole = whole] {
        return buildTrialTimeline(*engine->session, engine->detector, params, *detection, trial, whole);
      },
      [this](TrialTimeline timeline) {
        ++counters_.timelines;
        emit timelineReady(timeline);
      },
      [](const QString&) {});
}

Project Document::toProject(const QString& output) const {
  namespace fs = std::filesystem;
  Project p;
  p.session = folder_.toStdString();
  // The session's own model stays implicit, so that the project follows the session's manifest.
  const fs::path own = session_ && !session_->files.model.empty()
                           ? (fs::path(folder_.toStdString()) / session_->files.model).lexically_normal()
                           : fs::path();
  const fs::path model = fs::path(model_->file.toStdString()).lexically_normal();
  if (!model.empty() && model != own) p.model = model;
  p.modelSampling = sampling_;
  p.parameters = params_;
  p.seed.pairs = pairs_;
  p.annotations = annotations_;
  if (transformOrigin_ != "none") p.transform = StoredTransform{transform_, transformOrigin_};
  p.output = output.toStdString();
  return p;
}

}  // namespace actuate
