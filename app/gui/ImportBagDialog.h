#pragma once
// File > Import ROS Bag (issue 18): a ROS 1 bag's topics in a table and its map (docs/rosbag.md)
// as a form, with the same map as JSON in a second tab, kept in sync. The form starts from
// bagMapTemplate(bag), or from the map last imported from a bag in the same folder (QSettings,
// keyed by the folder): a lab's bags of one robot share one map. parseBagMap checks the map
// before the import, and its message stands under the form with the field it names marked.
//
// Opening the bag and the import run on a thread pool of the dialog's own, one job at a time;
// the destructor cancels and waits, so no job outlives the dialog. The import writes into a
// hidden sibling folder that is renamed into place only when complete: a failed or cancelled
// import leaves no folder that reads as a session. The dialog shows every error itself (no
// modal box), so scripted runs and tests never block on one.
#include <QDialog>
#include <QString>
#include <QStringList>
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "io/RosBag.h"

class QComboBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QTabWidget;
class QTableWidget;
class QThreadPool;

namespace actuate {

struct BagMap;

class ImportBagDialog : public QDialog {
  Q_OBJECT
 public:
  explicit ImportBagDialog(QWidget* parent = nullptr);
  ~ImportBagDialog() override;

  // Opens and indexes the bag in the background; bagOpened or bagFailed follows. Refused (false)
  // while a job runs.
  bool openBag(const QString& file);
  // Asks for a bag (a file dialog) and opens it.
  void chooseBagFile();
  QString bagFile() const { return bagFile_; }
  bool busy() const { return busy_; }
  const std::vector<BagTopicInfo>& topics() const { return topics_; }
  QTableWidget* topicTable() const { return topicTable_; }

  // The map the form describes, as JSON text; keys the form has no field for are kept as they
  // came.
  QString mapJson() const;
  // Fills the form from map JSON. False (and the message shown) where it is not a JSON object.
  bool setMapJson(const QString& json);
  // Starts over from bagMapTemplate(bag).
  void useTemplate();
  // True when the map shown came from the one remembered for the bag's folder.
  bool mapRemembered() const { return remembered_; }
  // The form's widget for a map key ("object", "ros.audio.topic", "ros.tactile.f1.field",
  // "ros.poses.frames.f2", "tactile.arrays[1].rows", ...), or null.
  QWidget* fieldWidget(const QString& key) const;

  // parseBagMap on the map; on a problem shows its message, marks the field it names (and
  // returns false).
  bool validate();
  QString problem() const;
  QString problemField() const { return problemField_; }

  void setOutputFolder(const QString& folder);
  QString outputFolder() const;
  // Validates, remembers the map for the bag's folder, then imports in the background; imported,
  // importFailed or importCancelled follows. False when refused (busy, no bag, a bad map, an
  // output folder that exists and is not empty).
  bool startImport();
  // Cancels the running job (opening or importing).
  void cancel();

  // The QSettings key under which the map for bags in `bagFile`'s folder is kept.
  static QString settingsKey(const QString& bagFile);

 signals:
  void bagOpened(const QString& file);
  void bagFailed(const QString& message);
  void imported(const QString& folder);
  void importFailed(const QString& message);
  void importCancelled();
  void busyChanged(bool busy);

 protected:
  void reject() override;

 private:
  void buildForm();
  void chooseOutput();
  void fillTopics();
  void fillCombos();
  void formFromJson();
  void jsonFromForm() const;
  void addArrayRow(const QString& name, int rows, int cols, double px, double py);
  void paperArrays();
  void tabChanged(int index);
  void showProblem(const QString& message, const QString& field);
  void clearProblem();
  // Throws FileError naming the key of a topic the bag lacks or a field that is not numeric.
  void checkAgainstBag(const BagMap& ros) const;
  void setBusy(bool on, const QString& what);
  std::function<bool(std::uint64_t, std::uint64_t)> reporter();
  QStringList topicsOf(const std::vector<std::string>& typeHints, bool anyNumeric) const;
  QStringList fieldsOf(const QString& topic, bool numeric) const;
  void refillFields(QComboBox* fields, const QString& topic, bool numeric);

  QThreadPool* pool_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  std::shared_ptr<RosBag> bag_;
  std::vector<BagTopicInfo> topics_;
  QString bagFile_;
  bool busy_ = false;
  bool remembered_ = false;
  bool filling_ = false;  // the form is being filled from JSON: no sync back
  // The map as JSON (nlohmann::ordered_json's text): the base the form's values are written into.
  mutable std::string base_;

  QLineEdit* bagEdit_;
  QLabel* bagInfo_;
  QTableWidget* topicTable_;
  QTabWidget* tabs_;
  QLineEdit* object_;
  QComboBox* behavior_;
  QLineEdit* model_;
  QLineEdit* localization_;
  QComboBox* actuation_;
  QComboBox* audioTopic_;
  QComboBox* audioInfo_;
  QComboBox* tactileMode_;
  QComboBox* allTopic_;
  QComboBox* allField_;
  QComboBox* allNameField_;
  QTableWidget* arrays_;
  QComboBox* poseMode_;
  QComboBox* tfTopic_;
  QLineEdit* baseFrame_;
  QComboBox* trialsMode_;
  QComboBox* trialsTopic_;
  QComboBox* trialsField_;
  QLineEdit* trialsCsv_;
  QComboBox* stamp_;
  QComboBox* timeZero_;
  QPlainTextEdit* json_;
  QLineEdit* output_;
  QLabel* problem_;
  QString problemField_;
  QWidget* marked_ = nullptr;
  QProgressBar* progress_;
  QPushButton* import_;
  QPushButton* cancel_button_;
};

}  // namespace actuate
