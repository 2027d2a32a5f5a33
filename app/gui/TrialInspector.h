#pragma once
// The two docks that look into one trial: the timeline (spectrogram, stages, deviating counts,
// detected events, cursor) and the tactile heatmaps at the cursor. It asks the document for a
// trial's timeline and shows what comes back.
#include <QObject>
#include <cstddef>
#include <optional>

class QWidget;

namespace actuate {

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
  TimelineView* timeline() const { return timeline_; }
  TactileHeatmapView* heatmap() const { return heatmap_; }

  // A new session: nothing shown until a trial is asked for.
  void clear();
  // Shows trial `trialId` (trials.csv's id), or the first one when none is given.
  void show(std::optional<int> trialId);
  void showTactileAt(double seconds);

 private:
  void take(const TrialTimeline& timeline);

  Document* doc_;
  const Feedback* feedback_;
  QWidget* timelinePanel_;
  QWidget* tactilePanel_;
  TimelineView* timeline_;
  TactileHeatmapView* heatmap_;
  bool wholeSession_ = false;
  std::optional<std::size_t> trial_;  // position in Session::trials
};

}  // namespace actuate
