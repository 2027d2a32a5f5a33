// Runs a fuzz target on saved inputs without libFuzzer, so that any compiler (and the sanitizer
// preset) replays the crash regressions: fuzz_replay_<target> FILE_OR_FOLDER...
// Each input is read and passed to LLVMFuzzerTestOneInput once; a finding aborts as it would
// under libFuzzer. Prints how many inputs ran; fails when none did. A missing file or folder is
// an error, except one given after --if-present (a target without crash regressions yet).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  bool optional = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--if-present") {
      optional = true;
      continue;
    }
    const fs::path p = argv[i];
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) inputs.push_back(e.path());
    } else if (fs::is_regular_file(p, ec)) {
      inputs.push_back(p);
    } else if (!optional) {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "usage: %s FILE_OR_FOLDER... (no inputs found)\n", argv[0]);
    return 2;
  }
  std::sort(inputs.begin(), inputs.end());
  for (const auto& file : inputs) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::fprintf(stderr, "replaying %s (%zu bytes)\n", file.c_str(), bytes.size());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  const auto& t = actuate::fuzz::tally();
  std::printf("%zu inputs ran, %ld reads: %ld refused, %ld of those because a third-party parser "
              "crashed (contained in its child process)\n",
              inputs.size(), t.read, t.refused, t.parserCrashed);
  return 0;
}
