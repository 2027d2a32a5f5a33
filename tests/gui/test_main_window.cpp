// The workbench window driven as a user would: open a session, move a detection parameter,
// select trials, pick points, fit from pairs, undo; a bad session leaves the open one alone.
#include <gtest/gtest.h>

#include <QApplication>
#include <QDoubleSpinBox>
#include <QFile>
#include <QProgressBar>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QSortFilterProxyModel>
#include <QStandardPaths>
#include <QTableView>
#include <QUndoStack>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkRenderer.h>
#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "app/DemoSession.h"
#include "tests/GridStl.h"
#include "app/gui/Document.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Application.h"
#include "tests/gui/GuiTestSupport.h"
#include "io/ProjectFile.h"
#include "model/Error.h"
#include "model/Registration.h"
#include "widgets/ModelView.h"
#include "widgets/ParametersPanel.h"
#include "widgets/Scene.h"

namespace actuate {
namespace {

namespace fs = std::filesystem;

class MainWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    window = std::make_unique<MainWindow>();
    window->setInteractive(false);
    window->resize(1200, 800);
    window->show();
    openAndWait(*window, sessionFolder());
  }
  std::unique_ptr<MainWindow> window;
};

TEST_F(MainWindowTest, LoadingFillsTheTrialTableFromTheDetection) {
  const DetectionResult* d = window->document()->detection();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(window->trialTable()->model()->rowCount(), 24);
  int actuated = 0;
  for (const auto& t : d->trials) actuated += t.actuated ? 1 : 0;
  EXPECT_EQ(tableCount(*window, 2, "yes"), actuated);
  EXPECT_EQ(tableCount(*window, 2, "no"), 24 - actuated);
  EXPECT_EQ(tableCount(*window, 4, "A+"), static_cast<int>(d->clouds.positive.size()));
  // Registered automatically on load, onto the simulator's true pose of the drill: the shown
  // transform is compared with ground_truth.json's model_from_robot as actuate-cli evaluate
  // compares them (rotationErrorDeg, translationError). On this session (24 trials, seed 4: 72
  // touch points) the registration's optimum itself lies 3.3 to 4.9 deg and 2.7 to 3.1 mm from
  // the truth (measured with actuate-cli process over SAC-IA seeds 1-6 and model seeds 1-3;
  // the default gives 4.79 deg, 2.99 mm). The bounds, 6 deg and 5 mm, leave about 1 deg and 2 mm
  // for sampling and convergence changes; a wrong pose is far beyond them (SAC-IA's best
  // hypothesis alone: 67 deg; ICP from the identity: 139 deg, 423 mm).
  ASSERT_NE(window->document()->registration(), nullptr);
  ASSERT_TRUE(window->document()->session()->groundTruth.has_value());
  const Eigen::Matrix4d truth = window->document()->session()->groundTruth->modelFromRobot;
  const double rotation = rotationErrorDeg(window->document()->transform(), truth);
  const double translation = translationError(window->document()->transform(), truth);
  std::printf("[ figures  ] workbench registration against ground truth: %.3f deg, %.2f mm\n",
              rotation, translation * 1e3);
  EXPECT_LT(rotation, 6.0);
  EXPECT_LT(translation, 0.005);  // m
  EXPECT_EQ(window->view()->shownPoints(), window->document()->modelCloud().size());
}

TEST_F(MainWindowTest, MovingTheAudioSigmaRedetectsAndUndoRestores) {
  const std::size_t before = window->document()->detection()->clouds.positive.size();
  ASSERT_GT(before, 0u);
  auto* sigma = qobject_cast<QDoubleSpinBox*>(window->parameters()->editor("Audio sigma"));
  ASSERT_NE(sigma, nullptr);
  const Eigen::Matrix4d transform = window->document()->transform();
  sigma->setValue(9.9);  // far above what the tool's sound reaches in most trials
  ASSERT_TRUE(waitFor([&] {
    return !window->document()->busy() && window->document()->params().detection.audio.sigma == 9.9;
  }));
  const std::size_t after = window->document()->detection()->clouds.positive.size();
  EXPECT_LT(after, before);
  EXPECT_EQ(tableCount(*window, 2, "yes"), static_cast<int>(after));
  // A threshold change keeps the registration's transform (it waits for a request).
  EXPECT_TRUE(window->document()->transform().isApprox(transform));
  window->document()->undoStack()->undo();
  ASSERT_TRUE(waitFor([&] { return !window->document()->busy(); }));
  EXPECT_DOUBLE_EQ(window->document()->params().detection.audio.sigma, 2.5);
  EXPECT_DOUBLE_EQ(sigma->value(), 2.5);
  EXPECT_EQ(window->document()->detection()->clouds.positive.size(), before);
}

