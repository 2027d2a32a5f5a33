// A project file (NAME.actuate.json).
#include "io/ProjectFile.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("input.actuate.json", data, size);
  fuzz::expectRefusalOrSuccess([&] { (void)readProject(file); });
  return 0;
}
