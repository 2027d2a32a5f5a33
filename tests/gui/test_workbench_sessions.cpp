// The workbench on what other programs write and on what a new user does: a session without a
// model, a model that cannot be read, projects that must reproduce their transform (here and in
// actuate-cli), another model without lost work, results that went out of date, Stop, a small
// window, what the status bar says. Each case failed on the window as it was before app/gui/.
#include <gtest/gtest.h>

#include <QApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFile>
#include <QHeaderView>
#include <QLabel>
#include <QProcess>
#include <QPushButton>
#include <QScrollBar>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTableView>
#include <QSettings>
#include <QTest>
#include <QToolBar>
#include <QUndoStack>
#include <Eigen/Geometry>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "app/gui/Application.h"
#include "app/gui/FileActions.h"
#include "app/gui/RegistrationPanel.h"
#include "app/gui/TrialPanel.h"
#include "io/ProjectFile.h"
#include "io/TransformFile.h"
#include "model/Registration.h"
#include "tests/gui/GuiTestSupport.h"
#include "widgets/ModelView.h"
#include "widgets/ParametersPanel.h"
#include "widgets/Scene.h"
#include "widgets/TimelineView.h"

namespace actuate {
namespace {

// A session as tests/data/write_session.py writes it: another program's recorder, following the
// format page alone, with no model (the format makes it optional).
const fs::path& foreignSession() {
  static const fs::path folder = [] {
    const fs::path f = workDir() / "foreign";
    QProcess p;
    p.start(ACTUATE_PYTHON, {ACTUATE_WRITE_SESSION, QString::fromStdString(f.string())});
    EXPECT_TRUE(p.waitForFinished(60000));
    EXPECT_EQ(p.exitCode(), 0) << p.readAllStandardError().toStdString();
    return f;
  }();
  return folder;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// actuate-cli process --project FILE --out DIR; the transform it wrote.
void processProject(const fs::path& file, const fs::path& out, Eigen::Matrix4d& transform) {
  QProcess cli;
  cli.start(ACTUATE_CLI, {"process", "--project", QString::fromStdString(file.string()), "--out",
                          QString::fromStdString(out.string()), "--quiet"});
  ASSERT_TRUE(cli.waitForFinished(180000));
  ASSERT_EQ(cli.exitCode(), 0) << cli.readAllStandardError().toStdString();
  transform = readTransformFile(out / "transform.json");
}

struct Window {
  Window() {
    w.setInteractive(false);
    w.resize(1200, 800);
    w.show();
  }
  MainWindow w;
  Document* doc() { return w.document(); }
};

bool idle(Document* doc) { return !doc->busy(); }

TEST(ForeignSessions, ASessionWithoutAModelOpensDetectsAndAsksForTheModel) {
  Window win;
  QSignalSpy loaded(&win.w, &MainWindow::sessionLoaded);
  QSignalSpy failed(&win.w, &MainWindow::loadFailed);
  QSignalSpy stageFailed(win.doc(), &Document::failed);
  win.w.openSession(QString::fromStdString(foreignSession().string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0 || failed.count() > 0; }));
  ASSERT_EQ(failed.count(), 0) << failed.at(0).at(0).toString().toStdString();
  ASSERT_TRUE(waitFor([&] { return idle(win.doc()) && win.doc()->detection(); }));
  Document* doc = win.doc();
  EXPECT_FALSE(doc->hasModel());
  // Detection works: three trials, and the tool actuated in each (the writer's ground truth).
  ASSERT_EQ(doc->detection()->trials.size(), 3u);
  EXPECT_EQ(doc->detection()->clouds.positive.size(), 3u);
  EXPECT_EQ(win.w.trialTable()->model()->rowCount(), 3);
  // Registration and density wait for a model; nothing ran against an empty one.
  EXPECT_EQ(doc->registration(), nullptr);
  EXPECT_EQ(doc->density(), nullptr);
  EXPECT_EQ(doc->counters().registrations, 0);
  EXPECT_EQ(doc->counters().densities, 0);
  EXPECT_EQ(stageFailed.count(), 0) << "no stage was even tried: "
                                    << (stageFailed.isEmpty() ? std::string() : stageFailed.at(0).at(1).toString().toStdString());
  EXPECT_FALSE(win.w.registrationPanel()->registerButton()->isEnabled());
  EXPECT_TRUE(win.w.registrationPanel()->reportText().contains("No model"));
  // The window asks for it.
  EXPECT_TRUE(win.w.modelBanner()->isVisible());
  // The 3D view shows the event clouds, in the robot frame.
  EXPECT_EQ(win.w.view()->scene().content().T.size(), doc->detection()->clouds.tactile.size());
  EXPECT_EQ(win.w.view()->scene().content().aPlus.size(), 3u);
  // The timeline works.
  ASSERT_TRUE(waitFor([&] { return win.w.timeline()->hasTimeline(); }));
  // A registration asked for anyway is refused with a message, not run on nothing.
  QSignalSpy docFailed(doc, &Document::failed);
  doc->requestRegistration(false);
  ASSERT_EQ(docFailed.count(), 1);
  EXPECT_TRUE(docFailed.at(0).at(1).toString().contains("no model"));

  // Given a model, registration and density run, and the model is one undoable step.
  QSignalSpy modelLoaded(&win.w, &MainWindow::modelLoaded);
  win.w.openModel(QString::fromStdString((sessionFolder() / "drill.ply").string()));
  ASSERT_TRUE(waitFor([&] { return modelLoaded.count() == 1; }));
  ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->density() && doc->registration(); }));
  EXPECT_TRUE(doc->hasModel());
  EXPECT_FALSE(win.w.modelBanner()->isVisible());
  EXPECT_EQ(doc->density()->F.size(), doc->modelCloud().size());
  EXPECT_TRUE(doc->isModified());
  while (doc->undoStack()->canUndo()) doc->undoStack()->undo();
  ASSERT_TRUE(waitFor([&] { return idle(doc); }));
  EXPECT_FALSE(doc->hasModel());
  EXPECT_EQ(doc->density(), nullptr);
}

