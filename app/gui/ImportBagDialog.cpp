#include "app/gui/ImportBagDialog.h"

#include <QCryptographicHash>
#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QComboBox>
#include <QMetaObject>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QThreadPool>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "io/BagImport.h"
#include "io/SessionWriter.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

// Columns of the arrays table.
enum ArrayColumn { Name, Rows, Cols, PitchX, PitchY, Topic, Field, Frame, PoseTopic, ColumnCount };

QString q(const std::string& s) { return QString::fromStdString(s); }
std::string s(const QString& t) { return t.trimmed().toStdString(); }

QString seconds(std::int64_t ns) { return QString::number(static_cast<double>(ns) * 1e-9, 'f', 3); }

QComboBox* editableCombo(QWidget* parent) {
  auto* c = new QComboBox(parent);
  c->setEditable(true);
  c->setInsertPolicy(QComboBox::NoInsert);
  c->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  c->setMinimumContentsLength(14);
  return c;
}

// Sets the combo's choices, keeping what it shows (a value typed or read from the map stays even
// when the bag has no such topic: the parser then says so).
void setChoices(QComboBox* c, const QStringList& choices) {
  const QString text = c->currentText();
  c->blockSignals(true);
  c->clear();
  c->addItems(choices);
  c->setCurrentText(text);
  c->blockSignals(false);
}

void setText(QComboBox* c, const QString& text) {
  c->blockSignals(true);
  const int i = c->findText(text);
  if (i >= 0) c->setCurrentIndex(i);
  if (c->isEditable()) c->setCurrentText(text);
  c->blockSignals(false);
}

std::string str(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// Sets a string key, or removes it when empty (an empty topic is "not mapped", not "").
void put(Json& j, const char* key, const QString& value) {
  if (value.trimmed().isEmpty())
    j.erase(key);
  else
    j[key] = s(value);
}

bool isType(const BagTopicInfo& t, const std::vector<std::string>& hints) {
  for (const auto& h : hints)
    if (t.type == h || (t.type.size() > h.size() && t.type.compare(t.type.size() - h.size(), h.size(), h) == 0))
      return true;
  return false;
}

// A row of labelled fields as one widget, to show or hide together.
QWidget* labelled(std::initializer_list<std::pair<const char*, QWidget*>> fields) {
  auto* box = new QWidget;
  auto* row = new QHBoxLayout(box);
  row->setContentsMargins(0, 0, 0, 0);
  for (const auto& [label, w] : fields) {
    row->addWidget(new QLabel(label));
    row->addWidget(w, 1);
  }
  return box;
}

}  // namespace

ImportBagDialog::ImportBagDialog(QWidget* parent) : QDialog(parent), pool_(new QThreadPool(this)) {
  pool_->setMaxThreadCount(1);
  setWindowTitle("Import ROS Bag");
  buildForm();
  resize(1180, 960);
}

ImportBagDialog::~ImportBagDialog() {
  cancel();
  pool_->waitForDone();
}

