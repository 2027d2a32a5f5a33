// X display connections for the offscreen renderer. Alone in its file: X11's headers define
// macros (Success, None, Status) that break Eigen and VTK headers.
#include <X11/Xlib.h>

#include <chrono>
#include <thread>

namespace actuate {

// Opening a display fails now and then when several clients connect to Xvfb at once (seen
// here: 5-15 % of connections with two processes connecting in a loop, with xwininfo as with
// VTK). A failed connect is retried; VTK itself would abort the process on the first failure.
void* openXDisplay() {
  for (int attempt = 0; attempt < 40; ++attempt) {
    if (Display* x = XOpenDisplay(nullptr)) return x;
    std::this_thread::sleep_for(std::chrono::milliseconds(25 + 25 * (attempt % 4)));
  }
  return nullptr;
}

void closeXDisplay(void* display) {
  if (display) XCloseDisplay(static_cast<Display*>(display));
}

}  // namespace actuate
