// widgets/ParametersPanel on Qt's offscreen platform: the standard-deviation floors are there,
// committed edits are separate undo steps while the steps of one drag merge, and Undo/Redo keys
// reach the window's actions while a spin box has focus.
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QKeyEvent>
#include <QKeySequence>
#include <QMainWindow>
#include <QMenu>
#include <QMenuBar>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QTest>
#include <memory>
#include <vector>

#include "WidgetTestSupport.h"
#include "widgets/ParametersPanel.h"

namespace actuate {
namespace {

// One edited() signal: what changed, with which merge id.
struct Edit {
  PipelineParams params;
  QString what;
  int mergeId = 0;
};

class PanelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::ensureApplication();
    panel = std::make_unique<ParametersPanel>();
    QObject::connect(panel.get(), &ParametersPanel::edited,
                     [this](const PipelineParams& p, const QString& what, int id) {
                       edits.push_back({p, what, id});
                     });
    panel->resize(420, 900);
    panel->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(panel.get()));
    panel->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(panel.get()));  // focus moves only in an active one
  }
  QDoubleSpinBox* doubleBox(const QString& label) {
    return qobject_cast<QDoubleSpinBox*>(panel->editor(label));
  }
  // Types `text` into the box and presses Enter: one committed edit.
  void typeAndEnter(QDoubleSpinBox* box, const QString& text) {
    box->setFocus();
    box->selectAll();
    QTest::keyClicks(box, text);
    QTest::keyClick(box, Qt::Key_Return);
  }
  std::unique_ptr<ParametersPanel> panel;
  std::vector<Edit> edits;
};

TEST_F(PanelTest, HasTheStandardDeviationFloorsWithTheirUnits) {
  QDoubleSpinBox* audio = doubleBox("Audio std floor dB");
  QDoubleSpinBox* tactile = doubleBox("Tactile std floor raw units");
  ASSERT_NE(audio, nullptr);
  ASSERT_NE(tactile, nullptr);
  // The defaults shown; the tooltips say the unit and what the floor does.
  EXPECT_DOUBLE_EQ(audio->value(), DetectionParams{}.audio.stdFloor);
  EXPECT_DOUBLE_EQ(tactile->value(), DetectionParams{}.tactile.stdFloor);
  EXPECT_TRUE(audio->toolTip().contains("dB")) << audio->toolTip().toStdString();
  EXPECT_TRUE(audio->toolTip().contains("standard-deviation floor"));
  EXPECT_TRUE(tactile->toolTip().contains("raw reading units")) << tactile->toolTip().toStdString();
  EXPECT_TRUE(tactile->toolTip().contains("standard-deviation floor"));
  // An edit reaches the field (and only it), and setParams shows a value.
  typeAndEnter(audio, "1.25");
  ASSERT_EQ(edits.size(), 1u);
  EXPECT_EQ(edits.back().what, "Audio std floor dB");
  EXPECT_DOUBLE_EQ(edits.back().params.detection.audio.stdFloor, 1.25);
  EXPECT_DOUBLE_EQ(edits.back().params.detection.tactile.stdFloor,
                   DetectionParams{}.tactile.stdFloor);
  typeAndEnter(tactile, "3.5");
  ASSERT_EQ(edits.size(), 2u);
  EXPECT_DOUBLE_EQ(edits.back().params.detection.tactile.stdFloor, 3.5);
  PipelineParams shown;
  shown.detection.tactile.stdFloor = 7.0;
  panel->setParams(shown);
  EXPECT_DOUBLE_EQ(tactile->value(), 7.0);
  EXPECT_DOUBLE_EQ(audio->value(), DetectionParams{}.audio.stdFloor);
  EXPECT_EQ(edits.size(), 2u);  // showing emits nothing
}

// Issue 16: the pairs' weight and tolerance of a seeded refinement, in the registration group.
TEST_F(PanelTest, HasThePairSigmaAndToleranceOfTheRefinement) {
  QDoubleSpinBox* sigma = doubleBox("Pair sigma m");
  QDoubleSpinBox* tolerance = doubleBox("Pair tolerance m");
  ASSERT_NE(sigma, nullptr);
  ASSERT_NE(tolerance, nullptr);
  EXPECT_DOUBLE_EQ(sigma->value(), RegistrationParams{}.pairSigma);
  EXPECT_DOUBLE_EQ(tolerance->value(), RegistrationParams{}.pairTolerance);
  EXPECT_GT(sigma->minimum(), 0.0);  // the JSON refuses 0 too
  EXPECT_GT(tolerance->minimum(), 0.0);
  typeAndEnter(sigma, "0.0015");
  ASSERT_EQ(edits.size(), 1u);
  EXPECT_EQ(edits.back().what, "Pair sigma m");
  EXPECT_DOUBLE_EQ(edits.back().params.registration.pairSigma, 0.0015);
  EXPECT_DOUBLE_EQ(edits.back().params.registration.pairTolerance, RegistrationParams{}.pairTolerance);
  typeAndEnter(tolerance, "0.012");
  ASSERT_EQ(edits.size(), 2u);
  EXPECT_DOUBLE_EQ(edits.back().params.registration.pairTolerance, 0.012);
  PipelineParams shown;
  shown.registration.pairSigma = 0.002;
  panel->setParams(shown);
  EXPECT_DOUBLE_EQ(sigma->value(), 0.002);
}

