#include "app/gui/AnnotationPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>
#include <cmath>

#include "app/gui/Document.h"
#include "model/Annotations.h"

namespace actuate {

namespace {

QString seconds(double s) { return QString::number(s, 'f', 3) + " s"; }

// The trial's detection (in Session::trials order), or null.
const TrialDetection* detectionOf(const Document* doc, std::optional<std::size_t> position) {
  const DetectionResult* d = doc->detection();
  if (!d || !position || *position >= d->trials.size()) return nullptr;
  return &d->trials[*position];
}

}  // namespace

AnnotationPanel::AnnotationPanel(Document* doc, QWidget* parent) : QWidget(parent), doc_(doc) {
  setObjectName("AnnotationPanel");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  title_ = new QLabel(this);
  title_->setTextFormat(Qt::RichText);
  layout->addWidget(title_);

  auto* form = new QFormLayout;
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  actuated_ = new QComboBox(this);
  actuated_->setObjectName("AnnotationActuated");
  actuated_->addItems({"Detected", "Yes", "No"});
  actuated_->setToolTip("Actuated: the audio detector's verdict, or yours (it wins)");
  form->addRow("Actuated", actuated_);
  onset_ = new QLabel(this);
  onset_->setObjectName("AnnotationOnset");
  onset_->setWordWrap(true);
  onset_->setToolTip("Drag the onset mark on the timeline to set it by hand");
  form->addRow("Onset", onset_);
  exclude_ = new QCheckBox("Exclude from the clouds", this);
  exclude_->setObjectName("AnnotationExclude");
  exclude_->setToolTip("The trial contributes nothing to T, A+, A- or the free space");
  form->addRow(QString(), exclude_);
  layout->addLayout(form);

  auto* touches = new QLabel("<b>Touches</b> (or click a cell of the array's heatmap)", this);
  touches->setWordWrap(true);
  layout->addWidget(touches);
  touchGrid_ = new QGridLayout;
  layout->addLayout(touchGrid_);

  auto* noteRow = new QFormLayout;
  note_ = new QLineEdit(this);
  note_->setObjectName("AnnotationNote");
  note_->setPlaceholderText("e.g. the arm slipped");
  noteRow->addRow("Note", note_);
  layout->addLayout(noteRow);
  disagreement_ = new QLabel(this);
  disagreement_->setObjectName("AnnotationDisagreement");
  disagreement_->setWordWrap(true);
  disagreement_->setStyleSheet("background: #ffd98a; color: #4a3000; padding: 3px");
  disagreement_->setVisible(false);
  layout->addWidget(disagreement_);
  clear_ = new QPushButton("Clear annotations", this);
  clear_->setObjectName("AnnotationClear");
  clear_->setToolTip("Back to the detector's values for this trial (one undo step)");
  layout->addWidget(clear_);
  layout->addStretch(1);

  connect(actuated_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int choice) {
    if (choice == kActuatedYes)
      edit("actuated", [](TrialAnnotation& a) { a.actuated = true; });
    else if (choice == kActuatedNo)
      edit("not actuated", [](TrialAnnotation& a) {
        a.actuated = false;
        a.actuationTime.reset();  // an onset cannot come with "not actuated"
      });
    else
      edit("actuation as detected", [](TrialAnnotation& a) {
        a.actuated.reset();
        a.actuationTime.reset();
      });
  });
  connect(exclude_, &QCheckBox::toggled, this, [this](bool on) {
    edit(on ? "excluded" : "included", [on](TrialAnnotation& a) {
      if (on)
        a.exclude = true;
      else
        a.exclude.reset();
    });
  });
  connect(note_, &QLineEdit::editingFinished, this, [this] {
    const std::string text = note_->text().trimmed().toStdString();
    edit("note", [text](TrialAnnotation& a) { a.note = text; });
  });
  connect(clear_, &QPushButton::clicked, this, [this] {
    edit("cleared", [](TrialAnnotation& a) { a = TrialAnnotation{}; });
  });
  connect(doc_, &Document::annotationsChanged, this, &AnnotationPanel::refresh);
  connect(doc_, &Document::detectionChanged, this, &AnnotationPanel::refresh);
  connect(doc_, &Document::sessionChanged, this, [this] {
    arraysFor_ = nullptr;  // another session: its own arrays
    setTrial(std::nullopt);
  });
  refresh();
}

