#include "app/gui/TrialPanel.h"

#include <QBrush>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QLineEdit>
#include <QSortFilterProxyModel>
#include <QStandardItemModel>
#include <QScrollBar>
#include <QTableView>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <map>

#include "app/gui/Document.h"
#include "model/SessionSummary.h"

namespace actuate {

namespace {

enum TrialColumn {
  kTrial, kTouched, kActuated, kEventTime, kAPoint, kTouchTimes, kTruth, kManual, kColumns
};

// What a row is, for the category filter (a bit set in column 0's kCategoryRole).
enum Category { kIsManual = 1, kIsDisagreeing = 2, kIsExcluded = 4 };
constexpr int kCategoryRole = Qt::UserRole + 1;

const QStringList& headers() {
  // Short, so that the table fits its dock; the tooltips say them in full.
  static const QStringList h = {"trial", "touched", "act.", "event s", "A", "touch s", "truth", "manual"};
  return h;
}

const QStringList& headerTips() {
  static const QStringList h = {
      "The trial's id (trials.csv)", "The arrays with a touch event", "Actuated: the audio detector's verdict",
      "Onset of the auditory event, seconds", "Which cloud the actuation array's point went to (A+ or A-)",
      "Times of the touch events, seconds (arrays touching together share one)",
      "Ground truth (simulated sessions): actuated or not, and the arrays that touched",
      "The values set by hand (the Annotation dock; dragging on the timeline) and the note; \u2260 "
      "detector: the detector now finds otherwise"};
  return h;
}

void labelColumns(QStandardItemModel* model) {
  model->setHorizontalHeaderLabels(headers());
  for (int c = 0; c < headerTips().size(); ++c)
    model->horizontalHeaderItem(c)->setToolTip(headerTips()[c]);
}

QStandardItem* numberItem(double v, int decimals) {
  auto* item = new QStandardItem;
  if (!std::isnan(v)) item->setData(QString::number(v, 'f', decimals).toDouble(), Qt::DisplayRole);
  item->setEditable(false);
  return item;
}

QStandardItem* textItem(const QString& s) {
  auto* item = new QStandardItem(s);
  item->setEditable(false);
  return item;
}

}  // namespace

// The text filter (any column) and the category filter together.
class TrialPanel::Filter : public QSortFilterProxyModel {
 public:
  using QSortFilterProxyModel::QSortFilterProxyModel;
  void setCategory(int mask) {
    category_ = mask;
    invalidateFilter();
  }

 protected:
  bool filterAcceptsRow(int row, const QModelIndex& parent) const override {
    if (category_ != 0) {
      const int is = sourceModel()->index(row, kTrial, parent).data(kCategoryRole).toInt();
      if ((is & category_) == 0) return false;
    }
    return QSortFilterProxyModel::filterAcceptsRow(row, parent);
  }

 private:
  int category_ = 0;
};

TrialPanel::TrialPanel(Document* doc, QWidget* parent) : QWidget(parent), doc_(doc) {
  auto* layout = new QVBoxLayout(this);
  summary_ = new QLabel("No session open.", this);
  summary_->setTextFormat(Qt::RichText);
  summary_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  summary_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  summary_->setWordWrap(true);
  stale_ = new QLabel(this);
  stale_->setObjectName("DetectionStale");
  stale_->setWordWrap(true);
  stale_->setStyleSheet("background: #fff3cd; color: #7a5200; padding: 4px; border: 1px solid #e0c060");
  stale_->setVisible(false);
  filter_ = new QLineEdit(this);
  filter_->setPlaceholderText("Filter trials (e.g. A+, f3, yes)");
  filter_->setClearButtonEnabled(true);
  category_ = new QComboBox(this);
  category_->setObjectName("TrialCategoryFilter");
  category_->addItems({"All", "Manual", "Disagreeing", "Excluded"});
  category_->setToolTip("Show all trials, those with values set by hand, those whose manual label "
                        "the detector now contradicts, or the excluded ones");
  model_ = new QStandardItemModel(0, kColumns, this);
  labelColumns(model_);
  proxy_ = new Filter(this);
  proxy_->setSourceModel(model_);
  proxy_->setFilterKeyColumn(-1);
  proxy_->setFilterCaseSensitivity(Qt::CaseInsensitive);
  table_ = new QTableView(this);
  table_->setModel(proxy_);
  table_->setSortingEnabled(true);
  table_->sortByColumn(kTrial, Qt::AscendingOrder);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->verticalHeader()->setVisible(false);
  // Sized to the contents once a session opens, not on every refill (that measures every row).
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Interactive);
  // No stretched last section: stretched, the manual column took the width the vertical scroll
  // bar needs once it appears, and pushed itself out of view.
  connect(filter_, &QLineEdit::textChanged, proxy_, &QSortFilterProxyModel::setFilterFixedString);
  connect(category_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    static const int masks[] = {0, kIsManual, kIsDisagreeing, kIsExcluded};
    proxy_->setCategory(masks[std::clamp(i, 0, 3)]);
  });
  connect(table_->selectionModel(), &QItemSelectionModel::selectionChanged, this, [this] {
    if (!refilling_) emit selectionChanged();  // a refill restores the selection itself
  });
  layout->addWidget(summary_);
  layout->addWidget(stale_);
  auto* filters = new QHBoxLayout;
  filters->addWidget(filter_, 1);
  filters->addWidget(category_);
  layout->addLayout(filters);
  layout->addWidget(table_, 1);
}

