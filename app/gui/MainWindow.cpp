#include "app/gui/MainWindow.h"

#include <QApplication>
#include <QCloseEvent>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QTimer>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSortFilterProxyModel>
#include <QSpinBox>
#include <QStandardItemModel>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTableView>
#include <QTableWidget>
#include <QToolBar>
#include <QUndoStack>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <map>

#include "app/DemoSession.h"
#include "app/gui/Document.h"
#include "io/EventsWriter.h"
#include "io/ModelIO.h"
#include "io/ProjectFile.h"
#include "io/ResultWriter.h"
#include "io/SessionReader.h"
#include "io/TransformFile.h"
#include "model/ColorMap.h"
#include "model/Error.h"
#include "model/SessionSummary.h"
#include "sim/ToolModel.h"
#include "widgets/ModelView.h"
#include "widgets/ParametersPanel.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

namespace actuate {

namespace fs = std::filesystem;

struct MainWindow::Loaded {
  std::shared_ptr<Session> session;
  PointCloud modelCloud;
  std::optional<Mesh> mesh;
  QString folder, modelFile, modelNote;
};

namespace {

enum TrialColumn { kTrial, kTouched, kActuated, kEventTime, kAPoint, kTouchTimes, kTruthActuated, kTruthTouched, kColumns };

QStandardItem* numberItem(double v, int decimals) {
  auto* item = new QStandardItem;
  if (std::isnan(v)) {
    item->setData(QString(), Qt::DisplayRole);
  } else {
    item->setData(QString::number(v, 'f', decimals).toDouble(), Qt::DisplayRole);
  }
  item->setEditable(false);
  return item;
}

QStandardItem* textItem(const QString& s) {
  auto* item = new QStandardItem(s);
  item->setEditable(false);
  return item;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), doc_(new Document(this)) {
  setWindowTitle("Actuate");
  setAcceptDrops(true);
  view_ = new ModelView(this);
  setCentralWidget(view_);

  auto dock = [&](const QString& title, const char* name, QWidget* w, Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, this);
    d->setObjectName(name);
    d->setWidget(w);
    addDockWidget(area, d);
    return d;
  };
  QDockWidget* sessionDock = dock("Session", "SessionDock", buildSessionPanel(), Qt::LeftDockWidgetArea);
  params_ = new ParametersPanel(this);
  QDockWidget* paramsDock = dock("Parameters", "ParametersDock", params_, Qt::RightDockWidgetArea);
  QDockWidget* regDock = dock("Registration", "RegistrationDock", buildRegistrationPanel(), Qt::RightDockWidgetArea);
  tabifyDockWidget(paramsDock, regDock);
  paramsDock->raise();
  QDockWidget* timelineDock = dock("Timeline", "TimelineDock", buildTimelinePanel(), Qt::BottomDockWidgetArea);
  QDockWidget* tactileDock = dock("Tactile arrays", "TactileDock", buildTactilePanel(), Qt::BottomDockWidgetArea);
  splitDockWidget(timelineDock, tactileDock, Qt::Horizontal);
  resizeDocks({timelineDock, tactileDock}, {3, 2}, Qt::Horizontal);
  (void)sessionDock;

  progress_ = new QProgressBar(this);
  progress_->setRange(0, 100);
  progress_->setMaximumWidth(220);
  progress_->setVisible(false);
  stop_ = new QPushButton("Stop", this);
  stop_->setVisible(false);
  stop_->setToolTip("Stop the running registration");
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(stop_);
  connect(stop_, &QPushButton::clicked, doc_, &Document::cancel);
  connect(stop_, &QPushButton::clicked, this, &MainWindow::stopLoading);

  buildMenus();

  // The document drives the views.
  connect(params_, &ParametersPanel::edited, doc_,
          [this](const PipelineParams& p, const QString& what, int mergeId) {
            doc_->setParams(p, what, mergeId);
          });
  connect(doc_, &Document::paramsChanged, this, [this] { params_->setParams(doc_->params()); });
  connect(doc_, &Document::detectionChanged, this, [this] {
    QElapsedTimer prof; prof.start();
    fillTrials();
    if (qEnvironmentVariableIsSet("ACTUATE_PROFILE")) fprintf(stderr, "PROF fillTrials %.1f ms\n", prof.nsecsElapsed() / 1e6);
    prof.restart();
    refreshScene(false);
    if (qEnvironmentVariableIsSet("ACTUATE_PROFILE")) fprintf(stderr, "PROF refreshScene %.1f ms\n", prof.nsecsElapsed() / 1e6);
    // A freshly opened session shows its first actuated trial in the timeline.
    if (!trialChosen_ && selectedTrials().empty()) {
      trialChosen_ = true;
      for (const auto& t : doc_->detection()->trials)
        if (t.actuated) {
          selectTrial(t.trial);
          break;
        }
    }
    requestTimeline();
  });
  connect(doc_, &Document::timelineReady, this, [this](const TrialTimeline& t) {
    const bool newTrial = !timeline_->hasTimeline() || timeline_->timeline().trial != t.trial;
    timeline_->setTimeline(t);
    // A new trial opens at its first touch (the arrays show the press), else the localization.
    if (newTrial) {
      const TimelineTrial& trial = t.current();
      double at = std::nan("");
      for (const auto& touch : trial.touches)
        if (touch.touched && !(touch.time >= at)) at = touch.time;
      if (std::isnan(at)) {
        const auto& stage = trial.stage(StageKind::Localization);
        at = 0.5 * (stage.start + stage.end);
      } else {
        at += 0.15;  // into the confirming run
      }
      timeline_->setCursorTime(at);
    }
    showTactileAt(timeline_->cursorTime());
  });
  connect(doc_, &Document::densityChanged, this, [this] {
    // Same model, new F: recolour in place (a full rebuild costs more than the density).
    const DensityResult* density = doc_->density();
    if (!sceneFitted_ || !density || density->F.size() != view_->scene().content().model.size()) {
      refreshScene(false);
      return;
    }
    std::optional<Eigen::Vector3d> peak;
    if (density->peak.index >= 0)
      peak = doc_->modelCloud().points[static_cast<std::size_t>(density->peak.index)];
    view_->scene().setDensity(density->F, peak);
    view_->render();
  });
  connect(doc_, &Document::transformChanged, this, [this] { refreshScene(false); });
  connect(doc_, &Document::pairsChanged, this, [this] {
    refreshPairs();
    refreshScene(false);
  });
  connect(doc_, &Document::registrationChanged, this, &MainWindow::refreshRegistration);
  connect(doc_, &Document::progress, this, [this](const QString& stage, double f) {
    progress_->setVisible(true);
    progress_->setFormat(stage + " %p%");
    progress_->setValue(static_cast<int>(std::lround(100 * f)));
    stop_->setVisible(stage == "register");
  });
  connect(doc_, &Document::busyChanged, this, [this](bool busy) {
    if (!busy) {
      progress_->setVisible(false);
      stop_->setVisible(false);
    }
  });
  connect(doc_, &Document::failed, this, [this](const QString& stage, const QString& message) {
    statusBar()->showMessage(stage + " failed: " + message, 10000);
    // A stopped registration is the user's own doing: no dialog for it.
    if (message != "cancelled" && interactive_)
      QMessageBox::warning(this, "Actuate: " + stage, message);
  });
  connect(doc_->undoStack(), &QUndoStack::cleanChanged, this, [this](bool clean) {
    setWindowModified(!clean);
  });
  connect(view_, &ModelView::clicked, this, &MainWindow::onViewClicked);
  connect(view_, &ModelView::gizmoMoved, this, [this](const Eigen::Matrix4d& motion) {
    doc_->setTransform(motion * doc_->transform(), "Move event cloud (gizmo)");
  });

