// A model file as .ply or .pcd (ACTUATE_FUZZ_EXTENSION), loaded as the pipeline loads a model:
// the header checks, then PCL (a cloud) or assimp (a PLY with faces), then sampling.
#include "io/ModelIO.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("input." ACTUATE_FUZZ_EXTENSION, data, size);
  fuzz::expectRefusalOrSuccess([&] {
    ModelLoadOptions options;
    options.sampling.count = 200;
    (void)loadModel(file, options);
  });
  return 0;
}
