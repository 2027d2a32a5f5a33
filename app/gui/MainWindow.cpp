#include "app/gui/MainWindow.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileInfo>
#include <QFrame>
#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QMenuBar>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QStyle>
#include <QStatusBar>
#include <QTableView>
#include <QTimer>
#include <QToolBar>
#include <QUndoStack>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "app/gui/AnnotationPanel.h"
#include "app/gui/Application.h"
#include "app/gui/Document.h"
#include "app/gui/ExportActions.h"
#include "app/gui/Feedback.h"
#include "app/gui/FileActions.h"
#include "app/gui/RegistrationPanel.h"
#include "app/gui/SessionLoader.h"
#include "app/gui/TrialInspector.h"
#include "app/gui/TrialPanel.h"
#include "app/gui/TrialPlayer.h"
#include "model/Camera.h"
#include "model/ColorMap.h"
#include "widgets/ModelView.h"
#include "widgets/ParametersPanel.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

// A dock's panel in a scroll area: a small window scrolls the panel instead of squeezing the
// 3D view or overlapping the docks.
QWidget* scrolled(QWidget* panel) {
  auto* area = new QScrollArea;
  area->setWidget(panel);
  area->setWidgetResizable(true);
  area->setFrameShape(QFrame::NoFrame);
  area->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
  return area;
}

QIcon icon(const QString& name) { return QIcon(":/icons/" + name + ".svg"); }

// What the scene draws of the shown transform's uncertainty (model frame): its unconstrained
// directions, the next touches, and C as each other hypothesis places it.
struct Uncertainty {
  std::vector<UnconstrainedDirection> unconstrained;
  std::vector<NextTouch> nextTouches;
  std::vector<std::vector<Eigen::Vector3d>> hypothesisEvents;
};

Uncertainty uncertaintyOf(const Document& doc) {
  Uncertainty u;
  const RegistrationResult* score = doc.hasSession() && doc.hasModel() ? doc.transformScore() : nullptr;
  if (!score) return u;
  u.unconstrained = score->unconstrained;
  u.nextTouches = doc.nextTouches();
  if (const DetectionResult* d = doc.detection(); d && score->hypotheses.size() > 1) {
    const PointCloud c = combinedEventCloud(d->clouds);
    for (std::size_t k = 1; k < score->hypotheses.size(); ++k) {
      const Eigen::Matrix4d& T = score->hypotheses[k].transform;
      std::vector<Eigen::Vector3d> moved;
      moved.reserve(c.points.size());
      for (const auto& p : c.points) moved.push_back((T * p.homogeneous()).head<3>());
      u.hypothesisEvents.push_back(std::move(moved));
    }
  }
  return u;
}

