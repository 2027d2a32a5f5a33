#include "app/gui/TrialInspector.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>
#include <cmath>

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
  auto* hint = new QLabel("click or drag to move the cursor; wheel zooms, double-click resets", timelinePanel_);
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

  connect(doc_, &Document::timelineReady, this, &TrialInspector::take);
}

void TrialInspector::clear() {
  trial_.reset();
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