TEST_F(MainWindowTest, SelectingATrialSelectsItsPointsAndClickingAPointSelectsItsTrial) {
  const DetectionResult* d = window->document()->detection();
  const int trial = d->clouds.tactile.at(5).trial;
  std::size_t expected = 0;
  for (const auto* cloud : {&d->clouds.tactile, &d->clouds.positive, &d->clouds.negative})
    for (const auto& p : *cloud) expected += p.trial == trial ? 1 : 0;
  window->selectTrial(trial);
  EXPECT_EQ(window->selectedTrials(), std::vector<int>{trial});
  EXPECT_EQ(window->view()->scene().selectionSize(), expected);

  // Click (in display coordinates) on a T point of another trial: its trial gets selected.
  const CloudPoint* target = nullptr;
  for (const auto& p : d->clouds.tactile)
    if (p.trial != trial) target = &p;
  ASSERT_NE(target, nullptr);
  window->view()->render();
  const Eigen::Vector3d at = (window->document()->transform() * target->position.homogeneous()).head<3>();
  vtkRenderer* ren = window->view()->scene().renderer();
  ren->SetWorldPoint(at.x(), at.y(), at.z(), 1.0);
  ren->WorldToDisplay();
  double xy[3];
  ren->GetDisplayPoint(xy);
  const auto pick = window->view()->scene().pickEvent(xy[0], xy[1]);
  ASSERT_TRUE(pick.has_value());
  emit window->view()->clicked(xy[0], xy[1]);
  // The picked point may be another one on the same pixel; its trial is what gets selected.
  const auto& cloud = pick->layer == SceneLayer::T ? d->clouds.tactile
                      : pick->layer == SceneLayer::APlus ? d->clouds.positive : d->clouds.negative;
  EXPECT_EQ(window->selectedTrials(), std::vector<int>{cloud[pick->index].trial});
}

TEST_F(MainWindowTest, FitFromThreePairsGivesTheTransformAndUndoRestoresThePrevious) {
  Document* doc = window->document();
  const Eigen::Matrix4d registered = doc->transform();
  Eigen::Affine3d g = Eigen::Translation3d(0.1, -0.2, 0.05) *
                      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const Eigen::Vector3d s[3] = {{0.5, 0.1, 0.2}, {0.6, 0.1, 0.25}, {0.55, 0.2, 0.3}};
  for (const auto& p : s) doc->addPair({p, g * p});
  ASSERT_EQ(doc->pairs().size(), 3u);
  const PairFit fit = doc->fitFromPairs();
  EXPECT_LT(fit.rmse, 1e-9);
  EXPECT_TRUE(doc->transform().isApprox(g.matrix(), 1e-9)) << doc->transform();
  EXPECT_TRUE(doc->isModified());
  doc->undoStack()->undo();  // the fit
  EXPECT_TRUE(doc->transform().isApprox(registered, 1e-12));
  doc->undoStack()->undo();  // the third pair
  EXPECT_EQ(doc->pairs().size(), 2u);
  doc->undoStack()->redo();
  EXPECT_EQ(doc->pairs().size(), 3u);
}