  auto* autosave = new QTimer(this);
  autosave->setInterval(30000);
  connect(autosave, &QTimer::timeout, this, &MainWindow::autosaveNow);
  autosave->start();

  statusBar()->showMessage("Ready. File > Open Session, or File > Open Demo.");
  QSettings settings;
  resize(1500, 920);
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
}

MainWindow::~MainWindow() = default;

QWidget* MainWindow::buildSessionPanel() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  summary_ = new QLabel("No session open.", panel);
  summary_->setTextFormat(Qt::RichText);
  summary_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  summary_->setWordWrap(true);
  filter_ = new QLineEdit(panel);
  filter_->setPlaceholderText("Filter trials (e.g. A+, f3, yes)");
  filter_->setClearButtonEnabled(true);
  trialModel_ = new QStandardItemModel(0, kColumns, panel);
  trialModel_->setHorizontalHeaderLabels({"trial", "touched", "actuated", "event s", "A point",
                                          "touch s", "truth act.", "truth touched"});
  trialProxy_ = new QSortFilterProxyModel(panel);
  trialProxy_->setSourceModel(trialModel_);
  trialProxy_->setFilterKeyColumn(-1);
  trialProxy_->setFilterCaseSensitivity(Qt::CaseInsensitive);
  trials_ = new QTableView(panel);
  trials_->setModel(trialProxy_);
  trials_->setSortingEnabled(true);
  trials_->sortByColumn(kTrial, Qt::AscendingOrder);
  trials_->setSelectionBehavior(QAbstractItemView::SelectRows);
  trials_->verticalHeader()->setVisible(false);
  // Sized to the contents once a session opens, not on every refill (that measures every row).
  trials_->horizontalHeader()->setSectionResizeMode(QHeaderView::Interactive);
  connect(filter_, &QLineEdit::textChanged, trialProxy_, &QSortFilterProxyModel::setFilterFixedString);
  connect(trials_->selectionModel(), &QItemSelectionModel::selectionChanged, this, [this] {
    if (refilling_) return;  // the refill restores the selection; the scene follows it
    refreshSelection();
    requestTimeline();
  });
  layout->addWidget(summary_);
  layout->addWidget(filter_);
  layout->addWidget(trials_, 1);
  panel->setMinimumWidth(460);
  return panel;
}

QWidget* MainWindow::buildTimelinePanel() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  auto* whole = new QPushButton("Whole session", panel);
  whole->setCheckable(true);
  whole->setToolTip("Show every trial on one time axis (the selected one framed)");
  connect(whole, &QPushButton::toggled, this, [this](bool on) {
    wholeSession_ = on;
    requestTimeline();
  });
  auto* hint = new QLabel("click or drag to move the cursor; wheel zooms, double-click resets", panel);
  hint->setStyleSheet("color: gray");
  bar->addWidget(whole);
  bar->addWidget(hint, 1);
  layout->addLayout(bar);
  timeline_ = new TimelineView(panel);
  timeline_->setMinimumHeight(260);
  layout->addWidget(timeline_, 1);
  connect(timeline_, &TimelineView::cursorMoved, this, &MainWindow::showTactileAt);
  return panel;
}

QWidget* MainWindow::buildTactilePanel() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* mode = new QComboBox(panel);
  mode->addItem("raw values");
  mode->addItem("z-scores against the background");
  layout->addWidget(mode);
  heatmap_ = new TactileHeatmapView(panel);
  heatmap_->setMinimumHeight(220);
  mode->setCurrentIndex(heatmap_->mode() == TactileHeatmapView::Mode::ZScore ? 1 : 0);
  layout->addWidget(heatmap_, 1);
  connect(mode, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    heatmap_->setMode(i == 1 ? TactileHeatmapView::Mode::ZScore : TactileHeatmapView::Mode::Raw);
  });
  return panel;
}

void MainWindow::requestTimeline() {
  const Session* session = doc_->session();
  if (!session || !doc_->detection() || session->trials.empty()) return;
  std::size_t position = timelineTrial_.value_or(0);
  const std::vector<int> selected = selectedTrials();
  if (!selected.empty())
    for (std::size_t i = 0; i < session->trials.size(); ++i)
      if (session->trials[i].index == selected.front()) position = i;
  timelineTrial_ = position;
  doc_->requestTimeline(position, wholeSession_);
}

void MainWindow::showTactileAt(double seconds) {
  const Session* session = doc_->session();
  if (!session || !timelineTrial_ || *timelineTrial_ >= session->trials.size()) return;
  try {
    if (const DetectionResult* d = doc_->detection())
      heatmap_->setFrame(tactileFrameAt(*session, *d, *timelineTrial_, seconds));
  } catch (const Error& e) {
    statusBar()->showMessage(QString::fromStdString(e.what()), 5000);
  }
}

void MainWindow::exportSpectrogram() {
  if (!timeline_->hasTimeline()) {
    QMessageBox::information(this, "Nothing to export", "Select a trial first.");
    return;
  }
  const QString file = QFileDialog::getSaveFileName(this, "Export the trial's spectrogram", "spectrogram.png", "PNG (*.png)");
  if (file.isEmpty()) return;
  if (timeline_->renderToImage(QSize(1600, 600)).save(file))
    statusBar()->showMessage("Saved " + file, 5000);
  else
    showError("Export failed", "cannot write " + file);
}

