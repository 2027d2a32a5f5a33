#pragma once
// The registration dock: run a registration or refine the current transform, see how good the
// transform shown is (its own figures, recomputed after every edit) and how it was made, with a
// registration made on other events or another model marked out of date; pick and fit point
// pairs; move the event cloud by numbers or with the gizmo. Edits go through the document.
#include <Eigen/Core>
#include <QWidget>
#include <optional>

class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace actuate {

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

 public slots:
  void refreshReport();
  void refreshPairs();

 signals:
  // The picked pair's event point changed (the view highlights it); nullopt when none.
  void pickedSourceChanged(const std::optional<Eigen::Vector3d>& robotPoint);

 private:
  Document* doc_;
  ModelView* view_;
  const Feedback* feedback_;
  QPushButton* register_;
  QPushButton* refine_;
  QLabel* report_;
  QTableWidget* pairs_;
  QPushButton* pickPair_;
  QDoubleSpinBox* nudge_[6] = {};
  bool picking_ = false;
  bool stale_ = false;
  std::optional<Eigen::Vector3d> pickedSource_;  // robot frame
};

}  // namespace actuate