TEST_F(MainWindowTest, DegeneratePairsAreRefusedAndChangeNothing) {
  Document* doc = window->document();
  const Eigen::Matrix4d before = doc->transform();
  for (double t : {0.0, 0.1, 0.2}) doc->addPair({Eigen::Vector3d(t, 0, 0), Eigen::Vector3d(0, t, 0)});
  try {
    doc->fitFromPairs();
    FAIL() << "collinear pairs were fitted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lie on one line"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(doc->transform().isApprox(before));
}

TEST_F(MainWindowTest, ABadSessionShowsAnErrorAndLeavesTheOpenOneIntact) {
  const fs::path bad = workDir() / "bad";
  fs::remove_all(bad);
  fs::copy(sessionFolder(), bad, fs::copy_options::recursive);
  std::ofstream(bad / "session.json") << "{ \"format\": ";
  QSignalSpy failed(window.get(), &MainWindow::loadFailed);
  const QString folderBefore = window->document()->folder();
  const std::size_t pointsBefore = window->document()->detection()->clouds.tactile.size();
  window->openSession(QString::fromStdString(bad.string()));
  ASSERT_TRUE(waitFor([&] { return failed.count() > 0; }));
  const QString message = failed.at(0).at(0).toString();
  EXPECT_TRUE(message.contains("session.json")) << message.toStdString();
  EXPECT_EQ(window->document()->folder(), folderBefore);
  EXPECT_EQ(window->document()->detection()->clouds.tactile.size(), pointsBefore);
  EXPECT_EQ(window->trialTable()->model()->rowCount(), 24);
}

TEST_F(MainWindowTest, AProjectSavesAndReopensParametersAndTransform) {
  Document* doc = window->document();
  PipelineParams p = doc->params();
  p.density.radius = 0.045;
  doc->setParams(p, "Radius d m");
  ASSERT_TRUE(waitFor([&] { return !doc->busy(); }));
  const Eigen::Matrix4d transform = doc->transform();
  const fs::path file = workDir() / "p.actuate.json";
  ASSERT_TRUE(window->saveProject(QString::fromStdString(file.string())));
  EXPECT_FALSE(doc->isModified());

  MainWindow other;
  other.setInteractive(false);
  QSignalSpy loaded(&other, &MainWindow::sessionLoaded);
  other.openProject(QString::fromStdString(file.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(waitFor([&] { return !other.document()->busy() && other.document()->density(); }));
  EXPECT_DOUBLE_EQ(other.document()->params().density.radius, 0.045);
  // The saved transform is the seed: no automatic registration replaces it.
  // As saved: the file holds the rotation made exactly orthonormal (ICP's is so within 1e-6).
  EXPECT_LT(rotationErrorDeg(other.document()->transform(), transform), 1e-4);
  EXPECT_LT(translationError(other.document()->transform(), transform), 1e-6);  // 1 um
  EXPECT_FALSE(other.document()->isModified());
}

TEST_F(MainWindowTest, ChangingDRecomputesOnlyTheDensity) {
  Document* doc = window->document();
  const Document::Counters before = doc->counters();
  auto* d = qobject_cast<QDoubleSpinBox*>(window->parameters()->editor("Radius d m"));
  ASSERT_NE(d, nullptr);
  const std::size_t evidenceBefore = doc->density()->withEvidence;
  d->setValue(0.02);
  ASSERT_TRUE(waitFor([&] { return !doc->busy() && doc->counters().densities > before.densities; }));
  const Document::Counters after = doc->counters();
  EXPECT_EQ(after.detections, before.detections);
  EXPECT_EQ(after.registrations, before.registrations);
  EXPECT_EQ(after.densities, before.densities + 1);
  // A smaller ball reaches fewer model points.
  EXPECT_LT(doc->density()->withEvidence, evidenceBefore);
}

TEST_F(MainWindowTest, StopCancelsARegistrationAndKeepsTheTransform) {
  Document* doc = window->document();
  const Eigen::Matrix4d before = doc->transform();
  PipelineParams p = doc->params();
  p.registration.sacIterations = 200000;  // long enough to be stopped
  doc->setParams(p, "SAC iterations");
  QSignalSpy failed(doc, &Document::failed);
  QSignalSpy progress(doc, &Document::progress);
  doc->requestRegistration(false);
  ASSERT_TRUE(waitFor([&] { return progress.count() > 0 || failed.count() > 0; }));
  doc->cancel();
  ASSERT_TRUE(waitFor([&] { return !doc->busy(); }));
  ASSERT_GE(failed.count(), 1);
  EXPECT_EQ(failed.last().at(0).toString(), "register");
  EXPECT_EQ(failed.last().at(1).toString(), "cancelled");
  EXPECT_TRUE(doc->transform().isApprox(before));
}

TEST_F(MainWindowTest, AnAutosaveIsOfferedBackAfterACrash) {
  QFile::remove(MainWindow::autosavePath());
  Document* doc = window->document();
  window->autosaveNow();
  EXPECT_FALSE(window->hasAutosave()) << "nothing unsaved, nothing to keep";
  PipelineParams p = doc->params();
  p.density.radius = 0.04;
  doc->setParams(p, "Radius d m");
  ASSERT_TRUE(waitFor([&] { return !doc->busy(); }));
  window->autosaveNow();
  ASSERT_TRUE(window->hasAutosave());
  EXPECT_DOUBLE_EQ(readProject(MainWindow::autosavePath().toStdString()).parameters.density.radius, 0.04);
  window.reset();  // a crash: the window goes without being closed

  MainWindow next;
  next.setInteractive(false);
  ASSERT_TRUE(next.hasAutosave());
  QSignalSpy loaded(&next, &MainWindow::sessionLoaded);
  next.offerRecovery();
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0 && !next.document()->busy(); }));
  EXPECT_DOUBLE_EQ(next.document()->params().density.radius, 0.04);
  EXPECT_TRUE(next.document()->isModified()) << "recovered changes are still unsaved";
  ASSERT_TRUE(next.saveProject(QString::fromStdString((workDir() / "rescued.actuate.json").string())));
  EXPECT_FALSE(next.hasAutosave()) << "a save removes the autosave";
}

