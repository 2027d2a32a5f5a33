#pragma once
// Renders a Scene without a window on screen, into pixels or a PNG. Deterministic: a fixed size,
// no multisampling, no FXAA, the scene's own camera, so the same input and options give the
// same image on the same machine (what snapshot tests rely on).
//
// Debian's VTK renders through X (GLX), also offscreen: a display is needed, which `xvfb-run`
// provides on a machine without one. Without $DISPLAY the constructor throws a clear Error
// instead of letting VTK abort.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "model/ColorMap.h"

namespace actuate {

class Scene;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows top to bottom, 3 bytes a pixel
  Rgb at(int x, int y) const {    // (0, 0) is the top-left pixel
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// Writes an 8-bit RGB PNG atomically (a temporary file renamed over the target). Throws
// FileError naming the file.
void writePng(const Image& image, const std::filesystem::path& file);

// Throws the Error the renderer would when there is no X display (to fail before long work).
void requireDisplay();

class OffscreenRenderer {
 public:
  // Throws Error for a size outside 1..16384 or when there is no X display to render through.
  OffscreenRenderer(int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  int width() const;
  int height() const;
  // Renders the scene as it stands (its camera included) and reads the pixels back.
  Image render(Scene& scene);
  // Renders only (no read-back): what a frame costs, for benchmarks.
  void renderFrame(Scene& scene);

 private:
  struct Internals;
  std::unique_ptr<Internals> d_;
};

}  // namespace actuate