QWidget* MainWindow::buildRegistrationPanel() {
  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  auto* buttons = new QHBoxLayout;
  auto* run = new QPushButton("Register", panel);
  run->setToolTip("SAC-IA (FPFH) then ICP, from scratch");
  auto* refine = new QPushButton("Refine with ICP", panel);
  refine->setToolTip("ICP from the current transform");
  buttons->addWidget(run);
  buttons->addWidget(refine);
  layout->addLayout(buttons);
  connect(run, &QPushButton::clicked, this, [this] { doc_->requestRegistration(false); });
  connect(refine, &QPushButton::clicked, this, [this] { doc_->requestRegistration(true); });
  registrationReport_ = new QLabel("Not registered yet.", panel);
  registrationReport_->setWordWrap(true);
  registrationReport_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(registrationReport_);

  layout->addWidget(new QLabel("<b>Point pairs</b> (event point, then model point)", panel));
  pairs_ = new QTableWidget(0, 3, panel);
  pairs_->setHorizontalHeaderLabels({"event point (robot, m)", "model point (m)", "residual mm"});
  pairs_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  pairs_->verticalHeader()->setVisible(false);
  pairs_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  pairs_->setSelectionBehavior(QAbstractItemView::SelectRows);
  layout->addWidget(pairs_, 1);
  auto* pairButtons = new QHBoxLayout;
  pickPair_ = new QPushButton("Pick pair", panel);
  pickPair_->setCheckable(true);
  pickPair_->setToolTip("Click an event point (T, A+ or A-) in the view, then the model point it belongs on");
  auto* remove = new QPushButton("Remove", panel);
  auto* fit = new QPushButton("Fit from pairs", panel);
  pairButtons->addWidget(pickPair_);
  pairButtons->addWidget(remove);
  pairButtons->addWidget(fit);
  layout->addLayout(pairButtons);
  connect(pickPair_, &QPushButton::toggled, this, [this](bool on) {
    picking_ = on;
    pickedSource_.reset();
    statusBar()->showMessage(on ? "Pick pair: click an event point" : "", on ? 0 : 1);
  });
  connect(remove, &QPushButton::clicked, this, [this] {
    const int row = pairs_->currentRow();
    if (row >= 0) doc_->removePair(static_cast<std::size_t>(row));
  });
  connect(fit, &QPushButton::clicked, this, [this] {
    try {
      const PairFit f = doc_->fitFromPairs();
      statusBar()->showMessage(QString("Fitted from %1 pairs: RMSE %2 mm")
                                   .arg(doc_->pairs().size())
                                   .arg(f.rmse * 1000, 0, 'f', 2), 10000);
    } catch (const Error& e) {
      showError("Cannot fit from these pairs", QString::fromStdString(e.what()));
    }
  });

  // Numeric correction: a move in the model frame about the event cloud's centre.
  layout->addWidget(new QLabel("<b>Move the event cloud</b> (model frame)", panel));
  auto* grid = new QGridLayout;
  const char* labels[6] = {"x mm", "y mm", "z mm", "rx deg", "ry deg", "rz deg"};
  for (int i = 0; i < 6; ++i) {
    nudge_[i] = new QDoubleSpinBox(panel);
    nudge_[i]->setRange(i < 3 ? -500 : -180, i < 3 ? 500 : 180);
    nudge_[i]->setDecimals(i < 3 ? 1 : 2);
    nudge_[i]->setSingleStep(i < 3 ? 1 : 1);
    grid->addWidget(new QLabel(labels[i], panel), i / 3 * 2, i % 3);
    grid->addWidget(nudge_[i], i / 3 * 2 + 1, i % 3);
  }
  layout->addLayout(grid);
  auto* apply = new QPushButton("Apply move", panel);
  connect(apply, &QPushButton::clicked, this, &MainWindow::applyNudge);
  auto* gizmo = new QPushButton("Gizmo", panel);
  gizmo->setCheckable(true);
  gizmo->setToolTip("A box round the event cloud in the view: drag a face to move along its "
                    "axis, the centre to move freely, an edge to turn; each drag is one undo step");
  connect(gizmo, &QPushButton::toggled, this, [this](bool on) { view_->setGizmoEnabled(on); });
  auto* moveButtons = new QHBoxLayout;
  moveButtons->addWidget(apply);
  moveButtons->addWidget(gizmo);
  layout->addLayout(moveButtons);
  return panel;
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  file->addAction("&Open Session...", this, &MainWindow::chooseSession, QKeySequence::Open);
  file->addAction("Open &Project...", this, &MainWindow::chooseProject);
  file->addAction("Open &Demo", this, &MainWindow::openDemo);
  file->addAction("Open &Model...", this, &MainWindow::chooseModel);
  file->addAction("S&imulate Session...", this, &MainWindow::simulateDialog);
  recentMenu_ = file->addMenu("Open &Recent");
  rebuildRecentMenu();
  file->addSeparator();
  file->addAction("&Save Project", this, [this] {
    if (projectFile_.isEmpty()) saveProjectAs(); else saveProject(projectFile_);
  }, QKeySequence::Save);
  file->addAction("Save Project &As...", this, &MainWindow::saveProjectAs, QKeySequence::SaveAs);
  file->addSeparator();
  QMenu* exportMenu = file->addMenu("&Export");
  exportMenu->addAction("Annotated model cloud (PLY, PCD, CSV)...", this, &MainWindow::exportDensity);
  exportMenu->addAction("Registered event clouds (T, A+, A-)...", this, &MainWindow::exportClouds);
  exportMenu->addAction("Transform (JSON)...", this, &MainWindow::exportTransform);
  exportMenu->addAction("Events (CSV)...", this, &MainWindow::exportEvents);
  exportMenu->addAction("Snapshot (PNG)...", this, &MainWindow::exportSnapshot);
  exportMenu->addAction("Spectrogram of the trial (PNG)...", this, &MainWindow::exportSpectrogram);
  file->addSeparator();
  file->addAction("&Quit", this, &QWidget::close, QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu("&Edit");
  QAction* undo = doc_->undoStack()->createUndoAction(this, "&Undo");
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = doc_->undoStack()->createRedoAction(this, "&Redo");
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  QMenu* viewMenu = menuBar()->addMenu("&View");
  auto* toolbar = addToolBar("View");
  toolbar->setObjectName("ViewToolbar");
  for (const auto& name : viewNames()) {
    QAction* a = viewMenu->addAction(QString::fromStdString(name).replace(0, 1, QString::fromStdString(name).left(1).toUpper()),
                                     this, [this, name] { view_->setView(name); });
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
  toolbar->addAction("Snapshot", this, &MainWindow::exportSnapshot);
  viewMenu->addSeparator();
  for (QDockWidget* d : findChildren<QDockWidget*>()) viewMenu->addAction(d->toggleViewAction());
}

void MainWindow::chooseSession() {
  const QString folder = QFileDialog::getExistingDirectory(this, "Open recorded session");
  if (!folder.isEmpty()) openSession(folder);
}

void MainWindow::chooseModel() {
  if (!doc_->hasSession()) {
    showError("Open a model", "open a session first: the model is what its events register onto");
    return;
  }
  const QString file = QFileDialog::getOpenFileName(
      this, "Open the tool's model", QString(),
      "Meshes and clouds (*.stl *.obj *.ply *.off *.dae *.gltf *.glb *.3ds *.pcd);;All files (*)");
  if (!file.isEmpty()) openModel(file);
}

std::function<bool(double)> MainWindow::loadProgress() {
  loadCancel_ = std::make_shared<std::atomic<bool>>(false);
  stop_->setToolTip("Stop reading the file");
  stop_->setVisible(true);
  QPointer<MainWindow> self(this);
  auto cancel = loadCancel_;
  // Called on the reading thread: the bar is updated on the GUI thread, at most once a percent.
  auto last = std::make_shared<std::atomic<int>>(-1);
  return [self, cancel, last](double f) {
    const int percent = static_cast<int>(std::lround(100 * std::clamp(f, 0.0, 1.0)));
    if (last->exchange(percent) != percent)
      QMetaObject::invokeMethod(
          self, [self, percent] {
            if (!self || !self->loading_) return;
            self->progress_->setRange(0, 100);
            self->progress_->setFormat("model %p%");
            self->progress_->setValue(percent);
          },
          Qt::QueuedConnection);
    return !cancel->load();
  };
}

void MainWindow::stopLoading() {
  if (loading_ && loadCancel_) loadCancel_->store(true);
}

void MainWindow::openModel(const QString& file) {
  if (!doc_->hasSession() || loading_) return;
  loading_ = true;
  statusBar()->showMessage("Reading " + file + " ...");
  progress_->setVisible(true);
  progress_->setRange(0, 0);
  progress_->setFormat("model");
  ModelLoadOptions options;
  options.progress = loadProgress();
  // A million-face mesh takes seconds: it is read on a pool thread (the parser itself in a child
  // process, io/IsolatedRead.h), and the window stays live.
  using Result = std::pair<std::shared_ptr<LoadedModel>, QString>;
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, file] {
    const Result r = watcher->result();
    watcher->deleteLater();
    loading_ = false;
    stop_->setVisible(false);
    stop_->setToolTip("Stop the running registration");
    progress_->setRange(0, 100);
    progress_->setVisible(false);
    if (!r.first) {
      if (r.second == "cancelled") {
        statusBar()->showMessage("Stopped reading " + file + "; the model is unchanged", 10000);
        return;
      }
      emit loadFailed(r.second);
      showError("Cannot open the model", r.second);
      return;
    }
    if (!doc_->hasSession()) return;
    LoadedModel& model = *r.first;
    const PipelineParams params = doc_->params();
    // The session stays; the document restarts on the new model with the same parameters.
    doc_->setSession(sessionHolder_, std::move(model.cloud), std::move(model.mesh), doc_->folder(),
                     file, true);
    doc_->applyParams(params);
    sceneFitted_ = false;
    fillSummary();
    refreshScene(true);
    statusBar()->clearMessage();
    for (const auto& w : model.warnings) statusBar()->showMessage(QString::fromStdString(w), 10000);
    emit modelLoaded(file);
  });
  watcher->setFuture(QtConcurrent::run([file, options]() -> Result {
    try {
      return {std::make_shared<LoadedModel>(loadModel(file.toStdString(), options)), QString()};
    } catch (const std::exception& e) {
      return {nullptr, QString::fromStdString(e.what())};
    }
  }));
}