void ImportBagDialog::buildForm() {
  auto* top = new QVBoxLayout(this);

  auto* bagRow = new QHBoxLayout;
  bagRow->addWidget(new QLabel("Bag:"));
  bagEdit_ = new QLineEdit;
  bagEdit_->setReadOnly(true);
  bagEdit_->setPlaceholderText("a ROS 1 bag (.bag)");
  bagRow->addWidget(bagEdit_, 1);
  auto* browse = new QPushButton("Choose...");
  connect(browse, &QPushButton::clicked, this, &ImportBagDialog::chooseBagFile);
  bagRow->addWidget(browse);
  top->addLayout(bagRow);
  bagInfo_ = new QLabel;
  bagInfo_->setWordWrap(true);
  top->addWidget(bagInfo_);

  auto* split = new QSplitter(Qt::Vertical);
  topicTable_ = new QTableWidget(0, 5);
  topicTable_->setHorizontalHeaderLabels({"Topic", "Type", "Messages", "From (s)", "To (s)"});
  topicTable_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  topicTable_->setSelectionBehavior(QAbstractItemView::SelectRows);
  topicTable_->verticalHeader()->setVisible(false);
  topicTable_->verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 8);
  topicTable_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  topicTable_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::Stretch);
  split->addWidget(topicTable_);

  tabs_ = new QTabWidget;
  auto* scroll = new QScrollArea;
  scroll->setWidgetResizable(true);
  auto* form = new QWidget;
  auto* formLayout = new QVBoxLayout(form);
  scroll->setWidget(form);
  tabs_->addTab(scroll, "Map");
  json_ = new QPlainTextEdit;
  json_->setLineWrapMode(QPlainTextEdit::NoWrap);
  QFont mono("Monospace");
  mono.setStyleHint(QFont::TypeWriter);
  json_->setFont(mono);
  tabs_->addTab(json_, "JSON");
  connect(tabs_, &QTabWidget::currentChanged, this, &ImportBagDialog::tabChanged);
  split->addWidget(tabs_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 3);
  split->setSizes({250, 640});  // a typical bag's topics whole, and the form
  top->addWidget(split, 1);

  // The session: the manifest's part of the map.
  auto* sessionBox = new QGroupBox("Session");
  auto* sf = new QFormLayout(sessionBox);
  auto* row1 = new QHBoxLayout;
  object_ = new QLineEdit;
  behavior_ = new QComboBox;
  behavior_->addItems({"squeeze", "press"});
  model_ = new QLineEdit;
  model_->setPlaceholderText("optional: the tool's model file");
  row1->addWidget(object_, 1);
  row1->addWidget(new QLabel("Behaviour:"));
  row1->addWidget(behavior_);
  row1->addWidget(new QLabel("Model:"));
  row1->addWidget(model_, 1);
  sf->addRow("Object:", row1);
  auto* row2 = new QHBoxLayout;
  localization_ = new QLineEdit;
  localization_->setToolTip("The arrays whose touches make the tactile cloud, separated by commas");
  actuation_ = new QComboBox;
  row2->addWidget(localization_, 1);
  row2->addWidget(new QLabel("Actuation array:"));
  row2->addWidget(actuation_);
  sf->addRow("Localization arrays:", row2);
  formLayout->addWidget(sessionBox);

  // Audio.
  auto* audioBox = new QGroupBox("Audio");
  auto* af = new QHBoxLayout(audioBox);
  audioTopic_ = editableCombo(this);
  audioInfo_ = editableCombo(this);
  af->addWidget(new QLabel("Topic:"));
  af->addWidget(audioTopic_, 1);
  af->addWidget(new QLabel("Info topic:"));
  af->addWidget(audioInfo_, 1);
  formLayout->addWidget(audioBox);

  // Tactile arrays, their topics and their poses.
  auto* arrayBox = new QGroupBox("Tactile arrays");
  auto* tv = new QVBoxLayout(arrayBox);
  auto* modeRow = new QHBoxLayout;
  tactileMode_ = new QComboBox;
  tactileMode_->addItems({"One topic per array", "One topic for all arrays"});
  allTopic_ = editableCombo(this);
  allField_ = editableCombo(this);
  allNameField_ = editableCombo(this);
  modeRow->addWidget(tactileMode_);
  QWidget* allBox = labelled({{"Topic:", allTopic_}, {"Field:", allField_}, {"Name field:", allNameField_}});
  modeRow->addWidget(allBox, 1);
  modeRow->addStretch(0);
  tv->addLayout(modeRow);
  auto* poseRow = new QHBoxLayout;
  poseMode_ = new QComboBox;
  poseMode_->addItems({"Poses from tf", "Poses from PoseStamped topics"});
  tfTopic_ = editableCombo(this);
  baseFrame_ = new QLineEdit;
  baseFrame_->setPlaceholderText("base_link");
  poseRow->addWidget(poseMode_);
  QWidget* tfBox = labelled({{"tf topic:", tfTopic_}, {"Base frame:", baseFrame_}});
  poseRow->addWidget(tfBox, 1);
  tv->addLayout(poseRow);
  arrays_ = new QTableWidget(0, ColumnCount);
  arrays_->setHorizontalHeaderLabels(
      {"Array", "Rows", "Cols", "Pitch x (m)", "Pitch y (m)", "Tactile topic", "Field", "tf frame", "Pose topic"});
  arrays_->verticalHeader()->setVisible(false);
  arrays_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  arrays_->horizontalHeader()->setSectionResizeMode(Topic, QHeaderView::Stretch);
  arrays_->horizontalHeader()->setSectionResizeMode(PoseTopic, QHeaderView::Stretch);
  arrays_->setMinimumHeight(170);
  tv->addWidget(arrays_);
  auto* arrayButtons = new QHBoxLayout;
  auto* add = new QPushButton("Add array");
  auto* remove = new QPushButton("Remove array");
  auto* paper = new QPushButton("The paper's four");
  paper->setToolTip("f1, f2, f3 (4 x 6, 4.5 mm) and palm (4 x 6, 9 mm)");
  auto* fromTemplate = new QPushButton("Start from the template");
  fromTemplate->setToolTip("Replace the whole map by the one guessed from the bag's topics");
  arrayButtons->addWidget(add);
  arrayButtons->addWidget(remove);
  arrayButtons->addWidget(paper);
  arrayButtons->addStretch(1);
  arrayButtons->addWidget(fromTemplate);
  tv->addLayout(arrayButtons);
  formLayout->addWidget(arrayBox);
  connect(add, &QPushButton::clicked, this, [this] {
    addArrayRow(QString("a%1").arg(arrays_->rowCount() + 1), 4, 6, 0.0045, 0.0045);
  });
  connect(remove, &QPushButton::clicked, this, [this] {
    const int r = arrays_->currentRow();
    if (r >= 0) arrays_->removeRow(r);
  });
  connect(paper, &QPushButton::clicked, this, &ImportBagDialog::paperArrays);
  connect(fromTemplate, &QPushButton::clicked, this, &ImportBagDialog::useTemplate);

  // Trials and time.
  auto* trialsBox = new QGroupBox("Trials and time");
  auto* trv = new QVBoxLayout(trialsBox);
  auto* trialRow = new QHBoxLayout;
  trialsMode_ = new QComboBox;
  trialsMode_->addItems({"Stage markers from a topic", "A trials.csv"});
  trialsTopic_ = editableCombo(this);
  trialsField_ = editableCombo(this);
  trialsCsv_ = new QLineEdit;
  trialsCsv_->setPlaceholderText("trials.csv (beside the bag)");
  trialRow->addWidget(trialsMode_);
  QWidget* markerBox = labelled({{"Topic:", trialsTopic_}, {"Field:", trialsField_}});
  QWidget* csvBox = labelled({{"File:", trialsCsv_}});
  trialRow->addWidget(markerBox, 1);
  trialRow->addWidget(csvBox, 1);
  trv->addLayout(trialRow);
  auto* timeRow = new QHBoxLayout;
  stamp_ = new QComboBox;
  stamp_->addItem("Header stamp", "header");
  stamp_->addItem("Record time", "record");
  stamp_->setToolTip("A message's time: its header stamp where it has a header, or the bag's record time");
  timeZero_ = new QComboBox;
  timeZero_->addItem("First message", "first_message");
  timeZero_->addItem("Bag start", "bag_start");
  timeZero_->setToolTip("Session time 0: the first message of the mapped topics, or the bag's first record");
  timeRow->addWidget(new QLabel("Message time:"));
  timeRow->addWidget(stamp_);
  timeRow->addWidget(new QLabel("Time zero:"));
  timeRow->addWidget(timeZero_);
  timeRow->addStretch(1);
  trv->addLayout(timeRow);
  formLayout->addWidget(trialsBox);
  formLayout->addStretch(1);

  auto* outRow = new QHBoxLayout;
  outRow->addWidget(new QLabel("Session folder:"));
  output_ = new QLineEdit;
  output_->setPlaceholderText("a new folder for the session");
  outRow->addWidget(output_, 1);
  auto* outBrowse = new QPushButton("Choose...");
  connect(outBrowse, &QPushButton::clicked, this, &ImportBagDialog::chooseOutput);
  outRow->addWidget(outBrowse);
  top->addLayout(outRow);

  problem_ = new QLabel;
  problem_->setWordWrap(true);
  problem_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  problem_->setStyleSheet("color: #b01c1c;");
  problem_->setVisible(false);
  top->addWidget(problem_);

  auto* bottom = new QHBoxLayout;
  progress_ = new QProgressBar;
  progress_->setRange(0, 100);
  progress_->setVisible(false);
  bottom->addWidget(progress_, 1);
  bottom->addStretch(0);
  import_ = new QPushButton("Import");
  import_->setDefault(true);
  import_->setEnabled(false);
  cancel_button_ = new QPushButton("Close");
  connect(import_, &QPushButton::clicked, this, [this] { startImport(); });
  connect(cancel_button_, &QPushButton::clicked, this, &ImportBagDialog::reject);
  bottom->addWidget(import_);
  bottom->addWidget(cancel_button_);
  top->addLayout(bottom);

  // Field combos follow their topic; the modes enable what they use.
  connect(allTopic_, &QComboBox::currentTextChanged, this,
          [this](const QString& t) { refillFields(allField_, t, true), refillFields(allNameField_, t, false); });
  connect(trialsTopic_, &QComboBox::currentTextChanged, this,
          [this](const QString& t) { refillFields(trialsField_, t, false); });
  // Only what the chosen sources use is shown (the map keeps one form of each section).
  auto modes = [this, allBox, tfBox, markerBox, csvBox] {
    const bool perArray = tactileMode_->currentIndex() == 0;
    const bool tf = poseMode_->currentIndex() == 0;
    const bool markers = trialsMode_->currentIndex() == 0;
    allBox->setVisible(!perArray);
    tfBox->setVisible(tf);
    markerBox->setVisible(markers);
    csvBox->setVisible(!markers);
    arrays_->setColumnHidden(Topic, !perArray);
    arrays_->setColumnHidden(Field, !perArray);
    arrays_->setColumnHidden(Frame, !tf);
    arrays_->setColumnHidden(PoseTopic, tf);
  };
  for (QComboBox* c : {tactileMode_, poseMode_, trialsMode_})
    connect(c, QOverload<int>::of(&QComboBox::currentIndexChanged), this, modes);
  // The actuation array's choices are the arrays' names.
  connect(arrays_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
    if (item->column() != Name) return;
    QStringList names;
    for (int r = 0; r < arrays_->rowCount(); ++r)
      if (auto* i = arrays_->item(r, Name)) names << i->text().trimmed();
    const QString current = actuation_->currentText();
    actuation_->clear();
    actuation_->addItems(names);
    setText(actuation_, current);
  });
  modes();
}