void TrialPanel::reset() { columnsSized_ = false; }

void TrialPanel::refreshStale() {
  if (!doc_->detectionStale()) {
    stale_->setVisible(false);
    return;
  }
  const QString problem = doc_->detectionProblem();
  stale_->setText(problem.isEmpty()
                      ? QString("Detecting events for the new parameters or annotations ...; the "
                                "table shows the previous detection.")
                      : QString("<b>Out of date:</b> detection with the current parameters and "
                                "annotations %1. The table and the clouds are the previous "
                                "detection.")
                            .arg(problem == "stopped" ? QString("was stopped")
                                                      : "failed (" + problem.toHtmlEscaped() + ")"));
  stale_->setVisible(true);
}

void TrialPanel::refreshSummary() {
  const Session* session = doc_->session();
  if (!session) return;
  // The session's own facts scan its data: once per session (and model), not per detection.
  if (summaryFor_ != session || summaryModelPoints_ != doc_->modelCloud().size()) {
    summaryFor_ = session;
    summaryModelPoints_ = doc_->modelCloud().size();
    const SessionSummary s = summarize(*session);
    QString arrays;
    for (const auto& a : s.arrays)
      arrays += QString("%1 %2x%3 &nbsp; ").arg(QString::fromStdString(a.name)).arg(a.rows).arg(a.cols);
    summaryBase_ = QString("<b>%1</b> (%2)<br>%3 trials, %4 s<br>audio %5 Hz, channel %6 of %7<br>"
                           "tactile %8 Hz<br>arrays: %9<br>actuation array: %10")
                       .arg(QString::fromStdString(s.object), QString::fromStdString(s.behavior))
                       .arg(s.trials)
                       .arg(s.duration, 0, 'f', 1)
                       .arg(s.audioRate, 0, 'f', 0)
                       .arg(s.audioChannel)
                       .arg(s.audioChannels)
                       .arg(s.tactileRate, 0, 'f', 1)
                       .arg(arrays, QString::fromStdString(s.actuationArray));
    if (s.hasGroundTruth)
      summaryBase_ += QString("<br>ground truth: %1 of %2 trials actuated").arg(s.groundTruthActuated).arg(s.trials);
    summaryBase_ += doc_->hasModel()
                        ? QString("<br>model: %1 points").arg(doc_->modelCloud().size())
                        : QString("<br><font color='#c60'>no model: open one to register the events</font>");
    if (!s.warnings.empty())
      summaryBase_ += QString("<br><font color='#c60'>%1 warning(s)</font>").arg(s.warnings.size());
  }
  QString html = summaryBase_;
  if (const DetectionResult* d = doc_->detection())
    html += QString("<br>detected: T %1, A+ %2, A- %3")
                .arg(d->clouds.tactile.size())
                .arg(d->clouds.positive.size())
                .arg(d->clouds.negative.size());
  summary_->setText(html);
}