void MainWindow::simulateDialog() {
  bool ok = false;
  QStringList tools;
  for (const auto& n : builtinToolNames()) tools << QString::fromStdString(n);
  const QString tool = QInputDialog::getItem(this, "Simulate a session", "Tool:", tools, 0, false, &ok);
  if (!ok) return;
  const int trials = QInputDialog::getInt(this, "Simulate a session", "Trials:", 60, 1, 5000, 1, &ok);
  if (!ok) return;
  const int seed = QInputDialog::getInt(this, "Simulate a session", "Random seed:", 1, 0, 2147483647, 1, &ok);
  if (!ok) return;
  const QString folder = QFileDialog::getExistingDirectory(this, "Write the session into (an empty folder)");
  if (folder.isEmpty()) return;
  simulateSession(tool, trials, static_cast<std::uint64_t>(seed), folder + "/" + tool + "-seed" + QString::number(seed));
}

void MainWindow::simulateSession(const QString& tool, int trials, std::uint64_t seed, const QString& folder) {
  statusBar()->showMessage("Simulating " + tool + " ...");
  progress_->setVisible(true);
  progress_->setRange(0, 100);
  progress_->setFormat("simulate %p%");
  auto* watcher = new QFutureWatcher<QString>(this);
  QPointer<MainWindow> self(this);
  connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, folder] {
    const QString error = watcher->result();
    watcher->deleteLater();
    progress_->setVisible(false);
    if (!error.isEmpty()) {
      emit loadFailed(error);
      showError("Simulation failed", error);
      return;
    }
    openSession(folder);
  });
  watcher->setFuture(QtConcurrent::run([=]() -> QString {
    try {
      SimulatorParams p;
      p.trials = trials;
      p.seed = seed;
      writeSimulatedSession(builtinToolModel(tool.toStdString()), p, folder.toStdString(), [self](double f) {
        if (self) QMetaObject::invokeMethod(self, [self, f] { if (self) self->progress_->setValue(static_cast<int>(100 * f)); }, Qt::QueuedConnection);
      });
      return QString();
    } catch (const std::exception& e) {
      return QString::fromStdString(e.what());
    }
  }));
}

void MainWindow::chooseProject() {
  const QString file = QFileDialog::getOpenFileName(this, "Open project", QString(),
                                                    "Actuate projects (*.actuate.json);;JSON (*.json)");
  if (!file.isEmpty()) openProject(file);
}

void MainWindow::showError(const QString& title, const QString& message) {
  statusBar()->showMessage(title + ": " + message, 10000);
  if (interactive_) QMessageBox::critical(this, title, message);
}

