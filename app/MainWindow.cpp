#include "app/MainWindow.h"

#include <QApplication>
#include <QDockWidget>
#include <QFileDialog>
#include <QFutureWatcher>
#include <QHeaderView>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <filesystem>

#include "app/DemoSession.h"
#include "io/ModelIO.h"
#include "io/SessionReader.h"
#include "model/Error.h"
#include "model/SessionSummary.h"
#include "widgets/ModelView.h"

namespace actuate {

namespace fs = std::filesystem;

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Actuate");
  view_ = new ModelView(this);
  setCentralWidget(view_);

  auto* panel = new QWidget(this);
  auto* layout = new QVBoxLayout(panel);
  summary_ = new QLabel("No session open.\nFile > Open Session, or File > Open Demo.", panel);
  summary_->setTextFormat(Qt::RichText);
  summary_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  trials_ = new QTableWidget(0, 7, panel);
  trials_->setHorizontalHeaderLabels(
      {"trial", "localize", "actuate", "length s", "actuated*", "touched*", ""});
  trials_->setColumnHidden(6, true);
  trials_->verticalHeader()->setVisible(false);
  trials_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  trials_->setSelectionBehavior(QAbstractItemView::SelectRows);
  trials_->setSortingEnabled(true);
  trials_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  layout->addWidget(summary_);
  layout->addWidget(trials_, 1);
  auto* dock = new QDockWidget("Session", this);
  dock->setObjectName("SessionDock");
  dock->setWidget(panel);
  panel->setMinimumWidth(430);
  addDockWidget(Qt::LeftDockWidgetArea, dock);

  QMenu* file = menuBar()->addMenu("&File");
  file->addAction("&Open Session...", this, &MainWindow::chooseSession, QKeySequence::Open);
  file->addAction("Open &Demo", this, &MainWindow::openDemo);
  file->addSeparator();
  file->addAction("&Quit", qApp, &QApplication::closeAllWindows, QKeySequence::Quit);
  QMenu* viewMenu = menuBar()->addMenu("&View");
  viewMenu->addAction(dock->toggleViewAction());
  statusBar()->showMessage("Ready");
  resize(1280, 800);
}

MainWindow::~MainWindow() = default;

void MainWindow::chooseSession() {
  const QString folder = QFileDialog::getExistingDirectory(this, "Open recorded session");
  if (!folder.isEmpty()) openSession(folder);
}

void MainWindow::openSession(const QString& folder) {
  if (loading_) return;
  loading_ = true;
  statusBar()->showMessage("Loading " + folder + " ...");
  auto* progress = new QProgressBar(this);
  progress->setRange(0, 0);  // busy: the reader reports no fractions yet
  progress->setMaximumWidth(200);
  statusBar()->addPermanentWidget(progress);

  using Result = std::pair<std::shared_ptr<Loaded>, QString>;
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, progress, folder] {
    const Result r = watcher->result();
    watcher->deleteLater();
    statusBar()->removeWidget(progress);
    progress->deleteLater();
    loading_ = false;
    if (!r.first) {
      statusBar()->showMessage("Could not open " + folder);
      emit loadFailed(r.second);
      if (interactive_) QMessageBox::critical(this, "Cannot open session", r.second);
      return;
    }
    display(*r.first);
    emit sessionLoaded(folder);
  });
  watcher->setFuture(QtConcurrent::run([folder]() -> Result {
    try {
      auto loaded = std::make_shared<Loaded>();
      loaded->folder = folder;
      loaded->session = readSession(fs::path(folder.toStdString()));
      if (!loaded->session.files.model.empty()) {
        const fs::path modelPath = fs::path(folder.toStdString()) / loaded->session.files.model;
        try {
          LoadedModel model = loadModel(modelPath);
          loaded->modelCloud = std::move(model.cloud);
          for (const auto& w : model.warnings) loaded->modelNote += QString::fromStdString(w) + " ";
        } catch (const Error& e) {
          // The session itself is fine; show it and say why the model is missing.
          loaded->modelNote = QString::fromStdString(e.what());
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
    if (interactive_)
      QMessageBox::critical(this, "Cannot create the demo", QString::fromStdString(e.what()));
  }
}

void MainWindow::display(const Loaded& loaded) {
  current_ = std::make_unique<Loaded>(loaded);
  fillSummary(*current_);
  fillTrials(current_->session);
  if (!current_->modelCloud.empty())
    view_->setModelCloud(current_->modelCloud);
  else
    view_->clear();
  setWindowTitle("Actuate - " + QString::fromStdString(fs::path(loaded.folder.toStdString())
                                                           .filename()
                                                           .string()));
  statusBar()->showMessage(QString("Loaded %1 trials from %2")
                               .arg(current_->session.trials.size())
                               .arg(loaded.folder));
}

void MainWindow::fillSummary(const Loaded& loaded) {
  const SessionSummary s = summarize(loaded.session);
  QString arrays;
  for (const auto& a : s.arrays)
    arrays += QString("%1 %2x%3 &nbsp; ").arg(QString::fromStdString(a.name)).arg(a.rows).arg(a.cols);
  QString html = QString(
                     "<b>%1</b> (%2)<br>%3 trials, %4 s<br>audio %5 Hz, channel %6 of %7<br>"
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
  if (!loaded.modelCloud.empty())
    html += QString("<br>model: %1 points").arg(loaded.modelCloud.size());
  if (!loaded.modelNote.isEmpty()) html += "<br><i>" + loaded.modelNote.toHtmlEscaped() + "</i>";
  if (!s.warnings.empty()) html += QString("<br><font color='#c60'>%1 warning(s)</font>").arg(s.warnings.size());
  html += "<br><small>* from ground_truth.json</small>";
  summary_->setText(html);
}

void MainWindow::fillTrials(const Session& session) {
  trials_->setSortingEnabled(false);
  trials_->setRowCount(static_cast<int>(session.trials.size()));
  auto number = [](double v, int decimals) {
    auto* item = new QTableWidgetItem;
    item->setData(Qt::DisplayRole, QString::number(v, 'f', decimals).toDouble());
    return item;
  };
  for (std::size_t i = 0; i < session.trials.size(); ++i) {
    const Trial& t = session.trials[i];
    const int row = static_cast<int>(i);
    trials_->setItem(row, 0, number(t.index, 0));
    trials_->setItem(row, 1, number(t.localizeStart, 2));
    trials_->setItem(row, 2, number(t.actuateStart, 2));
    trials_->setItem(row, 3, number(t.actuateEnd - t.localizeStart, 2));
    QString actuated, touched;
    if (session.groundTruth && i < session.groundTruth->trials.size()) {
      const auto& g = session.groundTruth->trials[i];
      actuated = g.actuated ? "yes" : "no";
      for (const auto& n : g.touched) touched += (touched.isEmpty() ? "" : ",") + QString::fromStdString(n);
    }
    trials_->setItem(row, 4, new QTableWidgetItem(actuated));
    trials_->setItem(row, 5, new QTableWidgetItem(touched));
  }
  trials_->setSortingEnabled(true);
  trials_->sortByColumn(0, Qt::AscendingOrder);
}

}  // namespace actuate