// n+ + n- per model point: how much is known there (the Evidence colouring).
std::vector<float> evidenceOf(const DensityResult& density) {
  std::vector<float> e(density.nPlus.size());
  for (std::size_t i = 0; i < e.size() && i < density.nMinus.size(); ++i)
    e[i] = static_cast<float>(density.nPlus[i] + density.nMinus[i]);
  return e;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), doc_(new Document(this)), feedback_(std::make_unique<Feedback>(this)) {
  setWindowTitle("Actuate");
  setWindowIcon(QIcon(":/actuate.svg"));
  setAcceptDrops(true);
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks);
  files_ = new FileActions(doc_, feedback_.get(), this);

  // The centre: the banner that asks for a model, over the 3D view.
  auto* centre = new QWidget(this);
  auto* centreLayout = new QVBoxLayout(centre);
  centreLayout->setContentsMargins(0, 0, 0, 0);
  centreLayout->setSpacing(0);
  modelBanner_ = new QFrame(centre);
  modelBanner_->setObjectName("ModelBanner");
  modelBanner_->setStyleSheet("#ModelBanner { background: #fff3cd; border-bottom: 1px solid #e0c060; }"
                              "#ModelBanner QLabel { color: #5c3d00; }");
  auto* bannerLayout = new QHBoxLayout(modelBanner_);
  modelBannerText_ = new QLabel(modelBanner_);
  modelBannerText_->setWordWrap(true);
  auto* bannerOpen = new QPushButton(icon("open-model"), "Open model...", modelBanner_);
  bannerLayout->addWidget(modelBannerText_, 1);
  bannerLayout->addWidget(bannerOpen);
  connect(bannerOpen, &QPushButton::clicked, files_, &FileActions::chooseModel);
  modelBanner_->setVisible(false);
  // Amber, as the model banner, when the registration shown is not confident: why, in words.
  uncertaintyBanner_ = new QFrame(centre);
  uncertaintyBanner_->setObjectName("UncertaintyBanner");
  uncertaintyBanner_->setStyleSheet("#UncertaintyBanner { background: #ffd98a; border-bottom: 1px solid #d69a00; }"
                                    "#UncertaintyBanner QLabel { color: #4a3000; }");
  auto* uncertaintyLayout = new QHBoxLayout(uncertaintyBanner_);
  uncertaintyBannerText_ = new QLabel(uncertaintyBanner_);
  uncertaintyBannerText_->setWordWrap(true);
  uncertaintyBannerText_->setTextFormat(Qt::RichText);
  uncertaintyLayout->addWidget(uncertaintyBannerText_, 1);
  uncertaintyBanner_->setVisible(false);
  view_ = new ModelView(centre);
  centreLayout->addWidget(modelBanner_);
  centreLayout->addWidget(uncertaintyBanner_);
  centreLayout->addWidget(view_, 1);
  centre->setMinimumSize(320, 240);  // docks give way before the view disappears
  setCentralWidget(centre);

  trials_ = new TrialPanel(doc_, this);
  params_ = new ParametersPanel(this);
  registration_ = new RegistrationPanel(doc_, view_, feedback_.get(), this);
  inspector_ = new TrialInspector(doc_, feedback_.get(), this);
  exports_ = new ExportActions(doc_, view_, inspector_->timeline(), feedback_.get(), this);

  auto dock = [&](const QString& title, const char* name, QWidget* w, Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, this);
    d->setObjectName(name);
    d->setWidget(w);
    addDockWidget(area, d);
    return d;
  };
  QDockWidget* sessionDock = dock("Session", "SessionDock", trials_, Qt::LeftDockWidgetArea);
  QDockWidget* paramsDock = dock("Parameters", "ParametersDock", scrolled(params_), Qt::RightDockWidgetArea);
  QDockWidget* regDock = dock("Registration", "RegistrationDock", scrolled(registration_), Qt::RightDockWidgetArea);
  tabifyDockWidget(paramsDock, regDock);
  paramsDock->raise();
  QDockWidget* timelineDock = dock("Timeline", "TimelineDock", scrolled(inspector_->timelinePanel()), Qt::BottomDockWidgetArea);
  QDockWidget* tactileDock = dock("Tactile arrays", "TactileDock", scrolled(inspector_->tactilePanel()), Qt::BottomDockWidgetArea);
  splitDockWidget(timelineDock, tactileDock, Qt::Horizontal);
  resizeDocks({timelineDock, tactileDock}, {3, 2}, Qt::Horizontal);
  // The trial's annotation editor, beside the timeline whose marks it edits.
  QDockWidget* annotationDock =
      dock("Annotation", "AnnotationDock", scrolled(inspector_->annotationPanel()), Qt::BottomDockWidgetArea);
  splitDockWidget(timelineDock, annotationDock, Qt::Horizontal);
  resizeDocks({timelineDock, annotationDock, tactileDock}, {5, 2, 3}, Qt::Horizontal);
  // The trial's views scroll rather than vanish in a small window, but keep a readable height.
  for (QDockWidget* d : {timelineDock, tactileDock}) d->widget()->setMinimumHeight(190);
  resizeDocks({timelineDock}, {330}, Qt::Vertical);
  // The trial table's columns whole, while that leaves the 3D view most of the window.
  connect(trials_, &TrialPanel::preferredWidth, this, [this, sessionDock](int pixels) {
    if (pixels > sessionDock->width() && pixels <= width() / 2)
      resizeDocks({sessionDock}, {pixels}, Qt::Horizontal);
  });

  progress_ = new QProgressBar(this);
  progress_->setRange(0, 100);
  progress_->setMaximumWidth(220);
  progress_->setVisible(false);
  stop_ = new QPushButton("Stop", this);
  stop_->setVisible(false);
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(stop_);
  // Stop: what the bar shows is what stops (a read, or a registration; never a detection).
  connect(stop_, &QPushButton::clicked, this, [this] {
    if (files_->isLoading()) files_->stopLoading();
    else doc_->cancel();
  });

  buildMenus();
  buildPlayback();

  // Reading and simulating.
  SessionLoader* loader = files_->loader();
  connect(loader, &SessionLoader::progress, this, [this](const QString& what, double f) {
    progress_->setVisible(true);
    progress_->setRange(0, f < 0 ? 0 : 100);
    progress_->setFormat(what + " %p%");
    if (f >= 0) progress_->setValue(static_cast<int>(std::lround(100 * f)));
    stop_->setToolTip("Stop " + (what == "simulate" ? QString("the simulation") : "reading the " + what));
    stop_->setVisible(what != "session");
  });
  connect(loader, &SessionLoader::busyChanged, this, [this](bool busy) {
    if (busy) return;
    progress_->setRange(0, 100);
    progress_->setVisible(doc_->busy());
    stop_->setVisible(false);
  });
  connect(files_, &FileActions::sessionOpened, this, &MainWindow::sessionOpened);
  connect(files_, &FileActions::sessionLoaded, this, &MainWindow::sessionLoaded);
  connect(files_, &FileActions::loadFailed, this, &MainWindow::loadFailed);
  connect(files_, &FileActions::modelLoaded, this, &MainWindow::modelLoaded);
  connect(files_, &FileActions::modelFailed, this, &MainWindow::modelFailed);

  // The document drives the views.
  connect(params_, &ParametersPanel::edited, doc_,
          [this](const PipelineParams& p, const QString& what, int mergeId) { doc_->setParams(p, what, mergeId); });
  connect(doc_, &Document::paramsChanged, this, [this] { params_->setParams(doc_->params()); });
  connect(doc_, &Document::staleChanged, trials_, &TrialPanel::refreshStale);
  connect(doc_, &Document::detectionChanged, this, [this] {
    trials_->refill();
    refreshScene(false);
    // A freshly opened session shows its first actuated trial in the timeline.
    if (!trialChosen_ && selectedTrials().empty()) {
      trialChosen_ = true;
      for (const auto& t : doc_->detection()->trials)
        if (t.actuated) {
          selectTrial(t.trial);
          break;
        }
    }
    showTrialInTimeline();
  });
  connect(trials_, &TrialPanel::selectionChanged, this, [this] {
    refreshSelection();
    showTrialInTimeline();
  });
  connect(doc_, &Document::densityChanged, this, [this] {
    // Same model, new F: recolour in place (a full rebuild costs more than the density).
    const DensityResult* density = doc_->density();
    if (!sceneFitted_ || !density || density->F.size() != view_->shownContent().model.size()) {
      refreshScene(false);
      return;
    }
    std::optional<Eigen::Vector3d> peak;
    if (density->peak.index >= 0) peak = doc_->modelCloud().points[static_cast<std::size_t>(density->peak.index)];
    // Recoloured on the view's worker and swapped in (ModelView::editContent).
    view_->editContent([F = density->F, peak, evidence = evidenceOf(*density),
                        spread = density->spread](SceneContent& s) mutable {
      if (F.size() != s.model.size()) return;  // another model is on its way, with its density
      s.F = std::move(F);
      s.peak = peak;
      s.evidence = std::move(evidence);
      s.spread = std::move(spread);
    });
  });
  // A new score (hypotheses, unconstrained directions) or new next touches: the banner and
  // those layers only.
  connect(doc_, &Document::scoreChanged, this, [this] { refreshUncertainty(); });
  connect(doc_, &Document::nextTouchesChanged, this, [this] { refreshUncertainty(); });
  connect(registration_, &RegistrationPanel::exportNextTouchesRequested, exports_, &ExportActions::exportNextTouches);
  connect(doc_, &Document::modelChanged, this, [this] {
    refreshModelBanner();
    trials_->refreshSummary();
    if (doc_->hasSession()) refreshScene(sceneHadModel_ != doc_->hasModel());
  });
  connect(doc_, &Document::transformChanged, this, [this] { refreshScene(false); });
  connect(doc_, &Document::pairsChanged, this, [this] { refreshScene(false); });
  connect(doc_, &Document::progress, this, [this](const QString& stage, double f) {
    if (files_->isLoading()) return;  // the read's bar has the status bar
    progress_->setVisible(true);
    progress_->setRange(0, 100);
    progress_->setFormat(stage + " %p%");
    progress_->setValue(static_cast<int>(std::lround(100 * f)));
    stop_->setVisible(stage == "register");
    stop_->setToolTip("Stop the running registration");
  });
  connect(doc_, &Document::busyChanged, this, [this](bool busy) {
    if (!busy && !files_->isLoading()) {
      progress_->setVisible(false);
      stop_->setVisible(false);
    }
  });
  connect(doc_, &Document::registrationFinished, this, [this](const QString& summary) {
    feedback_->status(summary, 20000);
  });
  connect(doc_, &Document::failed, this, [this](const QString& stage, const QString& message) {
    if (message == "cancelled") {
      // A stop is the user's own doing: no dialog for it.
      feedback_->status(stage == "register" ? "Registration stopped; the transform is unchanged"
                                            : stage + " stopped");
      return;
    }
    feedback_->error("Actuate: " + stage + " failed", message);
  });
  connect(doc_->undoStack(), &QUndoStack::cleanChanged, this, [this](bool clean) { setWindowModified(!clean); });
  connect(view_, &ModelView::clicked, this, &MainWindow::onViewClicked);
  connect(view_, &ModelView::buildFailed, this, [this](const QString& message) {
    feedback_->error("Actuate: the 3D view cannot show this", message);
  });
  connect(view_, &ModelView::gizmoMoved, this, [this](const Eigen::Matrix4d& motion) {
    doc_->setTransform(motion * doc_->transform(), "Move event cloud (gizmo)", "manual");
  });
  connect(registration_, &RegistrationPanel::pickedSourceChanged, this,
          [this](const std::optional<Eigen::Vector3d>& p) {
            pickHighlight_ = p;
            refreshSelection();
          });
  if (auto* app = qobject_cast<Application*>(QCoreApplication::instance()))
    connect(app, &Application::uncaughtError, this, [this](const QString& message) {
      feedback_->error("Internal error",
                       message + "\n\nThe step that failed was not completed; everything else is "
                                 "as it was. Save the project, and please report this.");
    });

  auto* autosave = new QTimer(this);
  autosave->setInterval(30000);
  connect(autosave, &QTimer::timeout, files_, &FileActions::autosaveNow);
  autosave->start();

  feedback_->status("Ready. File > Open Session, or File > Open Demo.", 0);
  QSettings settings;
  resize(1500, 920);
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
}