void ImportBagDialog::chooseBagFile() {
  QSettings settings;
  const QString file = QFileDialog::getOpenFileName(this, "Import a ROS bag", settings.value("importBag/lastFolder").toString(),
                                                    "ROS 1 bags (*.bag);;All files (*)");
  if (file.isEmpty()) return;
  settings.setValue("importBag/lastFolder", QFileInfo(file).absolutePath());
  openBag(file);
}

void ImportBagDialog::chooseOutput() {
  const QString dir = QFileDialog::getExistingDirectory(this, "Write the session into (a new folder is made inside)",
                                                        QFileInfo(output_->text()).absolutePath());
  if (dir.isEmpty()) return;
  output_->setText(dir + "/" + QFileInfo(bagFile_).completeBaseName());
}

QString ImportBagDialog::settingsKey(const QString& bagFile) {
  // A hash of the folder's absolute path: QSettings keys cannot hold every path's characters.
  const QString folder = QFileInfo(bagFile).absoluteDir().absolutePath();
  return "importBag/maps/" + QCryptographicHash::hash(folder.toUtf8(), QCryptographicHash::Sha1).toHex();
}

void ImportBagDialog::setBusy(bool on, const QString& what) {
  busy_ = on;
  progress_->setVisible(on);
  progress_->setValue(0);
  progress_->setFormat(what + " %p%");
  import_->setEnabled(!on && bag_);
  cancel_button_->setText(on ? "Cancel" : "Close");
  emit busyChanged(on);
}

std::function<bool(std::uint64_t, std::uint64_t)> ImportBagDialog::reporter() {
  auto cancel = cancel_;
  auto last = std::make_shared<std::atomic<int>>(-1);
  // On the worker: posts to the dialog (alive until the job ends: the destructor waits), at
  // most once a percent.
  return [this, cancel, last](std::uint64_t done, std::uint64_t total) {
    const int percent = total ? static_cast<int>(std::min<std::uint64_t>(100, done * 100 / total)) : 0;
    if (last->exchange(percent) != percent)
      QMetaObject::invokeMethod(this, [this, percent] { progress_->setValue(percent); }, Qt::QueuedConnection);
    return !cancel->load();
  };
}

