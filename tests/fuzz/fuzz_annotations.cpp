// An annotations file (actuate-annotations: the researcher's labels for batch use).
#include "io/AnnotationsFile.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("input.annotations.json", data, size);
  fuzz::expectRefusalOrSuccess([&] { (void)readAnnotationsFile(file); });
  return 0;
}
