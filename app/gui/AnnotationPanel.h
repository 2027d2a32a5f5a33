#pragma once
// The annotation editor for the trial shown in the timeline (issue 17): the researcher's
// verdict on the actuation, the exclusion, a touch per array and a note, each beside what the
// detector found. Every change is one Document::setAnnotation (one undo step); the panel shows
// the document's annotations and detection and never holds state of its own. The onset itself
// is set by dragging its mark on the timeline (TrialInspector), and shown here.
#include <QWidget>
#include <cstddef>
#include <optional>
#include <vector>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGridLayout;
class QLabel;
class QLineEdit;
class QPushButton;

namespace actuate {

class Document;
struct TrialAnnotation;

class AnnotationPanel : public QWidget {
  Q_OBJECT
 public:
  // The choices of the actuation and touch combos, in their order.
  enum ActuatedChoice { kActuatedDetected, kActuatedYes, kActuatedNo };
  enum TouchChoice { kTouchDetected, kTouchNone, kTouchAt };

  explicit AnnotationPanel(Document* doc, QWidget* parent = nullptr);

  // The trial edited (a position in Session::trials), or none.
  void setTrial(std::optional<std::size_t> position);
  std::optional<int> trialId() const;
  // The widgets again from the document (its annotations and detection changed).
  void refresh();

  QComboBox* actuatedCombo() const { return actuated_; }
  QLabel* onsetLabel() const { return onset_; }
  QCheckBox* excludeBox() const { return exclude_; }
  QComboBox* touchCombo(std::size_t array) const;
  QDoubleSpinBox* touchTime(std::size_t array) const;
  QLineEdit* noteEdit() const { return note_; }
  QPushButton* clearButton() const { return clear_; }

 private:
  void rebuildArrays();
  // The shown trial's annotation with `edit` applied, stored as one undo step named `what`.
  template <typename Edit>
  void edit(const QString& what, Edit edit);
  void touchEdited(std::size_t array);

  Document* doc_;
  std::optional<std::size_t> position_;
  QLabel* title_;
  QComboBox* actuated_;
  QLabel* onset_;
  QCheckBox* exclude_;
  QGridLayout* touchGrid_;
  struct ArrayRow {
    QLabel* name;
    QComboBox* choice;
    QDoubleSpinBox* time;
  };
  std::vector<ArrayRow> arrays_;
  const void* arraysFor_ = nullptr;  // the session the rows were made for
  QLineEdit* note_;
  QLabel* disagreement_;
  QPushButton* clear_;
  bool refreshing_ = false;
};

}  // namespace actuate