MainWindow::~MainWindow() {
  // The readers and the worker post to these objects: stop and wait for them first.
  files_->shutdown();
  doc_->shutdown();
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  QAction* openSession = file->addAction(icon("open-session"), "&Open Session...", files_, &FileActions::chooseSession);
  openSession->setShortcut(QKeySequence::Open);
  file->addAction("Open &Project...", files_, &FileActions::chooseProject);
  QAction* importBag = file->addAction("Import ROS &Bag...", files_, &FileActions::importBagDialog);
  connect(files_->loader(), &SessionLoader::busyChanged, importBag, [importBag](bool busy) { importBag->setEnabled(!busy); });
  file->addAction("Open &Demo", this, &MainWindow::openDemo);
  QAction* openModel = file->addAction(icon("open-model"), "Open &Model...", files_, &FileActions::chooseModel);
  QAction* simulate = file->addAction("S&imulate Session...", files_, &FileActions::simulateDialog);
  connect(files_->loader(), &SessionLoader::busyChanged, simulate, [simulate](bool busy) { simulate->setEnabled(!busy); });
  QMenu* recent = file->addMenu("Open &Recent");
  files_->setRecentMenu(recent);
  file->addSeparator();
  QAction* save = file->addAction(icon("save"), "&Save Project", files_, &FileActions::save);
  save->setShortcut(QKeySequence::Save);
  file->addAction("Save Project &As...", files_, &FileActions::saveProjectAs, QKeySequence::SaveAs);
  file->addSeparator();
  QMenu* exportMenu = file->addMenu("&Export");
  exportMenu->addAction("Annotated model cloud (PLY, PCD, CSV)...", exports_, &ExportActions::exportDensity);
  exportMenu->addAction("Registered event clouds (T, A+, A-)...", exports_, &ExportActions::exportClouds);
  exportMenu->addAction("Transform (JSON)...", exports_, &ExportActions::exportTransform);
  exportMenu->addAction("Events (CSV)...", exports_, &ExportActions::exportEvents);
  exportMenu->addAction("Next touches (JSON)...", exports_, &ExportActions::exportNextTouches);
  QAction* snapshot = exportMenu->addAction(icon("snapshot"), "Snapshot (PNG)...", exports_, &ExportActions::exportSnapshot);
  exportMenu->addAction("Spectrogram of the trial (PNG)...", exports_, &ExportActions::exportSpectrogram);
  file->addSeparator();
  file->addAction("&Quit", this, &QWidget::close, QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu("&Edit");
  QAction* undo = doc_->undoStack()->createUndoAction(this, "&Undo");
  undo->setShortcut(QKeySequence::Undo);
  undo->setIcon(icon("undo"));
  QAction* redo = doc_->undoStack()->createRedoAction(this, "&Redo");
  redo->setShortcut(QKeySequence::Redo);
  redo->setIcon(icon("redo"));
  edit->addAction(undo);
  edit->addAction(redo);

  auto* fileBar = addToolBar("File");
  fileBar->setObjectName("FileToolbar");
  fileBar->addAction(openSession);
  fileBar->addAction(openModel);
  fileBar->addAction(save);
  fileBar->addSeparator();
  fileBar->addAction(undo);
  fileBar->addAction(redo);
  fileBar->addSeparator();
  QAction* reg = fileBar->addAction(icon("register"), "Register", doc_, [this] { doc_->requestRegistration(false); });
  reg->setToolTip("Register the events onto the model: SAC-IA (FPFH) then ICP");
  QAction* refine = fileBar->addAction(icon("refine"), "Refine", doc_, [this] { doc_->requestRegistration(true); });
  refine->setToolTip("ICP from the current transform");
  auto enableRegistration = [this, reg, refine] {
    reg->setEnabled(doc_->hasSession() && doc_->hasModel());
    refine->setEnabled(doc_->hasSession() && doc_->hasModel());
  };
  connect(doc_, &Document::modelChanged, this, enableRegistration);
  enableRegistration();

  QMenu* viewMenu = menuBar()->addMenu("&View");
  auto* toolbar = addToolBar("View");
  toolbar->setObjectName("ViewToolbar");
  for (const auto& name : viewNames()) {
    QString label = QString::fromStdString(name);
    label[0] = label[0].toUpper();
    QAction* a = viewMenu->addAction(icon("view-" + QString::fromStdString(name)), label, this,
                                     [this, name] { view_->setView(name); });
    toolbar->addAction(a);
  }
  viewMenu->addSeparator();
  QMenu* layers = viewMenu->addMenu("&Layers");
  for (SceneLayer layer : allLayers()) {
    QAction* a = layers->addAction(layerName(layer));
    a->setCheckable(true);
    a->setChecked(defaultLayers().count(layer) > 0);
    connect(a, &QAction::toggled, this, [this, layer](bool on) {
      SceneStyle s = view_->scene().style();
      if (on) s.layers.insert(layer); else s.layers.erase(layer);
      view_->setStyle(s);
    });
  }
  // What colours the model points; the scalar bar names it.
  QMenu* colorBy = viewMenu->addMenu("&Colour by");
  auto* colorGroup = new QActionGroup(this);
  colorGroup->setExclusive(true);
  const std::pair<ColorBy, const char*> colorings[] = {
      {ColorBy::F, "&F (probability of actuation)"},
      {ColorBy::Evidence, "&Evidence (n+ + n-)"},
      {ColorBy::Spread, "&Spread of F over the hypotheses"}};
  for (const auto& [by, label] : colorings) {
    QAction* a = colorBy->addAction(label);
    a->setCheckable(true);
    a->setChecked(by == ColorBy::F);
    colorGroup->addAction(a);
    colorBy_[static_cast<int>(by)] = a;
    connect(a, &QAction::triggered, this, [this, by = by] {
      SceneStyle s = view_->scene().style();
      s.colorBy = by;
      view_->setStyle(s);
    });
  }
  toolbar->addSeparator();
  auto* maps = new QComboBox(this);
  for (const auto& m : ColorMap::names()) maps->addItem(QString::fromStdString(m));
  maps->setToolTip("Colour map of F");
  connect(maps, &QComboBox::currentTextChanged, this, [this](const QString& m) {
    SceneStyle s = view_->scene().style();
    s.colorMap = m.toStdString();
    view_->setStyle(s);
  });
  toolbar->addWidget(maps);
  auto* size = new QDoubleSpinBox(this);
  size->setRange(1, 20);
  size->setValue(3);
  size->setPrefix("points ");
  size->setToolTip("Model point size, pixels");
  connect(size, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double v) { view_->setPointSize(v); });
  toolbar->addWidget(size);
  toolbar->addAction(snapshot);
  viewMenu->addSeparator();
  for (QDockWidget* d : findChildren<QDockWidget*>()) viewMenu->addAction(d->toggleViewAction());
}

