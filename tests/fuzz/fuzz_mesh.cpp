// A mesh through assimp. The first byte picks the file's extension (assimp chooses its importer
// from it, and then from the content); the rest is the file.
#include "io/ModelIO.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  if (size < 1) return 0;
  static const char* const kExtensions[] = {"stl", "obj", "off", "dae"};
  const std::string name = std::string("input.") + kExtensions[data[0] % 4];
  const auto file = fuzz::writeInput(name, data + 1, size - 1);
  fuzz::expectRefusalOrSuccess([&] {
    ModelLoadOptions options;
    options.sampling.count = 200;
    (void)loadModel(file, options);
  });
  return 0;
}
