#pragma once
// How the workbench tells the user what happened: the status bar always, a dialog as well when
// the window is interactive (scripted runs and tests turn dialogs off). One object, shared by the
// window's controllers, so that every message goes the same way.
#include <QString>
#include <functional>

class QMainWindow;

namespace actuate {

class Feedback {
 public:
  explicit Feedback(QMainWindow* window) : window_(window) {}
  QMainWindow* window() const { return window_; }
  bool interactive() const { return interactive_; }
  void setInteractive(bool on) { interactive_ = on; }

  void status(const QString& message, int milliseconds = 10000) const;
  void error(const QString& title, const QString& message) const;
  void information(const QString& title, const QString& message) const;
  // Runs `action`; any exception (actuate::Error, std::bad_alloc, a PCL exception, ...) becomes
  // error(title, what) instead of escaping into Qt's event loop. What the document holds is left
  // as the action left it. Returns false when it threw.
  bool guard(const QString& title, const std::function<void()>& action) const;

 private:
  QMainWindow* window_;
  bool interactive_ = true;
};

}  // namespace actuate