TEST(ForeignSessions, TheCommandLineModelOptionOpensASessionWithThatModel) {
  Window win;
  QSignalSpy loaded(&win.w, &MainWindow::sessionLoaded);
  win.w.openPath(QString::fromStdString(foreignSession().string()),
                 QString::fromStdString((sessionFolder() / "drill.ply").string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(waitFor([&] { return idle(win.doc()) && win.doc()->density(); }));
  EXPECT_TRUE(win.doc()->hasModel());
  EXPECT_EQ(win.doc()->modelFile().toStdString(), (sessionFolder() / "drill.ply").string());
}

TEST(ForeignSessions, AManifestModelThatCannotBeReadOpensTheSessionWithoutItAndSaysWhy) {
  const fs::path bad = workDir() / "corrupt-model";
  fs::remove_all(bad);
  fs::copy(sessionFolder(), bad, fs::copy_options::recursive);
  std::ofstream(bad / "drill.ply", std::ios::trunc) << "ply\nformat ascii 1.0\nelement vertex 9999999\n";
  Window win;
  openAndWait(win.w, sessionFolder());
  QSignalSpy loaded(&win.w, &MainWindow::sessionLoaded);
  QSignalSpy modelFailed(&win.w, &MainWindow::modelFailed);
  win.w.openSession(QString::fromStdString(bad.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_EQ(modelFailed.count(), 1);
  EXPECT_TRUE(modelFailed.at(0).at(0).toString().contains("drill.ply")) << modelFailed.at(0).at(0).toString().toStdString();
  ASSERT_TRUE(waitFor([&] { return idle(win.doc()) && win.doc()->detection(); }));
  EXPECT_FALSE(win.doc()->hasModel());
  EXPECT_EQ(win.doc()->density(), nullptr);
  EXPECT_EQ(win.w.trialTable()->model()->rowCount(), 24);
  EXPECT_TRUE(win.w.modelBanner()->isVisible());
}

TEST(ForeignSessions, TheStatusBarNamesTheModelWhileItIsRead) {
  Window win;
  QStringList messages;
  QObject::connect(win.w.statusBar(), &QStatusBar::messageChanged, [&](const QString& m) { messages << m; });
  openAndWait(win.w, sessionFolder());
  const QString model = QString::fromStdString((sessionFolder() / "drill.ply").string());
  EXPECT_TRUE(messages.filter("Reading model " + model).size() > 0) << messages.join(" | ").toStdString();
}

class Workbench : public ::testing::Test {
 protected:
  void SetUp() override { openAndWait(win.w, sessionFolder()); }
  Window win;
};

TEST_F(Workbench, AProjectReopensExactlyTheTransformItSavedInTheGuiAndTheCli) {
  Document* doc = win.doc();
  // Pairs and a fit, then a small move by hand: neither SAC-IA nor ICP would land here.
  const Eigen::Matrix4d registered = doc->transform();
  const DetectionResult& d = *doc->detection();
  for (int i : {0, 3, 7}) {
    const Eigen::Vector3d s = d.clouds.tactile.at(static_cast<std::size_t>(i)).position;
    doc->addPair({s, (registered * s.homogeneous()).head<3>() + Eigen::Vector3d(0.004, 0, 0)});
  }
  doc->fitFromPairs();
  win.w.registrationPanel()->nudgeEditor(2)->setValue(3.0);  // z, mm
  win.w.registrationPanel()->applyNudge();
  EXPECT_EQ(doc->transformOrigin(), "manual");
  const Eigen::Matrix4d saved = doc->transform();
  const fs::path file = workDir() / "exact.actuate.json";
  ASSERT_TRUE(win.w.saveProject(QString::fromStdString(file.string())));
  const Project project = readProject(file);
  ASSERT_TRUE(project.transform.has_value());
  EXPECT_EQ(project.transform->madeBy, "manual");
  EXPECT_EQ(project.seed.pairs.size(), 3u);
  // The session's own model stays implicit (docs/cli.md).
  EXPECT_TRUE(project.model.empty()) << project.model;
  EXPECT_NE(slurp(file).find("\"model\": null"), std::string::npos);

  Window other;
  QSignalSpy loaded(&other.w, &MainWindow::sessionLoaded);
  other.w.openPath(QString::fromStdString(file.string()));  // a project, as from the command line
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(waitFor([&] { return idle(other.doc()) && other.doc()->density(); }));
  EXPECT_LT((other.doc()->transform() - saved).cwiseAbs().maxCoeff(), 1e-12) << other.doc()->transform();
  EXPECT_EQ(other.doc()->counters().registrations, 0) << "a stored transform is used as it is";
  EXPECT_EQ(other.doc()->pairs().size(), 3u);
  EXPECT_FALSE(other.doc()->isModified());

  // actuate-cli process on the same project uses the same transform.
  Eigen::Matrix4d fromCli;
  ASSERT_NO_FATAL_FAILURE(processProject(file, workDir() / "exact-out", fromCli));
  EXPECT_LT((fromCli - saved).cwiseAbs().maxCoeff(), 1e-12) << fromCli;
}

TEST_F(Workbench, AProjectWhoseSessionFailsLeavesSaveWritingTheOpenProject) {
  const fs::path good = workDir() / "good.actuate.json";
  ASSERT_TRUE(win.w.saveProject(QString::fromStdString(good.string())));
  const fs::path bad = workDir() / "bad-session";
  fs::remove_all(bad);
  fs::create_directories(bad);
  std::ofstream(bad / "session.json") << "{";
  const fs::path badProject = workDir() / "bad.actuate.json";
  std::ofstream(badProject) << "{\"format\": \"actuate-project\", \"version\": 2, \"session\": \"" << bad.string() << "\"}";
  QSignalSpy failed(&win.w, &MainWindow::loadFailed);
  win.w.openProject(QString::fromStdString(badProject.string()));
  ASSERT_TRUE(waitFor([&] { return failed.count() > 0; }));
  EXPECT_EQ(win.w.fileActions()->projectFile().toStdString(), good.string())
      << "Save would write the open session into the project that failed";
  EXPECT_EQ(win.doc()->folder().toStdString(), sessionFolder().string());
}

TEST_F(Workbench, AVersionOneProjectWithPairsIsFittedThenRefinedAsTheCliDoes) {
  Document* doc = win.doc();
  const Eigen::Matrix4d registered = doc->transform();
  const DetectionResult& d = *doc->detection();
  std::ostringstream pairs;
  for (int i : {0, 5, 9, 14}) {
    const Eigen::Vector3d s = d.clouds.tactile.at(static_cast<std::size_t>(i)).position;
    const Eigen::Vector3d t = (registered * s.homogeneous()).head<3>() + Eigen::Vector3d(0.006, -0.004, 0.002);
    pairs << (pairs.tellp() > 0 ? ", " : "") << "[" << s.x() << ", " << s.y() << ", " << s.z() << ", "
          << t.x() << ", " << t.y() << ", " << t.z() << "]";
  }
  const fs::path file = workDir() / "v1.actuate.json";
  std::ofstream(file) << "{\"format\": \"actuate-project\", \"version\": 1, \"session\": \""
                      << sessionFolder().string() << "\", \"seed\": {\"transform\": null, \"pairs\": ["
                      << std::setprecision(17) << pairs.str() << "]}}";
  Window other;
  QSignalSpy loaded(&other.w, &MainWindow::sessionLoaded);
  other.w.openProject(QString::fromStdString(file.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(waitFor([&] { return idle(other.doc()) && other.doc()->density() && other.doc()->registration(); }));
  EXPECT_EQ(other.doc()->transformOrigin(), "pairs+icp");
  EXPECT_EQ(other.doc()->counters().registrations, 1);
  EXPECT_FALSE(other.doc()->isModified()) << "what follows from the file is no unsaved work";

  Eigen::Matrix4d fromCli;
  ASSERT_NO_FATAL_FAILURE(processProject(file, workDir() / "v1-out", fromCli));
  // The same ICP from the same fit on the same clouds: the same answer. ICP composes its rotation
  // in single precision (~1e-7 off orthonormal) and the file holds it projected onto an exact
  // rotation, so the entries agree to 1e-5 (an angle metric would amplify that skew).
  EXPECT_LT((fromCli - other.doc()->transform()).cwiseAbs().maxCoeff(), 1e-5)
      << "cli\n" << fromCli << "\ngui\n" << other.doc()->transform();
  EXPECT_LT(translationError(fromCli, other.doc()->transform()), 1e-6);  // 1 um
  EXPECT_LT(translationError(fromCli, other.doc()->transform()), 1e-6);
}

TEST_F(Workbench, AnotherModelKeepsPairsAndTransformIsUndoableAndMarksTheRegistrationOutOfDate) {
  Document* doc = win.doc();
  const Eigen::Vector3d s = doc->detection()->clouds.tactile.front().position;
  doc->addPair({s, (doc->transform() * s.homogeneous()).head<3>()});
  win.w.registrationPanel()->nudgeEditor(0)->setValue(2.0);
  win.w.registrationPanel()->applyNudge();
  const Eigen::Matrix4d transform = doc->transform();
  const std::size_t points = doc->modelCloud().size();
  const int steps = doc->undoStack()->count();
  QSignalSpy loaded(&win.w, &MainWindow::modelLoaded);
  // The session's own mesh, as a file from elsewhere: an STL copy.
  const fs::path stl = workDir() / "drill-copy.ply";
  fs::copy_file(sessionFolder() / "drill.ply", stl, fs::copy_options::overwrite_existing);
  win.w.openModel(QString::fromStdString(stl.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() == 1; }));
  ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->density(); }));
  EXPECT_EQ(doc->pairs().size(), 1u);
  EXPECT_TRUE(doc->transform().isApprox(transform, 1e-15));
  EXPECT_EQ(doc->undoStack()->count(), steps + 1) << "nothing was cleared";
  EXPECT_TRUE(doc->isModified());
  EXPECT_TRUE(doc->registrationStale());
  EXPECT_TRUE(win.w.registrationPanel()->reportIsStale());
  EXPECT_TRUE(win.w.registrationPanel()->reportText().contains("Out of date"));
  doc->undoStack()->undo();
  ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->density(); }));
  EXPECT_EQ(doc->modelFile().toStdString(), (sessionFolder() / "drill.ply").string());
  EXPECT_EQ(doc->modelCloud().size(), points);
  EXPECT_FALSE(doc->registrationStale());
}

