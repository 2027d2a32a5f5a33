#pragma once
// The session dock: what the session is (a summary), whether its detection is current, and the
// trial table (filter, sort, selection). The table's last columns say which values of a trial
// are the researcher's (issue 17), marked amber where the detector now disagrees, with excluded
// trials greyed; a combo beside the text filter shows all trials, or only the manual,
// disagreeing or excluded ones. It reads the document and changes nothing in it; the
// window connects its selection to the 3D view and the timeline.
#include <QWidget>
#include <cstddef>
#include <vector>

class QComboBox;
class QLabel;
class QLineEdit;
class QSortFilterProxyModel;
class QStandardItemModel;
class QTableView;

namespace actuate {

class Document;

class TrialPanel : public QWidget {
  Q_OBJECT
 public:
  TrialPanel(Document* doc, QWidget* parent = nullptr);

  QTableView* table() const { return table_; }
  // All / Manual / Disagreeing / Excluded, in that order.
  QComboBox* categoryFilter() const { return category_; }
  // Trial ids (trials.csv's `trial`) of the selected rows.
  std::vector<int> selectedTrials() const;
  void selectTrial(int trial);
  // A new session: the columns are sized again once it has rows.
  void reset();
  // The table from the document's detection (keeps the selection), and the summary.
  void refill();
  void refreshSummary();
  void refreshStale();

 signals:
  // The user (not a refill) changed the selection.
  void selectionChanged();
  // The width that shows every column whole (after the columns are sized to a new session).
  void preferredWidth(int pixels);

 private:
  class Filter;
  Document* doc_;
  QLabel* summary_;
  QLabel* stale_;
  QLineEdit* filter_;
  QStandardItemModel* model_;
  QComboBox* category_;
  Filter* proxy_;
  QTableView* table_;
  bool columnsSized_ = false;
  bool refilling_ = false;
  const void* summaryFor_ = nullptr;
  std::size_t summaryModelPoints_ = 0;
  QString summaryBase_;
};

}  // namespace actuate
