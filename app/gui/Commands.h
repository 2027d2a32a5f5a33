#pragma once
// Undoable edits of a Document, one command per kind of edit (verb + noun, as Tiled's).
// Consecutive changes of one parameter (a slider drag, a spin box held down) merge into one
// command through their merge id, so one Undo takes the whole drag back.
#include <QUndoCommand>
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "model/Annotations.h"
#include "model/Pipeline.h"

namespace actuate {

class Document;
struct DocumentModel;

class ChangeParameters : public QUndoCommand {
 public:
  // mergeId < 0: never merges.
  ChangeParameters(Document* doc, PipelineParams before, PipelineParams after, const QString& what,
                   int mergeId);
  void undo() override;
  void redo() override;
  int id() const override { return mergeId_; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  Document* doc_;
  PipelineParams before_, after_;
  int mergeId_;
};

// A transform and how it was made (StoredTransform::madeBy), both restored by undo.
struct TransformState {
  Eigen::Matrix4d matrix;
  std::string origin;
};

class SetTransform : public QUndoCommand {
 public:
  SetTransform(Document* doc, TransformState before, TransformState after, const QString& what);
  void undo() override;
  void redo() override;

 private:
  Document* doc_;
  TransformState before_, after_;
};

class ChangePointPairs : public QUndoCommand {
 public:
  ChangePointPairs(Document* doc, std::vector<PointPair> before, std::vector<PointPair> after,
                   const QString& what);
  void undo() override;
  void redo() override;

 private:
  Document* doc_;
  std::vector<PointPair> before_, after_;
};

// Another model for the open session (the models are shared, not copied).
class ChangeModel : public QUndoCommand {
 public:
  ChangeModel(Document* doc, std::shared_ptr<const DocumentModel> before,
              std::shared_ptr<const DocumentModel> after, const QString& what);
  void undo() override;
  void redo() override;

 private:
  Document* doc_;
  std::shared_ptr<const DocumentModel> before_, after_;
};

// The researcher's labels of the whole session, before and after one edit (a trial's annotation
// set, changed or cleared); the maps are small, so each command holds both.
class ChangeAnnotations : public QUndoCommand {
 public:
  ChangeAnnotations(Document* doc, Annotations before, Annotations after, const QString& what);
  void undo() override;
  void redo() override;

 private:
  Document* doc_;
  Annotations before_, after_;
};

}  // namespace actuate
