#pragma once
#include <QMainWindow>
#include <QString>
#include <memory>

#include "model/Mesh.h"
#include "model/Session.h"

class QTableWidget;
class QLabel;
class QAction;

namespace actuate {

class ModelView;

// The workbench window: a session panel (facts and trials) and the 3D view of the tool model.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // Loads in the background; the window stays responsive. A bad session shows a dialog naming
  // the file and the problem and leaves what was open untouched.
  void openSession(const QString& folder);
  // Simulates the built-in drill demo (once, into the cache folder) and opens it.
  void openDemo();
  bool isLoading() const { return loading_; }
  // Off for scripted runs: errors go to loadFailed only, with no modal dialog.
  void setInteractive(bool on) { interactive_ = on; }

 signals:
  void sessionLoaded(const QString& folder);
  void loadFailed(const QString& message);

 private:
  struct Loaded {
    Session session;
    PointCloud modelCloud;
    QString folder;
    QString modelNote;
  };
  void chooseSession();
  void display(const Loaded& loaded);
  void fillSummary(const Loaded& loaded);
  void fillTrials(const Session& session);

  ModelView* view_ = nullptr;
  QLabel* summary_ = nullptr;
  QTableWidget* trials_ = nullptr;
  std::unique_ptr<Loaded> current_;
  bool loading_ = false;
  bool interactive_ = true;
};

}  // namespace actuate
