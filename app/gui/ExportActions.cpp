#include "app/gui/ExportActions.h"

#include <QFileDialog>
#include <QInputDialog>
#include <QLineEdit>
#include <QMainWindow>
#include <filesystem>

#include "app/gui/Document.h"
#include "app/gui/Feedback.h"
#include "io/DensityCsv.h"
#include "io/EventsWriter.h"
#include "io/ResultWriter.h"
#include "io/TouchesFile.h"
#include "io/TransformFile.h"
#include "model/ColorMap.h"
#include "model/Error.h"
#include "widgets/ModelView.h"
#include "widgets/TimelineView.h"

namespace actuate {

namespace fs = std::filesystem;

ExportActions::ExportActions(Document* doc, ModelView* view, TimelineView* timeline,
                             const Feedback* feedback, QObject* parent)
    : QObject(parent), doc_(doc), view_(view), timeline_(timeline), feedback_(feedback) {}

bool ExportActions::ready() const {
  if (doc_->detection() && doc_->density()) return true;
  feedback_->information("Nothing to export",
                         doc_->hasSession() && !doc_->hasModel()
                             ? "The session has no model yet: open one (File > Open Model) for a density."
                             : "Open a session and wait for its density first.");
  return false;
}

void ExportActions::writeDensity(const QString& file) const {
  if (!doc_->density()) throw Error("no density to export yet");
  if (file.endsWith(".csv", Qt::CaseInsensitive))
    writeDensityCsv(doc_->modelCloud(), *doc_->density(), file.toStdString());
  else
    writeDensityCloud(doc_->modelCloud(), *doc_->density(), ColorMap::byName(view_->scene().style().colorMap),
                      file.toStdString());
}

void ExportActions::writeClouds(const QString& folder) const {
  if (!doc_->detection()) throw Error("no events detected yet");
  const fs::path dir = folder.toStdString();
  const DetectionResult& d = *doc_->detection();
  writeTransformedEventCloud(d.clouds.tactile, doc_->transform(), *doc_->session(), dir / "T.ply");
  writeTransformedEventCloud(d.clouds.positive, doc_->transform(), *doc_->session(), dir / "A_plus.ply");
  writeTransformedEventCloud(d.clouds.negative, doc_->transform(), *doc_->session(), dir / "A_minus.ply");
}

void ExportActions::writeTransform(const QString& file) const {
  TransformRecord record;
  // The figures of what is shown: the transform's own score, manual corrections included.
  if (const RegistrationResult* s = doc_->transformScore()) record.result = *s;
  else if (const RegistrationResult* r = doc_->registration()) record.result = *r;
  record.result.transform = doc_->transform();
  record.params = doc_->params().registration;
  const std::string& origin = doc_->transformOrigin();
  record.madeBy = origin;
  // A registration says which method started it (global search, sac-ia, fpcs).
  const RegistrationResult* reg = doc_->registration();
  record.initialFrom = origin == "registration" ? (reg && !reg->initialFrom.empty() ? reg->initialFrom : "sac-ia")
                       : origin == "none"       ? "identity"
                       : origin == "refinement" ? "previous transform"
                                                : origin;
  record.inputs = {{"session", doc_->folder().toStdString()}, {"model", doc_->modelFile().toStdString()}};
  writeTransformFile(record, file.toStdString());
}

void ExportActions::writeEvents(const QString& file) const {
  if (!doc_->detection()) throw Error("no events detected yet");
  writeEventsCsv(*doc_->session(), *doc_->detection(), file.toStdString());
}

void ExportActions::writeNextTouches(const QString& file) const {
  if (doc_->nextTouches().empty())
    throw Error("no next touches: the registration is confident, or its touches are still being computed");
  writeTouchesFile(file.toStdString(), doc_->nextTouches());
}

void ExportActions::exportDensity() {
  if (!ready()) return;
  const QString file = QFileDialog::getSaveFileName(feedback_->window(), "Export annotated model cloud",
                                                    "density.ply", "PLY (*.ply);;PCD (*.pcd);;CSV (*.csv)");
  if (file.isEmpty()) return;
  if (feedback_->guard("Export failed", [&] { writeDensity(file); })) feedback_->status("Exported " + file, 5000);
}

void ExportActions::exportClouds() {
  if (!ready()) return;
  const QString folder = QFileDialog::getExistingDirectory(feedback_->window(), "Export T, A+ and A- (model frame) into");
  if (folder.isEmpty()) return;
  if (feedback_->guard("Export failed", [&] { writeClouds(folder); }))
    feedback_->status("Exported T.ply, A_plus.ply, A_minus.ply to " + folder, 5000);
}

void ExportActions::exportTransform() {
  if (!doc_->hasSession()) return;
  const QString file = QFileDialog::getSaveFileName(feedback_->window(), "Export transform", "transform.json", "JSON (*.json)");
  if (file.isEmpty()) return;
  if (feedback_->guard("Export failed", [&] { writeTransform(file); })) feedback_->status("Exported " + file, 5000);
}

void ExportActions::exportEvents() {
  if (!doc_->detection()) return;
  const QString file = QFileDialog::getSaveFileName(feedback_->window(), "Export events", "events.csv", "CSV (*.csv)");
  if (file.isEmpty()) return;
  if (feedback_->guard("Export failed", [&] { writeEvents(file); })) feedback_->status("Exported " + file, 5000);
}

void ExportActions::exportNextTouches() {
  if (doc_->nextTouches().empty()) {
    feedback_->information("Nothing to export",
                           doc_->transformScore() && doc_->transformScore()->confident
                               ? "The registration is confident: no touches are needed."
                               : "There are no next touches (yet): wait for the registration's analysis.");
    return;
  }
  const QString file = QFileDialog::getSaveFileName(feedback_->window(), "Export next touches",
                                                    "touches.json", "JSON (*.json)");
  if (file.isEmpty()) return;
  if (feedback_->guard("Export failed", [&] { writeNextTouches(file); }))
    feedback_->status(QString("Exported %1 next touches to %2").arg(doc_->nextTouches().size()).arg(file), 5000);
}

void ExportActions::exportSnapshot() {
  const QString file = QFileDialog::getSaveFileName(feedback_->window(), "Save snapshot", "snapshot.png", "PNG (*.png)");
  if (file.isEmpty()) return;
  bool ok = false;
  const QString size = QInputDialog::getText(feedback_->window(), "Snapshot size", "Width x height, pixels:",
                                             QLineEdit::Normal, "1600x1200", &ok);
  if (!ok) return;
  const QStringList wh = size.toLower().split('x');
  const int w = wh.size() == 2 ? wh[0].toInt() : 0, h = wh.size() == 2 ? wh[1].toInt() : 0;
  if (w < 1 || h < 1 || w > 16384 || h > 16384) {
    feedback_->error("Snapshot", "expected WIDTHxHEIGHT, such as 1600x1200");
    return;
  }
  if (feedback_->guard("Snapshot failed", [&] { view_->saveSnapshot(file, w, h); }))
    feedback_->status("Saved " + file, 5000);
}

void ExportActions::exportSpectrogram() {
  if (!timeline_->hasTimeline()) {
    feedback_->information("Nothing to export", "Select a trial first.");
    return;
  }
  const QString file = QFileDialog::getSaveFileName(feedback_->window(), "Export the trial's spectrogram",
                                                    "spectrogram.png", "PNG (*.png)");
  if (file.isEmpty()) return;
  if (timeline_->renderToImage(QSize(1600, 600)).save(file))
    feedback_->status("Saved " + file, 5000);
  else
    feedback_->error("Export failed", "cannot write " + file);
}

}  // namespace actuate
