#include "app/gui/Commands.h"

#include "app/gui/Document.h"

namespace actuate {

ChangeParameters::ChangeParameters(Document* doc, PipelineParams before, PipelineParams after,
                                   const QString& what, int mergeId)
    : QUndoCommand("Change " + what), doc_(doc), before_(std::move(before)),
      after_(std::move(after)), mergeId_(mergeId) {}

void ChangeParameters::undo() { doc_->applyParams(before_); }
void ChangeParameters::redo() { doc_->applyParams(after_); }

bool ChangeParameters::mergeWith(const QUndoCommand* other) {
  if (mergeId_ < 0 || other->id() != mergeId_) return false;
  after_ = static_cast<const ChangeParameters*>(other)->after_;
  return true;
}

SetTransform::SetTransform(Document* doc, TransformState before, TransformState after,
                           const QString& what)
    : QUndoCommand(what), doc_(doc), before_(std::move(before)), after_(std::move(after)) {}

void SetTransform::undo() { doc_->applyTransform(before_.matrix, before_.origin); }
void SetTransform::redo() { doc_->applyTransform(after_.matrix, after_.origin); }

ChangePointPairs::ChangePointPairs(Document* doc, std::vector<PointPair> before,
                                   std::vector<PointPair> after, const QString& what)
    : QUndoCommand(what), doc_(doc), before_(std::move(before)), after_(std::move(after)) {}

void ChangePointPairs::undo() { doc_->applyPairs(before_); }
void ChangePointPairs::redo() { doc_->applyPairs(after_); }

ChangeModel::ChangeModel(Document* doc, std::shared_ptr<const DocumentModel> before,
                         std::shared_ptr<const DocumentModel> after, const QString& what)
    : QUndoCommand(what), doc_(doc), before_(std::move(before)), after_(std::move(after)) {}

void ChangeModel::undo() { doc_->applyModel(before_); }
void ChangeModel::redo() { doc_->applyModel(after_); }

ChangeAnnotations::ChangeAnnotations(Document* doc, Annotations before, Annotations after,
                                     const QString& what)
    : QUndoCommand(what), doc_(doc), before_(std::move(before)), after_(std::move(after)) {}

void ChangeAnnotations::undo() { doc_->applyAnnotations(before_); }
void ChangeAnnotations::redo() { doc_->applyAnnotations(after_); }

}  // namespace actuate
