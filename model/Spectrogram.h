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
//    Nyquist bin. Its value is 10*log10(mean power of the FFT bins in it + 1e-12), in dB.
//  - a frame that holds a non-finite sample (NaN, +-inf: a float WAV's dropout marker) or whose
//    power overflows a float (samples beyond about 1e19) has no spectrum: it is flagged in
//    `noEvidence` and each of its bands reads kNoEvidenceDb (the -120 dB floor, so a view draws
//    it as silence); the detector leaves such frames out (docs/detection.md, "Frames without
//    evidence"). No NaN or infinity ever reaches `db`.
#include <cstdint>
#include <functional>
#include <string>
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

struct Spectrogram {
  double sampleRate = 0;
  int frameLength = 0, hop = 0, fftSize = 0, bins = 0;
  std::size_t frames = 0;
  std::vector<float> db;  // frames x bins, row-major
  // Per frame: 1 where the frame holds a non-finite sample or its power overflowed (see above).
  std::vector<std::uint8_t> noEvidence;
  std::size_t noEvidenceFrames = 0;  // how many are flagged

  const float* frame(std::size_t f) const { return db.data() + f * static_cast<std::size_t>(bins); }
  double frameTime(std::size_t f) const { return (f * double(hop) + frameLength / 2.0) / sampleRate; }
  // First frame whose centre is at or after t (frames when none).
  std::size_t frameAtOrAfter(double t) const;
  double bandLowHz(int b) const { return b * (sampleRate / 2.0) / bins; }
};

// Throws actuate::Error on bad parameters (frame shorter than 2 samples, bins < 1, ...).
// progress(fraction) is called now and then from the calling thread; returning false cancels
// (then actuate::Error("cancelled") is thrown).
Spectrogram computeSpectrogram(const std::vector<float>& samples, double sampleRate,
                               const SpectrogramParams& params,
                               const std::function<bool(double)>& progress = {});

std::string toString(WindowKind w);
WindowKind windowFromString(const std::string& s);  // throws Error on an unknown name

}  // namespace actuate
