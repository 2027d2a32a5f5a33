#pragma once
// Short-time power spectrum of the microphone, reduced to equal-width frequency bands.
//
// What a bin is (the paper says "256 frequency bins" and leaves the rest open):
//  - frame f covers samples [f*hop, f*hop + frameLength), with frameLength = round(frameSeconds
//    * rate) and hop = round(hopSeconds * rate); only whole frames are computed, so there are
//    floor((samples - frameLength) / hop) + 1 frames. Frame f's time is its centre,
//    (f*hop + frameLength/2) / rate.
//  - the frame is multiplied by the window (periodic Hann by default), zero-padded to fftSize
//    (the smallest size >= frameLength that the FFT handles fast, and >= 2*bins so that every band
//    holds at least one FFT bin), and transformed; the power of FFT bin j (frequency j*rate/fftSize,
//    j = 0..fftSize/2) is |X_j|^2 / sum(w^2).
//  - band b (b = 0..bins-1) covers [b, b+1) * (rate/2) / bins Hz; the last band also takes the
//    Nyquist bin. Its value is 10*log10(mean power of the FFT bins in it + 1e-12), in dB,
//    computed as (10 / ln 10) ln with Eigen's vectorized float log (within 3.1e-5 dB of
//    10*log10f; docs/detection.md, "Memory").
//  - a frame that holds a non-finite sample (NaN, +-inf: a float WAV's dropout marker) or whose
//    power overflows a float (samples beyond about 1e19) has no spectrum: it is flagged in
//    `noEvidence` and each of its bands reads kNoEvidenceDb (the -120 dB floor, so a view draws
//    it as silence); the detector leaves such frames out (docs/detection.md, "Frames without
//    evidence"). No NaN or infinity ever reaches `db`.
//
// Frames computed over ranges (issue 18): computeSpectrogram(..., ranges, ...) transforms only
// the frames of the given ranges (the detector's background windows and actuation stages), each
// from the same samples as the whole spectrogram's frame of that index, so every value is
// bit-identical to the whole spectrogram's. A frame outside them is still there to read:
// frame(f) computes its tile on first use and keeps it, and forEachFrame() streams a range
// through a small LRU of tiles without keeping them (the timeline's range on screen).
// noEvidence covers every frame of the recording: outside the computed ranges it flags the
// frames that hold a non-finite sample (a power overflow is only known from a computed frame).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace actuate {

enum class WindowKind { Hann, Hamming, Rectangular };
enum class FftBackend { OpenCV, Fftw };

struct SpectrogramParams {
  double frameSeconds = 0.0266;
  double hopSeconds = 0.0133;
  int bins = 256;
  WindowKind window = WindowKind::Hann;
  FftBackend backend = FftBackend::Fftw;
  int threads = 0;  // 0: all hardware threads

  bool operator==(const SpectrogramParams& o) const {
    return frameSeconds == o.frameSeconds && hopSeconds == o.hopSeconds && bins == o.bins &&
           window == o.window && backend == o.backend;
  }
};

// What a frame without evidence reads in every band: 10*log10(1e-12), the floor of any frame.
constexpr float kNoEvidenceDb = -120.0f;

// Frames [begin, end) of a spectrogram, stored from row `offset` of Spectrogram::db.
struct FrameSpan {
  std::size_t begin = 0, end = 0, offset = 0;
};

// Computes frames outside a spectrogram's spans on demand (defined in Spectrogram.cpp).
class SpectrogramSource;

struct Spectrogram {
  double sampleRate = 0;
  int frameLength = 0, hop = 0, fftSize = 0, bins = 0;
  std::size_t frames = 0;  // frames of the whole recording, computed or not
  std::vector<float> db;   // the computed frames x bins, row-major, span after span
  // The computed frames: sorted, disjoint, not adjacent; one span [0, frames) for a whole
  // spectrogram (then db is frames x bins in frame order, as before issue 18).
  std::vector<FrameSpan> spans;
  // Per frame of the recording: 1 where the frame holds a non-finite sample or (a computed
  // frame) its power overflowed (see above).
  std::vector<std::uint8_t> noEvidence;
  std::size_t noEvidenceFrames = 0;  // how many are flagged
  // Reads the samples for frames outside the spans: set only where some frame is not computed,
  // and then the samples must outlive the spectrogram (the detector's session does).
  std::shared_ptr<SpectrogramSource> source;

  // Frame f's bands (f < frames). A frame outside the spans is computed with its tile on first
  // use and kept for the spectrogram's lifetime (thread-safe; the pointer stays valid).
  const float* frame(std::size_t f) const {
    if (spans.size() == 1 && f >= spans[0].begin && f < spans[0].end)
      return db.data() + (f - spans[0].begin + spans[0].offset) * static_cast<std::size_t>(bins);
    return frameOutsideFirstSpan(f);
  }
  bool computed(std::size_t f) const;  // f lies in a span
  std::size_t computedFrames() const;  // frames in the spans
  // Calls fn(f, bands) for f = f0 .. f1-1 in order. Frames outside the spans come from a
  // bounded LRU of tiles shared by the spectrogram's copies, so a long range costs its FFTs
  // but not its memory.
  void forEachFrame(std::size_t f0, std::size_t f1,
                    const std::function<void(std::size_t, const float*)>& fn) const;
  double frameTime(std::size_t f) const { return (f * double(hop) + frameLength / 2.0) / sampleRate; }
  // First frame whose centre is at or after t (frames when none).
  std::size_t frameAtOrAfter(double t) const;
  double bandLowHz(int b) const { return b * (sampleRate / 2.0) / bins; }

 private:
  const float* frameOutsideFirstSpan(std::size_t f) const;
};

// Frames [begin, end) to compute.
using FrameRange = std::pair<std::size_t, std::size_t>;

// Throws actuate::Error on bad parameters (frame shorter than 2 samples, bins < 1, ...).
// progress(fraction) is called now and then from the calling thread; returning false cancels
// (then actuate::Error("cancelled") is thrown).
Spectrogram computeSpectrogram(const std::vector<float>& samples, double sampleRate,
                               const SpectrogramParams& params,
                               const std::function<bool(double)>& progress = {});

// Only the frames of `ranges` (any order, may overlap; clipped to the recording's frames),
// bit-identical to the whole spectrogram's; every other field as the whole spectrogram's (see
// the top of this file for noEvidence). `samples` must outlive the result (`source`).
// flagOtherFrames = false leaves the other frames' flags 0 and skips the scan of every sample
// it takes (for a caller that computes a recording's frames batch by batch).
Spectrogram computeSpectrogram(const std::vector<float>& samples, double sampleRate,
                               const SpectrogramParams& params,
                               const std::vector<FrameRange>& ranges,
                               const std::function<bool(double)>& progress = {},
                               bool flagOtherFrames = true);

// Geometry alone (rate, frame length, hop, FFT size, bins, frames); no frame computed.
// Throws like computeSpectrogram on bad parameters.
Spectrogram spectrogramShape(std::size_t samples, double sampleRate, const SpectrogramParams& params);

std::string toString(WindowKind w);
WindowKind windowFromString(const std::string& s);  // throws Error on an unknown name

}  // namespace actuate
