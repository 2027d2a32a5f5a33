#pragma once
// Every parameter of the method in one panel: detection (audio and tactile), registration and
// density, with "Reset to paper defaults". The panel shows a PipelineParams and reports edits;
// it changes nothing itself (the document turns an edit into an undoable command).
#include <QWidget>
#include <functional>
#include <vector>

#include "model/Pipeline.h"

class QFormLayout;

namespace actuate {

class ParametersPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ParametersPanel(QWidget* parent = nullptr);

  // Shows `params` without emitting edited().
  void setParams(const PipelineParams& params);
  const PipelineParams& params() const { return params_; }

  // For tests and scripted use: the editor of a field by its label ("Audio sigma").
  QWidget* editor(const QString& label) const;

 signals:
  // params: the whole new set; what: the field's label; mergeId: one per field, so that a drag
  // over one field is one undo step.
  void edited(const PipelineParams& params, const QString& what, int mergeId);

 private:
  struct Binding {
    QString label;
    QWidget* editor;
    std::function<void(const PipelineParams&)> show;
  };
  void addDouble(QFormLayout* form, const QString& label, double min, double max, double step,
                 int decimals, std::function<double&(PipelineParams&)> field, bool slider = false);
  void addInt(QFormLayout* form, const QString& label, int min, int max,
              std::function<int&(PipelineParams&)> field, const QString& special = {});
  void addBool(QFormLayout* form, const QString& label, std::function<bool&(PipelineParams&)> field);
  void addMethod(QFormLayout* form);
  void emitEdit(const QString& what);

  PipelineParams params_;
  std::vector<Binding> bindings_;
  bool updating_ = false;
};

}  // namespace actuate
