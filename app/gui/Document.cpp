#include "app/gui/Document.h"

#include <QFutureWatcher>
#include <QMetaObject>
#include <QPointer>
#include <QThreadPool>
#include <QtConcurrent/QtConcurrent>

#include "app/gui/Commands.h"
#include "io/ProjectFile.h"
#include "model/Error.h"

namespace actuate {

struct Document::Engine {
  std::shared_ptr<const Session> session;
  std::shared_ptr<const PointCloud> model;
  EventDetector detector;
  Registration registration;
  bool targetSet = false;
  Engine(std::shared_ptr<const Session> s, std::shared_ptr<const PointCloud> m)
      : session(std::move(s)), model(std::move(m)), detector(*session) {}
};

namespace {

template <typename T>
struct Outcome {
  std::optional<T> value;
  QString error;
};

// A progress callback for the worker: forwards fractions to the GUI thread as progress(stage)
// and tells the job to stop once `cancel` is set.
std::function<bool(double)> progressReporter(Document* doc, const QString& stage,
                                             std::shared_ptr<std::atomic<bool>> cancel) {
  QPointer<Document> self(doc);
  return [self, stage, cancel](double f) {
    if (self)
      QMetaObject::invokeMethod(self, [self, stage, f] { if (self) emit self->progress(stage, f); },
                                Qt::QueuedConnection);
    return !cancel->load();
  };
}

}  // namespace

template <typename T, typename Work, typename Apply>
void Document::runJob(Job job, Work work, Apply apply) {
  running_ = job;
  const int generation = generation_;
  static const char* const stages[] = {"", "detect", "register", "density", "timeline"};
  const QString stage = stages[static_cast<int>(job)];
  auto* watcher = new QFutureWatcher<Outcome<T>>(this);
  connect(watcher, &QFutureWatcher<Outcome<T>>::finished, this, [=] {
    Outcome<T> r = watcher->result();
    watcher->deleteLater();
    if (generation == generation_) {  // a result for a session since replaced is dropped
      if (r.value)
        apply(std::move(*r.value));
      else
        emit failed(stage, r.error);
    }
    finished();
  });
  watcher->setFuture(QtConcurrent::run(pool_, [work]() -> Outcome<T> {
    Outcome<T> out;
    try {
      out.value = work();
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
}

Document::Document(QObject* parent) : QObject(parent), pool_(new QThreadPool(this)) {
  pool_->setMaxThreadCount(1);  // one job at a time: the engine's caches are not thread-safe
}

Document::~Document() {
  if (cancel_) cancel_->store(true);
  pool_->waitForDone();
}

void Document::setSession(std::shared_ptr<const Session> session, PointCloud model,
                          std::optional<Mesh> mesh, const QString& folder, const QString& modelFile,
                          bool registerWhenDetected) {
  if (cancel_) cancel_->store(true);
  ++generation_;
  session_ = std::move(session);
  model_ = std::move(model);
  mesh_ = std::move(mesh);
  folder_ = folder;
  modelFile_ = modelFile;
  pairs_.clear();
  transform_ = Eigen::Matrix4d::Identity();
  detection_.reset();
  registration_.reset();
  density_.reset();
  undo_.clear();
  engine_ = std::make_shared<Engine>(session_, std::make_shared<const PointCloud>(model_));
  detectPending_ = true;
  densityPending_ = registerPending_ = false;
  registerAfterDetect_ = registerWhenDetected && model_.size() >= 3;
  emit sessionChanged();
  emit transformChanged();
  emit pairsChanged();
  schedule();
}

void Document::setParams(const PipelineParams& params, const QString& what, int mergeId) {
  undo_.push(new ChangeParameters(this, params_, params, what, mergeId));
}

void Document::setTransform(const Eigen::Matrix4d& transform, const QString& what) {
  undo_.push(new SetTransform(this, transform_, transform, what));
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
  setTransform(fit.transform, "Fit from pairs");
  return fit;
}

void Document::applyParams(const PipelineParams& params) {
  const PipelineParams old = params_;
  params_ = params;
  // Detection parameters re-detect (the density follows); density ones recompute it alone.
  auto sameDetection = [](const DetectionParams& a, const DetectionParams& b) {
    auto same = [](const ChannelDetectorParams& x, const ChannelDetectorParams& y) {
      return x.sigma == y.sigma && x.k == y.k && x.n == y.n && x.sameBackground(y);
    };
    return same(a.audio, b.audio) && same(a.tactile, b.tactile) &&
           a.densePerCell == b.densePerCell && a.spectrogram.bins == b.spectrogram.bins &&
           a.spectrogram.frameSeconds == b.spectrogram.frameSeconds &&
           a.spectrogram.hopSeconds == b.spectrogram.hopSeconds &&
           a.spectrogram.window == b.spectrogram.window && a.spectrogram.backend == b.spectrogram.backend;
  };
  const bool densityChanged = old.density.radius != params.density.radius ||
                              old.density.minEvidence != params.density.minEvidence ||
                              old.density.peakMinEvidence != params.density.peakMinEvidence;
  if (hasSession()) {
    if (!sameDetection(old.detection, params.detection))
      detectPending_ = true;
    else if (densityChanged)
      densityPending_ = true;
  }
  emit paramsChanged();
  schedule();
}

void Document::applyTransform(const Eigen::Matrix4d& transform) {
  transform_ = transform;
  emit transformChanged();
  if (detection_) densityPending_ = true;
  schedule();
}

void Document::applyPairs(std::vector<PointPair> pairs) {
  pairs_ = std::move(pairs);
  emit pairsChanged();
}

void Document::requestRegistration(bool refineFromCurrent) {
  if (!hasSession()) return;
  registerPending_ = true;
  registerRefine_ = refineFromCurrent;
  schedule();
}

void Document::cancel() {
  registerPending_ = false;
  if (cancel_) cancel_->store(true);
}

void Document::waitForIdle() {
  // Jobs deliver through the event loop: spin it until nothing runs or waits.
  while (busy() || (hasSession() && (detectPending_ || densityPending_ || registerPending_ ||
                                     timelinePending_))) {
    pool_->waitForDone(20);
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  }
}

void Document::schedule() {
  if (running_ != Job::None || !engine_) return;
  if (detectPending_) {
    startDetect();
  } else if (timelinePending_ && detection_) {
    startTimeline();  // interactive and short: before the long jobs
  } else if (registerPending_ && detection_) {
    startRegister();
  } else if (densityPending_ && detection_) {
    startDensity();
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
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  auto engine = engine_;
  const DetectionParams params = params_.detection;
  auto progress = progressReporter(this, "detect", cancel_);
  runJob<DetectionResult>(
      Job::Detect, [=] { return engine->detector.detect(params, progress); },
      [this](DetectionResult result) {
        ++counters_.detections;
        detection_ = std::move(result);
        // The clouds changed: the registration's report describes the old ones (the transform
        // stays: a manual correction survives a threshold change).
        densityPending_ = true;
        if (registerAfterDetect_) {
          registerAfterDetect_ = false;
          registerPending_ = true;
          registerRefine_ = false;
          automaticRegistration_ = true;
        }
        emit detectionChanged();
      });
}

void Document::startRegister() {
  registerPending_ = false;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  auto engine = engine_;
  const RegistrationParams params = params_.registration;
  const PointCloud source = combinedEventCloud(detection_->clouds);
  const std::optional<Eigen::Matrix4d> seed =
      registerRefine_ ? std::optional<Eigen::Matrix4d>(transform_) : std::nullopt;
  const bool refine = registerRefine_;
  const bool automatic = automaticRegistration_;
  automaticRegistration_ = false;
  auto progress = progressReporter(this, "register", cancel_);
  runJob<RegistrationResult>(
      Job::Register,
      [=] {
        if (!engine->targetSet) {
          engine->registration.setTarget(*engine->model);
          engine->targetSet = true;
        }
        return engine->registration.align(source, params, seed ? &*seed : nullptr, progress);
      },
      [this, refine, automatic](RegistrationResult result) {
        ++counters_.registrations;
        registration_ = result;
        emit registrationChanged();
        const bool wasClean = undo_.isClean();
        setTransform(result.transform, refine ? "Refine with ICP" : "Register (SAC-IA + ICP)");
        // The registration made on opening follows from the files and the defaults alone: it
        // is no unsaved work (undo still takes it back).
        if (automatic && wasClean) undo_.setClean();
      });
}

void Document::startDensity() {
  densityPending_ = false;
  auto engine = engine_;
  const DensityParams params = params_.density;
  const auto positives = transformPoints(detection_->clouds.positive, transform_);
  const auto negatives = transformPoints(detection_->clouds.negative, transform_);
  runJob<DensityResult>(
      Job::Density, [=] { return estimateDensity(engine->model->points, positives, negatives, params); },
      [this](DensityResult result) {
        ++counters_.densities;
        density_ = std::move(result);
        emit densityChanged();
      });
}

void Document::requestTimeline(std::size_t trial, bool wholeSession) {
  if (!hasSession() || trial >= session_->trials.size()) return;
  timelinePending_ = std::make_pair(trial, wholeSession);
  schedule();
}

void Document::startTimeline() {
  const auto [trial, whole] = *timelinePending_;
  timelinePending_.reset();
  auto engine = engine_;
  const DetectionParams params = params_.detection;
  auto detection = std::make_shared<const DetectionResult>(*detection_);
  runJob<TrialTimeline>(
      Job::Timeline,
      [=, trial = trial, whole = whole] {
        return buildTrialTimeline(*engine->session, engine->detector, params, *detection, trial, whole);
      },
      [this](TrialTimeline timeline) {
        ++counters_.timelines;
        emit timelineReady(timeline);
      });
}

Project Document::toProject(const QString& output) const {
  Project p;
  p.session = folder_.toStdString();
  p.model = modelFile_.toStdString();
  p.parameters = params_;
  p.seed.pairs = pairs_;
  // The transform in use is the seed of a rerun: ICP from it reproduces the correction.
  if (pairs_.empty() && !transform_.isIdentity()) p.seed.transform = transform_;
  p.output = output.toStdString();
  return p;
}

}  // namespace actuate