void MainWindow::openSession(const QString& folder) {
  if (loading_) return;
  if (doc_->hasSession() && !pendingProject_ && !maybeSave()) return;
  loading_ = true;
  statusBar()->showMessage("Loading " + folder + " ...");
  progress_->setVisible(true);
  progress_->setRange(0, 0);
  progress_->setFormat("loading");
  const std::optional<fs::path> modelOverride =
      pendingProject_ && !pendingProject_->model.empty() ? std::optional<fs::path>(pendingProject_->model)
                                                          : std::nullopt;
  const SamplingOptions sampling = pendingProject_ ? pendingProject_->modelSampling : SamplingOptions{};
  const std::function<bool(double)> modelProgress = loadProgress();
  using Result = std::pair<std::shared_ptr<Loaded>, QString>;
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, folder] {
    const Result r = watcher->result();
    watcher->deleteLater();
    progress_->setRange(0, 100);
    progress_->setVisible(false);
    stop_->setVisible(false);
    stop_->setToolTip("Stop the running registration");
    loading_ = false;
    if (!r.first) {
      pendingProject_.reset();
      statusBar()->showMessage("Could not open " + folder);
      emit loadFailed(r.second);
      if (interactive_) QMessageBox::critical(this, "Cannot open session", r.second);
      return;
    }
    display(*r.first);
    addRecent("recent/sessions", folder);
    emit sessionLoaded(folder);
  });
  watcher->setFuture(QtConcurrent::run([folder, modelOverride, sampling, modelProgress]() -> Result {
    try {
      auto loaded = std::make_shared<Loaded>();
      loaded->folder = folder;
      loaded->session = std::make_shared<Session>(readSession(fs::path(folder.toStdString())));
      fs::path modelPath;
      if (modelOverride)
        modelPath = *modelOverride;
      else if (!loaded->session->files.model.empty())
        modelPath = fs::path(folder.toStdString()) / loaded->session->files.model;
      if (!modelPath.empty()) {
        try {
          ModelLoadOptions options;
          options.sampling = sampling;
          options.progress = modelProgress;
          LoadedModel model = loadModel(modelPath, options);
          loaded->modelCloud = std::move(model.cloud);
          loaded->mesh = std::move(model.mesh);
          loaded->modelFile = QString::fromStdString(modelPath.string());
          for (const auto& w : model.warnings) loaded->modelNote += QString::fromStdString(w) + " ";
        } catch (const Error& e) {
          // The session itself is fine; show it and say why the model is missing.
          loaded->modelNote = std::string(e.what()) == "cancelled"
                                  ? QString("Stopped reading the model: open one with File > Open model")
                                  : QString::fromStdString(e.what());
        }
      }
      return {loaded, QString()};
    } catch (const std::exception& e) {
      return {nullptr, QString::fromStdString(e.what())};
    }
  }));
}

void MainWindow::openDemo() {
  try {
    const QString cache = QStandardPaths::writableLocation(QStandardPaths::CacheLocation);
    statusBar()->showMessage("Simulating the demo drill session ...");
    QApplication::setOverrideCursor(Qt::WaitCursor);
    const fs::path dir = ensureDemoSession(fs::path(cache.toStdString()) / "demo-drill");
    QApplication::restoreOverrideCursor();
    openSession(QString::fromStdString(dir.string()));
  } catch (const std::exception& e) {
    QApplication::restoreOverrideCursor();
    emit loadFailed(QString::fromStdString(e.what()));
    showError("Cannot create the demo", QString::fromStdString(e.what()));
  }
}

void MainWindow::openProject(const QString& file) {
  if (doc_->hasSession() && !maybeSave()) return;
  try {
    pendingProject_ = std::make_unique<Project>(readProject(file.toStdString()));
  } catch (const Error& e) {
    emit loadFailed(QString::fromStdString(e.what()));
    showError("Cannot open project", QString::fromStdString(e.what()));
    return;
  }
  if (recovered_) {
    projectFile_.clear();  // "Save" asks where: the autosave is not the user's file
  } else {
    projectFile_ = file;
    addRecent("recent/projects", file);
  }
  openSession(QString::fromStdString(pendingProject_->session.string()));
}

bool MainWindow::saveProject(const QString& file) {
  if (!doc_->hasSession()) return false;
  try {
    writeProject(doc_->toProject(), file.toStdString());
  } catch (const Error& e) {
    showError("Cannot save the project", QString::fromStdString(e.what()));
    return false;
  }
  projectFile_ = file;
  doc_->markSaved();
  QFile::remove(autosavePath());
  recovered_ = false;
  addRecent("recent/projects", file);
  statusBar()->showMessage("Saved " + file, 5000);
  return true;
}

QString MainWindow::autosavePath() {
  return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/autosave.actuate.json";
}

void MainWindow::autosaveNow() {
  if (!doc_->hasSession() || !doc_->isModified()) return;
  try {
    QDir().mkpath(QFileInfo(autosavePath()).absolutePath());
    writeProject(doc_->toProject(), autosavePath().toStdString());  // atomic, as every save
  } catch (const Error& e) {
    statusBar()->showMessage("Autosave failed: " + QString::fromStdString(e.what()), 10000);
  }
}

bool MainWindow::hasAutosave() const { return QFileInfo::exists(autosavePath()); }

void MainWindow::offerRecovery() {
  if (!hasAutosave()) return;
  if (interactive_) {
    const auto answer = QMessageBox::question(
        this, "Recover unsaved work",
        "Actuate did not close cleanly last time. Open the unsaved project it kept (" +
            QFileInfo(autosavePath()).lastModified().toString() + ")?",
        QMessageBox::Open | QMessageBox::Discard, QMessageBox::Open);
    if (answer != QMessageBox::Open) {
      QFile::remove(autosavePath());
      return;
    }
  }
  recoverAutosave();
}

void MainWindow::recoverAutosave() {
  if (!hasAutosave()) return;
  recovered_ = true;
  openProject(autosavePath());
}

bool MainWindow::saveProjectAs() {
  QString file = QFileDialog::getSaveFileName(this, "Save project", projectFile_,
                                              "Actuate projects (*.actuate.json)");
  if (file.isEmpty()) return false;
  if (!file.endsWith(".json")) file += ".actuate.json";
  return saveProject(file);
}

bool MainWindow::maybeSave() {
  if (!doc_->isModified() || !interactive_) return true;
  const auto answer = QMessageBox::question(
      this, "Unsaved changes", "The project has unsaved changes. Save them first?",
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Cancel) return false;
  if (answer == QMessageBox::Save) return projectFile_.isEmpty() ? saveProjectAs() : saveProject(projectFile_);
  return true;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!maybeSave()) {
    event->ignore();
    return;
  }
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  doc_->cancel();
  QFile::remove(autosavePath());  // a clean close: nothing to recover
  event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  const auto urls = event->mimeData()->urls();
  if (urls.isEmpty()) return;
  const QString path = urls.first().toLocalFile();
  if (path.endsWith(".json"))
    openProject(path);
  else
    openSession(QFileInfo(path).isDir() ? path : QFileInfo(path).absolutePath());
}

void MainWindow::addRecent(const QString& key, const QString& path) {
  QSettings settings;
  QStringList list = settings.value(key).toStringList();
  list.removeAll(path);
  list.prepend(path);
  while (list.size() > 8) list.removeLast();
  settings.setValue(key, list);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recentMenu_->clear();
  QSettings settings;
  for (const QString& s : settings.value("recent/sessions").toStringList())
    recentMenu_->addAction("Session: " + s, this, [this, s] { openSession(s); });
  for (const QString& p : settings.value("recent/projects").toStringList())
    recentMenu_->addAction("Project: " + p, this, [this, p] { openProject(p); });
  recentMenu_->setEnabled(!recentMenu_->isEmpty());
}