// --- the facade the tests, the benchmark and main() use -------------------------------------

void MainWindow::openSession(const QString& folder, const QString& modelFile) { files_->openSession(folder, modelFile); }
void MainWindow::openDemo() { files_->openDemo(); }
void MainWindow::openProject(const QString& file) { files_->openProject(file); }
bool MainWindow::saveProject(const QString& file) { return files_->saveProject(file); }
QString MainWindow::autosavePath() { return FileActions::autosavePath(); }
void MainWindow::autosaveNow() { files_->autosaveNow(); }
bool MainWindow::hasAutosave() const { return files_->hasAutosave(); }
void MainWindow::offerRecovery() { files_->offerRecovery(); }
void MainWindow::recoverAutosave() { files_->recoverAutosave(); }
void MainWindow::openModel(const QString& file) { files_->openModel(file); }
void MainWindow::stopLoading() { files_->stopLoading(); }
void MainWindow::simulateSession(const QString& tool, int trials, std::uint64_t seed, const QString& folder) {
  files_->simulate(tool, trials, seed, folder);
}
bool MainWindow::isLoading() const { return files_->isLoading(); }
void MainWindow::setInteractive(bool on) { feedback_->setInteractive(on); }
QTableView* MainWindow::trialTable() const { return trials_->table(); }
TimelineView* MainWindow::timeline() const { return inspector_->timeline(); }
TactileHeatmapView* MainWindow::heatmap() const { return inspector_->heatmap(); }
std::vector<int> MainWindow::selectedTrials() const { return trials_->selectedTrials(); }
void MainWindow::selectTrial(int trial) { trials_->selectTrial(trial); }

