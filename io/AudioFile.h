#pragma once
// The session's microphone recording: RIFF/WAVE files with PCM 16/24-bit or 32-bit float samples,
// read and written through libsndfile (which stays out of this header).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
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