void MainWindow::display(const Loaded& loaded) {
  std::unique_ptr<Project> project = std::move(pendingProject_);
  const bool seeded = project && !project->seed.empty();
  sessionHolder_ = loaded.session;
  doc_->setSession(loaded.session, loaded.modelCloud, loaded.mesh, loaded.folder, loaded.modelFile,
                   /*registerWhenDetected=*/!seeded);
  if (project) {
    doc_->applyParams(project->parameters);
    doc_->applyPairs(project->seed.pairs);
    if (!project->seed.pairs.empty()) {
      try {
        doc_->applyTransform(fitRigidFromPairs(project->seed.pairs).transform);
      } catch (const Error&) {  // readProject checked the pairs
      }
    } else if (project->seed.transform) {
      doc_->applyTransform(*project->seed.transform);
    }
    if (recovered_) {
      // Unsaved, as it was: one undoable step holds the recovered state.
      doc_->setParams(doc_->params(), "Recovered unsaved changes");
    } else {
      doc_->markSaved();
    }
  } else {
    projectFile_.clear();
  }
  params_->setParams(doc_->params());
  sceneFitted_ = false;
  timelineTrial_.reset();
  trialChosen_ = false;
  columnsSized_ = false;
  timeline_->clear();
  heatmap_->clear();
  fillSummary();
  fillTrials();
  refreshPairs();
  refreshRegistration();
  refreshScene(true);
  if (!loaded.modelNote.isEmpty()) statusBar()->showMessage(loaded.modelNote, 10000);
  setWindowTitle("Actuate - " + QString::fromStdString(fs::path(loaded.folder.toStdString()).filename().string()) + "[*]");
  statusBar()->showMessage(QString("Loaded %1 trials from %2; detecting events ...")
                               .arg(loaded.session->trials.size())
                               .arg(loaded.folder), 5000);
}

void MainWindow::fillSummary() {
  const Session* session = doc_->session();
  if (!session) return;
  // The session's own facts scan its data: once per session (and model), not per detection.
  if (summaryFor_ != session || summaryModelPoints_ != doc_->modelCloud().size()) {
    summaryFor_ = session;
    summaryModelPoints_ = doc_->modelCloud().size();
    summaryBase_ = sessionSummaryHtml();
  }
  QString html = summaryBase_;
  if (const DetectionResult* d = doc_->detection())
    html += QString("<br>detected: T %1, A+ %2, A- %3")
                .arg(d->clouds.tactile.size())
                .arg(d->clouds.positive.size())
                .arg(d->clouds.negative.size());
  summary_->setText(html);
}

QString MainWindow::sessionSummaryHtml() const {
  const Session* session = doc_->session();
  const SessionSummary s = summarize(*session);
  QString arrays;
  for (const auto& a : s.arrays)
    arrays += QString("%1 %2x%3 &nbsp; ").arg(QString::fromStdString(a.name)).arg(a.rows).arg(a.cols);
  QString html = QString("<b>%1</b> (%2)<br>%3 trials, %4 s<br>audio %5 Hz, channel %6 of %7<br>"
                         "tactile %8 Hz<br>arrays: %9<br>actuation array: %10")
                     .arg(QString::fromStdString(s.object), QString::fromStdString(s.behavior))
                     .arg(s.trials)
                     .arg(s.duration, 0, 'f', 1)
                     .arg(s.audioRate, 0, 'f', 0)
                     .arg(s.audioChannel)
                     .arg(s.audioChannels)
                     .arg(s.tactileRate, 0, 'f', 1)
                     .arg(arrays, QString::fromStdString(s.actuationArray));
  if (s.hasGroundTruth)
    html += QString("<br>ground truth: %1 of %2 trials actuated").arg(s.groundTruthActuated).arg(s.trials);
  if (!doc_->modelCloud().empty())
    html += QString("<br>model: %1 points").arg(doc_->modelCloud().size());
  if (!s.warnings.empty()) html += QString("<br><font color='#c60'>%1 warning(s)</font>").arg(s.warnings.size());
  return html;
}

void MainWindow::fillTrials() {
  const Session* session = doc_->session();
  const std::vector<int> selected = selectedTrials();
  if (!session) {
    trialModel_->setRowCount(0);
    return;
  }
  const DetectionResult* d = doc_->detection();
  // Which cloud each trial's actuation point went to, looked up once.
  std::map<int, QString> aPoints;
  if (d) {
    for (const auto& p : d->clouds.positive) aPoints[p.trial] = "A+";
    for (const auto& p : d->clouds.negative) aPoints[p.trial] = "A-";
  }
  // Filled off the view and swapped in: one reset of the proxy instead of one per row.
  auto* fresh = new QStandardItemModel(0, kColumns, this);
  fresh->setHorizontalHeaderLabels({"trial", "touched", "actuated", "event s", "A point",
                                    "touch s", "truth act.", "truth touched"});
  for (std::size_t i = 0; i < session->trials.size(); ++i) {
    QList<QStandardItem*> row;
    row << numberItem(session->trials[i].index, 0);
    QString touched, touchTimes, actuated, aPoint;
    double eventTime = std::nan("");
    if (d && i < d->trials.size()) {
      const TrialDetection& t = d->trials[i];
      for (const auto& touch : t.touches) {
        if (!touch.touched) continue;
        const QString name = QString::fromStdString(session->arrays[static_cast<std::size_t>(touch.array)].name);
        touched += (touched.isEmpty() ? "" : ",") + name;
        touchTimes += (touchTimes.isEmpty() ? "" : " ") + QString::number(touch.time, 'f', 2);
      }
      actuated = t.actuated ? "yes" : "no";
      if (t.actuated) eventTime = t.actuationTime;
    }
    if (const auto it = aPoints.find(session->trials[i].index); it != aPoints.end()) aPoint = it->second;
    row << textItem(touched) << textItem(actuated) << numberItem(eventTime, 3) << textItem(aPoint)
        << textItem(touchTimes);
    QString truthActuated, truthTouched;
    if (session->groundTruth && i < session->groundTruth->trials.size()) {
      const auto& g = session->groundTruth->trials[i];
      truthActuated = g.actuated ? "yes" : "no";
      for (const auto& n : g.touched) truthTouched += (truthTouched.isEmpty() ? "" : ",") + QString::fromStdString(n);
    }
    row << textItem(truthActuated) << textItem(truthTouched);
    fresh->appendRow(row);
  }
  QStandardItemModel* old = trialModel_;
  trialModel_ = fresh;
  trialProxy_->setSourceModel(fresh);
  old->deleteLater();
  refilling_ = true;
  for (int t : selected) selectTrial(t);
  refilling_ = false;
  if (!columnsSized_) {
    trials_->resizeColumnsToContents();
    columnsSized_ = true;
  }
  fillSummary();
}