void MainWindow::openPath(const QString& path, const QString& modelFile) {
  const QFileInfo info(path);
  if (!info.exists()) {
    const QString message = path + ": no such file or folder";
    emit loadFailed(message);
    feedback_->error("Cannot open", message);
    return;
  }
  if (info.isDir()) {
    openSession(path, modelFile);
    return;
  }
  if (info.fileName() == "session.json") {  // a session's manifest stands for its folder
    openSession(info.absolutePath(), modelFile);
    return;
  }
  openProject(path);
}

// --- views ------------------------------------------------------------------------------------

void MainWindow::sessionOpened() {
  params_->setParams(doc_->params());
  sceneFitted_ = false;
  trialChosen_ = false;
  pickHighlight_.reset();
  inspector_->clear();
  trials_->reset();
  trials_->refill();
  registration_->refreshPairs();
  registration_->refreshReport();
  refreshModelBanner();
  refreshScene(true);
  refreshUncertainty(false);
  setWindowTitle("Actuate - " + QString::fromStdString(fs::path(doc_->folder().toStdString()).filename().string()) + "[*]");
}

QString MainWindow::uncertaintyBannerText() const { return uncertaintyBannerText_->text(); }

QAction* MainWindow::colorByAction(ColorBy c) const { return colorBy_[static_cast<int>(c)]; }

