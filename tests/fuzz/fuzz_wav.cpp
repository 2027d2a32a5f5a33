// A WAV through the audio reader: the header, then every channel it claims; then the detector
// (spectrogram, background, sorted deviations, both rules' inputs) over the first channel, with a
// synthetic trial spanning the file and small parameters, so that whatever samples a file holds
// (NaN, infinities, huge values) reach the detection code.
#include <algorithm>

#include "io/AudioFile.h"
#include "model/EventDetector.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("input.wav", data, size);
  fuzz::expectRefusalOrSuccess([&] {
    AudioFileReader reader(file);
    AudioSignal first;
    for (int c = 0; c < reader.info().channels && c < 4; ++c) {
      AudioSignal s = reader.readChannel(c);
      if (c == 0) first = std::move(s);
    }
    (void)findNonFiniteSamples(first);
    // At most 2 s of it, so that a long file stays fast.
    first.samples.resize(std::min<std::size_t>(
        first.samples.size(), static_cast<std::size_t>(2.0 * std::max(1.0, first.sampleRate))));
    const double seconds = first.duration();
    if (!(seconds > 0)) return;
    Session session;
    session.audio = std::move(first);
    TactileArrayLayout array;
    array.name = "a";
    array.rows = 1;
    array.cols = 2;
    session.arrays = {array};
    session.actuationArray = "a";
    session.localizationArrays = {"a"};
    session.tactile.totalCells = 2;
    session.tactile.times = {0.0, seconds};
    session.tactile.values.assign(4, 0.0f);
    session.trials = {{0, 0.25 * seconds, 0.5 * seconds, 0.5 * seconds, seconds}};
    DetectionParams params;
    params.spectrogram.frameSeconds = std::max(2.0, 0.1 * seconds * session.audio.sampleRate) /
                                      session.audio.sampleRate;
    params.spectrogram.hopSeconds = params.spectrogram.frameSeconds / 2;
    params.spectrogram.bins = 16;
    params.spectrogram.threads = 1;
    params.audio.backgroundSeconds = 0.5 * seconds;
    params.audio.n = 2;
    EventDetector detector(session);
    (void)detector.detect(params);
    (void)detector.audioCounts(0, params);
  });
  return 0;
}