QComboBox* AnnotationPanel::touchCombo(std::size_t array) const {
  return array < arrays_.size() ? arrays_[array].choice : nullptr;
}

QDoubleSpinBox* AnnotationPanel::touchTime(std::size_t array) const {
  return array < arrays_.size() ? arrays_[array].time : nullptr;
}

std::optional<int> AnnotationPanel::trialId() const {
  const Session* session = doc_->session();
  if (!session || !position_ || *position_ >= session->trials.size()) return std::nullopt;
  return session->trials[*position_].index;
}

void AnnotationPanel::setTrial(std::optional<std::size_t> position) {
  position_ = position;
  refresh();
}

template <typename Edit>
void AnnotationPanel::edit(const QString& what, Edit change) {
  if (refreshing_) return;
  const std::optional<int> id = trialId();
  if (!id) return;
  TrialAnnotation a = annotationFor(doc_->annotations(), *id);
  change(a);
  a.trial = *id;
  doc_->setAnnotation(a, what);
  refresh();  // a no-op edit leaves the document as it was: show that
}

void AnnotationPanel::rebuildArrays() {
  const Session* session = doc_->session();
  if (arraysFor_ == session && session && arrays_.size() == session->arrays.size()) return;
  for (ArrayRow& row : arrays_) {
    delete row.name;
    delete row.choice;
    delete row.time;
  }
  arrays_.clear();
  arraysFor_ = session;
  if (!session) return;
  for (std::size_t i = 0; i < session->arrays.size(); ++i) {
    ArrayRow row;
    row.name = new QLabel(QString::fromStdString(session->arrays[i].name), this);
    row.choice = new QComboBox(this);
    row.choice->setObjectName(QString("AnnotationTouch_%1").arg(QString::fromStdString(session->arrays[i].name)));
    row.choice->addItems({"Detected", "No touch", "At time"});
    row.time = new QDoubleSpinBox(this);
    row.time->setDecimals(3);
    row.time->setRange(0, 1e7);
    row.time->setSingleStep(0.01);
    row.time->setSuffix(" s");
    row.time->setKeyboardTracking(false);
    const int r = static_cast<int>(i);
    touchGrid_->addWidget(row.name, r, 0);
    touchGrid_->addWidget(row.choice, r, 1);
    touchGrid_->addWidget(row.time, r, 2);
    connect(row.choice, qOverload<int>(&QComboBox::currentIndexChanged), this, [this, i](int) { touchEdited(i); });
    connect(row.time, &QDoubleSpinBox::editingFinished, this, [this, i] {
      if (arrays_[i].choice->currentIndex() == kTouchAt) touchEdited(i);
    });
    arrays_.push_back(row);
  }
}

void AnnotationPanel::touchEdited(std::size_t array) {
  const Session* session = doc_->session();
  if (!session || array >= session->arrays.size()) return;
  const std::string name = session->arrays[array].name;
  const QString shown = QString::fromStdString(name);
  const int choice = arrays_[array].choice->currentIndex();
  const double time = arrays_[array].time->value();
  if (choice == kTouchNone)
    edit(shown + ": no touch", [name](TrialAnnotation& a) { a.touches[name] = std::nullopt; });
  else if (choice == kTouchAt)
    edit(shown + ": touch at " + seconds(time), [name, time](TrialAnnotation& a) { a.touches[name] = time; });
  else
    edit(shown + " as detected", [name](TrialAnnotation& a) { a.touches.erase(name); });
}

