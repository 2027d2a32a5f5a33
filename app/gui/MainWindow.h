#pragma once
// The workbench window: the 3D view in the middle (with a banner asking for the model when the
// session has none, and one saying why when the registration shown is not confident), docks around it (session and trials, parameters, registration, timeline,
// tactile arrays), menus and toolbars. Wiring only: the document (app/gui/Document.h) holds the
// state and runs the work; each dock has a controller of its own (TrialPanel,
// RegistrationPanel, TrialInspector), and the File menu's work is FileActions and
// ExportActions.
#include <Eigen/Core>
#include <QMainWindow>
#include <QString>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

class QAction;
class QLabel;
class QProgressBar;
class QPushButton;
class QTableView;
class QWidget;

namespace actuate {

enum class ColorBy;
class Document;
class ExportActions;
class Feedback;
class FileActions;
class ModelView;
class ParametersPanel;
class RegistrationPanel;
class TactileHeatmapView;
class TimelineView;
class TrialInspector;
class TrialPanel;
class TrialPlayer;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // Loads in the background; the window stays responsive. A bad session shows a dialog naming
  // the file and the problem and leaves what was open untouched. `modelFile`: another model
  // than the manifest's (or one for a session without).
  void openSession(const QString& folder, const QString& modelFile = {});
  // Simulates the built-in drill demo (once, into the cache folder) and opens it.
  void openDemo();
  // A project: its session, model, parameters, pairs and transform. Errors as for sessions.
  void openProject(const QString& file);
  // A session folder or a project file, whichever `path` is (the command line, a drop).
  void openPath(const QString& path, const QString& modelFile = {});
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
  // Replaces the open session's model (mesh or cloud), one undoable step; the session,
  // parameters, pairs and transform stay. Read in the background; Stop cancels it.
  void openModel(const QString& file);
  // Cancels a session, model or simulation that is being read or written (Stop).
  void stopLoading();
  // Simulates a session of a built-in tool into `folder` in the background, then opens it.
  // Refused while another runs.
  void simulateSession(const QString& tool, int trials, std::uint64_t seed, const QString& folder);
  bool isLoading() const;
  // Off for scripted runs and tests: errors go to the signals and the status bar only, with no
  // modal dialog.
  void setInteractive(bool on);

  Document* document() const { return doc_; }
  ModelView* view() const { return view_; }
  ParametersPanel* parameters() const { return params_; }
  TrialPanel* trialPanel() const { return trials_; }
  RegistrationPanel* registrationPanel() const { return registration_; }
  FileActions* fileActions() const { return files_; }
  ExportActions* exports() const { return exports_; }
  QTableView* trialTable() const;
  TimelineView* timeline() const;
  TactileHeatmapView* heatmap() const;
  // The banner over the 3D view that asks for a model (hidden while there is one).
  QWidget* modelBanner() const { return modelBanner_; }
  // The amber banner over the 3D view while the transform shown is not confident, and its text
  // (why, in plain words; hidden when confident or not scored yet).
  QWidget* uncertaintyBanner() const { return uncertaintyBanner_; }
  QString uncertaintyBannerText() const;
  // View > Colour by: the exclusive action for each colouring of the model points.
  QAction* colorByAction(ColorBy c) const;
  // Trial ids of the selected rows of the trial table.
  std::vector<int> selectedTrials() const;
  void selectTrial(int trial);
  // Hearing a trial (app/gui/TrialPlayer.h): the player, and View > Play Trial (Space), which
  // plays the trial the timeline shows, or its visible range when zoomed, and pauses. Disabled,
  // with the reason as its tooltip, where there is no audio output.
  TrialPlayer* player() const { return player_; }
  QAction* playAction() const { return play_; }

 signals:
  void sessionLoaded(const QString& folder);
  void loadFailed(const QString& message);
  void modelLoaded(const QString& file);
  void modelFailed(const QString& message);

 protected:
  void closeEvent(QCloseEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  void buildMenus();
  void sessionOpened();
  void refreshScene(bool fitCamera);
  void refreshSelection(bool render = true);
  void refreshModelBanner();
  // The banner and the scene's unconstrained directions, next touches and hypothesis clouds
  // (cheap: only those actors are rebuilt).
  void refreshUncertainty(bool render = true);
  void onViewClicked(double x, double y);
  void showTrialInTimeline();
  void buildPlayback();
  void togglePlayback();
  void refreshPlayAction();

  Document* doc_ = nullptr;
  std::unique_ptr<Feedback> feedback_;
  FileActions* files_ = nullptr;
  ExportActions* exports_ = nullptr;
  ModelView* view_ = nullptr;
  QWidget* modelBanner_ = nullptr;
  QLabel* modelBannerText_ = nullptr;
  QWidget* uncertaintyBanner_ = nullptr;
  QLabel* uncertaintyBannerText_ = nullptr;
  QAction* colorBy_[3] = {};
  ParametersPanel* params_ = nullptr;
  TrialPanel* trials_ = nullptr;
  RegistrationPanel* registration_ = nullptr;
  TrialInspector* inspector_ = nullptr;
  TrialPlayer* player_ = nullptr;
  QAction* play_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QPushButton* stop_ = nullptr;
  bool trialChosen_ = false;
  bool sceneFitted_ = false;
  bool sceneHadModel_ = false;
  std::optional<Eigen::Vector3d> pickHighlight_;
};

}  // namespace actuate
