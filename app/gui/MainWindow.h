#pragma once
// The workbench window: the 3D view in the middle, docks around it (session and trials,
// parameters, registration), menus for files, export, editing and views. Wiring only: the
// document (app/Document.h) holds the state and runs the work; views show it.
#include <atomic>
#include <functional>
#include <memory>
#include <QMainWindow>
#include <Eigen/Core>
#include <QString>
#include <memory>
#include <optional>
#include <cstdint>
#include <vector>

#include "model/Mesh.h"
#include "model/Session.h"

class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSortFilterProxyModel;
class QStandardItemModel;
class QTableView;
class QTableWidget;
class QDoubleSpinBox;
class QMenu;

namespace actuate {

class Document;
class ModelView;
class ParametersPanel;
class TimelineView;
class TactileHeatmapView;
struct Project;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // Loads in the background; the window stays responsive. A bad session shows a dialog naming
  // the file and the problem and leaves what was open untouched.
  void openSession(const QString& folder);
  // Simulates the built-in drill demo (once, into the cache folder) and opens it.
  void openDemo();
  // A project: its session, model, parameters and seed. Errors as for sessions.
  void openProject(const QString& file);
  // Atomic; returns false (after a dialog when interactive) on failure.
  bool saveProject(const QString& file);
  // Autosave of an unsaved project (every 30 s while it has changes), offered back after a
  // crash: the file exists only while changes are unsaved; a save or a clean close removes it.
  static QString autosavePath();
  void autosaveNow();
  bool hasAutosave() const;
  // Opens the autosaved project (its changes stay unsaved). Interactive: asks first.
  void offerRecovery();
  void recoverAutosave();
  // Replaces the open session's model (mesh or cloud); the session and parameters stay. The
  // file is read in the background with its progress in the status bar; Stop cancels it.
  void openModel(const QString& file);
  // Cancels a session or model that is being read (the Stop button while loading).
  void stopLoading();
  // Simulates a session of a built-in tool into `folder` in the background, then opens it.
  void simulateSession(const QString& tool, int trials, std::uint64_t seed, const QString& folder);
  bool isLoading() const { return loading_; }
  // Off for scripted runs and tests: errors go to loadFailed only, with no modal dialog.
  void setInteractive(bool on) { interactive_ = on; }

  Document* document() const { return doc_; }
  ModelView* view() const { return view_; }
  ParametersPanel* parameters() const { return params_; }
  QTableView* trialTable() const { return trials_; }
  TimelineView* timeline() const { return timeline_; }
  TactileHeatmapView* heatmap() const { return heatmap_; }
  // Source rows of the trial table that are selected (trial indices).
  std::vector<int> selectedTrials() const;
  void selectTrial(int trial);

 signals:
  void sessionLoaded(const QString& folder);
  void loadFailed(const QString& message);
  void modelLoaded(const QString& file);

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  struct Loaded;
  void buildMenus();
  QWidget* buildSessionPanel();
  QWidget* buildRegistrationPanel();
  void chooseSession();
  void chooseProject();
  void chooseModel();
  void simulateDialog();
  bool saveProjectAs();
  void display(const Loaded& loaded);
  void fillSummary();
  void fillTrials();
  void refreshScene(bool fitCamera);
  void refreshSelection();
  void refreshSelection(bool render);
  QString sessionSummaryHtml() const;
  void refreshRegistration();
  void refreshPairs();
  void onViewClicked(double x, double y);
  void showError(const QString& title, const QString& message);
  void addRecent(const QString& key, const QString& path);
  void rebuildRecentMenu();
  bool maybeSave();
  void exportDensity();
  void exportClouds();
  void exportTransform();
  void exportEvents();
  void exportSnapshot();
  void applyNudge();
  void requestTimeline();
  void showTactileAt(double seconds);
  void exportSpectrogram();
  QWidget* buildTimelinePanel();
  QWidget* buildTactilePanel();

  Document* doc_ = nullptr;
  ModelView* view_ = nullptr;
  ParametersPanel* params_ = nullptr;
  QLabel* summary_ = nullptr;
  QLineEdit* filter_ = nullptr;
  QStandardItemModel* trialModel_ = nullptr;
  QSortFilterProxyModel* trialProxy_ = nullptr;
  QTableView* trials_ = nullptr;
  QLabel* registrationReport_ = nullptr;
  QTableWidget* pairs_ = nullptr;
  QPushButton* pickPair_ = nullptr;
  QDoubleSpinBox* nudge_[6] = {};
  QProgressBar* progress_ = nullptr;
  QPushButton* stop_ = nullptr;
  QMenu* recentMenu_ = nullptr;
  TimelineView* timeline_ = nullptr;
  TactileHeatmapView* heatmap_ = nullptr;
  bool wholeSession_ = false;
  bool trialChosen_ = false;
  bool columnsSized_ = false;
  bool refilling_ = false;
  bool recovered_ = false;  // the open project came from the autosave
  const Session* summaryFor_ = nullptr;
  std::size_t summaryModelPoints_ = 0;
  QString summaryBase_;  // the first detection of a session picked a trial to show
  std::optional<std::size_t> timelineTrial_;  // position in Session::trials
  std::unique_ptr<Project> pendingProject_;
  std::shared_ptr<const Session> sessionHolder_;  // applied once its session has loaded
  QString projectFile_;
  // Pair picking: a click on an event point, then a click on the model.
  bool picking_ = false;
  std::optional<Eigen::Vector3d> pickedSource_;  // robot frame
  bool loading_ = false;
  // Set by Stop while a session or model is read; the reading thread polls it.
  std::shared_ptr<std::atomic<bool>> loadCancel_;
  std::function<bool(double)> loadProgress();
  bool interactive_ = true;
  bool sceneFitted_ = false;
};

}  // namespace actuate