TEST_F(Workbench, ReDetectionShowsTheOldRegistrationAsOutOfDateUntilRegisteredAgain) {
  Document* doc = win.doc();
  EXPECT_FALSE(win.w.registrationPanel()->reportIsStale());
  PipelineParams p = doc->params();
  p.detection.audio.sigma = 3.5;
  doc->setParams(p, "Audio sigma");
  ASSERT_TRUE(waitFor([&] { return idle(doc) && !doc->detectionStale(); }));
  EXPECT_TRUE(doc->registrationStale());
  EXPECT_TRUE(win.w.registrationPanel()->reportText().contains("Out of date"));
  const int runs = doc->counters().registrations;
  doc->requestRegistration(true);
  ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->counters().registrations > runs; }));
  EXPECT_FALSE(doc->registrationStale());
  EXPECT_FALSE(win.w.registrationPanel()->reportText().contains("Out of date"));
}

TEST_F(Workbench, ARegistrationThatRanOutOfIterationsSaysSoAndOneThatSettledDoesNot) {
  Document* doc = win.doc();
  auto registerWith = [&](int iterations) {
    PipelineParams p = doc->params();
    p.registration.icpIterations = iterations;
    doc->setParams(p, "ICP iterations");
    ASSERT_TRUE(waitFor([&] { return idle(doc); }));
    const int runs = doc->counters().registrations;
    doc->requestRegistration(true);
    ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->counters().registrations > runs; }));
  };
  registerWith(1);
  ASSERT_TRUE(doc->registration());
  EXPECT_TRUE(doc->registration()->iterationCapHit);
  EXPECT_FALSE(doc->registration()->converged);
  QString text = win.w.registrationPanel()->reportText();
  EXPECT_TRUE(text.contains("not converged")) << text.toStdString();
  EXPECT_TRUE(text.contains("iteration cap hit")) << text.toStdString();
  registerWith(RegistrationParams{}.icpIterations);
  ASSERT_TRUE(doc->registration());
  EXPECT_TRUE(doc->registration()->converged);
  text = win.w.registrationPanel()->reportText();
  EXPECT_FALSE(text.contains("not converged")) << text.toStdString();
  EXPECT_FALSE(text.contains("cap hit")) << text.toStdString();
}

