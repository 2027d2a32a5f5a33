#include "app/gui/Feedback.h"

#include <QMainWindow>
#include <QMessageBox>
#include <QStatusBar>
#include <exception>

namespace actuate {

void Feedback::status(const QString& message, int milliseconds) const {
  window_->statusBar()->showMessage(message, milliseconds);
}

void Feedback::error(const QString& title, const QString& message) const {
  status(title + ": " + message);
  if (interactive_) QMessageBox::critical(window_, title, message);
}

void Feedback::information(const QString& title, const QString& message) const {
  status(title + ": " + message, 5000);
  if (interactive_) QMessageBox::information(window_, title, message);
}

bool Feedback::guard(const QString& title, const std::function<void()>& action) const {
  try {
    action();
    return true;
  } catch (const std::bad_alloc&) {
    error(title, "out of memory; nothing was changed by this step");
  } catch (const std::exception& e) {
    error(title, QString::fromStdString(e.what()));
  } catch (...) {
    error(title, "an unknown error");
  }
  return false;
}

}  // namespace actuate