TEST_F(PanelTest, AudioRuleIsSelectableAndResetGivesThePapersRule) {
  auto* rule = qobject_cast<QComboBox*>(panel->editor("Audio rule"));
  auto* n = qobject_cast<QSpinBox*>(panel->editor("Transient n"));
  auto* m = qobject_cast<QSpinBox*>(panel->editor("Transient m"));
  ASSERT_NE(rule, nullptr);
  ASSERT_NE(n, nullptr);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(rule->currentIndex(), 0);  // the paper's rule shown by default
  // Each rule's own fields are editable only under it.
  QWidget* paperN = panel->editor("Audio n");
  ASSERT_NE(paperN, nullptr);
  EXPECT_TRUE(paperN->isEnabled());
  EXPECT_FALSE(n->isEnabled());
  EXPECT_FALSE(m->isEnabled());
  EXPECT_TRUE(rule->toolTip().contains("Transient")) << rule->toolTip().toStdString();
  rule->setCurrentIndex(1);
  ASSERT_EQ(edits.size(), 1u);
  EXPECT_EQ(edits.back().what, "Audio rule");
  EXPECT_EQ(edits.back().params.detection.audioRule, AudioRule::Transient);
  EXPECT_EQ(edits.back().params.detection.audio.n, DetectionParams{}.audio.n);
  EXPECT_FALSE(paperN->isEnabled());
  EXPECT_TRUE(n->isEnabled());
  EXPECT_TRUE(m->isEnabled());
  m->setValue(4);
  ASSERT_EQ(edits.size(), 2u);
  EXPECT_EQ(edits.back().params.detection.transient.m, 4);
  EXPECT_EQ(edits.back().params.detection.audioRule, AudioRule::Transient);
  // setParams shows a project's rule without emitting.
  PipelineParams shown;
  shown.detection.audioRule = AudioRule::Transient;
  shown.detection.transient = {2, 3};
  panel->setParams(shown);
  EXPECT_EQ(rule->currentIndex(), 1);
  EXPECT_EQ(n->value(), 2);
  EXPECT_EQ(m->value(), 3);
  EXPECT_EQ(edits.size(), 2u);
  QAbstractButton* reset = nullptr;
  for (auto* b : panel->findChildren<QAbstractButton*>())
    if (b->text() == "Reset to paper defaults") reset = b;
  ASSERT_NE(reset, nullptr);
  reset->click();
  EXPECT_EQ(rule->currentIndex(), 0);
  EXPECT_EQ(edits.back().params.detection.audioRule, AudioRule::Paper);
  EXPECT_TRUE(paperN->isEnabled());
  EXPECT_FALSE(n->isEnabled());
}

// Enter, re-detection, Enter again: two undo steps, so two merge ids.
TEST_F(PanelTest, TwoCommittedEditsOfOneFieldCarryDifferentMergeIds) {
  QDoubleSpinBox* sigma = doubleBox("Audio sigma");
  ASSERT_NE(sigma, nullptr);
  typeAndEnter(sigma, "3.1");
  typeAndEnter(sigma, "3.4");
  ASSERT_EQ(edits.size(), 2u);
  EXPECT_DOUBLE_EQ(edits[0].params.detection.audio.sigma, 3.1);
  EXPECT_DOUBLE_EQ(edits[1].params.detection.audio.sigma, 3.4);
  EXPECT_GE(edits[0].mergeId, 0);
  EXPECT_GE(edits[1].mergeId, 0);
  EXPECT_NE(edits[0].mergeId, edits[1].mergeId);
  // Focus leaving the box commits too.
  QDoubleSpinBox* other = doubleBox("Tactile background s");
  ASSERT_NE(other, nullptr);
  sigma->setFocus();
  ASSERT_TRUE(QTest::qWaitFor([&] { return sigma->hasFocus(); }));
  sigma->selectAll();
  QTest::keyClicks(sigma, "2.9");
  other->setFocus();
  ASSERT_TRUE(QTest::qWaitFor([&] { return other->hasFocus(); }));
  typeAndEnter(sigma, "2.7");
  ASSERT_EQ(edits.size(), 4u);
  EXPECT_DOUBLE_EQ(edits[2].params.detection.audio.sigma, 2.9);
  EXPECT_DOUBLE_EQ(edits[3].params.detection.audio.sigma, 2.7);
  EXPECT_NE(edits[2].mergeId, edits[3].mergeId);
  // Each toggle of a check box is its own step too.
  auto* oneSided = qobject_cast<QAbstractButton*>(panel->editor("Audio one-sided"));
  ASSERT_NE(oneSided, nullptr);
  const std::size_t before = edits.size();
  oneSided->click();
  oneSided->click();
  ASSERT_EQ(edits.size(), before + 2);
  EXPECT_NE(edits[before].mergeId, edits[before + 1].mergeId);
}