bool ImportBagDialog::openBag(const QString& file) {
  if (busy_) return false;
  clearProblem();
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  bagEdit_->setText(file);
  bagInfo_->setText("Opening " + file + " ...");
  setBusy(true, "Opening");
  progress_->setRange(0, 0);
  struct Opened {
    std::shared_ptr<RosBag> bag;
    std::vector<BagTopicInfo> topics;
    std::string templ;
    QString error;
  };
  auto* watcher = new QFutureWatcher<Opened>(this);
  connect(watcher, &QFutureWatcher<Opened>::finished, this, [this, watcher, file] {
    Opened r = watcher->result();
    watcher->deleteLater();
    progress_->setRange(0, 100);
    if (!r.bag) {
      bag_.reset();
      topics_.clear();
      bagFile_.clear();
      fillTopics();
      setBusy(false, {});
      bagInfo_->setText("Cannot open " + file);
      showProblem(r.error, {});
      emit bagFailed(r.error);
      return;
    }
    bag_ = std::move(r.bag);
    topics_ = std::move(r.topics);
    bagFile_ = file;
    fillTopics();
    fillCombos();
    // The map last imported from this folder, else the template.
    const QString remembered = QSettings().value(settingsKey(file) + "/map").toString();
    remembered_ = !remembered.isEmpty() && setMapJson(remembered);
    if (!remembered_) setMapJson(q(r.templ));
    std::uint64_t messages = 0;
    for (const auto& t : topics_) messages += t.count;
    bagInfo_->setText(QString("%1 topics, %2 messages, %3 s. %4")
                          .arg(topics_.size())
                          .arg(messages)
                          .arg(seconds(bag_->endNs() - bag_->beginNs()))
                          .arg(remembered_ ? "The map is the one last used for a bag in this folder."
                                           : "The map is a template guessed from the topics: check it."));
    const QFileInfo info(file);
    output_->setText(info.absolutePath() + "/" + info.completeBaseName());
    setBusy(false, {});
    emit bagOpened(file);
  });
  const fs::path path = file.toStdString();
  watcher->setFuture(QtConcurrent::run(pool_, [path]() -> Opened {
    Opened out;
    try {
      auto bag = std::make_shared<RosBag>(path);
      out.topics = bag->topics();
      out.templ = bagMapTemplate(*bag);
      out.bag = std::move(bag);
    } catch (const std::bad_alloc&) {
      out.error = "out of memory opening " + QString::fromStdString(path.string());
    } catch (const std::exception& e) {
      out.error = QString::fromStdString(e.what());
    }
    return out;
  }));
  return true;
}

void ImportBagDialog::fillTopics() {
  topicTable_->setRowCount(static_cast<int>(topics_.size()));
  for (int r = 0; r < static_cast<int>(topics_.size()); ++r) {
    const BagTopicInfo& t = topics_[static_cast<std::size_t>(r)];
    auto* topic = new QTableWidgetItem(q(t.topic));
    topic->setToolTip(q(t.definition));
    topicTable_->setItem(r, 0, topic);
    topicTable_->setItem(r, 1, new QTableWidgetItem(q(t.type)));
    auto* count = new QTableWidgetItem(QString::number(t.count));
    count->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    topicTable_->setItem(r, 2, count);
    // From the bag's start: epoch seconds would all read alike.
    const std::int64_t t0 = bag_ ? bag_->beginNs() : 0;
    for (int c : {3, 4}) {
      auto* item = new QTableWidgetItem(seconds((c == 3 ? t.firstNs : t.lastNs) - t0));
      item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      item->setToolTip(q(formatRosTime(c == 3 ? t.firstNs : t.lastNs)));
      topicTable_->setItem(r, c, item);
    }
  }
  topicTable_->horizontalHeaderItem(3)->setToolTip("Record time of the first message, from the bag's start");
  topicTable_->horizontalHeaderItem(4)->setToolTip("Record time of the last message, from the bag's start");
}

QStringList ImportBagDialog::topicsOf(const std::vector<std::string>& typeHints, bool anyNumeric) const {
  QStringList fitting, others;
  for (const auto& t : topics_) {
    if (isType(t, typeHints))
      fitting << q(t.topic);
    else if (anyNumeric && !t.numericFields.empty())
      others << q(t.topic);
  }
  return QStringList{""} + fitting + others;
}

QStringList ImportBagDialog::fieldsOf(const QString& topic, bool numeric) const {
  QStringList out;
  for (const auto& t : topics_)
    if (q(t.topic) == topic)
      for (const auto& f : numeric ? t.numericFields : t.stringFields) out << q(f);
  return out;
}

void ImportBagDialog::refillFields(QComboBox* fields, const QString& topic, bool numeric) {
  setChoices(fields, fieldsOf(topic, numeric));
  // A field the new topic lacks is replaced by its first (the parser would refuse it anyway).
  if (!filling_ && fields->findText(fields->currentText()) < 0 && fields->count() > 0) fields->setCurrentIndex(0);
}

void ImportBagDialog::fillCombos() {
  // Topics of fitting types first, then (for numeric streams) any topic with a numeric field.
  setChoices(audioTopic_, topicsOf({"audio_common_msgs/AudioData", "audio_common_msgs/AudioDataStamped"}, true));
  setChoices(audioInfo_, topicsOf({"audio_common_msgs/AudioInfo"}, false));
  setChoices(allTopic_, topicsOf({}, true));
  setChoices(tfTopic_, topicsOf({"tf2_msgs/TFMessage", "tf/tfMessage"}, false));
  setChoices(trialsTopic_, topicsOf({"std_msgs/String"}, false));
  for (int r = 0; r < arrays_->rowCount(); ++r) {
    if (auto* c = qobject_cast<QComboBox*>(arrays_->cellWidget(r, Topic))) setChoices(c, topicsOf({}, true));
    if (auto* c = qobject_cast<QComboBox*>(arrays_->cellWidget(r, PoseTopic)))
      setChoices(c, topicsOf({"geometry_msgs/PoseStamped"}, false));
  }
}

