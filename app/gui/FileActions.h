#pragma once
// The File menu's work: open a session (with its model, or another), a project, a model, the
// demo; simulate a session; import a ROS bag; save projects (atomically), autosave and recovery, recent files.
// Reading runs on the SessionLoader, off the GUI thread; what was open stays until the new one
// has been read, and a bad file is a message naming it. Nothing the user did is dropped without
// asking: opening another session or project asks to save unsaved changes first, and another
// model is an undoable step of the document.
#include <QObject>
#include <QString>
#include <cstdint>
#include <memory>

class QMenu;
class QWidget;

namespace actuate {

class Document;
class Feedback;
class ImportBagDialog;
class SessionLoader;
struct LoadedSession;
struct Project;

class FileActions : public QObject {
  Q_OBJECT
 public:
  FileActions(Document* doc, const Feedback* feedback, QObject* parent = nullptr);
  ~FileActions() override;

  SessionLoader* loader() const { return loader_; }
  bool isLoading() const;
  // `modelFile`: open the session with this model instead of its manifest's (or where it names
  // none).
  void openSession(const QString& folder, const QString& modelFile = {});
  void openProject(const QString& file);
  void openModel(const QString& file);
  void openDemo();
  // Refused (with a message) while another read or simulation runs.
  void simulate(const QString& tool, int trials, std::uint64_t seed, const QString& folder);
  void stopLoading();

  const QString& projectFile() const { return projectFile_; }
  bool save();
  bool saveProject(const QString& file);
  bool saveProjectAs();
  // Asks to save unsaved changes; false when the user cancels.
  bool maybeSave();

  static QString autosavePath();
  void autosaveNow();
  bool hasAutosave() const;
  void offerRecovery();
  void recoverAutosave();
  void removeAutosave();

  void setRecentMenu(QMenu* menu);
  void chooseSession();
  void chooseProject();
  void chooseModel();
  void simulateDialog();
  // File > Import ROS Bag: the dialog (app/gui/ImportBagDialog.h), made on first use and kept,
  // so that it offers the last bag's folder again; the session it writes is opened.
  void importBagDialog();
  ImportBagDialog* bagDialog();
  // Stops and waits for a running read (the window is closing).
  void shutdown();

 signals:
  // A new session is in the document: the views start over.
  void sessionOpened();
  void sessionLoaded(const QString& folder);
  void loadFailed(const QString& message);
  void modelLoaded(const QString& file);
  // The session opened, but its model (or the one asked for) could not be read.
  void modelFailed(const QString& message);

 private:
  void sessionRead(const std::shared_ptr<LoadedSession>& loaded);
  void addRecent(const QString& key, const QString& path);
  void rebuildRecentMenu();

  Document* doc_;
  const Feedback* feedback_;
  SessionLoader* loader_;
  QMenu* recentMenu_ = nullptr;
  ImportBagDialog* bagDialog_ = nullptr;
  std::unique_ptr<Project> pendingProject_;  // applied once its session has been read
  QString projectFile_;
  QString pendingProjectFile_;  // the project being opened (empty: an autosave, or none)
  bool recovered_ = false;  // the open project came from the autosave
};

}  // namespace actuate
