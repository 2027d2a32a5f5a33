#include "widgets/OffscreenRenderer.h"

#include <vtkImageData.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>
#include <unistd.h>

#include "model/Error.h"
#include "widgets/Scene.h"

namespace actuate {

namespace fs = std::filesystem;

// widgets/XDisplay.cpp (X11's headers define macros that break Eigen's): a Display*, or null.
void* openXDisplay();
void closeXDisplay(void* display);

void writePng(const Image& image, const fs::path& file) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height)
    throw FileError(file.string(), 0, "", "the image to write is empty or inconsistent");
  // VTK images run bottom to top.
  auto data = vtkSmartPointer<vtkImageData>::New();
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* out = static_cast<std::uint8_t*>(data->GetScalarPointer());
  const std::size_t row = 3 * static_cast<std::size_t>(image.width);
  for (int y = 0; y < image.height; ++y)
    std::memcpy(out + row * (image.height - 1 - y), image.rgb.data() + row * y, row);
  const fs::path temp = file.parent_path() / (file.filename().string() + ".tmp-" + std::to_string(getpid()));
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName(temp.string().c_str());
  writer->SetInputData(data);
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !fs::exists(temp, ec) || fs::file_size(temp, ec) == 0) {
    fs::remove(temp, ec);
    throw FileError(file.string(), 0, "", "cannot write the PNG (is the folder writable?)");
  }
  fs::rename(temp, file, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw FileError(file.string(), 0, "", "cannot replace the file: " + ec.message());
  }
}

void requireDisplay() {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    throw Error("rendering needs an X display and $DISPLAY is not set; on a machine without "
                "one, run under Xvfb: xvfb-run -a -s \"-screen 0 1280x1024x24\" COMMAND");
  // VTK aborts the process when it cannot open the display; find out first.
  void* x = openXDisplay();
  closeXDisplay(x);
  if (!x)
    throw Error(std::string("rendering needs an X display and $DISPLAY (") + display +
                ") cannot be opened; run under Xvfb: xvfb-run -a -s \"-screen 0 1280x1024x24\" "
                "COMMAND");
}

struct OffscreenRenderer::Internals {
  void* display = nullptr;  // ours, handed to VTK (which then leaves it open)
  vtkSmartPointer<vtkRenderWindow> window;
  int width = 0, height = 0;
  ~Internals() {
    window = nullptr;  // before the display it draws through
    closeXDisplay(display);
  }
};

OffscreenRenderer::OffscreenRenderer(int width, int height) : d_(std::make_unique<Internals>()) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 1x1 .. 16384x16384");
  requireDisplay();
  // The connection is opened here, with retries, and given to VTK, which would abort the
  // process if its own attempt failed.
  d_->display = openXDisplay();
  if (!d_->display)
    throw Error("rendering needs an X display and the one of $DISPLAY cannot be opened");
  d_->width = width;
  d_->height = height;
  d_->window = vtkSmartPointer<vtkRenderWindow>::New();
  d_->window->SetDisplayId(d_->display);
  d_->window->SetOffScreenRendering(1);
  d_->window->SetMultiSamples(0);
  d_->window->SetAlphaBitPlanes(0);
  d_->window->SetSize(width, height);
}

OffscreenRenderer::~OffscreenRenderer() = default;

int OffscreenRenderer::width() const { return d_->width; }
int OffscreenRenderer::height() const { return d_->height; }

void OffscreenRenderer::renderFrame(Scene& scene) {
  vtkRenderer* renderer = scene.renderer();
  if (!d_->window->HasRenderer(renderer)) {
    d_->window->GetRenderers()->RemoveAllItems();
    d_->window->SetNumberOfLayers(2);
    d_->window->AddRenderer(renderer);
    d_->window->AddRenderer(scene.overlay());
  }
  renderer->ResetCameraClippingRange();
  d_->window->Render();
}

Image OffscreenRenderer::render(Scene& scene) {
  renderFrame(scene);
  Image image;
  image.width = d_->width;
  image.height = d_->height;
  auto pixels = vtkSmartPointer<vtkUnsignedCharArray>::New();
  // The back buffer holds the frame just drawn (offscreen there is no front buffer to trust).
  if (d_->window->GetRGBACharPixelData(0, 0, d_->width - 1, d_->height - 1, 0, pixels) == 0)
    throw Error("the renderer could not read the image back");
  image.rgb.resize(3 * static_cast<std::size_t>(d_->width) * d_->height);
  const auto* in = pixels->GetPointer(0);
  for (int y = 0; y < d_->height; ++y)
    for (int x = 0; x < d_->width; ++x) {
      const std::size_t src = 4 * (static_cast<std::size_t>(d_->height - 1 - y) * d_->width + x);
      const std::size_t dst = 3 * (static_cast<std::size_t>(y) * d_->width + x);
      image.rgb[dst] = in[src];
      image.rgb[dst + 1] = in[src + 1];
      image.rgb[dst + 2] = in[src + 2];
    }
  return image;
}

}  // namespace actuate