void ImportBagDialog::addArrayRow(const QString& name, int rows, int cols, double px, double py) {
  const int r = arrays_->rowCount();
  arrays_->insertRow(r);
  arrays_->setItem(r, Name, new QTableWidgetItem(name));
  arrays_->setItem(r, Rows, new QTableWidgetItem(QString::number(rows)));
  arrays_->setItem(r, Cols, new QTableWidgetItem(QString::number(cols)));
  arrays_->setItem(r, PitchX, new QTableWidgetItem(QString::number(px)));
  arrays_->setItem(r, PitchY, new QTableWidgetItem(QString::number(py)));
  auto* topic = editableCombo(arrays_);
  setChoices(topic, topicsOf({}, true));
  auto* field = editableCombo(arrays_);
  field->setMinimumContentsLength(8);
  connect(topic, &QComboBox::currentTextChanged, field, [this, field](const QString& t) { refillFields(field, t, true); });
  auto* frame = new QLineEdit(arrays_);
  frame->setFrame(false);
  auto* pose = editableCombo(arrays_);
  setChoices(pose, topicsOf({"geometry_msgs/PoseStamped"}, false));
  arrays_->setCellWidget(r, Topic, topic);
  arrays_->setCellWidget(r, Field, field);
  arrays_->setCellWidget(r, Frame, frame);
  arrays_->setCellWidget(r, PoseTopic, pose);
}

void ImportBagDialog::paperArrays() {
  // The paper's hand: three fingers and a palm of 4 x 6 cells (docs/detection.md); topics
  // already chosen for an array of the same name stay.
  Json map = Json::parse(mapJson().toStdString());
  Json arrays = Json::array();
  for (const char* n : {"f1", "f2", "f3", "palm"}) {
    const double p = std::string(n) == "palm" ? 0.009 : 0.0045;
    arrays.push_back({{"name", n}, {"rows", 4}, {"cols", 6}, {"pitch", {p, p}}});
  }
  map["tactile"]["arrays"] = arrays;
  map["tactile"]["localization_arrays"] = {"f1", "f2", "f3", "palm"};
  if (!map["tactile"].contains("actuation_array")) map["tactile"]["actuation_array"] = "f3";
  setMapJson(q(map.dump(2)));
}

QString ImportBagDialog::mapJson() const {
  jsonFromForm();
  return q(base_);
}

bool ImportBagDialog::setMapJson(const QString& text) {
  try {
    Json j = Json::parse(text.toStdString());
    if (!j.is_object()) throw std::runtime_error("the map is not a JSON object");
    base_ = j.dump(2);
  } catch (const std::exception& e) {
    showProblem(QString("The map is not valid JSON: ") + e.what(), {});
    return false;
  }
  formFromJson();
  if (tabs_->currentIndex() == 1) json_->setPlainText(q(base_));
  return true;
}

void ImportBagDialog::useTemplate() {
  if (!bag_) return;
  try {
    remembered_ = false;
    setMapJson(q(bagMapTemplate(*bag_)));
  } catch (const std::exception& e) {
    showProblem(e.what(), {});
  }
}

void ImportBagDialog::formFromJson() {
  filling_ = true;
  const Json j = Json::parse(base_);
  const Json empty = Json::object();
  auto obj = [&](const Json& parent, const char* key) -> const Json& {
    auto it = parent.find(key);
    return it != parent.end() && it->is_object() ? *it : empty;
  };
  object_->setText(q(str(j, "object")));
  setText(behavior_, q(str(j, "behavior")));
  model_->setText(q(str(j, "model")));
  const Json& tactile = obj(j, "tactile");
  const Json& ros = obj(j, "ros");
  const Json& rosTactile = obj(ros, "tactile");
  const Json& poses = obj(ros, "poses");
  const Json& frames = obj(poses, "frames");
  const Json& trials = obj(ros, "trials");
  const Json& audio = obj(ros, "audio");

  QStringList names;
  arrays_->setRowCount(0);
  if (auto it = tactile.find("arrays"); it != tactile.end() && it->is_array())
    for (const Json& a : *it) {
      if (!a.is_object()) continue;
      const QString name = q(str(a, "name"));
      double px = 0.0045, py = 0.0045;
      if (auto p = a.find("pitch"); p != a.end() && p->is_array() && p->size() == 2 && (*p)[0].is_number() &&
                                    (*p)[1].is_number()) {
        px = (*p)[0].get<double>();
        py = (*p)[1].get<double>();
      }
      addArrayRow(name, a.value("rows", 4), a.value("cols", 6), px, py);
      names << name;
      const int r = arrays_->rowCount() - 1;
      const Json& t = obj(rosTactile, name.toStdString().c_str());
      setText(qobject_cast<QComboBox*>(arrays_->cellWidget(r, Topic)), q(str(t, "topic")));
      auto* field = qobject_cast<QComboBox*>(arrays_->cellWidget(r, Field));
      refillFields(field, q(str(t, "topic")), true);
      setText(field, q(str(t, "field")));
      qobject_cast<QLineEdit*>(arrays_->cellWidget(r, Frame))->setText(q(str(frames, name.toStdString().c_str())));
      setText(qobject_cast<QComboBox*>(arrays_->cellWidget(r, PoseTopic)),
              q(str(obj(poses, name.toStdString().c_str()), "topic")));
    }
  QStringList localization;
  if (auto it = tactile.find("localization_arrays"); it != tactile.end() && it->is_array())
    for (const Json& n : *it)
      if (n.is_string()) localization << q(n.get<std::string>());
  localization_->setText(localization.join(", "));
  actuation_->clear();
  actuation_->addItems(names);
  setText(actuation_, q(str(tactile, "actuation_array")));

  setText(audioTopic_, q(str(audio, "topic")));
  setText(audioInfo_, q(str(audio, "info_topic")));

  const bool one = rosTactile.contains("topic");
  tactileMode_->setCurrentIndex(one ? 1 : 0);
  setText(allTopic_, one ? q(str(rosTactile, "topic")) : QString());
  refillFields(allField_, allTopic_->currentText(), true);
  refillFields(allNameField_, allTopic_->currentText(), false);
  setText(allField_, q(str(rosTactile, "field")));
  setText(allNameField_, q(str(rosTactile, "name_field")));

  // PoseStamped per array: the poses section names arrays, not a tf topic or frames.
  bool stamped = !poses.empty() && !poses.contains("frames") && !poses.contains("base_frame");
  for (const auto& n : names)
    if (poses.contains(n.toStdString())) stamped = true;
  poseMode_->setCurrentIndex(stamped ? 1 : 0);
  setText(tfTopic_, stamped ? QString() : q(poses.contains("topic") ? str(poses, "topic") : "/tf"));
  baseFrame_->setText(q(str(poses, "base_frame")));

  const bool csv = trials.contains("csv");
  trialsMode_->setCurrentIndex(csv ? 1 : 0);
  setText(trialsTopic_, q(str(trials, "topic")));
  refillFields(trialsField_, trialsTopic_->currentText(), false);
  setText(trialsField_, q(trials.contains("field") ? str(trials, "field") : "data"));
  trialsCsv_->setText(q(str(trials, "csv")));

  stamp_->setCurrentIndex(str(ros, "stamp") == "record" ? 1 : 0);
  timeZero_->setCurrentIndex(str(ros, "time_zero") == "bag_start" ? 1 : 0);
  filling_ = false;
}