TEST_F(Workbench, AFailedDetectionIsNotShownUnderTheNewParameters) {
  Document* doc = win.doc();
  const std::size_t before = doc->detection()->clouds.tactile.size();
  PipelineParams p = doc->params();
  p.detection.spectrogram.frameSeconds = 1e-5;  // a frame of no samples: the detector refuses it
  doc->setParams(p, "Window s");
  ASSERT_TRUE(waitFor([&] { return idle(doc); }));
  EXPECT_TRUE(doc->detectionStale());
  EXPECT_FALSE(doc->detectionProblem().isEmpty());
  auto* label = win.w.trialPanel()->findChild<QLabel*>("DetectionStale");
  ASSERT_NE(label, nullptr);
  EXPECT_TRUE(label->isVisible());
  EXPECT_TRUE(label->text().contains("Out of date")) << label->text().toStdString();
  EXPECT_EQ(doc->detection()->clouds.tactile.size(), before);
  doc->undoStack()->undo();
  ASSERT_TRUE(waitFor([&] { return idle(doc); }));
  EXPECT_FALSE(doc->detectionStale());
  EXPECT_FALSE(label->isVisible());
}

TEST_F(Workbench, StopStopsARegistrationButNotADetection) {
  Document* doc = win.doc();
  PipelineParams p = doc->params();
  p.detection.spectrogram.hopSeconds = 0.012;  // a new spectrogram: long enough to be stopped
  QSignalSpy failed(doc, &Document::failed);
  doc->setParams(p, "Hop s");
  ASSERT_TRUE(doc->busy()) << "the detection runs";
  doc->cancel();  // Stop, pressed while it runs
  ASSERT_TRUE(waitFor([&] { return idle(doc); }));
  EXPECT_EQ(failed.count(), 0);
  EXPECT_FALSE(doc->detectionStale());
  EXPECT_DOUBLE_EQ(doc->detection()->params.spectrogram.hopSeconds, 0.012);
}

