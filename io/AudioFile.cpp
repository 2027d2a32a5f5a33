#include "AudioFile.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "SessionIoDetail.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

// Frames per block when de-interleaving or converting: large enough for few library calls, small
// enough that a many-channel file never needs more than a few MiB at once.
constexpr sf_count_t kBlockFrames = 16384;

std::string formatName(int format) {
  SF_FORMAT_INFO info{};
  info.format = format;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof(info)) == 0 && info.name)
    return info.name;
  char text[32];
  std::snprintf(text, sizeof(text), "format 0x%x", static_cast<unsigned>(format));
  return text;
}

std::string encodingOf(int subtype) {
  switch (subtype) {
    case SF_FORMAT_PCM_16:
      return "pcm16";
    case SF_FORMAT_PCM_24:
      return "pcm24";
    case SF_FORMAT_FLOAT:
      return "float32";
    default:
      return {};
  }
}

int subtypeOf(const std::string& encoding) {
  if (encoding == "pcm16") return SF_FORMAT_PCM_16;
  if (encoding == "pcm24") return SF_FORMAT_PCM_24;
  if (encoding == "float32") return SF_FORMAT_FLOAT;
  throw std::invalid_argument("unknown audio encoding '" + encoding +
                              "' (expected pcm16, pcm24 or float32)");
}

struct SndFileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndFilePtr = std::unique_ptr<SNDFILE, SndFileCloser>;

// Our own float -> integer conversion: libsndfile scales by 32767 on writing and by 1/32768 on
// reading, which changes the gain by one step. Scaling by 2^(bits-1) both ways keeps a round trip
// within half a step.
template <typename Int>
Int quantise(float x, double scale, double lo, double hi) {
  return static_cast<Int>(std::clamp(std::nearbyint(static_cast<double>(x) * scale), lo, hi));
}

}  // namespace

struct AudioFileReader::Handle {
  SndFilePtr file;
};

AudioFileReader::AudioFileReader(const fs::path& file, std::string displayName)
    : handle_(std::make_unique<Handle>()),
      name_(displayName.empty() ? detail::displayPath(file) : std::move(displayName)) {
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (!fs::exists(status)) throw FileError(name_, 0, "", "file not found");
  if (fs::is_directory(status)) throw FileError(name_, 0, "", "is a folder, not a file");

  SF_INFO info{};
  handle_->file.reset(sf_open(file.c_str(), SFM_READ, &info));
  if (!handle_->file)
    throw FileError(name_, 0, "",
                    std::string("not a readable RIFF/WAVE file (") + sf_strerror(nullptr) + ")");
  const int major = info.format & SF_FORMAT_TYPEMASK;
  // WAVEX is RIFF/WAVE with WAVE_FORMAT_EXTENSIBLE, which many recorders write for > 2 channels.
  if (major != SF_FORMAT_WAV && major != SF_FORMAT_WAVEX)
    throw FileError(name_, 0, "", "not a RIFF/WAVE file: it is " + formatName(major));
  const int subtype = info.format & SF_FORMAT_SUBMASK;
  info_.encoding = encodingOf(subtype);
  if (info_.encoding.empty())
    throw FileError(name_, 0, "",
                    "WAV that is not PCM 16/24-bit or 32-bit float: " + formatName(subtype));
  if (info.channels < 1 || info.samplerate <= 0)
    throw FileError(name_, 0, "", "WAV header with no channels or no sample rate");
  // The sample count sizes the buffers; a header claiming more samples than the file can hold
  // (a broken or hostile size field) is refused here rather than allocated.
  const std::uintmax_t fileSize = fs::file_size(file, ec);
  const std::uintmax_t bytesPerSample =
      info_.encoding == "pcm16" ? 2 : info_.encoding == "pcm24" ? 3 : 4;
  const auto frames = static_cast<std::uintmax_t>(std::max<sf_count_t>(info.frames, 0));
  if (!ec && frames > fileSize / bytesPerSample / static_cast<std::uintmax_t>(info.channels))
    throw FileError(name_, 0, "",
                    "the header claims " + std::to_string(info.frames) + " samples of " +
                        std::to_string(info.channels) + " channel(s), more than the file's " +
                        std::to_string(fileSize) + " bytes can hold");
  info_.sampleRate = info.samplerate;
  info_.channels = info.channels;
  info_.frames = info.frames;
}

AudioFileReader::~AudioFileReader() = default;

