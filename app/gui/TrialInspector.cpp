#include "app/gui/TrialInspector.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>
#include <cmath>

#include "app/gui/AnnotationPanel.h"
#include "app/gui/Document.h"
#include "app/gui/Feedback.h"
#include "model/Error.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

namespace actuate {

TrialInspector::TrialInspector(Document* doc, const Feedback* feedback, QWidget* parent)
    : QObject(parent), doc_(doc), feedback_(feedback) {
  timelinePanel_ = new QWidget(parent);
  auto* layout = new QVBoxLayout(timelinePanel_);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  auto* whole = new QPushButton("Whole session", timelinePanel_);
  whole->setCheckable(true);
  whole->setToolTip("Show every trial on one time axis (the selected one framed)");
  connect(whole, &QPushButton::toggled, this, [this](bool on) {
    wholeSession_ = on;
    if (trial_ && doc_->session()) show(doc_->session()->trials[*trial_].index);
  });
  auto* hint = new QLabel("click or drag to move the cursor; drag the onset or a touch mark to set it "
                          "by hand; wheel zooms, double-click resets",
                          timelinePanel_);
  hint->setStyleSheet("color: gray");
  hint->setWordWrap(true);
  hint->setMinimumWidth(60);
  bar->addWidget(whole);
  bar->addWidget(hint, 1);
  layout->addLayout(bar);
  timeline_ = new TimelineView(timelinePanel_);
  timeline_->setMinimumHeight(160);
  layout->addWidget(timeline_, 1);
  connect(timeline_, &TimelineView::cursorMoved, this, &TrialInspector::showTactileAt);

  tactilePanel_ = new QWidget(parent);
  auto* tactile = new QVBoxLayout(tactilePanel_);
  tactile->setContentsMargins(2, 2, 2, 2);
  auto* mode = new QComboBox(tactilePanel_);
  mode->addItem("raw values");
  mode->addItem("z-scores against the background");
  tactile->addWidget(mode);
  heatmap_ = new TactileHeatmapView(tactilePanel_);
  heatmap_->setMinimumHeight(140);
  mode->setCurrentIndex(heatmap_->mode() == TactileHeatmapView::Mode::ZScore ? 1 : 0);
  tactile->addWidget(heatmap_, 1);
  connect(mode, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    heatmap_->setMode(i == 1 ? TactileHeatmapView::Mode::ZScore : TactileHeatmapView::Mode::Raw);
  });

  annotation_ = new AnnotationPanel(doc_, parent);
  // The timeline's marks and the heatmap's cells edit the trial shown (one undo step each).
  connect(timeline_, &TimelineView::actuationDragged, this, [this](double seconds) {
    annotate(QString("onset at %1 s").arg(seconds, 0, 'f', 3), [seconds](TrialAnnotation& a) {
      a.actuated = true;
      a.actuationTime = seconds;
    });
  });
  auto touchAt = [this](int array, double seconds) {
    const Session* session = doc_->session();
    if (!session || array < 0 || array >= static_cast<int>(session->arrays.size())) return;
    const std::string name = session->arrays[static_cast<std::size_t>(array)].name;
    annotate(QString("%1: touch at %2 s").arg(QString::fromStdString(name)).arg(seconds, 0, 'f', 3),
             [name, seconds](TrialAnnotation& a) { a.touches[name] = seconds; });
  };
  connect(timeline_, &TimelineView::touchDragged, this, touchAt);
  // A cell of array A clicked: A was touched at the frame shown (its time is the cursor's).
  connect(heatmap_, &TactileHeatmapView::cellClicked, this, [this, touchAt](int array, int) {
    if (!heatmap_->hasFrame() || !trial_ || heatmap_->frame().trial != *trial_) return;
    touchAt(array, heatmap_->frame().time);
  });

  connect(doc_, &Document::timelineReady, this, &TrialInspector::take);
}

template <typename Edit>
void TrialInspector::annotate(const QString& what, Edit edit) {
  const Session* session = doc_->session();
  if (!session || !trial_ || *trial_ >= session->trials.size()) return;
  const int id = session->trials[*trial_].index;
  TrialAnnotation a = annotationFor(doc_->annotations(), id);
  edit(a);
  a.trial = id;
  doc_->setAnnotation(a, what);
}

void TrialInspector::clear() {
  trial_.reset();
  annotation_->setTrial(std::nullopt);
  timeline_->clear();
  heatmap_->clear();
}

void TrialInspector::show(std::optional<int> trialId) {
  const Session* session = doc_->session();
  if (!session || !doc_->detection() || session->trials.empty()) return;
  std::size_t position = trial_.value_or(0);
  if (trialId)
    for (std::size_t i = 0; i < session->trials.size(); ++i)
      if (session->trials[i].index == *trialId) position = i;
  trial_ = position;
  annotation_->setTrial(position);
  doc_->requestTimeline(position, wholeSession_);
}

void TrialInspector::take(const TrialTimeline& t) {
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
}

void TrialInspector::showTactileAt(double seconds) {
  const Session* session = doc_->session();
  if (!session || !trial_ || *trial_ >= session->trials.size()) return;
  feedback_->guard("Tactile arrays", [&] {
    if (const DetectionResult* d = doc_->detection())
      heatmap_->setFrame(tactileFrameAt(*session, *d, *trial_, seconds));
  });
}

}  // namespace actuate
