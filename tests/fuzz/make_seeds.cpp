// Writes the seed corpora from the simulator's output: fuzz_make_seeds OUT_DIR writes
// OUT_DIR/<target>/<seed> for every target (files already there are left alone, so that a
// corpus grown by earlier runs is kept).
#include <cstdio>
#include <fstream>

#include "tests/fuzz/FuzzSupport.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  int written = 0;
  for (const char* const* t = actuate::fuzz::targetNames(); *t; ++t) {
    const fs::path dir = fs::path(argv[1]) / *t;
    fs::create_directories(dir);
    for (const auto& [name, bytes] : actuate::fuzz::seedsFor(*t)) {
      std::ofstream out(dir / name, std::ios::binary);
      out << bytes;
      if (!out) {
        std::fprintf(stderr, "cannot write %s\n", (dir / name).c_str());
        return 1;
      }
      ++written;
    }
  }
  std::printf("%d seeds written under %s\n", written, argv[1]);
  return 0;
}
