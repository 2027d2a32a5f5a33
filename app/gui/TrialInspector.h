#pragma once
// The docks that look into one trial: the timeline (spectrogram, stages, deviating counts,
// detected events, cursor), the tactile heatmaps at the cursor and the trial's annotation
// editor. It asks the document for a trial's timeline and shows what comes back, and turns a
// drag of a timeline mark or a click on a heatmap cell into an annotation of the trial shown.
#include <QObject>
#include <cstddef>
#include <optional>

class QWidget;

namespace actuate {

class AnnotationPanel;
class Document;
class Feedback;
class TimelineView;
class TactileHeatmapView;
struct TrialTimeline;

class TrialInspector : public QObject {
  Q_OBJECT
 public:
  TrialInspector(Document* doc, const Feedback* feedback, QWidget* parent);

  QWidget* timelinePanel() const { return timelinePanel_; }
  QWidget* tactilePanel() const { return tactilePanel_; }
  AnnotationPanel* annotationPanel() const { return annotation_; }
  TimelineView* timeline() const { return timeline_; }
  TactileHeatmapView* heatmap() const { return heatmap_; }

  // A new session: nothing shown until a trial is asked for.
  void clear();
  // Shows trial `trialId` (trials.csv's id), or the first one when none is given.
  void show(std::optional<int> trialId);
  void showTactileAt(double seconds);

 private:
  void take(const TrialTimeline& timeline);
  // The trial shown's annotation with `edit` applied, as one undo step (Document::setAnnotation).
  template <typename Edit>
  void annotate(const QString& what, Edit edit);

  Document* doc_;
  const Feedback* feedback_;
  QWidget* timelinePanel_;
  QWidget* tactilePanel_;
  TimelineView* timeline_;
  TactileHeatmapView* heatmap_;
  AnnotationPanel* annotation_;
  bool wholeSession_ = false;
  std::optional<std::size_t> trial_;  // position in Session::trials
};

}  // namespace actuate
