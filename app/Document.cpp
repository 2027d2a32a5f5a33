#include "app/Document.h"

#include <QFutureWatcher>
#include <QMetaObject>
#include <QPointer>
#include <QThreadPool>
#include <QtConcurrent/QtConcurrent>

#include "app/Commands.h"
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

}  // namespace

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
  running_ = Job::Detect;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  const int generation = generation_;
  auto engine = engine_;
  const DetectionParams params = params_.detection;
  QPointer<Document> self(this);
  auto cancel = cancel_;
  auto* watcher = new QFutureWatcher<Outcome<DetectionResult>>(this);
  connect(watcher, &QFutureWatcher<Outcome<DetectionResult>>::finished, this, [=] {
    const Outcome<DetectionResult> r = watcher->result();
    watcher->deleteLater();
    if (generation == generation_) {
      if (r.value) {
        ++counters_.detections;
        detection_ = *r.value;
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
      } else {
        emit failed("detect", r.error);
      }
    }
    finished();
  });
  watcher->setFuture(QtConcurrent::run(pool_, [=]() -> Outcome<DetectionResult> {
    Outcome<DetectionResult> out;
    try {
      out.value = engine->detector.detect(params, [=](double f) {
        if (self) QMetaObject::invokeMethod(self, [=] { if (self) emit self->progress("detect", f); }, Qt::QueuedConnection);
        return !cancel->load();
      });
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
}

void Document::startRegister() {
  registerPending_ = false;
  running_ = Job::Register;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  const int generation = generation_;
  auto engine = engine_;
  const RegistrationParams params = params_.registration;
  const PointCloud source = combinedEventCloud(detection_->clouds);
  const std::optional<Eigen::Matrix4d> seed =
      registerRefine_ ? std::optional<Eigen::Matrix4d>(transform_) : std::nullopt;
  const bool refine = registerRefine_;
  const bool automatic = automaticRegistration_;
  automaticRegistration_ = false;
  QPointer<Document> self(this);
  auto cancel = cancel_;
  auto* watcher = new QFutureWatcher<Outcome<RegistrationResult>>(this);
  connect(watcher, &QFutureWatcher<Outcome<RegistrationResult>>::finished, this, [=] {
    const Outcome<RegistrationResult> r = watcher->result();
    watcher->deleteLater();
    if (generation == generation_) {
      if (r.value) {
        ++counters_.registrations;
        registration_ = *r.value;
        emit registrationChanged();
        const bool wasClean = undo_.isClean();
        setTransform(r.value->transform, refine ? "Refine with ICP" : "Register (SAC-IA + ICP)");
        // The registration made on opening follows from the files and the defaults alone: it
        // is no unsaved work (undo still takes it back).
        if (automatic && wasClean) undo_.setClean();
      } else {
        emit failed("register", r.error);
      }
    }
    finished();
  });
  watcher->setFuture(QtConcurrent::run(pool_, [=]() -> Outcome<RegistrationResult> {
    Outcome<RegistrationResult> out;
    try {
      if (!engine->targetSet) {
        engine->registration.setTarget(*engine->model);
        engine->targetSet = true;
      }
      out.value = engine->registration.align(source, params, seed ? &*seed : nullptr, [=](double f) {
        if (self) QMetaObject::invokeMethod(self, [=] { if (self) emit self->progress("register", f); }, Qt::QueuedConnection);
        return !cancel->load();
      });
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
}

void Document::startDensity() {
  densityPending_ = false;
  running_ = Job::Density;
  const int generation = generation_;
  auto engine = engine_;
  const DensityParams params = params_.density;
  const auto positives = transformPoints(detection_->clouds.positive, transform_);
  const auto negatives = transformPoints(detection_->clouds.negative, transform_);
  auto* watcher = new QFutureWatcher<Outcome<DensityResult>>(this);
  connect(watcher, &QFutureWatcher<Outcome<DensityResult>>::finished, this, [=] {
    const Outcome<DensityResult> r = watcher->result();
    watcher->deleteLater();
    if (generation == generation_) {
      if (r.value) {
        ++counters_.densities;
        density_ = *r.value;
        emit densityChanged();
      } else {
        emit failed("density", r.error);
      }
    }
    finished();
  });
  watcher->setFuture(QtConcurrent::run(pool_, [=]() -> Outcome<DensityResult> {
    Outcome<DensityResult> out;
    try {
      out.value = estimateDensity(engine->model->points, positives, negatives, params);
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
}

void Document::requestTimeline(std::size_t trial, bool wholeSession) {
  if (!hasSession() || trial >= session_->trials.size()) return;
  timelinePending_ = std::make_pair(trial, wholeSession);
  schedule();
}

void Document::startTimeline() {
  const auto [trial, whole] = *timelinePending_;
  timelinePending_.reset();
  running_ = Job::Timeline;
  const int generation = generation_;
  auto engine = engine_;
  const DetectionParams params = params_.detection;
  auto detection = std::make_shared<const DetectionResult>(*detection_);
  auto* watcher = new QFutureWatcher<Outcome<TrialTimeline>>(this);
  connect(watcher, &QFutureWatcher<Outcome<TrialTimeline>>::finished, this, [=] {
    const Outcome<TrialTimeline> r = watcher->result();
    watcher->deleteLater();
    if (generation == generation_) {
      if (r.value) {
        ++counters_.timelines;
        emit timelineReady(*r.value);
      } else {
        emit failed("timeline", r.error);
      }
    }
    finished();
  });
  watcher->setFuture(QtConcurrent::run(pool_, [=]() -> Outcome<TrialTimeline> {
    Outcome<TrialTimeline> out;
    try {
      out.value = buildTrialTimeline(*engine->session, engine->detector, params, *detection, trial, whole);
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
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