TEST_F(Workbench, CtrlZInAParameterUndoesAndTwoCommittedEditsAreTwoSteps) {
  Document* doc = win.doc();
  auto* sigma = qobject_cast<QDoubleSpinBox*>(win.w.parameters()->editor("Audio sigma"));
  ASSERT_NE(sigma, nullptr);
  win.w.activateWindow();
  sigma->setFocus();
  ASSERT_TRUE(waitFor([&] { return sigma->hasFocus(); }, 5000));
  const int steps = doc->undoStack()->count();
  auto commit = [&](const char* text) {
    sigma->selectAll();
    QTest::keyClicks(sigma, text);
    QTest::keyClick(sigma, Qt::Key_Return);
    ASSERT_TRUE(waitFor([&] { return idle(doc); }));
  };
  commit("3.1");
  commit("3.3");
  EXPECT_DOUBLE_EQ(doc->params().detection.audio.sigma, 3.3);
  EXPECT_EQ(doc->undoStack()->count(), steps + 2) << "two committed edits, two undo steps";
  QTest::keyClick(sigma, Qt::Key_Z, Qt::ControlModifier);  // the focus stays in the spin box
  ASSERT_TRUE(waitFor([&] { return idle(doc); }));
  EXPECT_DOUBLE_EQ(doc->params().detection.audio.sigma, 3.1);
  EXPECT_DOUBLE_EQ(sigma->value(), 3.1);
}