void MainWindow::refreshUncertainty(bool render) {
  const RegistrationResult* score = doc_->hasSession() && doc_->hasModel() ? doc_->transformScore() : nullptr;
  const QString text = score ? uncertaintyText(*score, !doc_->nextTouches().empty()) : QString();
  if (!text.isEmpty()) uncertaintyBannerText_->setText(text);
  uncertaintyBanner_->setVisible(!text.isEmpty());
  if (!sceneFitted_) return;  // refreshScene gives the scene all of it
  // refreshScene has just asked for the whole content, this included: no second build.
  if (!render) return;
  Uncertainty u = uncertaintyOf(*doc_);
  const SceneContent& shown = view_->shownContent();
  // A reset score clears what refreshScene just cleared: no second frame for nothing.
  if (u.unconstrained.empty() && u.nextTouches.empty() && u.hypothesisEvents.empty() &&
      shown.unconstrained.empty() && shown.nextTouches.empty() && shown.hypothesisEvents.empty() &&
      !view_->building())
    return;
  // Built on the view's worker and swapped in (ModelView::editContent).
  view_->editContent([u = std::move(u)](SceneContent& s) mutable {
    s.unconstrained = std::move(u.unconstrained);
    s.nextTouches = std::move(u.nextTouches);
    s.hypothesisEvents = std::move(u.hypothesisEvents);
  });
}

