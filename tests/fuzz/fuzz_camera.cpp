// A camera file (render --camera, the workbench's saved views).
#include "io/CameraFile.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("camera.json", data, size);
  fuzz::expectRefusalOrSuccess([&] { (void)readCameraFile(file); });
  return 0;
}