void TrialPanel::refill() {
  const Session* session = doc_->session();
  const std::vector<int> selected = selectedTrials();
  if (!session) {
    model_->setRowCount(0);
    return;
  }
  const DetectionResult* d = doc_->detection();
  // Which cloud each trial's actuation point went to, looked up once.
  std::map<int, QString> aPoints;
  if (d) {
    for (const auto& p : d->clouds.positive) aPoints[p.trial] = "A+";
    for (const auto& p : d->clouds.negative) aPoints[p.trial] = "A-";
  }
  // Filled off the view and swapped in: one reset of the proxy instead of one per row.
  auto* fresh = new QStandardItemModel(0, kColumns, this);
  labelColumns(fresh);
  for (std::size_t i = 0; i < session->trials.size(); ++i) {
    QList<QStandardItem*> row;
    row << numberItem(session->trials[i].index, 0);
    QString touched, touchTimes, actuated, aPoint;
    double eventTime = std::nan("");
    if (d && i < d->trials.size()) {
      const TrialDetection& t = d->trials[i];
      for (const auto& touch : t.touches) {
        if (!touch.touched) continue;
        const QString name = QString::fromStdString(session->arrays[static_cast<std::size_t>(touch.array)].name);
        touched += (touched.isEmpty() ? "" : ",") + name;
        // Arrays that touched at the same moment share one time (the column stays narrow).
        const QString time = QString::number(touch.time, 'f', 2);
        if (!touchTimes.split(' ').contains(time)) touchTimes += (touchTimes.isEmpty() ? "" : " ") + time;
      }
      actuated = t.actuated ? "yes" : "no";
      if (t.actuated) eventTime = t.actuationTime;
    }
    if (const auto it = aPoints.find(session->trials[i].index); it != aPoints.end()) aPoint = it->second;
    row << textItem(touched) << textItem(actuated) << numberItem(eventTime, 3) << textItem(aPoint)
        << textItem(touchTimes);
    // One column for the truth, so that the table fits its dock with the manual column beside it.
    QString truth;
    if (session->groundTruth && i < session->groundTruth->trials.size()) {
      const auto& g = session->groundTruth->trials[i];
      QString truthTouched;
      for (const auto& n : g.touched)
        truthTouched += (truthTouched.isEmpty() ? "" : ",") + QString::fromStdString(n);
      truth = QString(g.actuated ? "yes" : "no") + (truthTouched.isEmpty() ? "" : ": " + truthTouched);
    }
    row << textItem(truth);
    // Which values are the researcher's, and whether the detector now disagrees with them.
    QStringList manual;
    QString note, disagreement;
    int category = 0;
    if (d && i < d->trials.size()) {
      const TrialDetection& t = d->trials[i];
      if (t.actuatedManual) manual << "actuated";
      QStringList against;
      if (t.actuationDisagrees()) against << QString("the detector says %1").arg(t.detected.actuated ? "actuated" : "not actuated");
      for (std::size_t a = 0; a < session->arrays.size(); ++a) {
        const QString name = QString::fromStdString(session->arrays[a].name);
        if (a < t.touchManual.size() && t.touchManual[a]) manual << name;
        if (t.touchDisagrees(a))
          against << QString("%1: the detector finds %2")
                         .arg(name)
                         .arg(a < t.detected.touched.size() && t.detected.touched[a] ? "a touch" : "no touch");
      }
      if (t.excluded) manual << "excluded";
      note = QString::fromStdString(t.note);
      if (!manual.isEmpty() || !note.isEmpty()) category |= kIsManual;
      if (!against.isEmpty()) {
        category |= kIsDisagreeing;
        disagreement = "\u2260 detector: " + against.join("; ");
      }
      if (t.excluded) category |= kIsExcluded;
    }
    QString manualText = manual.join(", ");
    if (!disagreement.isEmpty()) manualText += (manualText.isEmpty() ? "" : " ") + QString("\u2260 detector");
    // The note ends the cell (the column is capped in width; the tooltip holds it whole).
    if (!note.isEmpty()) manualText += (manualText.isEmpty() ? "" : " ") + QString("\u201c%1\u201d").arg(note);
    auto* manualItem = textItem(manualText);
    QStringList tip;
    if (!disagreement.isEmpty()) tip << disagreement;
    if (!note.isEmpty()) tip << "Note: " + note;
    manualItem->setToolTip(tip.join("\n"));
    if (!disagreement.isEmpty()) {
      manualItem->setBackground(QColor(255, 217, 138));  // the amber of the workbench's warnings
      manualItem->setForeground(QColor(74, 48, 0));
    }
    row << manualItem;
    row.front()->setData(category, kCategoryRole);
    if (category & kIsExcluded) {
      // Greyed: the trial contributes nothing to the clouds.
      for (QStandardItem* item : row)
        if (item != manualItem) item->setForeground(QColor(150, 150, 150));
      row.front()->setToolTip("Excluded: this trial contributes nothing to the clouds");
    }
    fresh->appendRow(row);
  }
  QStandardItemModel* old = model_;
  model_ = fresh;
  proxy_->setSourceModel(fresh);
  old->deleteLater();
  refilling_ = true;
  for (int t : selected) selectTrial(t);
  refilling_ = false;
  if (!columnsSized_ && d && fresh->rowCount() > 0) {  // sized to the detection's contents
    table_->resizeColumnsToContents();
    // A long note must not push the table past its dock; the tooltip shows it whole.
    table_->setColumnWidth(kManual, std::min(table_->columnWidth(kManual), 160));
    columnsSized_ = true;
    int width = 0;
    for (int c = 0; c < kColumns; ++c) width += table_->columnWidth(c);
    const QMargins m = layout()->contentsMargins();
    emit preferredWidth(width + table_->verticalScrollBar()->sizeHint().width() + 2 * table_->frameWidth() +
                        m.left() + m.right() + 4);
  }
  refreshSummary();
  refreshStale();
}

std::vector<int> TrialPanel::selectedTrials() const {
  std::vector<int> out;
  const Session* session = doc_->session();
  if (!session) return out;
  for (const QModelIndex& index : table_->selectionModel()->selectedRows()) {
    const int row = proxy_->mapToSource(index).row();
    if (row >= 0 && row < static_cast<int>(session->trials.size()))
      out.push_back(session->trials[static_cast<std::size_t>(row)].index);
  }
  return out;
}

void TrialPanel::selectTrial(int trial) {
  const Session* session = doc_->session();
  if (!session) return;
  for (std::size_t i = 0; i < session->trials.size(); ++i) {
    if (session->trials[i].index != trial) continue;
    const QModelIndex index = proxy_->mapFromSource(model_->index(static_cast<int>(i), 0));
    if (!index.isValid()) return;  // filtered out
    table_->selectionModel()->select(index, QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
    table_->scrollTo(index);
    return;
  }
}

}  // namespace actuate