void ImportBagDialog::jsonFromForm() const {
  Json j = base_.empty() ? Json::object() : Json::parse(base_);
  if (!j.contains("format")) j["format"] = "audio-tactile-session";
  if (!j.contains("version")) j["version"] = 1;
  put(j, "object", object_->text());
  put(j, "behavior", behavior_->currentText());
  put(j, "model", model_->text());

  Json& tactile = j["tactile"];
  if (!tactile.is_object()) tactile = Json::object();
  Json& ros = j["ros"];
  if (!ros.is_object()) ros = Json::object();
  Json oldRosTactile = ros.contains("tactile") && ros["tactile"].is_object() ? ros["tactile"] : Json::object();
  Json oldPoses = ros.contains("poses") && ros["poses"].is_object() ? ros["poses"] : Json::object();
  // Arrays keep the keys the form has no field for (a serial, the cell order).
  std::map<std::string, Json> oldArrays;
  if (tactile.contains("arrays") && tactile["arrays"].is_array())
    for (const Json& a : tactile["arrays"])
      if (a.is_object()) oldArrays[str(a, "name")] = a;

  const bool perArray = tactileMode_->currentIndex() == 0;
  const bool tf = poseMode_->currentIndex() == 0;
  Json arrays = Json::array();
  Json rosTactile = Json::object();
  Json poses = Json::object();
  if (tf) {
    for (auto it = oldPoses.begin(); it != oldPoses.end(); ++it)
      if (it.key() != "frames" && !it->is_object()) poses[it.key()] = *it;  // topic, static_topic, ...
    put(poses, "topic", tfTopic_->currentText());
    put(poses, "base_frame", baseFrame_->text());
    poses["frames"] = Json::object();
  }
  if (!perArray) {
    rosTactile = oldRosTactile.contains("topic") ? oldRosTactile : Json::object();
    put(rosTactile, "topic", allTopic_->currentText());
    put(rosTactile, "field", allField_->currentText());
    put(rosTactile, "name_field", allNameField_->currentText());
  }
  for (int r = 0; r < arrays_->rowCount(); ++r) {
    auto text = [&](int c) { return arrays_->item(r, c) ? arrays_->item(r, c)->text().trimmed() : QString(); };
    const std::string name = s(text(Name));
    Json a = oldArrays.count(name) ? oldArrays[name] : Json::object();
    a["name"] = name;
    // A number that does not read stays text: the parser names the key.
    auto number = [&](int c, bool integer) -> Json {
      bool ok = false;
      const double v = text(c).toDouble(&ok);
      if (!ok) return s(text(c));
      return integer && v == static_cast<int>(v) ? Json(static_cast<int>(v)) : Json(v);
    };
    a["rows"] = number(Rows, true);
    a["cols"] = number(Cols, true);
    a["pitch"] = {number(PitchX, false), number(PitchY, false)};
    arrays.push_back(a);
    if (perArray) {
      Json t = oldRosTactile.contains(name) && oldRosTactile[name].is_object() ? oldRosTactile[name] : Json::object();
      put(t, "topic", qobject_cast<QComboBox*>(arrays_->cellWidget(r, Topic))->currentText());
      put(t, "field", qobject_cast<QComboBox*>(arrays_->cellWidget(r, Field))->currentText());
      rosTactile[name] = t;
    }
    if (tf) {
      poses["frames"][name] = s(qobject_cast<QLineEdit*>(arrays_->cellWidget(r, Frame))->text());
    } else {
      Json p = oldPoses.contains(name) && oldPoses[name].is_object() ? oldPoses[name] : Json::object();
      put(p, "topic", qobject_cast<QComboBox*>(arrays_->cellWidget(r, PoseTopic))->currentText());
      poses[name] = p;
    }
  }
  tactile["arrays"] = arrays;
  Json localization = Json::array();
  for (const QString& n : localization_->text().split(',', Qt::SkipEmptyParts))
    if (!n.trimmed().isEmpty()) localization.push_back(s(n));
  tactile["localization_arrays"] = localization;
  put(tactile, "actuation_array", actuation_->currentText());

  Json audio = ros.contains("audio") && ros["audio"].is_object() ? ros["audio"] : Json::object();
  put(audio, "topic", audioTopic_->currentText());
  put(audio, "info_topic", audioInfo_->currentText());
  ros["audio"] = audio;
  ros["tactile"] = rosTactile;
  ros["poses"] = poses;
  Json trials = ros.contains("trials") && ros["trials"].is_object() ? ros["trials"] : Json::object();
  if (trialsMode_->currentIndex() == 0) {
    trials.erase("csv");
    put(trials, "topic", trialsTopic_->currentText());
    put(trials, "field", trialsField_->currentText());
  } else {
    trials.erase("topic");
    trials.erase("field");
    put(trials, "csv", trialsCsv_->text());
  }
  ros["trials"] = trials;
  ros["stamp"] = s(stamp_->currentData().toString());
  ros["time_zero"] = s(timeZero_->currentData().toString());
  base_ = j.dump(2);
}