void MainWindow::refreshModelBanner() {
  const bool missing = doc_->hasSession() && !doc_->hasModel();
  if (missing)
    modelBannerText_->setText("<b>This session has no model.</b> Its events are shown in the robot "
                              "frame; registration and the density map wait for the tool's model.");
  modelBanner_->setVisible(missing);
}

void MainWindow::showTrialInTimeline() {
  const std::vector<int> selected = selectedTrials();
  inspector_->show(selected.empty() ? std::nullopt : std::optional<int>(selected.front()));
}

void MainWindow::refreshScene(bool fitCamera) {
  SceneContent c;
  if (doc_->hasSession()) {
    c.model = doc_->modelCloud();
    if (const DensityResult* density = doc_->density())
      if (density->F.size() == c.model.size()) {
        c.F = density->F;
        c.evidence = evidenceOf(*density);
        c.spread = density->spread;
      }
    Uncertainty u = uncertaintyOf(*doc_);
    c.unconstrained = std::move(u.unconstrained);
    c.nextTouches = std::move(u.nextTouches);
    c.hypothesisEvents = std::move(u.hypothesisEvents);
    const Eigen::Matrix4d& T = doc_->transform();
    if (const DetectionResult* d = doc_->detection()) {
      c.T = transformPoints(d->clouds.tactile, T);
      c.aPlus = transformPoints(d->clouds.positive, T);
      c.aMinus = transformPoints(d->clouds.negative, T);
      if (const DensityResult* density = doc_->density())
        if (density->peak.index >= 0 && static_cast<std::size_t>(density->peak.index) < c.model.size())
          c.peak = c.model.points[static_cast<std::size_t>(density->peak.index)];
    }
    // The functional point is in the model frame: without a model there is nothing to mark.
    if (doc_->session()->groundTruth && doc_->hasModel())
      c.functionalPoint = doc_->session()->groundTruth->functionalPoint;
    c.surface = doc_->modelMesh();
    for (const PointPair& p : doc_->pairs()) c.pairs.push_back({(T * p.source.homogeneous()).head<3>(), p.target});
  }
  // The VTK data is built on the view's worker and swapped in when ready (ModelView::showContent):
  // the GUI thread only gathers the content. The swap renders once.
  const SceneContent& shown = view_->shownContent();
  // Without a model the camera frames the events: fit it again once they first arrive.
  const bool eventsArrived = !doc_->hasModel() && shown.T.empty() && !c.T.empty();
  view_->showContent(std::move(c), fitCamera || !sceneFitted_ || eventsArrived);
  if (fitCamera || !sceneFitted_ || eventsArrived) sceneFitted_ = doc_->hasSession();
  sceneHadModel_ = doc_->hasModel();
  refreshSelection(false);
}

void MainWindow::refreshSelection(bool render) {
  std::vector<Eigen::Vector3d> points;
  if (pickHighlight_) {
    // Picking a pair: the picked event point stays highlighted until its model point is picked.
    points.push_back(*pickHighlight_);
  } else if (const DetectionResult* d = doc_->detection()) {
    const std::vector<int> trials = selectedTrials();
    const Eigen::Matrix4d& T = doc_->transform();
    if (!trials.empty())
      for (const auto* cloud : {&d->clouds.tactile, &d->clouds.positive, &d->clouds.negative})
        for (const CloudPoint& p : *cloud)
          if (std::find(trials.begin(), trials.end(), p.trial) != trials.end())
            points.push_back((T * p.position.homogeneous()).head<3>());
  }
  view_->setSelection(points);  // drawn with the next frame (requested here, or the next swap)
  if (render) view_->requestRender();
}

