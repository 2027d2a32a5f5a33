// One file of a recorded session, replaced by the input; the whole folder is then read as the
// workbench and the CLI read it. Built four times, with ACTUATE_FUZZ_SESSION_FILE naming
// session.json, tactile.csv, poses.csv or trials.csv.
#include <cstdio>

#include "io/SessionReader.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto& folder = fuzz::templateSession();
  const auto file = folder / ACTUATE_FUZZ_SESSION_FILE;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) return 0;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  fuzz::expectRefusalOrSuccess([&] { readSession(folder); });
  return 0;
}