TEST_F(Workbench, AMoveByNumbersRescoresTheTransformShown) {
  Document* doc = win.doc();
  ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->transformScore(); }));
  const double before = doc->transformScore()->inlierRmse;
  EXPECT_NEAR(before, doc->registration()->inlierRmse, 1e-4);
  win.w.registrationPanel()->nudgeEditor(0)->setValue(8.0);  // 8 mm along x
  win.w.registrationPanel()->applyNudge();
  ASSERT_TRUE(waitFor([&] { return idle(doc) && doc->transformScore(); }));
  const RegistrationResult* score = doc->transformScore();
  EXPECT_GT(score->fitness, doc->registration()->fitness * 1.5);
  const QString rmse = QString::number(score->inlierRmse * 1000, 'f', 2);
  EXPECT_TRUE(win.w.registrationPanel()->reportText().contains("inlier RMSE " + rmse + " mm"))
      << win.w.registrationPanel()->reportText().toStdString();
  EXPECT_TRUE(win.w.registrationPanel()->reportText().contains("a move by hand"));
}

TEST_F(Workbench, TheStatusBarSaysWhatARegistrationFound) {
  Document* doc = win.doc();
  QSignalSpy done(doc, &Document::registrationFinished);
  win.w.registrationPanel()->refineButton()->click();
  ASSERT_TRUE(waitFor([&] { return idle(doc) && done.count() == 1; }));
  const QString message = win.w.statusBar()->currentMessage();
  EXPECT_TRUE(message.contains("Refine with ICP done")) << message.toStdString();
  EXPECT_TRUE(message.contains(QString::number(doc->registration()->inlierRmse * 1000, 'f', 2) + " mm"))
      << message.toStdString();
}

TEST_F(Workbench, AnExceptionThatEscapesASlotIsShownAndTheWorkStays) {
  auto* app = qobject_cast<Application*>(QCoreApplication::instance());
  ASSERT_NE(app, nullptr);
  struct Thrower : QObject {
    bool event(QEvent* e) override {
      if (e->type() == QEvent::User) throw std::bad_alloc();
      return QObject::event(e);
    }
  } thrower;
  const Eigen::Matrix4d transform = win.doc()->transform();
  QSignalSpy uncaught(app, &Application::uncaughtError);
  QCoreApplication::postEvent(&thrower, new QEvent(QEvent::User));
  ASSERT_TRUE(waitFor([&] { return uncaught.count() == 1; }));
  EXPECT_TRUE(uncaught.at(0).at(0).toString().contains("out of memory"));
  EXPECT_TRUE(win.w.statusBar()->currentMessage().contains("Internal error"));
  EXPECT_TRUE(win.doc()->transform().isApprox(transform));
  EXPECT_EQ(win.w.trialTable()->model()->rowCount(), 24);
}

