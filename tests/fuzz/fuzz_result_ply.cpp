// The PLY files of a result folder (density.ply, T.ply, A_plus.ply, A_minus.ply), read back by
// `render`, `evaluate` and the workbench with our own PLY reader (io/ResultReader.h).
#include "io/ResultReader.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("result.ply", data, size);
  fuzz::expectRefusalOrSuccess([&] { (void)readDensityCloudPly(file); });
  fuzz::expectRefusalOrSuccess([&] { (void)readEventCloudPly(file); });
  return 0;
}
