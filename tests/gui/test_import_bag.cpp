// File > Import ROS Bag (issue 18): the dialog on bags written here by tests/data/rosbag_writer.py
// with a tactile message type the project has never seen (acme_hand/TactileFrame). What each bag
// holds is known by construction (topics, counts, times, the trials' stage times), and the
// dialog's table, form and the session the window opens are held against it. Skipped where
// Debian's python3-rosbag is missing.
#include <QVTKOpenGLNativeWidget.h>
#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QLineEdit>
#include <QProcess>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTableWidget>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/gui/Application.h"
#include "app/gui/FileActions.h"
#include "app/gui/ImportBagDialog.h"
#include "io/BagImport.h"
#include "io/SessionReader.h"
#include "model/Error.h"
#include "tests/RosbagTestSupport.h"
#include "tests/gui/GuiTestSupport.h"

namespace actuate {
namespace {

using Json = nlohmann::json;

// The bag: 16 kHz mono S16LE audio in 0.1 s AudioData chunks with an AudioInfo; four arrays of
// 24 cells at 50 Hz on their own topics (header stamps = record times); /tf with base_link ->
// ARRAY_link at 50 Hz (array i at x = 0.4 + 0.01 i, z = 0.2); stage markers of TRIALS trials,
// trial n: localize [2 + 3n, 3 + 3n), actuate [3 + 3n, 3.5 + 3n). Times from T0 = 1712345678 s,
// the first data message; the (latched) info comes 10 ms before it, as a recorder that started
// before the microphone leaves it.
const char* kWriter = R"PY(
import sys
sys.path.insert(0, sys.argv[1])
import rosbag_writer as rw
out, trials = sys.argv[2], int(sys.argv[3])
T0 = 1712345678 * 10**9
S = 10**9
dur = 3 * trials + 3
rw.define("acme_hand/TactileFrame", "Header header\nfloat32[] pressure\nuint16 sensor_id\n")
arrays = ["f1", "f2", "f3", "palm"]
with rw.open_bag(out) as bag:
    bag.write("/mic/audio_info", rw.make("audio_common_msgs/AudioInfo",
              {"channels": 1, "sample_rate": 16000, "sample_format": "S16LE", "bitrate": 256000,
               "coding_format": "wave"}), rw.ros_time(T0 - S // 100))
    for k in range(dur * 10):
        bag.write("/mic/audio", rw.make("audio_common_msgs/AudioData", {"data": {"ramp": 3200}}),
                  rw.ros_time(T0 + k * S // 10))
    for k in range(dur * 50):
        t = T0 + k * S // 50
        for i, a in enumerate(arrays):
            bag.write("/hand/tactile/" + a, rw.make("acme_hand/TactileFrame",
                      {"header": {"seq": k, "stamp": t, "frame_id": a + "_link"},
                       "pressure": [100.0 + i + (c % 5) for c in range(24)], "sensor_id": i}), rw.ros_time(t))
        tfs = [{"header": {"seq": k, "stamp": t, "frame_id": "base_link"}, "child_frame_id": a + "_link",
                "transform": {"translation": {"x": 0.4 + 0.01 * i, "y": 0.0, "z": 0.2},
                              "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}
               for i, a in enumerate(arrays)]
        bag.write("/tf", rw.make("tf2_msgs/TFMessage", {"transforms": tfs}), rw.ros_time(t))
    for n in range(trials):
        base = T0 + (2 + 3 * n) * S
        for stage, off in (("localize_start", 0), ("localize_end", S), ("actuate_start", S),
                           ("actuate_end", 3 * S // 2)):
            bag.write("/behavior/stage", rw.make("std_msgs/String", {"data": stage}), rw.ros_time(base + off))
)PY";


fs::path writeBag(const fs::path& bag, int trials) {
  fs::create_directories(bag.parent_path());
  const fs::path script = workDir() / "make_bag.py";
  if (!fs::exists(script)) std::ofstream(script) << kWriter;
  QProcess p;
  p.start(ACTUATE_PYTHON, {QString::fromStdString(script.string()), ACTUATE_TEST_DATA,
                           QString::fromStdString(bag.string()), QString::number(trials)});
  EXPECT_TRUE(p.waitForFinished(120000));
  EXPECT_EQ(p.exitCode(), 0) << p.readAllStandardError().toStdString();
  return bag;
}

// Two bags of one robot in one folder (3 and 2 trials), written once per process.
const fs::path& bagA() {
  static const fs::path f = writeBag(workDir() / "robot" / "run-a.bag", 3);
  return f;
}
const fs::path& bagB() {
  static const fs::path f = writeBag(workDir() / "robot" / "run-b.bag", 2);
  return f;
}

const std::vector<std::string> kArrays = {"f1", "f2", "f3", "palm"};


void openBag(ImportBagDialog& d, const fs::path& bag) {
  QSignalSpy opened(&d, &ImportBagDialog::bagOpened);
  QSignalSpy failed(&d, &ImportBagDialog::bagFailed);
  ASSERT_TRUE(d.openBag(QString::fromStdString(bag.string())));
  ASSERT_TRUE(waitFor([&] { return opened.count() + failed.count() > 0; })) << "the bag did not open";
  ASSERT_EQ(failed.count(), 0) << failed.first().first().toString().toStdString();
}

template <typename W>
W* widget(const ImportBagDialog& d, const QString& key) {
  auto* w = qobject_cast<W*>(d.fieldWidget(key));
  EXPECT_NE(w, nullptr) << "no widget of the right kind for " << key.toStdString();
  return w;
}

// What the template leaves as placeholders for a person to fill: the object, the base frame and
// the arrays' frames.
void fillPlaceholders(ImportBagDialog& d, const QString& object) {
  widget<QLineEdit>(d, "object")->setText(object);
  widget<QLineEdit>(d, "ros.poses.base_frame")->setText("base_link");
  for (const auto& a : kArrays)
    widget<QLineEdit>(d, QString::fromStdString("ros.poses.frames." + a))->setText(QString::fromStdString(a + "_link"));
}

void forgetMaps() {
  QSettings settings;
  settings.remove("importBag");
}

class ImportBag : public ::testing::Test {
 protected:
  void SetUp() override { forgetMaps(); }
};

TEST_F(ImportBag, TheDialogListsTheBagsTopicsWithTheirTypesCountsAndTimes) {
  SKIP_WITHOUT_ROSBAG();
  ImportBagDialog d;
  openBag(d, bagA());
  struct Expected {
    const char* topic;
    const char* type;
    int count;
    const char* from;
    const char* to;
  };
  // 12 s of data: audio chunks every 0.1 s, tactile and tf every 0.02 s, markers of 3 trials;
  // times from the bag's start (the info message, 10 ms before the data).
  const std::vector<Expected> expected = {
      {"/mic/audio_info", "audio_common_msgs/AudioInfo", 1, "0.000", "0.000"},
      {"/mic/audio", "audio_common_msgs/AudioData", 120, "0.010", "11.910"},
      {"/hand/tactile/f1", "acme_hand/TactileFrame", 600, "0.010", "11.990"},
      {"/hand/tactile/palm", "acme_hand/TactileFrame", 600, "0.010", "11.990"},
      {"/tf", "tf2_msgs/TFMessage", 600, "0.010", "11.990"},
      {"/behavior/stage", "std_msgs/String", 12, "2.010", "9.510"},
  };
  const QTableWidget* t = d.topicTable();
  ASSERT_EQ(t->rowCount(), 8);  // the four tactile topics, audio and info, tf, markers
  for (const auto& e : expected) {
    int row = -1;
    for (int r = 0; r < t->rowCount(); ++r)
      if (t->item(r, 0)->text() == e.topic) row = r;
    ASSERT_GE(row, 0) << e.topic << " not listed";
    EXPECT_EQ(t->item(row, 1)->text().toStdString(), e.type) << e.topic;
    EXPECT_EQ(t->item(row, 2)->text().toInt(), e.count) << e.topic;
    EXPECT_EQ(t->item(row, 3)->text().toStdString(), e.from) << e.topic;
    EXPECT_EQ(t->item(row, 4)->text().toStdString(), e.to) << e.topic;
  }
  // A tactile field combo offers the custom type's numeric fields, and no string field.
  auto* field = widget<QComboBox>(d, "ros.tactile.f2.field");
  ASSERT_NE(field, nullptr);
  EXPECT_GE(field->findText("pressure"), 0);
  EXPECT_GE(field->findText("sensor_id"), 0);
  EXPECT_LT(field->findText("header.frame_id"), 0);
}

TEST_F(ImportBag, TheTemplateFillsTheFormAndTheFormWritesItBack) {
  SKIP_WITHOUT_ROSBAG();
  ImportBagDialog d;
  openBag(d, bagA());
  EXPECT_FALSE(d.mapRemembered());
  EXPECT_EQ(widget<QComboBox>(d, "ros.audio.topic")->currentText(), "/mic/audio");
  EXPECT_EQ(widget<QComboBox>(d, "ros.audio.info_topic")->currentText(), "/mic/audio_info");
  EXPECT_EQ(widget<QComboBox>(d, "ros.trials.topic")->currentText(), "/behavior/stage");
  EXPECT_EQ(widget<QComboBox>(d, "ros.poses.topic")->currentText(), "/tf");
  for (const auto& a : kArrays) {
    const QString key = QString::fromStdString("ros.tactile." + a);
    EXPECT_TRUE(widget<QComboBox>(d, key + ".topic")->currentText().startsWith("/hand/tactile/")) << a;
    EXPECT_EQ(widget<QComboBox>(d, key + ".field")->currentText(), "pressure") << a;
  }
  // Every key the template sets comes back from the form with its value (the form adds only
  // the defaults it shows: stamp and time zero).
  const RosBag bag(bagA());
  const Json templ = Json::parse(bagMapTemplate(bag));
  const Json form = Json::parse(d.mapJson().toStdString());
  const Json patch = Json::diff(templ, form);
  for (const Json& op : patch) {
    const std::string path = op["path"];
    EXPECT_TRUE(op["op"] == "add" && (path == "/ros/stamp" || path == "/ros/time_zero"))
        << "the form changed the template at " << path << ": " << op.dump();
  }
}

TEST_F(ImportBag, AWrongFieldShowsTheParsersMessageAtTheFieldItNames) {
  SKIP_WITHOUT_ROSBAG();
  ImportBagDialog d;
  openBag(d, bagA());
  fillPlaceholders(d, "drill");
  ASSERT_TRUE(d.validate()) << d.problem().toStdString();
  EXPECT_TRUE(d.problem().isEmpty());

  // Rows that are not a number: the parser's own words, and the arrays table marked.
  QTableWidget* arrays = widget<QTableWidget>(d, "tactile.arrays");
  ASSERT_NE(arrays, nullptr);
  arrays->item(1, 1)->setText("four");
  std::string parserMessage, parserField;
  try {
    parseBagMap(d.mapJson().toStdString(), "the map");
    ADD_FAILURE() << "the parser took rows \"four\"";
  } catch (const FileError& e) {
    parserMessage = e.what();
    parserField = e.field();
  }
  EXPECT_FALSE(d.validate());
  EXPECT_EQ(d.problem().toStdString(), parserMessage);
  EXPECT_EQ(d.problemField().toStdString(), parserField);
  EXPECT_NE(parserField.find("rows"), std::string::npos) << parserField;
  EXPECT_FALSE(arrays->styleSheet().isEmpty()) << "the field the message names is not marked";
  EXPECT_FALSE(d.startImport());
  arrays->item(1, 1)->setText("4");
  ASSERT_TRUE(d.validate()) << d.problem().toStdString();
  EXPECT_TRUE(arrays->styleSheet().isEmpty());

  // A tf frame left empty: the parser names ros.poses.frames.f3, whose cell is marked.
  auto* frame = widget<QLineEdit>(d, "ros.poses.frames.f3");
  frame->setText("");
  EXPECT_FALSE(d.validate());
  EXPECT_TRUE(d.problemField().startsWith("ros.poses.frames")) << d.problemField().toStdString();
  EXPECT_FALSE(frame->styleSheet().isEmpty());
  frame->setText("f3_link");

  // A field the bag's type does not have (the parser cannot know it; the dialog checks it
  // against the bag's definitions before a run): named with the numeric fields there are.
  auto* field = widget<QComboBox>(d, "ros.tactile.f1.field");
  field->setCurrentText("presure");
  EXPECT_FALSE(d.validate());
  EXPECT_EQ(d.problemField(), "ros.tactile.f1.field");
  EXPECT_TRUE(d.problem().contains("presure") && d.problem().contains("pressure")) << d.problem().toStdString();
  EXPECT_FALSE(field->styleSheet().isEmpty());

  // An unknown ros key typed in the JSON: the strict parser names it.
  Json map = Json::parse(d.mapJson().toStdString());
  map["ros"]["tactile"]["f1"]["field"] = "pressure";
  map["ros"]["tactile"]["f1"]["feild"] = "pressure";
  ASSERT_TRUE(d.setMapJson(QString::fromStdString(map.dump())));
  EXPECT_FALSE(d.validate());
  EXPECT_TRUE(d.problem().contains("ros.tactile.f1.feild")) << d.problem().toStdString();

  // Not JSON at all: said, and the form keeps what it had.
  EXPECT_FALSE(d.setMapJson("{\"object\": "));
  EXPECT_TRUE(d.problem().contains("not valid JSON")) << d.problem().toStdString();
  EXPECT_EQ(widget<QLineEdit>(d, "object")->text(), "drill");
}

TEST_F(ImportBag, AnImportWritesTheSessionTheBagHoldsAndTheWindowOpensIt) {
  SKIP_WITHOUT_ROSBAG();
  MainWindow w;
  w.setInteractive(false);
  ImportBagDialog* d = w.fileActions()->bagDialog();
  openBag(*d, bagA());
  fillPlaceholders(*d, "bag-drill");
  const fs::path out = workDir() / "imported" / "run-a";
  d->setOutputFolder(QString::fromStdString(out.string()));
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  QSignalSpy failed(d, &ImportBagDialog::importFailed);
  ASSERT_TRUE(d->startImport()) << d->problem().toStdString();
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0 || failed.count() > 0; }));
  ASSERT_EQ(failed.count(), 0) << failed.first().first().toString().toStdString();
  EXPECT_EQ(loaded.first().first().toString().toStdString(), out.string());
  ASSERT_TRUE(w.document()->hasSession());
  const Session& s = *w.document()->session();
  EXPECT_EQ(s.object, "bag-drill");
  ASSERT_EQ(s.arrays.size(), kArrays.size());
  for (std::size_t i = 0; i < kArrays.size(); ++i) EXPECT_EQ(s.arrays[i].name, kArrays[i]);
  // Three trials at the marker times the bag was written with (time zero: its first message).
  ASSERT_EQ(s.trials.size(), 3u);
  for (int n = 0; n < 3; ++n) {
    const Trial& t = s.trials[static_cast<std::size_t>(n)];
    EXPECT_NEAR(t.localizeStart, 2.0 + 3 * n, 1e-9);
    EXPECT_NEAR(t.localizeEnd, 3.0 + 3 * n, 1e-9);
    EXPECT_NEAR(t.actuateStart, 3.0 + 3 * n, 1e-9);
    EXPECT_NEAR(t.actuateEnd, 3.5 + 3 * n, 1e-9);
  }
  // The streams: 120 chunks of 1600 samples, 600 tactile rows (arrays published together),
  // each array's tf pose.
  EXPECT_EQ(s.audio.samples.size(), 120u * 1600u);
  EXPECT_DOUBLE_EQ(s.audio.sampleRate, 16000.0);
  EXPECT_EQ(s.tactile.sampleCount(), 600u);
  EXPECT_FLOAT_EQ(s.tactile.value(0, s.columnOffset(3) + 2), 100.0f + 3 + 2);
  ASSERT_EQ(s.poses.size(), kArrays.size());
  // The window's trial table shows the three.
  EXPECT_EQ(w.trialTable()->model()->rowCount(), 3);
  EXPECT_FALSE(d->isVisible());
}

TEST_F(ImportBag, TheMapIsOfferedAgainForTheNextBagFromTheSameFolder) {
  SKIP_WITHOUT_ROSBAG();
  MainWindow w;
  w.setInteractive(false);
  {
    ImportBagDialog first;
    openBag(first, bagA());
    fillPlaceholders(first, "remembered-drill");
    widget<QComboBox>(first, "ros.stamp")->setCurrentIndex(1);  // record time
    first.setOutputFolder(QString::fromStdString((workDir() / "remember" / "a").string()));
    QSignalSpy done(&first, &ImportBagDialog::imported);
    QSignalSpy failed(&first, &ImportBagDialog::importFailed);
    ASSERT_TRUE(first.startImport()) << first.problem().toStdString();
    ASSERT_TRUE(waitFor([&] { return done.count() + failed.count() > 0; }));
    ASSERT_EQ(failed.count(), 0) << failed.first().first().toString().toStdString();
  }
  // Another dialog (as after a restart: the map is in QSettings), another bag of that folder.
  ImportBagDialog* d = w.fileActions()->bagDialog();
  openBag(*d, bagB());
  EXPECT_TRUE(d->mapRemembered());
  EXPECT_EQ(widget<QLineEdit>(*d, "object")->text(), "remembered-drill");
  EXPECT_EQ(widget<QLineEdit>(*d, "ros.poses.frames.palm")->text(), "palm_link");
  EXPECT_EQ(widget<QComboBox>(*d, "ros.stamp")->currentIndex(), 1);
  const fs::path out = workDir() / "remember" / "b";
  d->setOutputFolder(QString::fromStdString(out.string()));
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  ASSERT_TRUE(d->startImport()) << d->problem().toStdString();
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  ASSERT_TRUE(w.document()->hasSession());
  EXPECT_EQ(w.document()->session()->object, "remembered-drill");
  EXPECT_EQ(w.document()->session()->trials.size(), 2u);  // bag B's two

  // A bag in another folder starts from the template again.
  const fs::path elsewhere = workDir() / "other-robot" / "run.bag";
  fs::create_directories(elsewhere.parent_path());
  fs::copy_file(bagB(), elsewhere, fs::copy_options::overwrite_existing);
  ImportBagDialog fresh;
  openBag(fresh, elsewhere);
  EXPECT_FALSE(fresh.mapRemembered());
  EXPECT_EQ(widget<QLineEdit>(fresh, "object")->text(), "?");
  EXPECT_NE(ImportBagDialog::settingsKey(QString::fromStdString(elsewhere.string())),
            ImportBagDialog::settingsKey(QString::fromStdString(bagB().string())));
}

TEST_F(ImportBag, CancelLeavesNoSessionFolderAndTheWindowAsItWas) {
  SKIP_WITHOUT_ROSBAG();
  static const fs::path drill = simulateDrill(6, "drill6");
  MainWindow w;
  w.setInteractive(false);
  openAndWait(w, drill);
  const QString before = w.document()->folder();
  ImportBagDialog* d = w.fileActions()->bagDialog();
  openBag(*d, bagA());
  fillPlaceholders(*d, "cancelled");
  const fs::path parent = workDir() / "cancelled";
  const fs::path out = parent / "run-a";
  d->setOutputFolder(QString::fromStdString(out.string()));
  QSignalSpy cancelled(d, &ImportBagDialog::importCancelled);
  QSignalSpy done(d, &ImportBagDialog::imported);
  QSignalSpy failed(d, &ImportBagDialog::importFailed);
  ASSERT_TRUE(d->startImport());
  EXPECT_TRUE(d->busy());
  d->cancel();
  ASSERT_TRUE(waitFor([&] { return cancelled.count() + done.count() + failed.count() > 0; }));
  EXPECT_EQ(cancelled.count(), 1);
  EXPECT_EQ(done.count(), 0);
  EXPECT_EQ(failed.count(), 0);
  EXPECT_FALSE(d->busy());
  // Nothing under the parent reads as a session (no session.json anywhere), nothing left over.
  EXPECT_FALSE(fs::exists(out));
  if (fs::exists(parent))
    for (const auto& e : fs::recursive_directory_iterator(parent))
      ADD_FAILURE() << "left behind: " << e.path();
  EXPECT_EQ(w.document()->folder(), before);
  EXPECT_EQ(w.document()->session()->trials.size(), 6u);
  // The dialog is still usable: the same import, not cancelled, goes through.
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  ASSERT_TRUE(d->startImport()) << d->problem().toStdString();
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0 || failed.count() > 0; }));
  EXPECT_EQ(w.document()->session()->trials.size(), 3u);
  EXPECT_TRUE(fs::exists(out / "session.json"));
}

TEST_F(ImportBag, ABagThatWillNotOpenIsSaidInTheDialog) {
  SKIP_WITHOUT_ROSBAG();
  ImportBagDialog d;
  const fs::path notBag = workDir() / "not-a.bag";
  std::ofstream(notBag) << "this is not a bag\n";
  QSignalSpy failed(&d, &ImportBagDialog::bagFailed);
  ASSERT_TRUE(d.openBag(QString::fromStdString(notBag.string())));
  ASSERT_TRUE(waitFor([&] { return failed.count() > 0; }));
  EXPECT_TRUE(d.problem().contains("not-a.bag")) << d.problem().toStdString();
  EXPECT_EQ(d.topicTable()->rowCount(), 0);
  EXPECT_FALSE(d.startImport());
  // Half a bag (cut mid-chunk): refused as well, and a good bag opens after both.
  const fs::path half = workDir() / "half.bag";
  fs::copy_file(bagA(), half, fs::copy_options::overwrite_existing);
  fs::resize_file(half, fs::file_size(half) / 2);
  ASSERT_TRUE(d.openBag(QString::fromStdString(half.string())));
  ASSERT_TRUE(waitFor([&] { return failed.count() > 1; }));
  EXPECT_TRUE(d.problem().contains("half.bag")) << d.problem().toStdString();
  openBag(d, bagA());
  EXPECT_EQ(d.topicTable()->rowCount(), 8);
  EXPECT_TRUE(d.problem().isEmpty());
}

// docs/images/import-bag.png: not a check, run by hand (--gtest_also_run_disabled_tests
// --gtest_filter=*Screenshot*, ACTUATE_SCREENSHOT=FILE) under xvfb-run.
TEST_F(ImportBag, DISABLED_ScreenshotForTheDocs) {
  SKIP_WITHOUT_ROSBAG();
  const char* file = std::getenv("ACTUATE_SCREENSHOT");
  ASSERT_NE(file, nullptr) << "set ACTUATE_SCREENSHOT to the PNG to write";
  const fs::path bag = workDir() / "lab" / "drill-2024-04-05.bag";
  fs::create_directories(bag.parent_path());
  fs::copy_file(bagA(), bag, fs::copy_options::overwrite_existing);
  ImportBagDialog d;
  d.resize(1180, 960);
  d.show();
  openBag(d, bag);
  fillPlaceholders(d, "drill");
  d.setOutputFolder("/data/sessions/drill-2024-04-05");
  waitFor([] { return false; }, 500);
  ASSERT_TRUE(d.grab().save(file));
}

}  // namespace
}  // namespace actuate

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QStandardPaths::setTestModeEnabled(true);
  actuate::Application app(argc, argv);
  QApplication::setOrganizationName("ActuateTests");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