// The steps of one slider drag are one undo step; the next drag is another.
TEST_F(PanelTest, TheStepsOfOneDragShareAMergeId) {
  QDoubleSpinBox* sigma = doubleBox("Tactile sigma");
  ASSERT_NE(sigma, nullptr);
  auto* slider = sigma->parentWidget()->findChild<QSlider*>();
  ASSERT_NE(slider, nullptr);
  // QSlider's own mouse handling: press (setSliderDown), moves (setSliderPosition), release.
  auto drag = [&](std::initializer_list<int> positions) {
    slider->setSliderDown(true);
    for (int p : positions) slider->setSliderPosition(p);
    slider->setSliderDown(false);
  };
  drag({26, 27, 28, 29});
  ASSERT_EQ(edits.size(), 4u);
  EXPECT_NEAR(edits.back().params.detection.tactile.sigma, 2.9, 1e-9);
  for (const Edit& e : edits) EXPECT_EQ(e.mergeId, edits.front().mergeId);
  drag({30, 31});
  ASSERT_EQ(edits.size(), 6u);
  EXPECT_EQ(edits[4].mergeId, edits[5].mergeId);
  EXPECT_NE(edits[4].mergeId, edits[0].mergeId);
  // A committed typed edit after a drag is a step of its own.
  typeAndEnter(sigma, "4.5");
  ASSERT_EQ(edits.size(), 7u);
  EXPECT_NE(edits[6].mergeId, edits[5].mergeId);
}

// An arrow key held steps the box with auto-repeated presses: one undo step, ended by the
// release; pressing it again starts another.
TEST_F(PanelTest, AnArrowHeldIsOneEditAndItsReleaseEndsIt) {
  QDoubleSpinBox* sigma = doubleBox("Audio sigma");
  ASSERT_NE(sigma, nullptr);
  sigma->setFocus();
  auto key = [&](QEvent::Type type, bool autoRepeat) {
    QKeyEvent e(type, Qt::Key_Up, Qt::NoModifier, QString(), autoRepeat);
    QApplication::sendEvent(sigma, &e);
  };
  key(QEvent::KeyPress, false);
  key(QEvent::KeyRelease, true);  // auto-repeat sends release and press pairs
  key(QEvent::KeyPress, true);
  key(QEvent::KeyRelease, true);
  key(QEvent::KeyPress, true);
  key(QEvent::KeyRelease, false);
  // Qt steps once per press, and once more when auto-repeat starts: at least three steps.
  const std::size_t held = edits.size();
  ASSERT_GE(held, 3u);
  EXPECT_GT(edits.back().params.detection.audio.sigma, 2.75);
  for (const Edit& e : edits) EXPECT_EQ(e.mergeId, edits.front().mergeId);
  key(QEvent::KeyPress, false);
  key(QEvent::KeyRelease, false);
  ASSERT_EQ(edits.size(), held + 1);
  EXPECT_NE(edits.back().mergeId, edits.front().mergeId);
}

// The first key of a standard sequence, as QTest::keyClick takes it.
void clickSequence(QWidget* w, QKeySequence::StandardKey which) {
  const QList<QKeySequence> bindings = QKeySequence::keyBindings(which);
  ASSERT_FALSE(bindings.isEmpty());
  const int combined = bindings.front()[0];
  QTest::keyClick(w, static_cast<Qt::Key>(combined & ~Qt::KeyboardModifierMask),
                  static_cast<Qt::KeyboardModifiers>(combined & Qt::KeyboardModifierMask));
}

TEST(ParametersPanel, UndoAndRedoReachTheWindowWhileASpinBoxHasFocus) {
  testing::ensureApplication();
  QMainWindow window;
  QMenu* edit = window.menuBar()->addMenu("Edit");
  QAction* undo = edit->addAction("Undo");
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = edit->addAction("Redo");
  redo->setShortcut(QKeySequence::Redo);
  auto* panel = new ParametersPanel(&window);
  window.setCentralWidget(panel);
  window.resize(500, 900);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  window.activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(&window));
  QSignalSpy undone(undo, &QAction::triggered), redone(redo, &QAction::triggered);
  for (const char* label : {"Audio sigma", "Tactile std floor raw units", "Tactile n"}) {
    SCOPED_TRACE(label);
    QWidget* box = panel->editor(label);
    ASSERT_NE(box, nullptr);
    box->setFocus();
    ASSERT_TRUE(QTest::qWaitFor([&] { return box->hasFocus(); }));
    const int u = undone.count(), r = redone.count();
    clickSequence(box, QKeySequence::Undo);
    EXPECT_EQ(undone.count(), u + 1);
    clickSequence(box, QKeySequence::Redo);
    EXPECT_EQ(redone.count(), r + 1);
  }
  // Other keys still edit the box: typing and Enter change the value.
  auto* sigma = qobject_cast<QDoubleSpinBox*>(panel->editor("Audio sigma"));
  sigma->setFocus();
  sigma->selectAll();
  QTest::keyClicks(sigma, "3.3");
  QTest::keyClick(sigma, Qt::Key_Return);
  EXPECT_DOUBLE_EQ(sigma->value(), 3.3);
}

}  // namespace
}  // namespace actuate
