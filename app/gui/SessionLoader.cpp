#include "app/gui/SessionLoader.h"

#include <QFutureWatcher>
#include <QMetaObject>
#include <QThreadPool>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>
#include <cmath>

#include "app/DemoSession.h"
#include "io/SessionReader.h"
#include "model/Error.h"
#include "sim/ToolModel.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

template <typename T>
struct Outcome {
  std::shared_ptr<T> value;
  QString error;
  bool stopped = false;
};

}  // namespace

SessionLoader::SessionLoader(QObject* parent) : QObject(parent), pool_(new QThreadPool(this)) {
  pool_->setMaxThreadCount(1);
}

SessionLoader::~SessionLoader() { shutdown(); }

void SessionLoader::stop() {
  if (cancel_) cancel_->store(true);
}

void SessionLoader::shutdown() {
  stop();
  pool_->waitForDone();
}

std::function<bool(double)> SessionLoader::reporter(const QString& what) {
  auto cancel = cancel_;
  auto last = std::make_shared<std::atomic<int>>(-1);
  // On the reading thread: posts to this object (alive until the job ends), at most once a
  // percent.
  return [this, cancel, last, what](double f) {
    const int percent = static_cast<int>(std::lround(100 * std::clamp(f, 0.0, 1.0)));
    if (last->exchange(percent) != percent)
      QMetaObject::invokeMethod(this, [this, what, percent] { emit progress(what, percent / 100.0); },
                                Qt::QueuedConnection);
    return !cancel->load();
  };
}

template <typename T, typename Work, typename Done>
void SessionLoader::start(Work work, Done done) {
  busy_ = true;
  emit busyChanged(true);
  auto* watcher = new QFutureWatcher<Outcome<T>>(this);
  connect(watcher, &QFutureWatcher<Outcome<T>>::finished, this, [this, watcher, done] {
    const Outcome<T> r = watcher->result();
    watcher->deleteLater();
    busy_ = false;
    emit busyChanged(false);
    done(r);
  });
  auto cancel = cancel_;
  watcher->setFuture(QtConcurrent::run(pool_, [work, cancel]() -> Outcome<T> {
    Outcome<T> out;
    try {
      out.value = work();
    } catch (const std::bad_alloc&) {
      out.error = "out of memory";
    } catch (const std::exception& e) {
      out.stopped = cancel->load() && std::string(e.what()) == "cancelled";
      out.error = QString::fromStdString(e.what());
    } catch (...) {
      out.error = "an unknown error";
    }
    return out;
  }));
}

bool SessionLoader::readSession(const QString& folder, const std::optional<fs::path>& model,
                                const SamplingOptions& sampling) {
  if (busy_) return false;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  emit status("Reading session " + folder + " ...");
  emit progress("session", -1);
  auto modelProgress = reporter("model");
  auto cancel = cancel_;
  start<LoadedSession>(
      [this, folder, model, sampling, modelProgress, cancel] {
        auto loaded = std::make_shared<LoadedSession>();
        loaded->folder = folder;
        loaded->session = std::make_shared<Session>(actuate::readSession(fs::path(folder.toStdString())));
        fs::path modelPath;
        if (model)
          modelPath = *model;
        else if (!loaded->session->files.model.empty())
          modelPath = fs::path(folder.toStdString()) / loaded->session->files.model;
        if (modelPath.empty()) return loaded;
        const QString file = QString::fromStdString(modelPath.string());
        QMetaObject::invokeMethod(this, [this, file] { emit status("Reading model " + file + " ..."); },
                                  Qt::QueuedConnection);
        try {
          ModelLoadOptions options;
          options.sampling = sampling;
          options.progress = modelProgress;
          LoadedModel m = loadModel(modelPath, options);
          loaded->modelCloud = std::move(m.cloud);
          loaded->mesh = std::move(m.mesh);
          loaded->modelFile = file;
          loaded->modelWarnings = std::move(m.warnings);
        } catch (const std::exception& e) {
          // The session itself is fine: it opens without a model, and the window says why.
          loaded->modelStopped = cancel->load();
          loaded->modelProblem = loaded->modelStopped ? QString("stopped reading the model")
                                                      : QString::fromStdString(e.what());
          loaded->modelFile.clear();
        }
        return loaded;
      },
      [this, folder](const Outcome<LoadedSession>& r) {
        if (r.value)
          emit sessionRead(r.value);
        else
          emit sessionFailed(folder, r.error);
      });
  return true;
}

bool SessionLoader::readModel(const QString& file, const SamplingOptions& sampling) {
  if (busy_) return false;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  emit status("Reading model " + file + " ...");
  emit progress("model", -1);
  ModelLoadOptions options;
  options.sampling = sampling;
  options.progress = reporter("model");
  // A million-face mesh takes seconds; the parser itself runs in a child process
  // (io/IsolatedRead.h).
  start<LoadedModel>([file, options] { return std::make_shared<LoadedModel>(loadModel(file.toStdString(), options)); },
                     [this, file](const Outcome<LoadedModel>& r) {
                       if (r.value)
                         emit modelRead(file, r.value);
                       else if (r.stopped)
                         emit modelStopped(file);
                       else
                         emit modelFailed(file, r.error);
                     });
  return true;
}

bool SessionLoader::simulate(const QString& tool, int trials, std::uint64_t seed, const QString& folder) {
  if (busy_) return false;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  emit status("Simulating " + tool + " into " + folder + " ...");
  emit progress("simulate", 0);
  auto report = reporter("simulate");
  start<QString>(
      [tool, trials, seed, folder, report] {
        SimulatorParams p;
        p.trials = trials;
        p.seed = seed;
        // The simulator's progress cannot say "stop": a stop is an exception out of it.
        writeSimulatedSession(builtinToolModel(tool.toStdString()), p, folder.toStdString(),
                              [report](double f) {
                                if (!report(f)) throw Error("cancelled");
                              });
        return std::make_shared<QString>(folder);
      },
      [this](const Outcome<QString>& r) {
        if (r.value)
          emit simulated(*r.value);
        else if (r.stopped)
          emit simulationStopped();
        else
          emit simulationFailed(r.error);
      });
  return true;
}

}  // namespace actuate