std::vector<int> MainWindow::selectedTrials() const {
  std::vector<int> out;
  const Session* session = doc_->session();
  if (!session) return out;
  for (const QModelIndex& index : trials_->selectionModel()->selectedRows()) {
    const int row = trialProxy_->mapToSource(index).row();
    if (row >= 0 && row < static_cast<int>(session->trials.size())) out.push_back(session->trials[static_cast<std::size_t>(row)].index);
  }
  return out;
}

void MainWindow::selectTrial(int trial) {
  const Session* session = doc_->session();
  if (!session) return;
  for (std::size_t i = 0; i < session->trials.size(); ++i) {
    if (session->trials[i].index != trial) continue;
    const QModelIndex index = trialProxy_->mapFromSource(trialModel_->index(static_cast<int>(i), 0));
    if (!index.isValid()) return;  // filtered out
    trials_->selectionModel()->select(index, QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
    trials_->scrollTo(index);
    return;
  }
}

void MainWindow::refreshScene(bool fitCamera) {
  SceneContent c;
  if (doc_->hasSession()) {
    c.model = doc_->modelCloud();
    if (const DensityResult* density = doc_->density())
      if (density->F.size() == c.model.size()) c.F = density->F;
    const Eigen::Matrix4d& T = doc_->transform();
    if (const DetectionResult* d = doc_->detection()) {
      c.T = transformPoints(d->clouds.tactile, T);
      c.aPlus = transformPoints(d->clouds.positive, T);
      c.aMinus = transformPoints(d->clouds.negative, T);
      if (const DensityResult* density = doc_->density())
        if (density->peak.index >= 0 && static_cast<std::size_t>(density->peak.index) < c.model.size())
          c.peak = c.model.points[static_cast<std::size_t>(density->peak.index)];
    }
    if (doc_->session()->groundTruth) {
      c.functionalPoint = doc_->session()->groundTruth->functionalPoint;
    }
    c.surface = doc_->modelMesh();
    for (const PointPair& p : doc_->pairs())
      c.pairs.push_back({(T * p.source.homogeneous()).head<3>(), p.target});
  }
  const SceneContent& shown = view_->scene().content();
  if (fitCamera || !sceneFitted_) {
    view_->setContent(std::move(c));
    sceneFitted_ = doc_->hasSession();
  } else if (shown.model.points == c.model.points && shown.functionalPoint == c.functionalPoint &&
             shown.surface.has_value() == c.surface.has_value()) {
    // Same model: only the events (and the density, when it came with them) change.
    view_->scene().setEvents(std::move(c.T), std::move(c.aPlus), std::move(c.aMinus), std::move(c.pairs));
    if (c.F.size() == shown.model.size() || c.F.empty()) view_->scene().setDensity(std::move(c.F), c.peak);
  } else {
    view_->scene().setContent(std::move(c));
  }
  refreshSelection(false);
  if (view_->gizmoEnabled()) view_->placeGizmo();
  view_->render();  // once: a frame costs tens of ms under software OpenGL
}

void MainWindow::refreshSelection() { refreshSelection(true); }

void MainWindow::refreshSelection(bool render) {
  std::vector<Eigen::Vector3d> points;
  const DetectionResult* d = doc_->detection();
  const std::vector<int> trials = selectedTrials();
  if (d && !trials.empty()) {
    const Eigen::Matrix4d& T = doc_->transform();
    for (const auto* cloud : {&d->clouds.tactile, &d->clouds.positive, &d->clouds.negative})
      for (const CloudPoint& p : *cloud)
        if (std::find(trials.begin(), trials.end(), p.trial) != trials.end())
          points.push_back((T * p.position.homogeneous()).head<3>());
  }
  view_->scene().setSelection(points);
  if (render) view_->render();
}

void MainWindow::refreshRegistration() {
  const RegistrationResult* r = doc_->registration();
  if (!r) {
    registrationReport_->setText("Not registered yet.");
    return;
  }
  registrationReport_->setText(
      QString("fitness %1 m&sup2;, inlier RMSE %2 mm, inliers %3 %<br>%4 ICP iterations, "
              "converged: %5, %6 s<br><i>%7</i>")
          .arg(r->fitness, 0, 'g', 3)
          .arg(r->inlierRmse * 1000, 0, 'f', 2)
          .arg(r->inlierFraction * 100, 0, 'f', 1)
          .arg(r->icpIterations)
          .arg(r->converged ? "yes" : "no")
          .arg(r->seconds, 0, 'f', 2)
          .arg(QString::fromStdString(r->message).toHtmlEscaped()));
  statusBar()->showMessage(QString("Registered: inlier RMSE %1 mm").arg(r->inlierRmse * 1000, 0, 'f', 2), 8000);
}

void MainWindow::refreshPairs() {
  const auto& pairs = doc_->pairs();
  pairs_->setRowCount(static_cast<int>(pairs.size()));
  std::vector<double> residuals(pairs.size(), std::nan(""));
  const Eigen::Matrix4d& T = doc_->transform();
  for (std::size_t i = 0; i < pairs.size(); ++i)
    residuals[i] = ((T * pairs[i].source.homogeneous()).head<3>() - pairs[i].target).norm();
  auto fmt = [](const Eigen::Vector3d& v) {
    return QString("%1, %2, %3").arg(v.x(), 0, 'f', 4).arg(v.y(), 0, 'f', 4).arg(v.z(), 0, 'f', 4);
  };
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const int row = static_cast<int>(i);
    pairs_->setItem(row, 0, new QTableWidgetItem(fmt(pairs[i].source)));
    pairs_->setItem(row, 1, new QTableWidgetItem(fmt(pairs[i].target)));
    pairs_->setItem(row, 2, new QTableWidgetItem(QString::number(residuals[i] * 1000, 'f', 2)));
  }
}

