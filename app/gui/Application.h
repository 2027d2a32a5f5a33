#pragma once
// The workbench's QApplication: the one place where an exception that escaped a slot or an event
// handler (std::bad_alloc, a PCL or VTK exception, a bug) is caught, instead of unwinding through
// Qt's event loop, which Qt does not support. It is reported through uncaughtError (the window
// shows it) and the event counts as handled; the document is left as the handler left it.
#include <QApplication>

namespace actuate {

class Application : public QApplication {
  Q_OBJECT
 public:
  Application(int& argc, char** argv);
  bool notify(QObject* receiver, QEvent* event) override;
  int uncaughtErrors() const { return uncaught_; }

 signals:
  void uncaughtError(const QString& message);

 private:
  int uncaught_ = 0;
};

}  // namespace actuate
