#pragma once
// File > Export: the annotated model cloud (PLY, PCD, CSV), the registered event clouds, the
// transform, the events, the next touches (JSON for the robot), a snapshot of the 3D view and the trial's spectrogram. Each asks for a
// file, writes it atomically through io/ and says what it wrote; a failure is a message.
#include <QObject>

namespace actuate {

class Document;
class Feedback;
class ModelView;
class TimelineView;

class ExportActions : public QObject {
  Q_OBJECT
 public:
  ExportActions(Document* doc, ModelView* view, TimelineView* timeline, const Feedback* feedback,
                QObject* parent = nullptr);

  // The writers behind the dialogs (tests call them with a path). Throw on failure.
  void writeDensity(const QString& file) const;
  void writeClouds(const QString& folder) const;
  void writeTransform(const QString& file) const;
  void writeEvents(const QString& file) const;
  // An actuate-touches file (io/TouchesFile.h) of Document::nextTouches().
  void writeNextTouches(const QString& file) const;

 public slots:
  void exportDensity();
  void exportClouds();
  void exportTransform();
  void exportEvents();
  void exportNextTouches();
  void exportSnapshot();
  void exportSpectrogram();

 private:
  bool ready() const;
  Document* doc_;
  ModelView* view_;
  TimelineView* timeline_;
  const Feedback* feedback_;
};

}  // namespace actuate