void ImportBagDialog::tabChanged(int index) {
  if (index == 1) {
    json_->setPlainText(mapJson());
  } else if (json_->document()->isModified()) {
    // Back to the form: what was typed as JSON becomes the form (or, where it is not JSON, the
    // JSON tab stays with the message).
    if (setMapJson(json_->toPlainText())) {
      json_->document()->setModified(false);
      clearProblem();
    } else {
      tabs_->blockSignals(true);
      tabs_->setCurrentIndex(1);
      tabs_->blockSignals(false);
    }
  }
}

QWidget* ImportBagDialog::fieldWidget(const QString& key) const {
  auto rowOf = [this](const QString& name) {
    for (int r = 0; r < arrays_->rowCount(); ++r)
      if (arrays_->item(r, Name) && arrays_->item(r, Name)->text().trimmed() == name) return r;
    return -1;
  };
  const QStringList parts = key.split('.');
  if (parts.isEmpty()) return nullptr;
  if (key == "object") return object_;
  if (key == "behavior") return behavior_;
  if (key == "model") return model_;
  if (key.startsWith("tactile.localization_arrays")) return localization_;
  if (key.startsWith("tactile.actuation_array")) return actuation_;
  if (key.startsWith("tactile")) return arrays_;
  if (parts[0] != "ros" || parts.size() < 2) return nullptr;
  const QString section = parts[1];
  const QString sub = parts.size() > 2 ? parts[2] : QString();
  const QString leaf = parts.size() > 3 ? parts[3] : QString();
  if (section == "audio") return sub == "info_topic" ? audioInfo_ : audioTopic_;
  if (section == "stamp") return stamp_;
  if (section == "time_zero") return timeZero_;
  if (section == "trials") {
    if (sub == "field") return trialsField_;
    if (sub == "csv") return trialsCsv_;
    return trialsMode_->currentIndex() == 0 ? static_cast<QWidget*>(trialsTopic_) : trialsCsv_;
  }
  if (section == "tactile") {
    if (sub == "topic") return allTopic_;
    if (sub == "field") return allField_;
    if (sub == "name_field") return allNameField_;
    const int r = rowOf(sub);
    if (r < 0) return tactileMode_->currentIndex() == 1 ? static_cast<QWidget*>(allTopic_) : arrays_;
    return arrays_->cellWidget(r, leaf == "field" ? Field : Topic);
  }
  if (section == "poses") {
    if (sub == "base_frame") return baseFrame_;
    if (sub == "topic" || sub == "static_topic") return tfTopic_;
    if (sub == "frames") {
      const int r = rowOf(leaf);
      return r < 0 ? static_cast<QWidget*>(arrays_) : arrays_->cellWidget(r, Frame);
    }
    const int r = rowOf(sub);
    return r < 0 ? static_cast<QWidget*>(poseMode_) : arrays_->cellWidget(r, PoseTopic);
  }
  return nullptr;
}

void ImportBagDialog::clearProblem() {
  problem_->clear();
  problem_->setVisible(false);
  problemField_.clear();
  if (marked_) marked_->setStyleSheet({});
  marked_ = nullptr;
}

void ImportBagDialog::showProblem(const QString& message, const QString& field) {
  clearProblem();
  problemField_ = field;
  problem_->setText(message);
  problem_->setVisible(true);
  if (QWidget* w = fieldWidget(field)) {
    marked_ = w;
    w->setStyleSheet("border: 2px solid #d03030;");
    if (tabs_->currentIndex() == 0)
      if (auto* scroll = qobject_cast<QScrollArea*>(tabs_->widget(0))) scroll->ensureWidgetVisible(w);
  }
}

QString ImportBagDialog::problem() const { return problem_->text(); }

bool ImportBagDialog::validate() {
  if (tabs_->currentIndex() == 1 && json_->document()->isModified()) {
    if (!setMapJson(json_->toPlainText())) return false;
    json_->document()->setModified(false);
  }
  clearProblem();
  if (!bag_) {
    showProblem("Choose a bag first", {});
    return false;
  }
  try {
    checkAgainstBag(parseBagMap(mapJson().toStdString(), "the map").ros);
  } catch (const FileError& e) {
    showProblem(QString::fromStdString(e.what()), QString::fromStdString(e.field()));
    return false;
  } catch (const std::exception& e) {
    showProblem(QString::fromStdString(e.what()), {});
    return false;
  }
  return true;
}

