// resources/actuate.qrc, as the workbench sees it after linking actuate_resources (no
// Q_INIT_RESOURCE): the application icon is there; every toolbar icon draws at 24x24 through
// QIcon (Qt's qsvg plugin, libqt5svg5) with ink on a transparent ground; and the icon list below
// matches the qrc, the files in resources/icons/ and the camera's named views. For review, the
// icons drawn at 24 and 72 px on light and dark grounds go to the work folder (icons.png).
#include <gtest/gtest.h>

#include <QApplication>
#include <QDir>
#include <QFile>
#include <QIcon>
#include <QImage>
#include <QPainter>
#include <QPixmap>
#include <QString>
#include <QXmlStreamReader>
#include <set>
#include <string>

#include "model/Camera.h"

namespace actuate {
namespace {

using Names = std::set<std::string>;

// The toolbar icons, resources/icons/NAME.svg: one per named view, then the actions.
const Names& expectedIcons() {
  static const Names names = [] {
    Names n;
    for (const auto& view : viewNames()) n.insert("view-" + view);
    for (const char* action :
         {"snapshot", "register", "refine", "undo", "redo", "open-session", "open-model", "save"})
      n.insert(action);
    return n;
  }();
  return names;
}

std::string join(const Names& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// What the qrc lists: the files of its one prefix "/", as written in it.
Names qrcFiles() {
  QFile file(QStringLiteral(ACTUATE_RESOURCES_QRC));
  if (!file.open(QIODevice::ReadOnly)) {
    ADD_FAILURE() << "cannot read " << ACTUATE_RESOURCES_QRC;
    return {};
  }
  Names files;
  QXmlStreamReader xml(&file);
  while (!xml.atEnd()) {
    if (xml.readNext() != QXmlStreamReader::StartElement) continue;
    if (xml.name() == QLatin1String("qresource")) {
      EXPECT_EQ(xml.attributes().value("prefix").toString().toStdString(), "/");
    }
    if (xml.name() == QLatin1String("file"))
      files.insert(xml.readElementText().trimmed().toStdString());
  }
  EXPECT_FALSE(xml.hasError()) << ACTUATE_RESOURCES_QRC << ": " << xml.errorString().toStdString();
  return files;
}

class Resources : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (QApplication::instance()) return;
    qputenv("QT_QPA_PLATFORM", "offscreen");
    static int argc = 1;
    static char name[] = "test_resources";
    static char* argv[] = {name, nullptr};
    new QApplication(argc, argv);  // never destroyed: one per process
  }
};

TEST_F(Resources, QrcListsTheAppIconAndExactlyTheExpectedIcons) {
  const Names files = qrcFiles();
  EXPECT_EQ(files.count("actuate.svg"), 1u) << ACTUATE_RESOURCES_QRC << " lacks actuate.svg";
  Names icons;
  for (const auto& f : files) {
    if (f == "actuate.svg") continue;
    const std::string prefix = "icons/", suffix = ".svg";
    const bool shaped = f.size() > prefix.size() + suffix.size() && f.rfind(prefix, 0) == 0 &&
                        f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0;
    EXPECT_TRUE(shaped) << "qrc entry '" << f << "' is not icons/NAME.svg";
    if (shaped) icons.insert(f.substr(prefix.size(), f.size() - prefix.size() - suffix.size()));
  }
  EXPECT_EQ(icons, expectedIcons())
      << "qrc: " << join(icons) << "\ntest: " << join(expectedIcons());
}

TEST_F(Resources, EveryIconFileIsInTheQrc) {
  const QDir dir(QStringLiteral(ACTUATE_SOURCE_DIR "/resources/icons"));
  Names onDisk;
  for (const QString& f : dir.entryList({"*.svg"}, QDir::Files))
    onDisk.insert(f.chopped(4).toStdString());
  EXPECT_EQ(onDisk, expectedIcons()) << "resources/icons/: " << join(onDisk);
}

TEST_F(Resources, AppIconIsRegistered) {
  EXPECT_TRUE(QFile::exists(":/actuate.svg")) << ":/actuate.svg is not registered";
  const QImage img = QIcon(":/actuate.svg").pixmap(64, 64).toImage();
  EXPECT_FALSE(img.isNull()) << "is Qt's SVG plugin there (libqt5svg5)?";
  EXPECT_EQ(img.width(), 64);
  EXPECT_EQ(img.height(), 64);
}

// One icon; ASSERTs end this icon's checks only.
void checkIcon(const std::string& name) {
  const QString path = QString::fromStdString(":/icons/" + name + ".svg");
  ASSERT_TRUE(QFile::exists(path)) << path.toStdString() << " is not registered";

  // Drawn on a 24x24 grid: the viewBox is the design's.
  QFile file(path);
  ASSERT_TRUE(file.open(QIODevice::ReadOnly));
  QXmlStreamReader xml(&file);
  ASSERT_TRUE(xml.readNextStartElement());
  EXPECT_EQ(xml.name().toString().toStdString(), "svg");
  EXPECT_EQ(xml.attributes().value("viewBox").toString().toStdString(), "0 0 24 24");

  const QImage img = QIcon(path).pixmap(24, 24).toImage().convertToFormat(QImage::Format_ARGB32);
  ASSERT_FALSE(img.isNull()) << "is Qt's SVG plugin there (libqt5svg5)?";
  ASSERT_EQ(img.width(), 24);
  ASSERT_EQ(img.height(), 24);
  int inked = 0, clear = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const int alpha = qAlpha(img.pixel(x, y));
      inked += alpha > 128;
      clear += alpha == 0;
    }
  // A stroke icon: at least a tenth of the pixels inked and a quarter left transparent.
  EXPECT_GE(inked, 24 * 24 / 10) << "inked pixels";
  EXPECT_GE(clear, 24 * 24 / 4) << "transparent pixels";
}

TEST_F(Resources, EveryIconDrawsAt24WithInkOnATransparentGround) {
  for (const auto& name : expectedIcons()) {
    SCOPED_TRACE(name);
    checkIcon(name);
  }
}

TEST_F(Resources, WritesAContactSheetForReview) {
  const QColor grounds[] = {QColor("#ffffff"), QColor("#efefef"), QColor("#353535"),
                            QColor("#1e1e1e")};
  const int cell = 96, n = static_cast<int>(expectedIcons().size());
  QImage sheet(cell * n, cell * 4, QImage::Format_RGB32);
  QPainter p(&sheet);
  for (int row = 0; row < 4; ++row) p.fillRect(0, row * cell, cell * n, cell, grounds[row]);
  int column = 0;
  for (const auto& name : expectedIcons()) {
    const QIcon icon(QString::fromStdString(":/icons/" + name + ".svg"));
    for (int row = 0; row < 4; ++row) {
      p.drawPixmap(column * cell + 4, row * cell + 4, icon.pixmap(24, 24));
      p.drawPixmap(column * cell + 20, row * cell + 20, icon.pixmap(72, 72));
    }
    ++column;
  }
  p.end();
  const QString out = QStringLiteral(ACTUATE_TEST_WORK_DIR "/icons.png");
  EXPECT_TRUE(sheet.save(out)) << "cannot write " << out.toStdString();
}

}  // namespace
}  // namespace actuate