void MainWindow::onViewClicked(double x, double y) {
  if (registration_->takeClick(x, y)) return;
  const DetectionResult* d = doc_->detection();
  if (!d) return;
  const auto pick = view_->scene().pickEvent(x, y);
  if (!pick) return;
  const std::vector<CloudPoint>& cloud = pick->layer == SceneLayer::T       ? d->clouds.tactile
                                         : pick->layer == SceneLayer::APlus ? d->clouds.positive
                                                                            : d->clouds.negative;
  if (pick->index >= cloud.size()) return;
  const CloudPoint& p = cloud[pick->index];
  selectTrial(p.trial);
  feedback_->status(QString("%1 point of trial %2").arg(layerName(pick->layer)).arg(p.trial), 5000);
}

// --- hearing a trial ---------------------------------------------------------------------------

void MainWindow::buildPlayback() {
  player_ = new TrialPlayer(nullptr, this);
  play_ = new QAction(style()->standardIcon(QStyle::SP_MediaPlay), "&Play Trial", this);
  // Window-wide; a line edit or spin box with the focus still types its space (they accept the
  // shortcut override for printable keys).
  play_->setShortcut(Qt::Key_Space);
  play_->setShortcutContext(Qt::WindowShortcut);
  connect(play_, &QAction::triggered, this, &MainWindow::togglePlayback);
  QMenu* menu = menuBar()->addMenu("&Playback");
  menu->addAction(play_);
  QToolBar* bar = addToolBar("Playback");
  bar->setObjectName("PlaybackToolbar");
  bar->addAction(play_);
  // The cursor and the heatmaps follow the sound.
  connect(player_, &TrialPlayer::positionChanged, this, [this](double seconds) {
    inspector_->timeline()->setCursorTime(seconds);
    inspector_->showTactileAt(seconds);
  });
  connect(player_, &TrialPlayer::stateChanged, this, &MainWindow::refreshPlayAction);
  connect(player_, &TrialPlayer::availabilityChanged, this, &MainWindow::refreshPlayAction);
  connect(player_, &TrialPlayer::failed, this, [this](const QString& message) { feedback_->status(message); });
  // Another session or another trial: what was playing is no longer on screen.
  connect(files_, &FileActions::sessionOpened, this, [this] {
    player_->stop();
    player_->recheck();
    refreshPlayAction();
  });
  connect(trials_, &TrialPanel::selectionChanged, player_, &TrialPlayer::stop);
  refreshPlayAction();
}

void MainWindow::refreshPlayAction() {
  const bool playing = player_->state() == TrialPlayer::State::Playing;
  play_->setIcon(style()->standardIcon(playing ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  play_->setText(playing ? "&Pause" : "&Play Trial");
  play_->setEnabled(player_->available() && doc_->hasSession());
  play_->setToolTip(player_->available()
                        ? QString("Play the trial shown in the timeline, or its visible range when "
                                  "zoomed; Space plays and pauses")
                        : player_->unavailableReason());
}

void MainWindow::togglePlayback() {
  switch (player_->state()) {
    case TrialPlayer::State::Playing: player_->pause(); return;
    case TrialPlayer::State::Paused: player_->resume(); return;
    case TrialPlayer::State::Stopped: break;
  }
  const Session* session = doc_->session();
  const auto range = playRangeOf(*inspector_->timeline());
  if (!session || !range) {
    feedback_->status("No trial in the timeline to play yet", 5000);
    return;
  }
  if (player_->play(session->audio, range->first, range->second))
    feedback_->status(QString("Playing %1 to %2 s").arg(range->first, 0, 'f', 2).arg(range->second, 0, 'f', 2), 5000);
}

// --- closing and dropping ---------------------------------------------------------------------

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!files_->maybeSave()) {
    event->ignore();
    return;
  }
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  files_->shutdown();
  doc_->shutdown();
  files_->removeAutosave();  // a clean close: nothing to recover
  event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const auto urls = event->mimeData()->urls();
  if (!urls.isEmpty()) openPath(urls.first().toLocalFile());
}

}  // namespace actuate
