// What registration is unsure of, where the user looks (issue 16): the banner over the 3D view,
// the hypotheses table (choosing one is one undo step), the next touches and their export, the
// evaluation against ground truth, the colourings, and pairs that constrain "Refine with ICP".
// The sessions are simulated, so the ground truth is known.
#include <gtest/gtest.h>

#include <QAction>
#include <QGroupBox>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QUndoStack>
#include <cmath>

#include "app/gui/ExportActions.h"
#include "app/gui/RegistrationPanel.h"
#include "io/TouchesFile.h"
#include "model/RegistrationEvaluation.h"
#include "tests/gui/GuiTestSupport.h"
#include "widgets/ModelView.h"
#include "widgets/Scene.h"

namespace actuate {
namespace {

// A stapler session the registration is not sure of (the stapler's touches never pin its pose:
// docs/registration.md), kept small for speed: actuate-cli process on it reports 4 hypotheses, a
// slide along the model's x (±23 mm), a turn about x and 5 next touches.
constexpr int kStaplerTrials = 20;
constexpr std::uint64_t kStaplerSeed = 2;

const fs::path& staplerFolder() {
  static const fs::path folder = [] {
    SimulatorParams p;
    p.trials = kStaplerTrials;
    p.seed = kStaplerSeed;
    const fs::path f = workDir() / "stapler";
    writeSimulatedSession(makeStapler(), p, f);
    return f;
  }();
  return folder;
}

struct Window {
  explicit Window(const fs::path& folder) {
    w.setInteractive(false);
    w.resize(1200, 800);
    w.show();
    openAndWait(w, folder);
    settle();
  }
  // The score's suggestions and spread, and the view's builds of what they changed (the view
  // builds on a worker of its own; scene() waits for a build in flight).
  void settle() {
    w.document()->waitForIdle();
    for (int i = 0; i < 10; ++i) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    w.view()->scene();
  }
  MainWindow w;
  Document* doc() { return w.document(); }
};

bool sameMatrix(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, double tol = 1e-12) {
  return (a - b).cwiseAbs().maxCoeff() <= tol;
}

TEST(Uncertainty, TheBannerSaysWhyTheStaplerIsNotSureAndTheSceneDrawsIt) {
  Window win(staplerFolder());
  Document* doc = win.doc();
  const RegistrationResult* score = doc->transformScore();
  ASSERT_NE(score, nullptr);
  ASSERT_FALSE(score->confident) << "the stapler session must be one registration is unsure of";
  ASSERT_GT(score->hypotheses.size(), 1u) << "choose a seed with several hypotheses";
  EXPECT_TRUE(win.w.uncertaintyBanner()->isVisible());
  const QString text = win.w.uncertaintyBannerText();
  EXPECT_TRUE(text.contains(QString("%1 poses fit equally well").arg(score->hypotheses.size())))
      << text.toStdString();
  for (const UnconstrainedDirection& u : score->unconstrained)
    EXPECT_TRUE(text.contains(describeUnconstrained(u).toHtmlEscaped())) << text.toStdString();
  // Next touches were computed for this score, and the banner points to them.
  ASSERT_FALSE(doc->nextTouches().empty());
  EXPECT_TRUE(text.contains("next touches")) << text.toStdString();
  // The scene draws what the score and the suggestions say.
  const SceneContent& shown = win.w.view()->scene().content();
  EXPECT_EQ(shown.unconstrained.size(), score->unconstrained.size());
  EXPECT_EQ(shown.nextTouches.size(), doc->nextTouches().size());
  ASSERT_EQ(shown.hypothesisEvents.size(), score->hypotheses.size() - 1);
  // C under hypothesis 2: its transform applied to the robot-frame events.
  const PointCloud c = combinedEventCloud(doc->detection()->clouds);
  ASSERT_EQ(shown.hypothesisEvents[0].size(), c.size());
  EXPECT_LT((shown.hypothesisEvents[0][0] -
             (score->hypotheses[1].transform * c.points[0].homogeneous()).head<3>()).norm(), 1e-9);
  // The spread of F over the hypotheses came with the density, and the evidence is n+ + n-.
  const DensityResult* density = doc->density();
  ASSERT_NE(density, nullptr);
  ASSERT_EQ(density->spread.size(), density->F.size());
  EXPECT_EQ(shown.spread.size(), density->F.size());
  ASSERT_EQ(shown.evidence.size(), density->F.size());
  for (std::size_t i = 0; i < density->F.size(); i += 97)
    EXPECT_EQ(shown.evidence[i], static_cast<float>(density->nPlus[i] + density->nMinus[i]));
  // The table lists every hypothesis, the best moving C by nothing.
  QTableWidget* table = win.w.registrationPanel()->hypothesesTable();
  EXPECT_EQ(table->rowCount(), static_cast<int>(score->hypotheses.size()));
  EXPECT_EQ(table->item(0, 4)->text(), "0.0");
  QTableWidget* touches = win.w.registrationPanel()->nextTouchesTable();
  EXPECT_EQ(touches->rowCount(), static_cast<int>(doc->nextTouches().size()));
  EXPECT_EQ(touches->item(0, 2)->text().toStdString(), doc->nextTouches()[0].array);
}

TEST(Uncertainty, ChoosingHypothesisTwoAppliesItAsOneUndoStepAndTheDensityFollows) {
  Window win(staplerFolder());
  Document* doc = win.doc();
  ASSERT_NE(doc->transformScore(), nullptr);
  ASSERT_GT(doc->transformScore()->hypotheses.size(), 1u);
  const Eigen::Matrix4d before = doc->transform();
  const Eigen::Matrix4d second = doc->transformScore()->hypotheses[1].transform;
  const int steps = doc->undoStack()->count();
  const int densities = doc->counters().densities;
  QSignalSpy densityChanged(doc, &Document::densityChanged);
  // Double-clicking row 2 is what the user does.
  QTableWidget* table = win.w.registrationPanel()->hypothesesTable();
  emit table->cellDoubleClicked(1, 0);
  EXPECT_TRUE(sameMatrix(doc->transform(), second));
  EXPECT_EQ(doc->transformOrigin(), "hypothesis");
  EXPECT_EQ(doc->undoStack()->count(), steps + 1);
  EXPECT_EQ(doc->undoStack()->undoText(), "Choose hypothesis 2");
  doc->waitForIdle();
  EXPECT_GT(doc->counters().densities, densities);
  EXPECT_GT(densityChanged.count(), 0);
  // The new score is of the chosen pose.
  ASSERT_NE(doc->transformScore(), nullptr);
  EXPECT_TRUE(sameMatrix(doc->transformScore()->transform, second));
  doc->undoStack()->undo();
  EXPECT_TRUE(sameMatrix(doc->transform(), before));
  EXPECT_EQ(doc->undoStack()->count(), steps + 1);  // undone, still redoable
  EXPECT_EQ(doc->undoStack()->index(), steps);
  doc->waitForIdle();
}

TEST(Uncertainty, ExportedNextTouchesReadBackAsTheDocumentHoldsThem) {
  Window win(staplerFolder());
  Document* doc = win.doc();
  ASSERT_FALSE(doc->nextTouches().empty());
  EXPECT_TRUE(win.w.registrationPanel()->exportTouchesButton()->isEnabled());
  const fs::path file = workDir() / "next-touches.json";
  win.w.exports()->writeNextTouches(QString::fromStdString(file.string()));
  const std::vector<NextTouch> back = readTouchesFile(file, doc->session()->localizationArrays);
  const std::vector<NextTouch>& held = doc->nextTouches();
  ASSERT_EQ(back.size(), held.size());
  for (std::size_t i = 0; i < held.size(); ++i) {
    EXPECT_LT((back[i].modelPoint - held[i].modelPoint).norm(), 1e-12) << i;
    EXPECT_LT((back[i].modelNormal - held[i].modelNormal).norm(), 1e-12) << i;
    EXPECT_LT((back[i].robotPoint - held[i].robotPoint).norm(), 1e-12) << i;
    EXPECT_LT((back[i].robotApproach - held[i].robotApproach).norm(), 1e-12) << i;
    EXPECT_EQ(back[i].array, held[i].array) << i;
    EXPECT_DOUBLE_EQ(back[i].gain, held[i].gain) << i;
    EXPECT_EQ(back[i].gainKind, held[i].gainKind) << i;
  }
  // A transform moved by hand clears them until its own score has its own.
  doc->setTransform(doc->transform(), "Move event cloud", "manual");
  EXPECT_TRUE(doc->nextTouches().empty());
  EXPECT_THROW(win.w.exports()->writeNextTouches(QString::fromStdString(file.string())), std::exception);
  doc->waitForIdle();
  EXPECT_FALSE(doc->nextTouches().empty());
}

TEST(Uncertainty, TheEvaluationGroupReportsWhatEvaluateComputes) {
  Window win(staplerFolder());
  Document* doc = win.doc();
  RegistrationPanel* panel = win.w.registrationPanel();
  ASSERT_TRUE(doc->session()->groundTruth.has_value());
  EXPECT_TRUE(panel->evaluationGroup()->isVisible());
  const GroundTruth& truth = *doc->session()->groundTruth;
  const RegistrationEvaluation expected = evaluateRegistration(
      *doc->transformScore(), truth.modelFromRobot, doc->modelCloud(), truth.functionalPoint);
  const QString text = panel->evaluationText();
  EXPECT_TRUE(text.contains(QString("Rotation error %1&deg;").arg(expected.rotationErrorDeg, 0, 'f', 2)))
      << text.toStdString();
  EXPECT_TRUE(text.contains(QString("translation error %1 mm").arg(expected.translationError * 1000, 0, 'f', 1)))
      << text.toStdString();
  EXPECT_TRUE(text.contains(QString("lands %1 mm").arg(expected.functionalPointMoved * 1000, 0, 'f', 1)))
      << text.toStdString();
  // Updated after an edit: the truth itself scores no error.
  doc->setTransform(truth.modelFromRobot, "Move event cloud", "manual");
  doc->waitForIdle();
  EXPECT_TRUE(panel->evaluationText().contains("Rotation error 0.00&deg;, translation error 0.0 mm"))
      << panel->evaluationText().toStdString();
  EXPECT_TRUE(panel->evaluationText().contains("(within tolerance)"));
}

TEST(Uncertainty, AConfidentWrongAnswerIsRedAndBold) {
  RegistrationEvaluation e;
  e.rotationErrorDeg = 40;
  e.translationError = 0.05;
  e.hypotheses = 1;
  e.confident = true;
  e.confidentWrong = true;
  const QString wrong = evaluationHtml(e);
  EXPECT_TRUE(wrong.contains("<b style='color:#c00000'>Confident and wrong</b>")) << wrong.toStdString();
  e.right = e.within = true;
  e.confidentWrong = false;
  const QString right = evaluationHtml(e);
  EXPECT_FALSE(right.contains("#c00000")) << right.toStdString();
  EXPECT_TRUE(right.contains("Confident, and right"));
  e.confident = false;
  EXPECT_FALSE(evaluationHtml(e).contains("#c00000"));
}

TEST(Uncertainty, DirectionsAreDescribedByTheNearestModelAxis) {
  UnconstrainedDirection slide;
  slide.type = UnconstrainedDirection::Type::Translation;
  slide.axis = Eigen::Vector3d(-1, 0.1, 0).normalized();  // 5.7 deg from -x
  slide.range = 0.012;
  EXPECT_EQ(describeUnconstrained(slide), QString::fromUtf8("slide along x (model frame) is not fixed by the touches (±12 mm)"));
  UnconstrainedDirection turn;
  turn.type = UnconstrainedDirection::Type::Rotation;
  turn.axis = Eigen::Vector3d::UnitY();
  EXPECT_EQ(describeUnconstrained(turn), "turn about the y axis is free");
  turn.axis = Eigen::Vector3d(1, 1, 0).normalized();  // 45 deg from x and y: a vector
  turn.range = 20;
  EXPECT_EQ(describeUnconstrained(turn), QString::fromUtf8("turn about (0.71, 0.71, 0.00) is not fixed by the touches (±20°)"));
  RegistrationResult confident;
  confident.confident = true;
  EXPECT_TRUE(uncertaintyText(confident, true).isEmpty());
}

TEST(Uncertainty, ColourByActionsSetTheSceneStyle) {
  Window win(staplerFolder());
  for (ColorBy c : {ColorBy::Evidence, ColorBy::Spread, ColorBy::F}) {
    QAction* a = win.w.colorByAction(c);
    ASSERT_NE(a, nullptr);
    a->trigger();
    EXPECT_TRUE(a->isChecked());
    EXPECT_EQ(win.w.view()->scene().style().colorBy, c) << toString(c);
  }
  // Exclusive: one checked at a time.
  win.w.colorByAction(ColorBy::Spread)->trigger();
  EXPECT_FALSE(win.w.colorByAction(ColorBy::F)->isChecked());
  EXPECT_FALSE(win.w.colorByAction(ColorBy::Evidence)->isChecked());
}

TEST(Uncertainty, RefineWithIcpKeepsThePairsThatWerePicked) {
  Window win(staplerFolder());
  Document* doc = win.doc();
  const GroundTruth& truth = *doc->session()->groundTruth;
  // The user has put the events where they belong and pinned four of them with pairs: the
  // event points (robot frame) and where the truth puts them (model frame).
  doc->setTransform(truth.modelFromRobot, "Move event cloud", "manual");
  const PointCloud c = combinedEventCloud(doc->detection()->clouds);
  ASSERT_GE(c.size(), 8u);
  for (std::size_t i : {std::size_t(0), c.size() / 3, 2 * c.size() / 3, c.size() - 1})
    doc->addPair({c.points[i], (truth.modelFromRobot * c.points[i].homogeneous()).head<3>()});
  doc->waitForIdle();
  QSignalSpy finished(doc, &Document::registrationFinished);
  QSignalSpy failed(doc, &Document::failed);
  win.w.registrationPanel()->refineButton()->click();
  ASSERT_TRUE(waitFor([&] { return (finished.count() > 0 || failed.count() > 0) && !doc->busy(); }));
  ASSERT_NE(doc->registration(), nullptr);
  // The refinement was given the pairs: it reports a residual for each.
  ASSERT_EQ(doc->registration()->pairResiduals.size(), doc->pairs().size());
  const double tolerance = doc->params().registration.pairTolerance;
  for (const PointPair& p : doc->pairs())
    EXPECT_LE(((doc->transform() * p.source.homogeneous()).head<3>() - p.target).norm(), tolerance + 1e-9);
  if (doc->registration()->pairsRefused) {
    // Refused: the transform stays, and the user was told why.
    EXPECT_TRUE(sameMatrix(doc->transform(), truth.modelFromRobot));
    ASSERT_GT(failed.count(), 0);
    EXPECT_TRUE(failed.at(0).at(1).toString().contains("refused"));
  }
}

TEST(Uncertainty, TheDrillDemoIsConfidentAndShowsNoBanner) {
  // The demo (120 trials, seed 1) is confident (actuate-cli process: one hypothesis, nothing
  // unconstrained); the 24-trial drill of the other tests leaves a direction open.
  Window demo(ensureDemoSession(workDir() / "demo"));
  const RegistrationResult* score = demo.doc()->transformScore();
  ASSERT_NE(score, nullptr);
  ASSERT_TRUE(score->confident);
  EXPECT_FALSE(demo.w.uncertaintyBanner()->isVisible());
  EXPECT_TRUE(demo.doc()->nextTouches().empty());
  EXPECT_EQ(demo.w.registrationPanel()->hypothesesTable()->rowCount(), 1);
  EXPECT_TRUE(demo.w.view()->scene().content().unconstrained.empty());
  EXPECT_TRUE(demo.w.registrationPanel()->evaluationText().contains("Confident, and right"))
      << demo.w.registrationPanel()->evaluationText().toStdString();

  Window drill(sessionFolder());
  ASSERT_NE(drill.doc()->transformScore(), nullptr);
  ASSERT_FALSE(drill.doc()->transformScore()->confident);
  EXPECT_TRUE(drill.w.uncertaintyBanner()->isVisible());
  EXPECT_FALSE(drill.doc()->nextTouches().empty());
}

TEST(Uncertainty, TheDemoMovedFiveCentimetresIsJudgedAgainstTheTruth) {
  Window demo(ensureDemoSession(workDir() / "demo"));
  Document* doc = demo.doc();
  Eigen::Matrix4d moved = Eigen::Matrix4d::Identity();
  moved(0, 3) = 0.05;  // 5 cm along the model's x
  doc->setTransform(moved * doc->transform(), "Move event cloud", "manual");
  doc->waitForIdle();
  const RegistrationEvaluation* e = doc->evaluation();
  ASSERT_NE(e, nullptr);
  std::printf("[ figures  ] demo moved 5 cm: %s, %s, %.1f mm off\n", e->confident ? "confident" : "not confident",
              e->right ? "right" : "wrong", e->translationError * 1000);
  EXPECT_FALSE(e->right);
  const bool red = demo.w.registrationPanel()->evaluationText().contains("color:#c00000");
  EXPECT_EQ(red, e->confidentWrong);
  EXPECT_EQ(demo.w.uncertaintyBanner()->isVisible(), !e->confident);
}

}  // namespace
}  // namespace actuate