AudioSignal AudioFileReader::readChannel(int channel) {
  if (channel < 0 || channel >= info_.channels)
    throw std::out_of_range("channel " + std::to_string(channel) + " of a file with " +
                            std::to_string(info_.channels) + " channels");
  SNDFILE* f = handle_->file.get();
  if (sf_seek(f, 0, SEEK_SET) < 0) throw FileError(name_, 0, "", "cannot seek to the start");

  AudioSignal signal;
  signal.sampleRate = info_.sampleRate;
  signal.channel = channel;
  signal.channelCount = info_.channels;
  signal.encoding = info_.encoding;
  signal.samples.resize(static_cast<std::size_t>(info_.frames));

  const auto channels = static_cast<std::size_t>(info_.channels);
  std::vector<float> block(info_.channels == 1 ? 0
                                               : static_cast<std::size_t>(kBlockFrames) * channels);
  std::size_t done = 0;
  while (done < signal.samples.size()) {
    const sf_count_t want =
        std::min<sf_count_t>(kBlockFrames, static_cast<sf_count_t>(signal.samples.size() - done));
    // Mono reads straight into the result; otherwise de-interleave one block at a time.
    float* target = info_.channels == 1 ? signal.samples.data() + done : block.data();
    const sf_count_t got = sf_readf_float(f, target, want);
    if (got <= 0) break;
    if (info_.channels > 1) {
      const float* src = block.data() + channel;
      float* dst = signal.samples.data() + done;
      for (sf_count_t i = 0; i < got; ++i, src += channels) dst[i] = *src;
    }
    done += static_cast<std::size_t>(got);
  }
  if (done < signal.samples.size()) {
    const std::string why = sf_error(f) ? std::string(": ") + sf_strerror(f) : std::string();
    throw FileError(name_, 0, "",
                    "truncated: the header promises " + std::to_string(info_.frames) +
                        " samples per channel, the file holds " + std::to_string(done) + why);
  }
  return signal;
}

NonFiniteSamples findNonFiniteSamples(const AudioSignal& signal, std::size_t maxRanges) {
  NonFiniteSamples out;
  const std::vector<float>& x = signal.samples;
  const double rate = signal.sampleRate > 0 ? signal.sampleRate : 1.0;
  for (std::size_t i = 0; i < x.size();) {
    if (std::isfinite(x[i])) {
      ++i;
      continue;
    }
    const std::size_t first = i;
    for (; i < x.size() && !std::isfinite(x[i]); ++i) {
      ++out.count;
      out.nan += std::isnan(x[i]) ? 1 : 0;
    }
    ++out.runs;
    if (out.ranges.size() < maxRanges)
      out.ranges.emplace_back(static_cast<double>(first) / rate, static_cast<double>(i - 1) / rate);
  }
  return out;
}

std::string describeNonFiniteSamples(const NonFiniteSamples& found, const std::string& fileName) {
  if (found.empty()) return {};
  char text[96];
  std::string w = fileName + ": " + std::to_string(found.count) + " non-finite sample" +
                  (found.count == 1 ? "" : "s") + " (" + std::to_string(found.nan) + " NaN, " +
                  std::to_string(found.count - found.nan) + " infinite) in " +
                  std::to_string(found.runs) + " run" + (found.runs == 1 ? "" : "s") + ", at ";
  for (std::size_t r = 0; r < found.ranges.size(); ++r) {
    const auto& [a, b] = found.ranges[r];
    if (a == b)
      std::snprintf(text, sizeof(text), "%.4f s", a);
    else
      std::snprintf(text, sizeof(text), "%.4f-%.4f s", a, b);
    w += (r ? ", " : "") + std::string(text);
  }
  if (found.runs > found.ranges.size())
    w += " and " + std::to_string(found.runs - found.ranges.size()) + " more run(s)";
  return w + ": the spectrogram frames holding them carry no evidence (left out of detection)";
}

namespace {

// libsndfile's virtual I/O over a byte range.
struct MemoryStream {
  const std::uint8_t* data;
  sf_count_t size, pos = 0;
};
sf_count_t memLength(void* user) { return static_cast<MemoryStream*>(user)->size; }
sf_count_t memSeek(sf_count_t offset, int whence, void* user) {
  auto* m = static_cast<MemoryStream*>(user);
  const sf_count_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? m->pos : m->size;
  m->pos = std::clamp<sf_count_t>(base + offset, 0, m->size);
  return m->pos;
}
sf_count_t memRead(void* ptr, sf_count_t count, void* user) {
  auto* m = static_cast<MemoryStream*>(user);
  const sf_count_t n = std::max<sf_count_t>(0, std::min(count, m->size - m->pos));
  std::copy(m->data + m->pos, m->data + m->pos + n, static_cast<std::uint8_t*>(ptr));
  m->pos += n;
  return n;
}
sf_count_t memWrite(const void*, sf_count_t, void*) { return 0; }
sf_count_t memTell(void* user) { return static_cast<MemoryStream*>(user)->pos; }

}  // namespace