void AnnotationPanel::refresh() {
  refreshing_ = true;
  rebuildArrays();
  const Session* session = doc_->session();
  const std::optional<int> id = trialId();
  const TrialDetection* t = detectionOf(doc_, position_);
  const bool on = id.has_value();
  for (QWidget* w : std::initializer_list<QWidget*>{actuated_, exclude_, note_, clear_}) w->setEnabled(on);
  for (ArrayRow& row : arrays_) row.choice->setEnabled(on);
  if (!on) {
    title_->setText("<b>Annotation</b>: no trial shown");
    onset_->clear();
    disagreement_->setVisible(false);
    for (ArrayRow& row : arrays_) row.time->setEnabled(false);
    refreshing_ = false;
    return;
  }
  const TrialAnnotation a = annotationFor(doc_->annotations(), *id);
  title_->setText(QString("<b>Annotation of trial %1</b>%2")
                      .arg(*id)
                      .arg(a.empty() ? QString(" (none: the detector's values)") : QString()));
  {
    const QSignalBlocker block(actuated_);
    actuated_->setItemText(kActuatedDetected,
                           t ? QString("Detected: %1").arg(t->detected.actuated ? "yes" : "no")
                             : QString("Detected"));
    actuated_->setCurrentIndex(!a.actuated && !a.actuationTime ? kActuatedDetected
                               : a.actuated.value_or(true) ? kActuatedYes
                                                           : kActuatedNo);
  }
  QString onset;
  if (t && t->actuated && std::isfinite(t->actuationTime)) {
    onset = seconds(t->actuationTime) + (a.actuationTime ? " (manual)" : t->actuatedManual ? "" : " (detector)");
    if (t->actuatedManual && t->detected.actuated && t->detected.actuationTime != t->actuationTime)
      onset += "; detector " + seconds(t->detected.actuationTime);
  } else if (t) {
    onset = t->detected.actuated && t->actuatedManual
                ? "none (not actuated); detector " + seconds(t->detected.actuationTime)
                : QString("none");
  }
  onset_->setText(onset);
  {
    const QSignalBlocker block(exclude_);
    exclude_->setChecked(a.excluded());
  }
  for (std::size_t i = 0; i < arrays_.size() && session; ++i) {
    ArrayRow& row = arrays_[i];
    const std::string& name = session->arrays[i].name;
    const auto it = a.touches.find(name);
    const QSignalBlocker b1(row.choice), b2(row.time);
    const bool detected = t && i < t->detected.touched.size() && t->detected.touched[i];
    row.choice->setItemText(kTouchDetected,
                            !t ? QString("Detected")
                            : detected ? "Detected: " + seconds(t->detected.touchTimes[i])
                                       : QString("Detected: none"));
    const int choice = it == a.touches.end() ? kTouchDetected : it->second ? kTouchAt : kTouchNone;
    row.choice->setCurrentIndex(choice);
    // The time a switch to "At time" takes: the manual one, else the detector's, else the
    // localization stage's start.
    double time = session->trials[*position_].localizeStart;
    if (it != a.touches.end() && it->second)
      time = *it->second;
    else if (detected)
      time = t->detected.touchTimes[i];
    row.time->setValue(time);
    // Typed into only for "At time" (Return or leaving it commits); otherwise it shows the
    // detector's time.
    row.time->setEnabled(choice == kTouchAt);
  }
  if (!note_->hasFocus() || note_->text().trimmed().toStdString() == a.note)
    note_->setText(QString::fromStdString(a.note));
  QStringList against;
  if (t && t->actuationDisagrees())
    against << QString("the detector says %1").arg(t->detected.actuated ? "actuated" : "not actuated");
  for (std::size_t i = 0; t && session && i < session->arrays.size(); ++i)
    if (t->touchDisagrees(i))
      against << QString("%1: the detector finds %2")
                     .arg(QString::fromStdString(session->arrays[i].name))
                     .arg(i < t->detected.touched.size() && t->detected.touched[i] ? "a touch" : "no touch");
  disagreement_->setText("\u2260 detector: " + against.join("; "));
  disagreement_->setVisible(!against.isEmpty());
  refreshing_ = false;
}

}  // namespace actuate