TEST_F(MainWindowTest, AGizmoDragMovesTheEventsAndIsOneUndoStep) {
  Document* doc = window->document();
  const Eigen::Matrix4d before = doc->transform();
  window->view()->setGizmoEnabled(true);
  EXPECT_TRUE(window->view()->gizmoEnabled());
  Eigen::Affine3d motion = Eigen::Translation3d(0.01, 0, 0) * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ());
  emit window->view()->gizmoMoved(motion.matrix());
  EXPECT_TRUE(doc->transform().isApprox(motion.matrix() * before, 1e-12));
  // The moved events are what the scene shows.
  const Eigen::Vector3d p0 = doc->detection()->clouds.tactile.front().position;
  EXPECT_TRUE(window->view()->scene().content().T.front().isApprox((doc->transform() * p0.homogeneous()).head<3>(), 1e-12));
  doc->undoStack()->undo();
  EXPECT_TRUE(doc->transform().isApprox(before, 1e-12));
  window->view()->setGizmoEnabled(false);
  EXPECT_FALSE(window->view()->gizmoEnabled());
}

TEST_F(MainWindowTest, AnotherModelReplacesTheModelAndKeepsTheSession) {
  // The session's own mesh, sampled more densely.
  const fs::path mesh = sessionFolder() / "drill.ply";
  ASSERT_TRUE(fs::exists(mesh));
  const std::size_t trials = window->document()->session()->trials.size();
  QSignalSpy loaded(window.get(), &MainWindow::modelLoaded);
  window->openModel(QString::fromStdString(mesh.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() == 1; }));
  ASSERT_TRUE(waitFor([&] { return !window->document()->busy() && window->document()->density(); }));
  EXPECT_EQ(window->document()->session()->trials.size(), trials);
  EXPECT_EQ(window->document()->modelFile().toStdString(), mesh.string());
  EXPECT_EQ(window->document()->density()->F.size(), window->document()->modelCloud().size());
  // A file that is not a model: a message, and the model stays.
  const std::size_t points = window->document()->modelCloud().size();
  QSignalSpy failed(window.get(), &MainWindow::loadFailed);
  window->openModel(QString::fromStdString((sessionFolder() / "session.json").string()));
  ASSERT_TRUE(waitFor([&] { return !window->isLoading(); }));
  EXPECT_EQ(failed.count(), 1);
  EXPECT_EQ(window->document()->modelCloud().size(), points);
}

TEST_F(MainWindowTest, AMillionFaceModelLoadsInTheBackgroundAndStopCancelsIt) {
  const fs::path big = workDir() / "grid-1M.stl";
  if (!fs::exists(big)) test::writeGridStl(big, 708);  // 1,002,528 faces, 50 MB
  const std::size_t points = window->document()->modelCloud().size();
  QSignalSpy loaded(window.get(), &MainWindow::modelLoaded);
  QSignalSpy failed(window.get(), &MainWindow::loadFailed);
  window->openModel(QString::fromStdString(big.string()));
  // openModel returned at once: the file is read off the GUI thread.
  EXPECT_TRUE(window->isLoading());
  // The event loop runs while it reads: progress reaches the bar.
  QProgressBar* bar = window->findChild<QProgressBar*>();
  ASSERT_NE(bar, nullptr);
  EXPECT_TRUE(waitFor([&] { return bar->isVisible(); }));
  window->stopLoading();
  ASSERT_TRUE(waitFor([&] { return !window->isLoading(); }));
  EXPECT_EQ(loaded.count(), 0);
  EXPECT_EQ(failed.count(), 0);  // a stop is not a failure
  EXPECT_EQ(window->document()->modelCloud().size(), points);
  // Not stopped, it loads.
  window->openModel(QString::fromStdString(big.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() == 1; }));
  EXPECT_EQ(window->document()->modelMesh()->triangles.size(), 1002528u);
}

TEST_F(MainWindowTest, SimulatingASessionOpensIt) {
  QSignalSpy loaded(window.get(), &MainWindow::sessionLoaded);
  const fs::path folder = workDir() / "simulated-stapler";
  window->simulateSession("stapler", 6, 3, QString::fromStdString(folder.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(waitFor([&] { return !window->document()->busy() && window->document()->detection(); }));
  EXPECT_EQ(window->document()->session()->trials.size(), 6u);
  EXPECT_EQ(window->document()->session()->object, "stapler");
  EXPECT_TRUE(fs::exists(folder / "ground_truth.json"));
}

}  // namespace
}  // namespace actuate

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QStandardPaths::setTestModeEnabled(true);  // settings and caches of their own
  actuate::Application app(argc, argv);  // the workbench's own: it catches what escapes a slot
  QApplication::setOrganizationName("ActuateTests");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
