#pragma once
// Every parameter of the method in one panel: detection (audio and tactile, their standard-
// deviation floors included), registration and density, with "Reset to paper defaults". The
// panel shows a PipelineParams and reports edits; it changes nothing itself (the document turns
// an edit into an undoable command). Undo and Redo keys reach the window's actions even while a
// spin box has focus (a spin box's line edit would take them for its own text).
#include <QHash>
#include <QString>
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
  ~ParametersPanel() override;

  // Shows `params` without emitting edited().
  void setParams(const PipelineParams& params);
  const PipelineParams& params() const { return params_; }

  // For tests and scripted use: the editor of a field by its label ("Audio sigma").
  QWidget* editor(const QString& label) const;

 signals:
  // params: the whole new set; what: the field's label; mergeId: the same for the steps of one
  // continuous edit of one field (a slider drag, a spin box's arrow held or its wheel turned),
  // so that it is one undo step; a committed edit (Enter, focus leaving, slider or arrow
  // released) ends it, and the field's next edit carries a new id. -1: never merges.
  void edited(const PipelineParams& params, const QString& what, int mergeId);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  // The audio rule's own fields are editable only under that rule (the others' are unused).
  void enableRuleFields();
  struct Binding {
    QString label;
    QWidget* editor;
    std::function<void(const PipelineParams&)> show;
  };
  void addDouble(QFormLayout* form, const QString& label, double min, double max, double step,
                 int decimals, std::function<double&(PipelineParams&)> field, bool slider = false,
                 const QString& toolTip = {});
  void addInt(QFormLayout* form, const QString& label, int min, int max,
              std::function<int&(PipelineParams&)> field, const QString& special = {});
  void addBool(QFormLayout* form, const QString& label, std::function<bool&(PipelineParams&)> field);
  void addMethod(QFormLayout* form);
  void emitEdit(const QString& what);
  // Ends the current continuous edit of a field: its next edit gets a new merge id.
  void endEdit(const QString& what);
  // Marks `w` as an editor (or slider) of field `label` and filters its events.
  void watch(QWidget* w, const QString& label);

  PipelineParams params_;
  std::vector<Binding> bindings_;
  QHash<QString, int> mergeIds_;  // the current edit's merge id per field
  int nextMergeId_;
  bool updating_ = false;
};

}  // namespace actuate