void ImportBagDialog::checkAgainstBag(const BagMap& ros) const {
  // What the parser cannot know without the bag: that the topics exist and the fields are
  // numeric. Said here, before a run, in the parser's words (file: key: problem).
  const std::string file = bagFile_.toStdString();
  auto find = [this](const std::string& topic) -> const BagTopicInfo* {
    for (const auto& t : topics_)
      if (t.topic == topic) return &t;
    return nullptr;
  };
  auto topic = [&](const std::string& name, const std::string& key) -> const BagTopicInfo* {
    if (name.empty()) return nullptr;
    const BagTopicInfo* t = find(name);
    if (!t) throw FileError(file, 0, key, "the bag has no topic " + name);
    return t;
  };
  topic(ros.audio.topic, "ros.audio.topic");
  topic(ros.audio.infoTopic, "ros.audio.info_topic");
  for (const auto& m : ros.tactile) {
    const std::string key = m.array.empty() ? "ros.tactile" : "ros.tactile." + m.array;
    const BagTopicInfo* t = topic(m.topic, key + ".topic");
    if (!t || m.field.empty() || t->numericFields.empty()) continue;
    if (std::find(t->numericFields.begin(), t->numericFields.end(), m.field) == t->numericFields.end()) {
      std::string choices;
      for (const auto& f : t->numericFields) choices += (choices.empty() ? "" : ", ") + f;
      throw FileError(file, 0, key + ".field",
                      m.topic + " (" + t->type + ") has no numeric field '" + m.field + "'; its numeric fields: " + choices);
    }
  }
  if (!ros.poses.frames.empty()) topic(ros.poses.topic, "ros.poses.topic");
  for (const auto& [array, name] : ros.poses.poseTopics) topic(name, "ros.poses." + array + ".topic");
  topic(ros.trials.topic, "ros.trials.topic");
}

void ImportBagDialog::setOutputFolder(const QString& folder) { output_->setText(folder); }

QString ImportBagDialog::outputFolder() const { return output_->text().trimmed(); }

bool ImportBagDialog::startImport() {
  if (busy_) return false;
  if (!validate()) return false;
  const QString outText = outputFolder();
  if (outText.isEmpty()) {
    showProblem("Choose the folder to write the session into", {});
    return false;
  }
  const fs::path out = fs::absolute(fs::path(outText.toStdString())).lexically_normal();
  std::error_code probe;
  if (fs::exists(out, probe) && !(fs::is_directory(out, probe) && fs::is_empty(out, probe))) {
    showProblem(outText + " exists and is not empty: choose a new folder for the session", {});
    return false;
  }
  BagImportMap map;
  const std::string json = mapJson().toStdString();
  try {
    map = parseBagMap(json, "the map");
  } catch (const std::exception& e) {
    showProblem(QString::fromStdString(e.what()), {});
    return false;
  }
  // Remembered before the run: a map that was checked is worth keeping even when the import
  // then fails on the data.
  QSettings settings;
  settings.setValue(settingsKey(bagFile_) + "/map", q(json));
  settings.setValue(settingsKey(bagFile_) + "/folder", QFileInfo(bagFile_).absolutePath());

  cancel_ = std::make_shared<std::atomic<bool>>(false);
  setBusy(true, "Importing");
  bagInfo_->setText("Importing " + bagFile_ + " into " + outText + " ...");
  struct Outcome {
    QString error;
    bool ok = false, stopped = false;
  };
  auto* watcher = new QFutureWatcher<Outcome>(this);
  connect(watcher, &QFutureWatcher<Outcome>::finished, this, [this, watcher, outText] {
    const Outcome r = watcher->result();
    watcher->deleteLater();
    setBusy(false, {});
    if (r.ok) {
      bagInfo_->setText("Imported into " + outText);
      emit imported(outText);
      accept();
    } else if (r.stopped) {
      bagInfo_->setText("Import cancelled: nothing was written");
      emit importCancelled();
    } else {
      bagInfo_->setText("The import failed");
      showProblem(r.error, {});
      emit importFailed(r.error);
    }
  });
  auto bag = bag_;
  auto cancel = cancel_;
  auto progress = reporter();
  watcher->setFuture(QtConcurrent::run(pool_, [bag, map, out, cancel, progress]() -> Outcome {
    Outcome o;
    // Written beside the target and renamed into place when whole: a cancel or a failure leaves
    // no folder that would read as a session.
    const fs::path partial =
        out.parent_path() / ("." + out.filename().string() + ".importing-" + std::to_string(getpid()));
    try {
      std::error_code ec;
      fs::remove_all(partial, ec);
      const Session session = importBag(*bag, map, progress);
      if (cancel->load()) throw Error("cancelled");
      SessionWriteOptions options;  // as importBagToFolder: the bag's encoding kept
      options.audioEncoding = session.audio.encoding;
      writeSession(session, partial, options);
      if (cancel->load()) throw Error("cancelled");
      fs::create_directories(out.parent_path());
      if (fs::exists(out)) fs::remove(out);  // empty (checked before the run)
      fs::rename(partial, out);
      o.ok = true;
    } catch (const std::bad_alloc&) {
      o.error = "out of memory importing the bag";
    } catch (const std::exception& e) {
      o.stopped = cancel->load();
      o.error = QString::fromStdString(e.what());
    }
    if (!o.ok) {
      std::error_code ec;
      fs::remove_all(partial, ec);
    }
    return o;
  }));
  return true;
}

void ImportBagDialog::cancel() {
  if (cancel_) cancel_->store(true);
}

void ImportBagDialog::reject() {
  // Cancel stops what runs; only an idle dialog closes.
  if (busy_) {
    cancel();
    return;
  }
  QDialog::reject();
}

}  // namespace actuate
