#pragma once
// The session's microphone recording: RIFF/WAVE files with PCM 16/24-bit or 32-bit float samples,
// read and written through libsndfile (which stays out of this header).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "model/Session.h"

namespace actuate {

// What a WAV's header says.
struct AudioFileInfo {
  double sampleRate = 0;
  int channels = 0;
  std::int64_t frames = 0;  // samples per channel
  std::string encoding;     // "pcm16", "pcm24" or "float32"

  double duration() const { return sampleRate > 0 ? static_cast<double>(frames) / sampleRate : 0; }
};

// An open WAV. Opening checks that the file exists, is RIFF/WAVE and holds PCM 16/24-bit or
// 32-bit float samples; each failure throws FileError naming the file.
class AudioFileReader {
 public:
  // `displayName` is how errors name the file (default: its absolute path).
  explicit AudioFileReader(const std::filesystem::path& file, std::string displayName = {});
  ~AudioFileReader();
  AudioFileReader(const AudioFileReader&) = delete;
  AudioFileReader& operator=(const AudioFileReader&) = delete;

  const AudioFileInfo& info() const { return info_; }
  // The whole of one channel (0-based, < info().channels) as floats in [-1, 1] (float files as
  // they are). Reads block by block, so memory is that of the one channel, not of the whole file.
  // Throws std::out_of_range for a channel the file does not have, FileError on read errors.
  AudioSignal readChannel(int channel);

 private:
  struct Handle;
  std::unique_ptr<Handle> handle_;
  std::string name_;
  AudioFileInfo info_;
};

// Where a signal holds non-finite samples (NaN, +-inf): a float WAV may carry them (a
// recorder's dropout marker, a broken converter); the format admits float WAV, so the reader
// accepts them and says where they are. The detector gives frames holding them no evidence
// (docs/detection.md, "Frames without evidence").
struct NonFiniteSamples {
  std::size_t count = 0;  // samples that are NaN or infinite
  std::size_t nan = 0;    // of which NaN (the rest are +-inf)
  std::size_t runs = 0;   // runs of consecutive non-finite samples
  // The first runs (at most the `maxRanges` asked for), as [first, last] sample times in seconds.
  std::vector<std::pair<double, double>> ranges;
  bool empty() const { return count == 0; }
};
NonFiniteSamples findNonFiniteSamples(const AudioSignal& signal, std::size_t maxRanges = 5);
// "FILE: 12 non-finite samples (10 NaN, 2 infinite) in 2 runs, at 1.2500-1.2502 s, 3.0000 s:
// the spectrogram frames holding them carry no evidence" (empty when there are none).
std::string describeNonFiniteSamples(const NonFiniteSamples& found, const std::string& fileName);

// An encoded stream held in memory (an MP3 stream gathered from a bag's audio messages; any
// format libsndfile reads, MPEG audio from libsndfile 1.1), decoded through libsndfile's virtual
// I/O: frames x channels floats, interleaved. FileError naming `displayName` when it does not
// decode.
struct DecodedAudio {
  double sampleRate = 0;
  int channels = 0;
  std::vector<float> interleaved;
};
DecodedAudio decodeAudioBytes(const std::uint8_t* data, std::size_t size,
                              const std::string& displayName);

// Writes a WAV of `channels` interleaved channels (frames x channels floats). `encoding` is
// "pcm16", "pcm24" or "float32"; PCM clips to [-1, 1) and rounds to the nearest step, so that
// reading back gives the sample within half a step (1/65536 for pcm16). The sample rate is rounded
// to an integer (WAV stores no fractions). The file is written through a temporary and renamed,
// and its bytes depend on the samples only (no PEAK chunk with a timestamp). Throws FileError on
// failure, std::invalid_argument for an unknown encoding or a size mismatch.
void writeWav(const std::filesystem::path& file, const std::vector<float>& interleaved,
              int channels, double sampleRate, const std::string& encoding);
// Mono: the signal's samples as one channel.
void writeWav(const std::filesystem::path& file, const AudioSignal& signal,
              const std::string& encoding);

}  // namespace actuate
