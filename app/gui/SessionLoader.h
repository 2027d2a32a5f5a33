#pragma once
// Reads sessions and models and simulates sessions off the GUI thread, one job at a time, on a
// thread pool of its own that the destructor stops and waits for: no job outlives the window,
// and nothing on a reading thread touches a widget or a QPointer (progress is posted to this
// object, which exists until the job has ended).
#include <QObject>
#include <QString>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "io/ModelIO.h"
#include "model/Mesh.h"
#include "model/Session.h"

class QThreadPool;

namespace actuate {

// A session as read, with its model (empty when it has none or it could not be read).
struct LoadedSession {
  std::shared_ptr<Session> session;
  PointCloud modelCloud;
  std::optional<Mesh> mesh;
  QString folder;
  QString modelFile;     // the model that was read (empty: none)
  QString modelProblem;  // why the manifest's (or the asked-for) model is missing (empty: none)
  bool modelStopped = false;
  std::vector<std::string> modelWarnings;
};

class SessionLoader : public QObject {
  Q_OBJECT
 public:
  explicit SessionLoader(QObject* parent = nullptr);
  ~SessionLoader() override;

  bool busy() const { return busy_; }
  // Each returns false (and does nothing) while another job runs.
  // The session's own model unless `model` names another; `sampling` for a mesh model.
  bool readSession(const QString& folder, const std::optional<std::filesystem::path>& model,
                   const SamplingOptions& sampling);
  bool readModel(const QString& file, const SamplingOptions& sampling);
  bool simulate(const QString& tool, int trials, std::uint64_t seed, const QString& folder);
  // Asks the running job to stop (a model or a simulation stops within a moment; the session's
  // own files are small and read to the end).
  void stop();
  // Stops and waits for the running job (the window is closing).
  void shutdown();

 signals:
  // What runs now ("Reading session ...", "Reading model ..."), and how far (fraction < 0:
  // unknown). From the GUI thread.
  void status(const QString& text);
  void progress(const QString& what, double fraction);
  void sessionRead(std::shared_ptr<actuate::LoadedSession> loaded);
  void sessionFailed(const QString& folder, const QString& message);
  void modelRead(const QString& file, std::shared_ptr<actuate::LoadedModel> model);
  void modelFailed(const QString& file, const QString& message);
  void modelStopped(const QString& file);
  void simulated(const QString& folder);
  void simulationFailed(const QString& message);
  void simulationStopped();
  void busyChanged(bool busy);

 private:
  template <typename T, typename Work, typename Done>
  void start(Work work, Done done);
  std::function<bool(double)> reporter(const QString& what);

  QThreadPool* pool_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  bool busy_ = false;
};

}  // namespace actuate