TEST_F(Workbench, ASmallWindowKeepsThe3DViewAndTheDocksApart) {
  win.w.resize(800, 600);
  QApplication::processEvents();
  auto sizes = [&] {
    std::ostringstream o;
    o << "window " << win.w.width() << "x" << win.w.height() << " min " << win.w.minimumSizeHint().width() << "x"
      << win.w.minimumSizeHint().height();
    for (QDockWidget* d : win.w.findChildren<QDockWidget*>())
      o << "; " << d->objectName().toStdString() << " min " << d->minimumSizeHint().width() << "x"
        << d->minimumSizeHint().height();
    for (QToolBar* t : win.w.findChildren<QToolBar*>())
      o << "; " << t->objectName().toStdString() << " min " << t->minimumSizeHint().width();
    return o.str();
  };
  ASSERT_TRUE(waitFor([&] { return win.w.width() <= 820 && win.w.height() <= 620; }, 5000)) << sizes();
  QCoreApplication::processEvents(QEventLoop::AllEvents, 100);
  EXPECT_GE(win.w.view()->width(), 300);
  EXPECT_GE(win.w.view()->height(), 200);
  std::vector<QDockWidget*> shown;
  for (QDockWidget* d : win.w.findChildren<QDockWidget*>())
    if (d->isVisible() && !d->visibleRegion().isEmpty()) shown.push_back(d);
  for (std::size_t i = 0; i < shown.size(); ++i)
    for (std::size_t j = i + 1; j < shown.size(); ++j)
      EXPECT_FALSE(shown[i]->geometry().intersects(shown[j]->geometry()))
          << shown[i]->objectName().toStdString() << " overlaps " << shown[j]->objectName().toStdString();
}

TEST_F(Workbench, TheTrialTableShowsItsLastColumnWhole) {
  {
    // The default size and dock layout, not what a window an earlier test closed saved.
    QSettings settings;
    settings.remove("window/geometry");
    settings.remove("window/state");
  }
  MainWindow fresh;
  fresh.setInteractive(false);
  fresh.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&fresh));
  openAndWait(fresh, sessionFolder());
  QTableView* table = fresh.trialTable();
  const int last = table->model()->columnCount() - 1;
  QCoreApplication::processEvents(QEventLoop::AllEvents, 100);
  std::ostringstream widths;
  for (int c = 0; c <= last; ++c) widths << table->columnWidth(c) << " ";
  EXPECT_LE(table->columnViewportPosition(last) + table->columnWidth(last), table->viewport()->width())
      << widths.str();
  EXPECT_GE(table->columnWidth(last), table->horizontalHeader()->sectionSizeHint(last));
}

TEST(Lifetime, ClosingTheWindowWhileASimulationRunsWaitsForIt) {
  const fs::path folder = workDir() / "closing-stapler";
  {
    Window win;
    QSignalSpy loaded(&win.w, &MainWindow::sessionLoaded);
    win.w.simulateSession("stapler", 40, 5, QString::fromStdString(folder.string()));
    EXPECT_TRUE(win.w.isLoading());
    // A second start while it runs is refused.
    win.w.simulateSession("drill", 3, 5, QString::fromStdString((workDir() / "second").string()));
    EXPECT_TRUE(win.w.statusBar()->currentMessage().contains("Already"));
  }  // destroyed at once: the simulation is stopped and waited for, nothing posts to a dead window
  EXPECT_FALSE(fs::exists(workDir() / "second"));
}

TEST(CommandLine, ActuateOpensAProjectGivenOnTheCommandLine) {
  Window win;
  openAndWait(win.w, sessionFolder());
  const fs::path file = workDir() / "cmdline.actuate.json";
  ASSERT_TRUE(win.w.saveProject(QString::fromStdString(file.string())));
  QProcess gui;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("XDG_CONFIG_HOME", QString::fromStdString((workDir() / "config").string()));
  gui.setProcessEnvironment(env);
  gui.start(ACTUATE_GUI, {QString::fromStdString(file.string()), "--quit-after-load"});
  if (!gui.waitForFinished(180000)) {
    // It hung once in CI under the sanitizers and never here: say where each thread was.
    QProcess gdb;
    gdb.start("gdb", {"-batch", "-p", QString::number(gui.processId()), "-ex", "thread apply all bt 25"});
    const bool dumped = gdb.waitForFinished(120000);
    gui.kill();
    gui.waitForFinished(10000);
    FAIL() << "actuate " << file.string() << " --quit-after-load did not finish in 180 s\n"
           << "stderr:\n" << gui.readAllStandardError().toStdString() << "\nthreads"
           << (dumped ? "" : " (gdb did not finish or is not installed)") << ":\n"
           << gdb.readAllStandardOutput().toStdString();
  }
  EXPECT_EQ(gui.exitCode(), 0) << gui.readAllStandardError().toStdString();
}

}  // namespace
}  // namespace actuate