void MainWindow::onViewClicked(double x, double y) {
  const DetectionResult* d = doc_->detection();
  if (!d) return;
  if (picking_ && pickedSource_) {
    const auto index = view_->scene().pickModel(x, y);
    if (!index) {
      statusBar()->showMessage("Pick pair: no model point there; click on the model");
      return;
    }
    doc_->addPair({*pickedSource_, doc_->modelCloud().points[*index]});
    pickedSource_.reset();
    refreshSelection();
    pickPair_->setChecked(false);
    statusBar()->showMessage(QString("Pair added (%1 pairs)").arg(doc_->pairs().size()), 5000);
    return;
  }
  const auto pick = view_->scene().pickEvent(x, y);
  if (!pick) return;
  const std::vector<CloudPoint>& cloud = pick->layer == SceneLayer::T       ? d->clouds.tactile
                                         : pick->layer == SceneLayer::APlus ? d->clouds.positive
                                                                            : d->clouds.negative;
  if (pick->index >= cloud.size()) return;
  const CloudPoint& p = cloud[pick->index];
  if (picking_) {
    pickedSource_ = p.position;
    // The picked event point stays highlighted until its model point is picked.
    view_->scene().setSelection({(doc_->transform() * p.position.homogeneous()).head<3>()});
    view_->render();
    statusBar()->showMessage(QString("Pick pair: event point of trial %1; now click the model point").arg(p.trial));
    return;
  }
  selectTrial(p.trial);
  statusBar()->showMessage(QString("%1 point of trial %2").arg(layerName(pick->layer)).arg(p.trial), 5000);
}

void MainWindow::applyNudge() {
  const DetectionResult* d = doc_->detection();
  if (!d) return;
  // About the centre of the event cloud as it sits on the model now.
  const PointCloud c = combinedEventCloud(d->clouds);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) centre += (doc_->transform() * p.homogeneous()).head<3>();
  if (!c.points.empty()) centre /= static_cast<double>(c.points.size());
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  Eigen::Affine3d move = Eigen::Translation3d(centre + Eigen::Vector3d(nudge_[0]->value(), nudge_[1]->value(), nudge_[2]->value()) / 1000.0) *
                         Eigen::AngleAxisd(nudge_[5]->value() * kDeg, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(nudge_[4]->value() * kDeg, Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(nudge_[3]->value() * kDeg, Eigen::Vector3d::UnitX()) *
                         Eigen::Translation3d(-centre);
  doc_->setTransform(move.matrix() * doc_->transform(), "Move event cloud");
  for (auto* n : nudge_) n->setValue(0);
}

namespace {
bool ready(MainWindow* w, Document* doc) {
  if (doc->detection() && doc->density()) return true;
  QMessageBox::information(w, "Nothing to export", "Open a session and wait for its density first.");
  return false;
}
}  // namespace

void MainWindow::exportDensity() {
  if (!ready(this, doc_)) return;
  const QString file = QFileDialog::getSaveFileName(this, "Export annotated model cloud", "density.ply",
                                                    "PLY (*.ply);;PCD (*.pcd);;CSV (*.csv)");
  if (file.isEmpty()) return;
  try {
    const ColorMap colors = ColorMap::byName(view_->scene().style().colorMap);
    const DensityResult& density = *doc_->density();
    if (file.endsWith(".csv", Qt::CaseInsensitive)) {
      std::string csv = "x,y,z,F,n_plus,n_minus\n";
      const auto& pts = doc_->modelCloud().points;
      char line[200];
      for (std::size_t i = 0; i < pts.size(); ++i) {
        // An undefined F stays empty, as in events.csv.
        const std::string f = std::isnan(density.F[i]) ? "" : std::to_string(density.F[i]);
        std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%s,%u,%u\n", pts[i].x(), pts[i].y(), pts[i].z(),
                      f.c_str(), density.nPlus[i], density.nMinus[i]);
        csv += line;
      }
      writeTextFile(csv, file.toStdString());
    } else {
      writeDensityCloud(doc_->modelCloud(), density, colors, file.toStdString());
    }
    statusBar()->showMessage("Exported " + file, 5000);
  } catch (const Error& e) {
    showError("Export failed", QString::fromStdString(e.what()));
  }
}

void MainWindow::exportClouds() {
  if (!ready(this, doc_)) return;
  const QString folder = QFileDialog::getExistingDirectory(this, "Export T, A+ and A- (model frame) into");
  if (folder.isEmpty()) return;
  try {
    const fs::path dir = folder.toStdString();
    const DetectionResult& d = *doc_->detection();
    writeTransformedEventCloud(d.clouds.tactile, doc_->transform(), *doc_->session(), dir / "T.ply");
    writeTransformedEventCloud(d.clouds.positive, doc_->transform(), *doc_->session(), dir / "A_plus.ply");
    writeTransformedEventCloud(d.clouds.negative, doc_->transform(), *doc_->session(), dir / "A_minus.ply");
    statusBar()->showMessage("Exported T.ply, A_plus.ply, A_minus.ply to " + folder, 5000);
  } catch (const Error& e) {
    showError("Export failed", QString::fromStdString(e.what()));
  }
}

void MainWindow::exportTransform() {
  if (!doc_->hasSession()) return;
  const QString file = QFileDialog::getSaveFileName(this, "Export transform", "transform.json", "JSON (*.json)");
  if (file.isEmpty()) return;
  try {
    TransformRecord record;
    if (const RegistrationResult* r = doc_->registration()) record.result = *r;
    record.result.transform = doc_->transform();  // what is shown, manual corrections included
    record.params = doc_->params().registration;
    record.initialFrom = doc_->registration() ? "sac-ia" : "identity";
    record.inputs = {{"session", doc_->folder().toStdString()}, {"model", doc_->modelFile().toStdString()}};
    writeTransformFile(record, file.toStdString());
    statusBar()->showMessage("Exported " + file, 5000);
  } catch (const Error& e) {
    showError("Export failed", QString::fromStdString(e.what()));
  }
}

void MainWindow::exportEvents() {
  if (!doc_->detection()) return;
  const QString file = QFileDialog::getSaveFileName(this, "Export events", "events.csv", "CSV (*.csv)");
  if (file.isEmpty()) return;
  try {
    writeEventsCsv(*doc_->session(), *doc_->detection(), file.toStdString());
    statusBar()->showMessage("Exported " + file, 5000);
  } catch (const Error& e) {
    showError("Export failed", QString::fromStdString(e.what()));
  }
}

void MainWindow::exportSnapshot() {
  const QString file = QFileDialog::getSaveFileName(this, "Save snapshot", "snapshot.png", "PNG (*.png)");
  if (file.isEmpty()) return;
  bool ok = false;
  const QString size = QInputDialog::getText(this, "Snapshot size", "Width x height, pixels:",
                                             QLineEdit::Normal, "1600x1200", &ok);
  if (!ok) return;
  const QStringList wh = size.toLower().split('x');
  const int w = wh.size() == 2 ? wh[0].toInt() : 0, h = wh.size() == 2 ? wh[1].toInt() : 0;
  if (w < 1 || h < 1 || w > 16384 || h > 16384) {
    showError("Snapshot", "expected WIDTHxHEIGHT, such as 1600x1200");
    return;
  }
  try {
    view_->saveSnapshot(file, w, h);
    statusBar()->showMessage("Saved " + file, 5000);
  } catch (const Error& e) {
    showError("Snapshot failed", QString::fromStdString(e.what()));
  }
}

}  // namespace actuate