DecodedAudio decodeAudioBytes(const std::uint8_t* data, std::size_t size,
                              const std::string& displayName) {
  MemoryStream stream{data, static_cast<sf_count_t>(size)};
  SF_VIRTUAL_IO io{memLength, memSeek, memRead, memWrite, memTell};
  SF_INFO info{};
  SndFilePtr file(sf_open_virtual(&io, SFM_READ, &info, &stream));
  if (!file)
    throw FileError(displayName, 0, "",
                    std::string("audio that does not decode (") + sf_strerror(nullptr) + ")");
  if (info.channels < 1 || info.samplerate <= 0)
    throw FileError(displayName, 0, "", "decoded audio with no channels or no sample rate");
  DecodedAudio out;
  out.sampleRate = info.samplerate;
  out.channels = info.channels;
  // MPEG streams report no exact length up front: read block by block to the end.
  std::vector<float> block(static_cast<std::size_t>(kBlockFrames) *
                           static_cast<std::size_t>(info.channels));
  for (;;) {
    const sf_count_t got = sf_readf_float(file.get(), block.data(), kBlockFrames);
    if (got <= 0) break;
    out.interleaved.insert(out.interleaved.end(), block.begin(),
                           block.begin() + got * info.channels);
  }
  if (sf_error(file.get()))
    throw FileError(displayName, 0, "",
                    std::string("audio decoding failed: ") + sf_strerror(file.get()));
  return out;
}

void writeWav(const fs::path& file, const std::vector<float>& interleaved, int channels,
              double sampleRate, const std::string& encoding) {
  const int subtype = subtypeOf(encoding);
  if (channels < 1) throw std::invalid_argument("writeWav: no channels");
  if (interleaved.size() % static_cast<std::size_t>(channels) != 0)
    throw std::invalid_argument("writeWav: sample count is not a multiple of the channel count");
  if (!(sampleRate >= 1.0 && sampleRate < 1e7))
    throw std::invalid_argument("writeWav: sample rate out of range");
  const std::string name = detail::displayPath(file);
  for (float x : interleaved)
    if (!std::isfinite(x)) throw FileError(name, 0, "", "cannot write a non-finite audio sample");

  detail::writeFileAtomically(file, [&](const fs::path& temp) {
    SF_INFO info{};
    info.samplerate = static_cast<int>(std::lround(sampleRate));
    info.channels = channels;
    info.format = SF_FORMAT_WAV | subtype;
    SndFilePtr out(sf_open(temp.c_str(), SFM_WRITE, &info));
    if (!out) throw FileError(name, 0, "", std::string("cannot create: ") + sf_strerror(nullptr));
    // The PEAK chunk of float files carries the time of writing: the bytes would differ per run.
    sf_command(out.get(), SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);

    const auto frames =
        static_cast<sf_count_t>(interleaved.size() / static_cast<std::size_t>(channels));
    const std::size_t blockSamples =
        static_cast<std::size_t>(kBlockFrames) * static_cast<std::size_t>(channels);
    std::vector<short> shorts(subtype == SF_FORMAT_PCM_16 ? blockSamples : 0);
    std::vector<int> ints(subtype == SF_FORMAT_PCM_24 ? blockSamples : 0);
    for (sf_count_t start = 0; start < frames; start += kBlockFrames) {
      const sf_count_t n = std::min(kBlockFrames, frames - start);
      const float* src =
          interleaved.data() + static_cast<std::size_t>(start) * static_cast<std::size_t>(channels);
      const std::size_t count = static_cast<std::size_t>(n) * static_cast<std::size_t>(channels);
      sf_count_t written = 0;
      if (subtype == SF_FORMAT_PCM_16) {
        for (std::size_t i = 0; i < count; ++i)
          shorts[i] = quantise<short>(src[i], 32768.0, -32768.0, 32767.0);
        written = sf_writef_short(out.get(), shorts.data(), n);
      } else if (subtype == SF_FORMAT_PCM_24) {
        // libsndfile's int samples are 32-bit; a 24-bit file keeps the top 24 bits.
        for (std::size_t i = 0; i < count; ++i)
          ints[i] = quantise<int>(src[i], 8388608.0, -8388608.0, 8388607.0) * 256;
        written = sf_writef_int(out.get(), ints.data(), n);
      } else {
        written = sf_writef_float(out.get(), src, n);
      }
      if (written != n)
        throw FileError(name, 0, "", std::string("write failed: ") + sf_strerror(out.get()));
    }
    sf_write_sync(out.get());
    if (sf_close(out.release()) != 0) throw FileError(name, 0, "", "write failed on close");
  });
}

void writeWav(const fs::path& file, const AudioSignal& signal, const std::string& encoding) {
  writeWav(file, signal.samples, 1, signal.sampleRate, encoding);
}

}  // namespace actuate
