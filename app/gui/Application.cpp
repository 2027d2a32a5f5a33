#include "app/gui/Application.h"

#include <QMetaObject>
#include <cstdio>
#include <exception>
#include <new>

namespace actuate {

Application::Application(int& argc, char** argv) : QApplication(argc, argv) {}

bool Application::notify(QObject* receiver, QEvent* event) {
  QString message;
  try {
    return QApplication::notify(receiver, event);
  } catch (const std::bad_alloc&) {
    message = "out of memory";
  } catch (const std::exception& e) {
    message = QString::fromLocal8Bit(e.what());
  } catch (...) {
    message = "an unknown exception";
  }
  ++uncaught_;
  std::fprintf(stderr, "actuate: internal error: %s\n", message.toLocal8Bit().constData());
  // Reported from the event loop, not from inside this handler (a dialog here would nest).
  QMetaObject::invokeMethod(this, [this, message] { emit uncaughtError(message); }, Qt::QueuedConnection);
  return true;
}

}  // namespace actuate
