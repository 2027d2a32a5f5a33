// A WAV through the audio reader: the header, then every channel it claims.
#include "io/AudioFile.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("input.wav", data, size);
  fuzz::expectRefusalOrSuccess([&] {
    AudioFileReader reader(file);
    for (int c = 0; c < reader.info().channels && c < 4; ++c) (void)reader.readChannel(c);
  });
  return 0;
}
