// The researcher's labels in the workbench (issue 17), each made through the widget a user
// would use: the Annotation dock's combos, check box and note, a drag of the onset on the
// timeline, a click on a heatmap cell. Each is checked against what it must do to the clouds
// (which trial's point goes where, ground truth from the detection before it), to the density
// (the counts of the model points around the moved point, under the unchanged transform), to
// the undo stack (one step, undone exactly), to the trial table, and against a re-detection
// with other parameters; then the saved project, read back and processed by actuate-cli, gives
// the document's events, clouds and transform.
#include <gtest/gtest.h>

#include <QApplication>
#include <QBrush>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QMouseEvent>
#include <QProcess>
#include <QPushButton>
#include <QTest>
#include <QUndoStack>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "app/gui/AnnotationPanel.h"
#include "app/gui/TrialPanel.h"
#include "io/ProjectFile.h"
#include "io/ResultReader.h"
#include "io/TransformFile.h"
#include "tests/MouseDrag.h"
#include "tests/gui/GuiTestSupport.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

namespace actuate {
namespace {

// The trial table's columns the annotations add (TrialPanel: appended after the others).
constexpr int kTrialColumn = 0, kManualColumn = 7;

struct Window {
  Window() {
    w.setInteractive(false);
    w.resize(1400, 950);
    w.show();
    openAndWait(w, sessionFolder());
    settle();
  }
  // Every job the last edit queued (re-detection, score, density, the timeline) has run.
  void settle() {
    w.document()->waitForIdle();
    for (int i = 0; i < 10; ++i) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    w.document()->waitForIdle();
  }
  // Selects trial `id` in the table and waits for the timeline and the Annotation dock to show it.
  void show(int id) {
    w.selectTrial(id);
    ASSERT_TRUE(waitFor([&] {
      return panel()->trialId() == id && w.timeline()->hasTimeline() &&
             w.timeline()->timeline().current().index == id && !doc()->busy();
    })) << "trial " << id << " not shown";
    settle();
  }
  Document* doc() { return w.document(); }
  AnnotationPanel* panel() { return w.findChild<AnnotationPanel*>(); }
  MainWindow w;
};

int countOf(const std::vector<CloudPoint>& cloud, int trial) {
  return static_cast<int>(std::count_if(cloud.begin(), cloud.end(), [&](const CloudPoint& p) { return p.trial == trial; }));
}

const CloudPoint* pointOf(const std::vector<CloudPoint>& cloud, int trial, int array = -2) {
  for (const CloudPoint& p : cloud)
    if (p.trial == trial && (array == -2 || p.array == array)) return &p;
  return nullptr;
}

const TrialDetection& detectionOf(const Document* doc, int trial) {
  for (const TrialDetection& t : doc->detection()->trials)
    if (t.trial == trial) return t;
  throw std::runtime_error("no trial " + std::to_string(trial));
}

// The trial table's cell (the view's model: sorted and filtered as shown), or an empty string.
QString cell(MainWindow& w, int trial, int column) {
  const auto* m = w.trialTable()->model();
  for (int r = 0; r < m->rowCount(); ++r)
    if (m->index(r, kTrialColumn).data().toInt() == trial) return m->index(r, column).data().toString();
  return {};
}

std::vector<int> shownTrials(MainWindow& w) {
  std::vector<int> out;
  const auto* m = w.trialTable()->model();
  for (int r = 0; r < m->rowCount(); ++r) out.push_back(m->index(r, kTrialColumn).data().toInt());
  std::sort(out.begin(), out.end());
  return out;
}

// How the density around point q (model frame) must change when one event there moves from
// A+ to A- (dPlus = -1, dMinus = +1) or leaves (-1, 0): model points within the radius change by
// exactly that, the others not at all. Points within 0.1 % of the radius are not judged.
void expectDensityShift(const Document* doc, const DensityResult& before, const Eigen::Vector3d& q,
                        int dPlus, int dMinus, int& inside) {
  const DensityResult& after = *doc->density();
  const auto& P = doc->modelCloud().points;
  ASSERT_EQ(after.nPlus.size(), P.size());
  ASSERT_EQ(before.nPlus.size(), P.size());
  const double r = doc->params().density.radius;
  int wrongInside = 0, wrongOutside = 0;
  inside = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const double d = (P[i] - q).norm();
    const long plus = long(after.nPlus[i]) - long(before.nPlus[i]);
    const long minus = long(after.nMinus[i]) - long(before.nMinus[i]);
    if (d < 0.999 * r) {
      ++inside;
      wrongInside += plus != dPlus || minus != dMinus ? 1 : 0;
    } else if (d > 1.001 * r) {
      wrongOutside += plus != 0 || minus != 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(wrongInside, 0) << "of " << inside << " model points within d of the moved point";
  EXPECT_EQ(wrongOutside, 0);
}

Eigen::Vector3d mapped(const Eigen::Matrix4d& T, const Eigen::Vector3d& p) { return (T * p.homogeneous()).head<3>(); }

void drag(QWidget* w, int x0, int x1, int y) { testing::mouseDrag(w, x0, x1, y, 8); }

TEST(Annotations, NotActuatedInTheComboMovesThePointToAMinusAndTheDensityFollowsAsOneUndoStep) {
  Window win;
  Document* doc = win.doc();
  const DetectionResult before = *doc->detection();
  const DensityResult densityBefore = *doc->density();
  const Eigen::Matrix4d T = doc->transform();
  ASSERT_FALSE(before.clouds.positive.empty());
  const CloudPoint moved = before.clouds.positive[before.clouds.positive.size() / 2];
  const int id = moved.trial;
  ASSERT_EQ(countOf(before.clouds.positive, id), 1);
  win.show(id);
  const int steps = doc->undoStack()->count();
  EXPECT_TRUE(win.panel()->actuatedCombo()->itemText(AnnotationPanel::kActuatedDetected).contains("yes"));

  win.panel()->actuatedCombo()->setCurrentIndex(AnnotationPanel::kActuatedNo);
  win.settle();
  ASSERT_EQ(doc->undoStack()->count(), steps + 1);
  EXPECT_EQ(doc->undoStack()->undoText(), QString("Annotate trial %1: not actuated").arg(id));
  ASSERT_EQ(doc->annotations().count(id), 1u);
  EXPECT_TRUE(doc->annotations().at(id).actuated == std::optional<bool>(false));
  EXPECT_FALSE(doc->detectionStale());
  // The trial's point went from A+ to A-, where it is; nothing else moved.
  const DetectionResult& after = *doc->detection();
  EXPECT_EQ(after.clouds.positive.size(), before.clouds.positive.size() - 1);
  EXPECT_EQ(after.clouds.negative.size(), before.clouds.negative.size() + 1);
  EXPECT_EQ(after.clouds.tactile.size(), before.clouds.tactile.size());
  EXPECT_EQ(countOf(after.clouds.positive, id), 0);
  const CloudPoint* now = pointOf(after.clouds.negative, id);
  ASSERT_NE(now, nullptr);
  EXPECT_LT((now->position - moved.position).norm(), 1e-12);
  const TrialDetection& t = detectionOf(doc, id);
  EXPECT_FALSE(t.actuated);
  EXPECT_TRUE(t.actuatedManual);
  EXPECT_TRUE(t.detected.actuated) << "the detector's own verdict is kept beside the manual one";
  EXPECT_TRUE(t.actuationDisagrees());
  // The transform stays; F around the moved point lost one A+ and gained one A-.
  EXPECT_EQ((doc->transform() - T).cwiseAbs().maxCoeff(), 0.0);
  int inside = 0;
  expectDensityShift(doc, densityBefore, mapped(T, moved.position), -1, +1, inside);
  EXPECT_GT(inside, 10) << "the moved point lies on the model";

  // The table: the Manual column names it and says the detector disagrees; the filters find it.
  const QString manual = cell(win.w, id, kManualColumn);
  EXPECT_TRUE(manual.startsWith("actuated")) << manual.toStdString();
  EXPECT_TRUE(manual.contains(QString::fromUtf8("\u2260 detector"))) << manual.toStdString();
  EXPECT_EQ(cell(win.w, id, 2), "no");  // the act. column shows the value in use
  QComboBox* filter = win.w.trialPanel()->categoryFilter();
  filter->setCurrentIndex(1);  // Manual
  EXPECT_EQ(shownTrials(win.w), std::vector<int>{id});
  filter->setCurrentIndex(2);  // Disagreeing
  EXPECT_EQ(shownTrials(win.w), std::vector<int>{id});
  filter->setCurrentIndex(3);  // Excluded
  EXPECT_TRUE(shownTrials(win.w).empty());
  filter->setCurrentIndex(0);
  EXPECT_EQ(static_cast<std::size_t>(win.w.trialTable()->model()->rowCount()), before.trials.size());
  // The timeline says it too.
  EXPECT_TRUE(win.w.timeline()->timeline().current().actuationManual);
  EXPECT_FALSE(win.w.timeline()->timeline().current().actuated);

  // Undo: the clouds and the density as they were.
  doc->undoStack()->undo();
  win.settle();
  EXPECT_TRUE(doc->annotations().empty());
  EXPECT_EQ(doc->detection()->clouds.positive.size(), before.clouds.positive.size());
  EXPECT_EQ(doc->detection()->clouds.negative.size(), before.clouds.negative.size());
  const CloudPoint* back = pointOf(doc->detection()->clouds.positive, id);
  ASSERT_NE(back, nullptr);
  EXPECT_LT((back->position - moved.position).norm(), 1e-12);
  EXPECT_EQ(doc->density()->nPlus, densityBefore.nPlus);
  EXPECT_EQ(doc->density()->nMinus, densityBefore.nMinus);
  EXPECT_TRUE(cell(win.w, id, kManualColumn).isEmpty());
  EXPECT_EQ(win.panel()->actuatedCombo()->currentIndex(), AnnotationPanel::kActuatedDetected);
  // The same choice again is a no-op for the undo stack only once it changes something.
  const int count = doc->undoStack()->count();
  win.panel()->actuatedCombo()->setCurrentIndex(AnnotationPanel::kActuatedDetected);
  EXPECT_EQ(doc->undoStack()->count(), count);
}

TEST(Annotations, ExcludeAndNoteInTheDockLeaveTheTrialOutAndShowInTheTable) {
  Window win;
  Document* doc = win.doc();
  const DetectionResult before = *doc->detection();
  const DensityResult densityBefore = *doc->density();
  const Eigen::Matrix4d T = doc->transform();
  // A trial with touch events and an A point.
  int id = -1;
  for (const TrialDetection& t : before.trials)
    if (countOf(before.clouds.tactile, t.trial) > 0 &&
        countOf(before.clouds.positive, t.trial) + countOf(before.clouds.negative, t.trial) == 1) {
      id = t.trial;
      break;
    }
  ASSERT_GE(id, 0);
  const bool wasPositive = countOf(before.clouds.positive, id) == 1;
  const CloudPoint a = *pointOf(wasPositive ? before.clouds.positive : before.clouds.negative, id);
  win.show(id);
  const int steps = doc->undoStack()->count();

  win.panel()->excludeBox()->click();
  win.settle();
  ASSERT_EQ(doc->undoStack()->count(), steps + 1);
  EXPECT_EQ(doc->undoStack()->undoText(), QString("Annotate trial %1: excluded").arg(id));
  const DetectionResult& after = *doc->detection();
  EXPECT_EQ(countOf(after.clouds.tactile, id) + countOf(after.clouds.positive, id) + countOf(after.clouds.negative, id), 0);
  EXPECT_EQ(after.clouds.tactile.size(), before.clouds.tactile.size() - static_cast<std::size_t>(countOf(before.clouds.tactile, id)));
  EXPECT_EQ(after.clouds.positive.size() + after.clouds.negative.size(),
            before.clouds.positive.size() + before.clouds.negative.size() - 1);
  EXPECT_TRUE(detectionOf(doc, id).excluded);
  int inside = 0;
  expectDensityShift(doc, densityBefore, mapped(T, a.position), wasPositive ? -1 : 0, wasPositive ? 0 : -1, inside);
  EXPECT_GT(inside, 10);
  EXPECT_EQ(cell(win.w, id, kManualColumn), "excluded");
  win.w.trialPanel()->categoryFilter()->setCurrentIndex(3);
  EXPECT_EQ(shownTrials(win.w), std::vector<int>{id});
  win.w.trialPanel()->categoryFilter()->setCurrentIndex(0);
  // Greyed in the table.
  const auto* m = win.w.trialTable()->model();
  for (int r = 0; r < m->rowCount(); ++r)
    if (m->index(r, kTrialColumn).data().toInt() == id) {
      EXPECT_EQ(m->index(r, kTrialColumn).data(Qt::ForegroundRole).value<QBrush>().color(), QColor(150, 150, 150));
    }
  EXPECT_TRUE(win.w.timeline()->timeline().current().excluded);

  // The note: committed when editing finishes (Return), one more step; the clouds stay.
  QLineEdit* note = win.panel()->noteEdit();
  note->setFocus();
  note->setText("the arm slipped");
  QTest::keyClick(note, Qt::Key_Return);
  win.settle();
  ASSERT_EQ(doc->undoStack()->count(), steps + 2);
  EXPECT_EQ(doc->annotations().at(id).note, "the arm slipped");
  EXPECT_TRUE(doc->annotations().at(id).excluded());
  EXPECT_EQ(cell(win.w, id, kManualColumn), QString::fromUtf8("excluded \u201cthe arm slipped\u201d"));
  EXPECT_EQ(doc->detection()->clouds.tactile.size(), after.clouds.tactile.size());

  // Two undos: the note, then the exclusion; everything as it was.
  doc->undoStack()->undo();
  win.settle();
  EXPECT_TRUE(doc->annotations().at(id).note.empty());
  doc->undoStack()->undo();
  win.settle();
  EXPECT_TRUE(doc->annotations().empty());
  EXPECT_EQ(doc->detection()->clouds.tactile.size(), before.clouds.tactile.size());
  EXPECT_EQ(countOf(doc->detection()->clouds.tactile, id), countOf(before.clouds.tactile, id));
  EXPECT_EQ(doc->density()->nPlus, densityBefore.nPlus);
  EXPECT_EQ(doc->density()->nMinus, densityBefore.nMinus);
  EXPECT_FALSE(win.panel()->excludeBox()->isChecked());
  EXPECT_TRUE(win.panel()->noteEdit()->text().isEmpty());
}

TEST(Annotations, DraggingTheOnsetAndClickingAHeatmapCellSetManualValues) {
  Window win;
  Document* doc = win.doc();
  const DetectionResult before = *doc->detection();
  const CloudPoint aPoint = before.clouds.positive.front();
  const int id = aPoint.trial;
  win.show(id);
  TimelineView* tv = win.w.timeline();
  ASSERT_GT(tv->width(), 300);
  const TimelineTrial shown = tv->timeline().current();  // a copy: the view gets a new timeline
  ASSERT_TRUE(shown.actuated);
  ASSERT_FALSE(shown.actuationManual);
  const QRectF spec = tv->spectrogramRect();
  const double perPixel = (tv->viewRange().second - tv->viewRange().first) / spec.width();
  const int x = static_cast<int>(std::floor(tv->xAtTime(shown.actuationTime)));
  const int to = x + 40 < spec.right() - 2 ? x + 40 : x - 40;
  const double expected = tv->timeAtX(to);
  const int steps = doc->undoStack()->count();
  drag(tv, x + 1, to, int(spec.center().y()));
  win.settle();
  ASSERT_EQ(doc->undoStack()->count(), steps + 1);
  EXPECT_TRUE(doc->undoStack()->undoText().startsWith(QString("Annotate trial %1: onset at").arg(id)))
      << doc->undoStack()->undoText().toStdString();
  ASSERT_EQ(doc->annotations().count(id), 1u);
  const TrialAnnotation& a = doc->annotations().at(id);
  ASSERT_TRUE(a.actuationTime.has_value());
  EXPECT_NEAR(*a.actuationTime, expected, perPixel);
  const TrialDetection& t = detectionOf(doc, id);
  EXPECT_TRUE(t.actuated);
  EXPECT_TRUE(t.actuatedManual);
  EXPECT_EQ(t.actuationTime, *a.actuationTime);
  EXPECT_EQ(t.detected.actuationTime, shown.actuationTime);
  // Still actuated: the A point stays in A+.
  EXPECT_EQ(doc->detection()->clouds.positive.size(), before.clouds.positive.size());
  ASSERT_NE(pointOf(doc->detection()->clouds.positive, id), nullptr);
  // The timeline shows the manual onset in the manual colour, and the dock shows its time.
  const TimelineTrial& marked = tv->timeline().current();
  ASSERT_TRUE(marked.actuationManual);
  EXPECT_EQ(marked.actuationTime, *a.actuationTime);
  EXPECT_EQ(marked.detectedActuationTime, shown.actuationTime);
  const QImage img = tv->renderToImage(tv->size()).convertToFormat(QImage::Format_RGB32);
  const int xm = static_cast<int>(std::floor(tv->xAtTime(marked.actuationTime)));
  EXPECT_EQ(QColor(img.pixel(xm, int(spec.center().y()))), TimelineView::manualColor());
  EXPECT_TRUE(win.panel()->onsetLabel()->text().contains(QString::number(*a.actuationTime, 'f', 3)))
      << win.panel()->onsetLabel()->text().toStdString();
  EXPECT_TRUE(cell(win.w, id, kManualColumn).startsWith("actuated"));

  // A click on a heatmap cell of an array: a manual touch of it at the frame's time, and a T
  // point of that array and trial at that time. The cursor first, by a click on the timeline
  // in the localization stage (away from the marks).
  TactileHeatmapView* heat = win.w.heatmap();
  const Session& session = *doc->session();
  const std::size_t array = session.arrays.size() - 1;
  const std::string name = session.arrays[array].name;
  std::size_t position = 0;
  for (std::size_t i = 0; i < session.trials.size(); ++i)
    if (session.trials[i].index == id) position = i;
  const double at = session.trials[position].localizeStart +
                    0.7 * (session.trials[position].localizeEnd - session.trials[position].localizeStart);
  const int xc = static_cast<int>(std::floor(tv->xAtTime(at)));
  QTest::mouseClick(tv, Qt::LeftButton, Qt::NoModifier, QPoint(xc, int(spec.center().y())));
  ASSERT_TRUE(waitFor([&] { return heat->hasFrame() && std::abs(heat->frame().time - tv->cursorTime()) < 1e-12; }));
  ASSERT_EQ(doc->undoStack()->count(), steps + 1) << "moving the cursor edits nothing";
  const double frameTime = heat->frame().time;
  const QRectF c = heat->cellRect(static_cast<int>(array), 0);
  ASSERT_FALSE(c.isEmpty());
  QTest::mouseClick(heat, Qt::LeftButton, Qt::NoModifier, c.center().toPoint());
  win.settle();
  ASSERT_EQ(doc->undoStack()->count(), steps + 2);
  EXPECT_EQ(doc->undoStack()->undoText(),
            QString("Annotate trial %1: %2: touch at %3 s").arg(id).arg(QString::fromStdString(name)).arg(frameTime, 0, 'f', 3));
  const auto touch = doc->annotations().at(id).touches.find(name);
  ASSERT_NE(touch, doc->annotations().at(id).touches.end());
  ASSERT_TRUE(touch->second.has_value());
  EXPECT_EQ(*touch->second, frameTime);
  const CloudPoint* tp = pointOf(doc->detection()->clouds.tactile, id, static_cast<int>(array));
  ASSERT_NE(tp, nullptr) << "the manual touch's T point";
  EXPECT_EQ(tp->time, frameTime);
  const TrialDetection& tt = detectionOf(doc, id);
  EXPECT_TRUE(tt.touchManual.at(array));
  EXPECT_TRUE(tt.touches.at(array).touched);
  EXPECT_EQ(tt.touches.at(array).time, frameTime);
  EXPECT_TRUE(cell(win.w, id, kManualColumn).contains(QString::fromStdString(name)));
  EXPECT_EQ(win.panel()->touchCombo(array)->currentIndex(), AnnotationPanel::kTouchAt);
  EXPECT_NEAR(win.panel()->touchTime(array)->value(), frameTime, 5e-4);
  // The timeline marks the touch as manual.
  EXPECT_TRUE(tv->timeline().current().touches.at(array).manual);
  // Undo takes the touch back, then the onset.
  doc->undoStack()->undo();
  win.settle();
  EXPECT_EQ(doc->annotations().at(id).touches.count(name), 0u);
  doc->undoStack()->undo();
  win.settle();
  EXPECT_TRUE(doc->annotations().empty());
  EXPECT_EQ(detectionOf(doc, id).actuationTime, shown.actuationTime);
  EXPECT_EQ(doc->detection()->clouds.tactile.size(), before.clouds.tactile.size());
}

TEST(Annotations, ASigmaChangeKeepsEveryAnnotationAndReDetectsTheRest) {
  Window win;
  Document* doc = win.doc();
  const CloudPoint moved = doc->detection()->clouds.positive.front();
  const int id = moved.trial;
  win.show(id);
  win.panel()->actuatedCombo()->setCurrentIndex(AnnotationPanel::kActuatedNo);
  win.settle();
  const Annotations kept = doc->annotations();
  ASSERT_EQ(kept.size(), 1u);
  const DetectionResult before = *doc->detection();
  // Audio sigma far up: the detector's verdicts and onsets change.
  PipelineParams params = doc->params();
  params.detection.audio.sigma *= 2.5;
  doc->setParams(params, "Audio sigma");
  win.settle();
  EXPECT_TRUE(doc->annotations() == kept);
  EXPECT_FALSE(doc->detectionStale());
  // Ground truth: the detector on its own with the new parameters.
  EventDetector plain(*doc->session());
  const DetectionResult truth = plain.detect(params.detection);
  const DetectionResult& now = *doc->detection();
  ASSERT_EQ(now.trials.size(), truth.trials.size());
  int changed = 0;
  for (std::size_t i = 0; i < now.trials.size(); ++i) {
    const TrialDetection& t = now.trials[i];
    const TrialDetection& g = truth.trials[i];
    changed += before.trials[i].detected.actuated != g.actuated ||
                       before.trials[i].detected.actuationTime != g.actuationTime
                   ? 1
                   : 0;
    EXPECT_EQ(t.detected.actuated, g.actuated) << "trial " << t.trial;
    if (t.trial == id) {
      EXPECT_FALSE(t.actuated) << "the manual label stays";
      EXPECT_TRUE(t.actuatedManual);
      EXPECT_EQ(t.actuationDisagrees(), g.actuated);
    } else {
      EXPECT_EQ(t.actuated, g.actuated) << "trial " << t.trial;
      if (g.actuated) {
        EXPECT_EQ(t.actuationTime, g.actuationTime) << "trial " << t.trial;
      }
      EXPECT_FALSE(t.anyManual());
    }
  }
  EXPECT_GT(changed, 0) << "choose a sigma that changes the detector's results";
  EXPECT_EQ(countOf(now.clouds.positive, id), 0);
  EXPECT_EQ(countOf(now.clouds.negative, id), 1);
  // The table says whether the detector still disagrees.
  EXPECT_EQ(cell(win.w, id, kManualColumn).contains(QString::fromUtf8("\u2260")), detectionOf(doc, id).actuationDisagrees());
  // Undoing the parameter change keeps the annotation too.
  doc->undoStack()->undo();
  win.settle();
  EXPECT_TRUE(doc->annotations() == kept);
  EXPECT_EQ(doc->detection()->clouds.negative.size(), before.clouds.negative.size());
}

TEST(Annotations, TheSavedProjectReadsBackAndActuateCliGivesTheSameResults) {
  Window win;
  Document* doc = win.doc();
  const Session& session = *doc->session();
  const DetectionResult before = *doc->detection();
  ASSERT_GE(before.clouds.positive.size(), 2u);
  // Three trials, each labelled through the dock.
  const int notActuated = before.clouds.positive.front().trial;
  const int excluded = before.clouds.positive.back().trial;
  int touched = -1;
  for (const TrialDetection& t : before.trials)
    if (t.trial != notActuated && t.trial != excluded) touched = t.trial;
  ASSERT_GE(touched, 0);
  win.show(notActuated);
  win.panel()->actuatedCombo()->setCurrentIndex(AnnotationPanel::kActuatedNo);
  win.settle();
  win.show(excluded);
  win.panel()->excludeBox()->click();
  win.settle();
  QLineEdit* note = win.panel()->noteEdit();
  note->setText("probe slipped");
  QTest::keyClick(note, Qt::Key_Return);
  win.settle();
  win.show(touched);
  // Array 0: no touch; array 1: a touch at a time typed in.
  const std::size_t last = session.arrays.size() - 1;
  win.panel()->touchCombo(0)->setCurrentIndex(AnnotationPanel::kTouchNone);
  win.settle();
  std::size_t position = 0;
  for (std::size_t i = 0; i < session.trials.size(); ++i)
    if (session.trials[i].index == touched) position = i;
  const double typed = std::round((session.trials[position].localizeStart + 0.5) * 1000) / 1000;
  // "At time" (one step, at the time shown), then the time typed in and Return (another).
  win.panel()->touchCombo(last)->setCurrentIndex(AnnotationPanel::kTouchAt);
  win.settle();
  QDoubleSpinBox* spin = win.panel()->touchTime(last);
  ASSERT_TRUE(spin->isEnabled());
  spin->setFocus();
  spin->setValue(typed);
  QTest::keyClick(spin, Qt::Key_Return);
  win.settle();
  ASSERT_EQ(doc->annotations().size(), 3u);
  const TrialAnnotation& ta = doc->annotations().at(touched);
  ASSERT_EQ(ta.touches.size(), 2u);
  EXPECT_FALSE(ta.touches.at(session.arrays[0].name).has_value());
  EXPECT_TRUE(ta.touches.at(session.arrays[last].name) == std::optional<double>(typed));
  EXPECT_EQ(countOf(doc->detection()->clouds.tactile, excluded), 0);
  EXPECT_EQ(pointOf(doc->detection()->clouds.tactile, touched, 0), nullptr);
  ASSERT_NE(pointOf(doc->detection()->clouds.tactile, touched, static_cast<int>(last)), nullptr);

  // Saved as File > Save saves it; read back, the same annotations.
  const fs::path file = workDir() / "annotated.actuate.json";
  ASSERT_TRUE(win.w.saveProject(QString::fromStdString(file.string())));
  const Project project = readProject(file);
  EXPECT_TRUE(project.annotations == doc->annotations()) << project.annotations.size();

  // actuate-cli process on it: the same events, clouds and transform.
  const fs::path out = workDir() / "annotated-out";
  QProcess cli;
  cli.start(ACTUATE_CLI, {"process", "--project", QString::fromStdString(file.string()), "--out",
                          QString::fromStdString(out.string()), "--quiet"});
  ASSERT_TRUE(cli.waitForFinished(180000));
  ASSERT_EQ(cli.exitCode(), 0) << cli.readAllStandardError().toStdString();
  const Eigen::Matrix4d T = doc->transform();
  EXPECT_LT((readTransformFile(out / "transform.json") - T).cwiseAbs().maxCoeff(), 1e-12);
  const DetectionResult events = readEventsCsv(session, out / "events.csv");
  const DetectionResult& mine = *doc->detection();
  ASSERT_EQ(events.trials.size(), mine.trials.size());
  for (std::size_t i = 0; i < mine.trials.size(); ++i) {
    const TrialDetection& c = events.trials[i];
    const TrialDetection& g = mine.trials[i];
    EXPECT_EQ(c.trial, g.trial);
    EXPECT_EQ(c.actuated, g.actuated) << "trial " << g.trial;
    if (g.actuated) {
      EXPECT_NEAR(c.actuationTime, g.actuationTime, 1e-9) << "trial " << g.trial;
    }
    EXPECT_EQ(c.actuatedManual, g.actuatedManual) << "trial " << g.trial;
    EXPECT_EQ(c.excluded, g.excluded) << "trial " << g.trial;
    ASSERT_EQ(c.touches.size(), g.touches.size());
    for (std::size_t a = 0; a < g.touches.size(); ++a) {
      EXPECT_EQ(c.touches[a].touched, g.touches[a].touched) << "trial " << g.trial << " array " << a;
      if (g.touches[a].touched) {
        EXPECT_NEAR(c.touches[a].time, g.touches[a].time, 1e-9);
      }
      EXPECT_EQ(c.touchManual.at(a), g.touchManual.at(a)) << "trial " << g.trial << " array " << a;
    }
  }
  EXPECT_TRUE(events.trials[position].touchManual.at(last));
  // The clouds, in the model frame, point for point (matched by trial and array).
  auto expectSameCloud = [&](const std::vector<CloudPoint>& ours, const char* ply) {
    const EventCloud theirs = readEventCloudPly(out / ply);
    ASSERT_EQ(theirs.points.size(), ours.size()) << ply;
    ASSERT_EQ(theirs.trial.size(), ours.size()) << ply;
    std::vector<std::tuple<int, int, Eigen::Vector3d>> a, b;
    for (const CloudPoint& p : ours) a.emplace_back(p.trial, p.array, mapped(T, p.position));
    for (std::size_t i = 0; i < theirs.points.size(); ++i)
      b.emplace_back(theirs.trial[i], theirs.array.empty() ? -1 : theirs.array[i], theirs.points[i]);
    auto byKey = [](const auto& x, const auto& y) {
      return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
    };
    std::stable_sort(a.begin(), a.end(), byKey);
    std::stable_sort(b.begin(), b.end(), byKey);
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(std::get<0>(a[i]), std::get<0>(b[i])) << ply;
      EXPECT_EQ(std::get<1>(a[i]), std::get<1>(b[i])) << ply;
      worst = std::max(worst, (std::get<2>(a[i]) - std::get<2>(b[i])).norm());
    }
    EXPECT_LT(worst, 1e-9) << ply;
  };
  expectSameCloud(mine.clouds.tactile, "T.ply");
  expectSameCloud(mine.clouds.positive, "A_plus.ply");
  expectSameCloud(mine.clouds.negative, "A_minus.ply");
  EXPECT_EQ(countOf(mine.clouds.negative, notActuated), 1);

  // The project opened again applies them: the same clouds.
  Window other;
  QSignalSpy loaded(&other.w, &MainWindow::sessionLoaded);
  other.w.openPath(QString::fromStdString(file.string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(waitFor([&] { return !other.doc()->busy() && other.doc()->density() && !other.doc()->detectionStale(); }));
  other.settle();
  EXPECT_TRUE(other.doc()->annotations() == doc->annotations());
  EXPECT_EQ(other.doc()->detection()->clouds.tactile.size(), mine.clouds.tactile.size());
  EXPECT_EQ(other.doc()->detection()->clouds.positive.size(), mine.clouds.positive.size());
  EXPECT_EQ(other.doc()->detection()->clouds.negative.size(), mine.clouds.negative.size());
  EXPECT_FALSE(other.doc()->isModified());
}

TEST(Annotations, AProjectAnnotationTheSessionCannotHaveIsReportedNotApplied) {
  Window win;
  Document* doc = win.doc();
  Project p = doc->toProject();
  TrialAnnotation bad;
  bad.trial = doc->session()->trials.front().index;
  bad.touches["f9"] = 1.0;  // the drill has no array f9
  p.annotations[bad.trial] = bad;
  QSignalSpy failed(doc, &Document::failed);
  doc->applyProject(p, false);
  win.settle();
  ASSERT_EQ(failed.size(), 1);
  EXPECT_TRUE(failed.at(0).at(1).toString().contains("f9")) << failed.at(0).at(1).toString().toStdString();
  EXPECT_TRUE(doc->annotations().empty());
  EXPECT_NE(doc->detection(), nullptr);
}

}  // namespace
}  // namespace actuate
