#pragma once
// The registration dock: run a registration or refine the current transform, see how good the
// transform shown is (its own figures, recomputed after every edit) and how it was made, with a
// registration made on other events or another model marked out of date; pick and fit point
// pairs; move the event cloud by numbers or with the gizmo. Edits go through the document.
// What registration is unsure of: the hypotheses (one chosen is one undo step), the next
// touches that would settle it, and, on a session with ground truth, how far off it is.
#include <Eigen/Core>
#include <QString>
#include <QWidget>
#include <optional>
#include <vector>

class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace actuate {

struct RegistrationEvaluation;
struct RegistrationResult;
struct UnconstrainedDirection;

// One unconstrained direction in plain words: "slide along x (model frame) is not fixed by the
// touches (±12 mm)", "turn about the y axis is free". An axis within 10 degrees of a model axis
// is named by it, others are given as a vector.
QString describeUnconstrained(const UnconstrainedDirection& direction);
// Why a score is not confident, for the banner over the 3D view ("2 poses fit equally well;
// ..."), with a pointer to the next touches when there are some; empty when it is confident.
QString uncertaintyText(const RegistrationResult& score, bool hasNextTouches);
// The evaluation against ground truth as the dock shows it (rich text): a confident wrong
// answer in red bold.
QString evaluationHtml(const RegistrationEvaluation& evaluation);

class Document;
class Feedback;
class ModelView;

class RegistrationPanel : public QWidget {
  Q_OBJECT
 public:
  RegistrationPanel(Document* doc, ModelView* view, const Feedback* feedback, QWidget* parent = nullptr);

  // A click in the 3D view while picking a pair: takes it and returns true.
  bool takeClick(double x, double y);
  bool picking() const { return picking_; }
  // The report's text as shown (tests read it).
  QString reportText() const;
  bool reportIsStale() const;
  QPushButton* registerButton() const { return register_; }
  QPushButton* refineButton() const { return refine_; }
  QDoubleSpinBox* nudgeEditor(int axis) const { return nudge_[axis]; }
  // Moves the event cloud by the numbers in the editors (model frame, about the cloud's centre).
  void applyNudge();
  // The hypotheses of the shown transform's score, one row each (best first).
  QTableWidget* hypothesesTable() const { return hypotheses_; }
  // Applies hypothesis `row` (0: the best) as one undo step; false when there is no such row.
  bool useHypothesis(int row);
  QTableWidget* nextTouchesTable() const { return touches_; }
  QPushButton* exportTouchesButton() const { return exportTouches_; }
  // The group shown only for a session with ground truth, and its text.
  QGroupBox* evaluationGroup() const { return evaluation_; }
  QString evaluationText() const;

 public slots:
  void refreshReport();
  void refreshPairs();
  void refreshHypotheses();
  void refreshNextTouches();
  void refreshEvaluation();

 signals:
  // The picked pair's event point changed (the view highlights it); nullopt when none.
  void pickedSourceChanged(const std::optional<Eigen::Vector3d>& robotPoint);
  // "Export next touches..." was clicked (the window's ExportActions asks for the file).
  void exportNextTouchesRequested();

 private:
  Document* doc_;
  ModelView* view_;
  const Feedback* feedback_;
  QPushButton* register_;
  QPushButton* refine_;
  QLabel* report_;
  QTableWidget* pairs_;
  QTableWidget* hypotheses_;
  QPushButton* useHypothesis_;
  QTableWidget* touches_;
  QPushButton* exportTouches_;
  QGroupBox* evaluation_;
  QLabel* evaluationText_;
  QPushButton* pickPair_;
  QDoubleSpinBox* nudge_[6] = {};
  bool picking_ = false;
  bool stale_ = false;
  std::optional<Eigen::Vector3d> pickedSource_;  // robot frame
};

}  // namespace actuate
