#include "app/gui/FileActions.h"

#include <QApplication>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QMainWindow>
#include <QMenu>
#include <QMessageBox>
#include <QSettings>
#include <QStandardPaths>

#include "app/DemoSession.h"
#include "app/gui/Document.h"
#include "app/gui/Feedback.h"
#include "app/gui/ImportBagDialog.h"
#include "app/gui/SessionLoader.h"
#include "io/ProjectFile.h"
#include "model/Error.h"
#include "sim/ToolModel.h"

namespace actuate {

namespace fs = std::filesystem;

FileActions::FileActions(Document* doc, const Feedback* feedback, QObject* parent)
    : QObject(parent), doc_(doc), feedback_(feedback), loader_(new SessionLoader(this)) {
  connect(loader_, &SessionLoader::sessionRead, this, &FileActions::sessionRead);
  connect(loader_, &SessionLoader::sessionFailed, this, [this](const QString& folder, const QString& message) {
    pendingProject_.reset();
    pendingProjectFile_.clear();
    recovered_ = false;
    emit loadFailed(message);
    feedback_->error("Cannot open session " + folder, message);
  });
  connect(loader_, &SessionLoader::modelRead, this, [this](const QString& file, std::shared_ptr<LoadedModel> model) {
    if (!doc_->hasSession()) return;
    // One undoable step; the session, parameters, pairs and transform stay.
    doc_->setModel(std::move(model->cloud), std::move(model->mesh), file);
    QString note = "Opened model " + file;
    for (const auto& w : model->warnings) note += "; " + QString::fromStdString(w);
    if (doc_->registrationStale()) note += ". The registration was made on the previous model: Register again";
    feedback_->status(note, 15000);
    emit modelLoaded(file);
  });
  connect(loader_, &SessionLoader::modelFailed, this, [this](const QString& file, const QString& message) {
    emit loadFailed(message);
    feedback_->error("Cannot open the model " + file, message);
  });
  connect(loader_, &SessionLoader::modelStopped, this, [this](const QString& file) {
    feedback_->status("Stopped reading " + file + "; the model is unchanged");
  });
  connect(loader_, &SessionLoader::simulated, this, [this](const QString& folder) { openSession(folder); });
  connect(loader_, &SessionLoader::simulationFailed, this, [this](const QString& message) {
    emit loadFailed(message);
    feedback_->error("Simulation failed", message);
  });
  connect(loader_, &SessionLoader::simulationStopped, this, [this] { feedback_->status("Simulation stopped"); });
  connect(loader_, &SessionLoader::status, this, [this](const QString& text) { feedback_->status(text, 0); });
}

FileActions::~FileActions() { shutdown(); }

void FileActions::shutdown() {
  if (bagDialog_) bagDialog_->cancel();  // its destructor (with the window's) waits for it
  loader_->shutdown();
}

bool FileActions::isLoading() const { return loader_->busy(); }

void FileActions::stopLoading() { loader_->stop(); }

void FileActions::openSession(const QString& folder, const QString& modelFile) {
  if (loader_->busy()) {
    feedback_->status("Still reading: wait for it, or Stop it first");
    return;
  }
  if (doc_->hasSession() && !pendingProject_ && !maybeSave()) return;
  std::optional<fs::path> model;
  if (!modelFile.isEmpty()) model = fs::path(modelFile.toStdString());
  else if (pendingProject_ && !pendingProject_->model.empty()) model = pendingProject_->model;
  const SamplingOptions sampling = pendingProject_ ? pendingProject_->modelSampling : SamplingOptions{};
  loader_->readSession(folder, model, sampling);
}

void FileActions::sessionRead(const std::shared_ptr<LoadedSession>& loaded) {
  std::unique_ptr<Project> project = std::move(pendingProject_);
  doc_->setSession(loaded->session, std::move(loaded->modelCloud), std::move(loaded->mesh), loaded->folder,
                   loaded->modelFile, /*registerWhenDetected=*/!project);
  if (project) {
    // A project that does not apply still leaves its session open, with the message.
    feedback_->guard("Cannot apply the project", [&] { doc_->applyProject(*project, recovered_); });
    // "Save" asks where for a recovered autosave: it is not the user's file.
    projectFile_ = pendingProjectFile_;
    if (!projectFile_.isEmpty()) addRecent("recent/projects", projectFile_);
  } else {
    projectFile_.clear();
  }
  recovered_ = false;
  emit sessionOpened();
  addRecent("recent/sessions", loaded->folder);
  QString text = QString("Loaded %1 trials from %2; detecting events ...")
                     .arg(loaded->session->trials.size())
                     .arg(loaded->folder);
  if (!doc_->hasModel() && loaded->modelProblem.isEmpty())
    text += " The session has no model: open one (File > Open Model) to register the events.";
  for (const auto& w : loaded->modelWarnings) text += " " + QString::fromStdString(w);
  feedback_->status(text, 15000);
  emit sessionLoaded(loaded->folder);
  if (!loaded->modelProblem.isEmpty()) {
    const QString message = loaded->modelStopped
                                ? QString("Stopped reading the model: the session is open without one. "
                                          "Open one with File > Open Model.")
                                : loaded->modelProblem +
                                      "\n\nThe session is open without a model: detection, the "
                                      "timeline and the tactile arrays work; open a model with File > "
                                      "Open Model to register the events.";
    emit modelFailed(loaded->modelProblem);
    if (loaded->modelStopped)
      feedback_->status(message, 15000);
    else
      feedback_->error("The model could not be read", message);
  }
}

void FileActions::openProject(const QString& file) {
  if (loader_->busy()) {
    feedback_->status("Still reading: wait for it, or Stop it first");
    return;
  }
  if (doc_->hasSession() && !maybeSave()) return;
  try {
    pendingProject_ = std::make_unique<Project>(readProject(file.toStdString()));
  } catch (const std::exception& e) {
    recovered_ = false;
    emit loadFailed(QString::fromStdString(e.what()));
    feedback_->error("Cannot open project", QString::fromStdString(e.what()));
    return;
  }
  // The project becomes the one "Save" writes only once its session has opened.
  pendingProjectFile_ = recovered_ ? QString() : file;
  openSession(QString::fromStdString(pendingProject_->session.string()));
}

void FileActions::openModel(const QString& file) {
  if (!doc_->hasSession()) {
    feedback_->error("Open a model", "open a session first: the model is what its events register onto");
    return;
  }
  if (loader_->busy()) {
    feedback_->status("Still reading: wait for it, or Stop it first");
    return;
  }
  loader_->readModel(file, doc_->modelSampling());
}

void FileActions::openDemo() {
  feedback_->guard("Cannot create the demo", [this] {
    const QString cache = QStandardPaths::writableLocation(QStandardPaths::CacheLocation);
    feedback_->status("Simulating the demo drill session ...", 0);
    QApplication::setOverrideCursor(Qt::WaitCursor);
    struct Restore {
      ~Restore() { QApplication::restoreOverrideCursor(); }
    } restore;
    const fs::path dir = ensureDemoSession(fs::path(cache.toStdString()) / "demo-drill");
    openSession(QString::fromStdString(dir.string()));
  });
}

void FileActions::simulate(const QString& tool, int trials, std::uint64_t seed, const QString& folder) {
  if (!loader_->simulate(tool, trials, seed, folder))
    feedback_->status("Already reading or simulating: wait for it, or Stop it first");
}

bool FileActions::save() { return projectFile_.isEmpty() ? saveProjectAs() : saveProject(projectFile_); }

bool FileActions::saveProject(const QString& file) {
  if (!doc_->hasSession()) return false;
  if (!feedback_->guard("Cannot save the project", [&] { writeProject(doc_->toProject(), file.toStdString()); }))
    return false;
  projectFile_ = file;
  doc_->markSaved();
  removeAutosave();
  addRecent("recent/projects", file);
  feedback_->status("Saved " + file, 5000);
  return true;
}

bool FileActions::saveProjectAs() {
  QString file = QFileDialog::getSaveFileName(feedback_->window(), "Save project", projectFile_,
                                              "Actuate projects (*.actuate.json)");
  if (file.isEmpty()) return false;
  if (!file.endsWith(".json")) file += ".actuate.json";
  return saveProject(file);
}

bool FileActions::maybeSave() {
  if (!doc_->isModified() || !feedback_->interactive()) return true;
  const auto answer = QMessageBox::question(
      feedback_->window(), "Unsaved changes", "The project has unsaved changes. Save them first?",
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Cancel) return false;
  if (answer == QMessageBox::Save) return save();
  return true;
}

QString FileActions::autosavePath() {
  return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/autosave.actuate.json";
}

void FileActions::autosaveNow() {
  if (!doc_->hasSession() || !doc_->isModified()) return;
  try {
    QDir().mkpath(QFileInfo(autosavePath()).absolutePath());
    writeProject(doc_->toProject(), autosavePath().toStdString());  // atomic, as every save
  } catch (const std::exception& e) {
    feedback_->status("Autosave failed: " + QString::fromStdString(e.what()));
  }
}

bool FileActions::hasAutosave() const { return QFileInfo::exists(autosavePath()); }

void FileActions::removeAutosave() { QFile::remove(autosavePath()); }

void FileActions::offerRecovery() {
  if (!hasAutosave()) return;
  if (feedback_->interactive()) {
    const auto answer = QMessageBox::question(
        feedback_->window(), "Recover unsaved work",
        "Actuate did not close cleanly last time. Open the unsaved project it kept (" +
            QFileInfo(autosavePath()).lastModified().toString() + ")?",
        QMessageBox::Open | QMessageBox::Discard, QMessageBox::Open);
    if (answer != QMessageBox::Open) {
      removeAutosave();
      return;
    }
  }
  recoverAutosave();
}

void FileActions::recoverAutosave() {
  if (!hasAutosave()) return;
  recovered_ = true;
  openProject(autosavePath());
}

void FileActions::chooseSession() {
  const QString folder = QFileDialog::getExistingDirectory(feedback_->window(), "Open recorded session");
  if (!folder.isEmpty()) openSession(folder);
}

void FileActions::chooseProject() {
  const QString file = QFileDialog::getOpenFileName(feedback_->window(), "Open project", QString(),
                                                    "Actuate projects (*.actuate.json);;JSON (*.json)");
  if (!file.isEmpty()) openProject(file);
}

void FileActions::chooseModel() {
  if (!doc_->hasSession()) {
    feedback_->error("Open a model", "open a session first: the model is what its events register onto");
    return;
  }
  const QString file = QFileDialog::getOpenFileName(
      feedback_->window(), "Open the tool's model", QString(),
      "Meshes and clouds (*.stl *.obj *.ply *.off *.dae *.gltf *.glb *.3ds *.pcd);;All files (*)");
  if (!file.isEmpty()) openModel(file);
}

void FileActions::simulateDialog() {
  if (loader_->busy()) {
    feedback_->status("Already reading or simulating: wait for it, or Stop it first");
    return;
  }
  QWidget* w = feedback_->window();
  bool ok = false;
  QStringList tools;
  for (const auto& n : builtinToolNames()) tools << QString::fromStdString(n);
  const QString tool = QInputDialog::getItem(w, "Simulate a session", "Tool:", tools, 0, false, &ok);
  if (!ok) return;
  const int trials = QInputDialog::getInt(w, "Simulate a session", "Trials:", 60, 1, 5000, 1, &ok);
  if (!ok) return;
  const int seed = QInputDialog::getInt(w, "Simulate a session", "Random seed:", 1, 0, 2147483647, 1, &ok);
  if (!ok) return;
  const QString folder = QFileDialog::getExistingDirectory(w, "Write the session into (an empty folder)");
  if (folder.isEmpty()) return;
  simulate(tool, trials, static_cast<std::uint64_t>(seed), folder + "/" + tool + "-seed" + QString::number(seed));
}

ImportBagDialog* FileActions::bagDialog() {
  if (!bagDialog_) {
    bagDialog_ = new ImportBagDialog(feedback_->window());
    connect(bagDialog_, &ImportBagDialog::imported, this, [this](const QString& folder) {
      feedback_->status("Imported " + bagDialog_->bagFile() + " into " + folder, 15000);
      openSession(folder);
    });
  }
  return bagDialog_;
}

void FileActions::importBagDialog() {
  ImportBagDialog* d = bagDialog();
  d->open();
  if (d->bagFile().isEmpty() && !d->busy()) QMetaObject::invokeMethod(d, [d] { d->chooseBagFile(); }, Qt::QueuedConnection);
}

void FileActions::setRecentMenu(QMenu* menu) {
  recentMenu_ = menu;
  rebuildRecentMenu();
}

void FileActions::addRecent(const QString& key, const QString& path) {
  QSettings settings;
  QStringList list = settings.value(key).toStringList();
  list.removeAll(path);
  list.prepend(path);
  while (list.size() > 8) list.removeLast();
  settings.setValue(key, list);
  rebuildRecentMenu();
}

void FileActions::rebuildRecentMenu() {
  if (!recentMenu_) return;
  recentMenu_->clear();
  QSettings settings;
  for (const QString& s : settings.value("recent/sessions").toStringList())
    recentMenu_->addAction("Session: " + s, this, [this, s] { openSession(s); });
  for (const QString& p : settings.value("recent/projects").toStringList())
    recentMenu_->addAction("Project: " + p, this, [this, p] { openProject(p); });
  recentMenu_->setEnabled(!recentMenu_->isEmpty());
}

}  // namespace actuate
