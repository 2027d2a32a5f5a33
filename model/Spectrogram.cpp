#include "Spectrogram.h"

#include <fftw3.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "Error.h"

namespace actuate {

namespace {

// Smallest n >= minimum with no prime factor above 5: fast for both FFT libraries.
int smoothSize(int minimum) {
  for (int n = std::max(minimum, 1);; ++n) {
    int m = n;
    for (int p : {2, 3, 5})
      while (m % p == 0) m /= p;
    if (m == 1) return n;
  }
}

std::vector<float> makeWindow(WindowKind kind, int length) {
  std::vector<float> w(static_cast<std::size_t>(length), 1.0f);
  for (int i = 0; i < length; ++i) {
    const double phase = 2.0 * M_PI * i / length;  // periodic: the standard choice for STFTs
    if (kind == WindowKind::Hann) w[static_cast<std::size_t>(i)] = static_cast<float>(0.5 - 0.5 * std::cos(phase));
    if (kind == WindowKind::Hamming) w[static_cast<std::size_t>(i)] = static_cast<float>(0.54 - 0.46 * std::cos(phase));
  }
  return w;
}

struct Layout {
  int frameLength, hop, fftSize, bins;
  std::vector<float> window;
  double windowEnergy;
  std::vector<int> bandOf;     // FFT bin -> band
  std::vector<float> bandInv;  // 1 / (FFT bins in band)
};

// One worker's share: frames [begin, end). Each backend fills power[j] for j = 0..fftSize/2.
class FrameTransformer {
 public:
  virtual ~FrameTransformer() = default;
  // Transforms `count` windowed frames laid out row by row in `in` (count x fftSize) and writes
  // each frame's power spectrum (count x (fftSize/2+1)) to `power`.
  virtual void transform(float* in, int count, float* power) = 0;
};

class OpenCvTransformer : public FrameTransformer {
 public:
  explicit OpenCvTransformer(int n) : n_(n) {}
  void transform(float* in, int count, float* power) override {
    cv::Mat rows(count, n_, CV_32F, in);
    cv::Mat out;
    cv::dft(rows, out, cv::DFT_ROWS);  // packed CCS: Re0, Re1, Im1, ..., [Re(n/2)]
    const int half = n_ / 2;
    for (int r = 0; r < count; ++r) {
      const float* o = out.ptr<float>(r);
      float* p = power + static_cast<std::size_t>(r) * (half + 1);
      p[0] = o[0] * o[0];
      for (int j = 1; j < (n_ + 1) / 2; ++j) p[j] = o[2 * j - 1] * o[2 * j - 1] + o[2 * j] * o[2 * j];
      if (n_ % 2 == 0) p[half] = o[n_ - 1] * o[n_ - 1];
    }
  }

 private:
  int n_;
};

std::mutex& fftwPlannerMutex() {
  static std::mutex m;  // FFTW's planner is not thread-safe; execution is
  return m;
}

class FftwTransformer : public FrameTransformer {
 public:
  explicit FftwTransformer(int n) : n_(n) {
    in_ = fftwf_alloc_real(static_cast<std::size_t>(n));
    out_ = fftwf_alloc_complex(static_cast<std::size_t>(n / 2 + 1));
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    // ESTIMATE: MEASURE would time candidates and could pick differently run to run.
    plan_ = fftwf_plan_dft_r2c_1d(n, in_, out_, FFTW_ESTIMATE);
  }
  ~FftwTransformer() override {
    {
      std::lock_guard<std::mutex> lock(fftwPlannerMutex());
      fftwf_destroy_plan(plan_);
    }
    fftwf_free(in_);
    fftwf_free(out_);
  }
  FftwTransformer(const FftwTransformer&) = delete;
  FftwTransformer& operator=(const FftwTransformer&) = delete;

  void transform(float* in, int count, float* power) override {
    const int half = n_ / 2;
    for (int r = 0; r < count; ++r) {
      std::copy(in + static_cast<std::size_t>(r) * n_, in + static_cast<std::size_t>(r + 1) * n_, in_);
      fftwf_execute(plan_);
      float* p = power + static_cast<std::size_t>(r) * (half + 1);
      for (int j = 0; j <= half; ++j) p[j] = out_[j][0] * out_[j][0] + out_[j][1] * out_[j][1];
    }
  }

 private:
  int n_;
  float* in_ = nullptr;
  fftwf_complex* out_ = nullptr;
  fftwf_plan plan_ = nullptr;
};

void computeRange(const std::vector<float>& samples, const Layout& L, FftBackend backend,
                  std::size_t begin, std::size_t end, float* db, std::uint8_t* noEvidence,
                  std::atomic<std::size_t>& done, const std::atomic<bool>& cancelled) {
  constexpr int kBatch = 128;
  std::unique_ptr<FrameTransformer> fft;
  if (backend == FftBackend::OpenCV)
    fft = std::make_unique<OpenCvTransformer>(L.fftSize);
  else
    fft = std::make_unique<FftwTransformer>(L.fftSize);
  const int half = L.fftSize / 2;
  std::vector<float> in(static_cast<std::size_t>(kBatch) * L.fftSize, 0.0f);
  std::vector<float> power(static_cast<std::size_t>(kBatch) * (half + 1));
  std::vector<float> acc(static_cast<std::size_t>(L.bins));
  const float scale = static_cast<float>(1.0 / L.windowEnergy);
  for (std::size_t f0 = begin; f0 < end && !cancelled; f0 += kBatch) {
    const int count = static_cast<int>(std::min<std::size_t>(kBatch, end - f0));
    for (int r = 0; r < count; ++r) {
      const float* src = samples.data() + (f0 + static_cast<std::size_t>(r)) * static_cast<std::size_t>(L.hop);
      float* dst = in.data() + static_cast<std::size_t>(r) * L.fftSize;
      bool finite = true;
      for (int i = 0; i < L.frameLength; ++i) {
        finite = finite && std::isfinite(src[i]);
        dst[i] = src[i] * L.window[static_cast<std::size_t>(i)];
      }
      // A non-finite sample: no spectrum. The frame is transformed as silence and flagged below.
      if (!finite) std::fill(dst, dst + L.frameLength, 0.0f);
      noEvidence[f0 + static_cast<std::size_t>(r)] = finite ? 0 : 1;
      std::fill(dst + L.frameLength, dst + L.fftSize, 0.0f);  // zero padding
    }
    fft->transform(in.data(), count, power.data());
    for (int r = 0; r < count; ++r) {
      std::fill(acc.begin(), acc.end(), 0.0f);
      const float* p = power.data() + static_cast<std::size_t>(r) * (half + 1);
      for (int j = 0; j <= half; ++j) acc[static_cast<std::size_t>(L.bandOf[static_cast<std::size_t>(j)])] += p[j];
      float* out = db + (f0 + static_cast<std::size_t>(r)) * static_cast<std::size_t>(L.bins);
      // float log10: the double version made the logarithms cost more than the FFTs.
      bool finite = true;
      for (int b = 0; b < L.bins; ++b) {
        const auto i = static_cast<std::size_t>(b);
        out[b] = 10.0f * std::log10(acc[i] * L.bandInv[i] * scale + 1e-12f);
        finite = finite && std::isfinite(out[b]);
      }
      // Finite samples whose power overflows a float (beyond about 1e19) have no spectrum either.
      std::uint8_t& flag = noEvidence[f0 + static_cast<std::size_t>(r)];
      if (!finite) flag = 1;
      if (flag) std::fill(out, out + L.bins, kNoEvidenceDb);
    }
    done += static_cast<std::size_t>(count);
  }
}

}  // namespace

std::size_t Spectrogram::frameAtOrAfter(double t) const {
  if (frames == 0 || sampleRate <= 0) return 0;
  // centre(f) >= t  <=>  f >= (t*rate - frameLength/2) / hop
  const double f = std::ceil((t * sampleRate - frameLength / 2.0) / hop - 1e-9);
  if (f <= 0) return 0;
  return std::min(frames, static_cast<std::size_t>(f));
}

Spectrogram computeSpectrogram(const std::vector<float>& samples, double sampleRate,
                               const SpectrogramParams& params,
                               const std::function<bool(double)>& progress) {
  if (!(sampleRate > 0)) throw Error("spectrogram: sample rate must be positive");
  if (params.bins < 1 || params.bins > 65536) throw Error("spectrogram: bins must be 1 to 65536");
  if (!(params.frameSeconds > 0) || !(params.hopSeconds > 0))
    throw Error("spectrogram: frame and hop must be positive");
  Layout L;
  L.frameLength = static_cast<int>(std::lround(params.frameSeconds * sampleRate));
  L.hop = static_cast<int>(std::lround(params.hopSeconds * sampleRate));
  if (L.frameLength < 2 || L.hop < 1)
    throw Error("spectrogram: frame of " + std::to_string(L.frameLength) + " samples is too short");
  if (L.frameLength > (1 << 24)) throw Error("spectrogram: frame is too long");
  L.fftSize = smoothSize(std::max(L.frameLength, 2 * params.bins));
  L.bins = params.bins;
  L.window = makeWindow(params.window, L.frameLength);
  L.windowEnergy = 0;
  for (float w : L.window) L.windowEnergy += double(w) * w;
  const int half = L.fftSize / 2;
  L.bandOf.resize(static_cast<std::size_t>(half + 1));
  std::vector<int> counts(static_cast<std::size_t>(L.bins), 0);
  for (int j = 0; j <= half; ++j) {
    // Band of frequency j*rate/N: floor(j * 2 * bins / N), the Nyquist bin into the last band.
    const int b = std::min(L.bins - 1, static_cast<int>((static_cast<long long>(j) * 2 * L.bins) / L.fftSize));
    L.bandOf[static_cast<std::size_t>(j)] = b;
    ++counts[static_cast<std::size_t>(b)];
  }
  L.bandInv.resize(static_cast<std::size_t>(L.bins));
  for (int b = 0; b < L.bins; ++b) L.bandInv[static_cast<std::size_t>(b)] = 1.0f / counts[static_cast<std::size_t>(b)];

  Spectrogram s;
  s.sampleRate = sampleRate;
  s.frameLength = L.frameLength;
  s.hop = L.hop;
  s.fftSize = L.fftSize;
  s.bins = L.bins;
  s.frames = samples.size() >= static_cast<std::size_t>(L.frameLength)
                 ? (samples.size() - static_cast<std::size_t>(L.frameLength)) / static_cast<std::size_t>(L.hop) + 1
                 : 0;
  s.db.resize(s.frames * static_cast<std::size_t>(L.bins));
  s.noEvidence.assign(s.frames, 0);
  if (s.frames == 0) return s;

  unsigned threads = params.threads > 0 ? static_cast<unsigned>(params.threads)
                                        : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, (s.frames + 1023) / 1024));
  threads = std::max(1u, threads);
  std::atomic<std::size_t> done{0};
  std::atomic<bool> cancelled{false};
  std::vector<std::thread> pool;
  const std::size_t per = (s.frames + threads - 1) / threads;
  for (unsigned t = 1; t < threads; ++t) {
    const std::size_t b = t * per, e = std::min(s.frames, b + per);
    if (b < e)
      pool.emplace_back(computeRange, std::cref(samples), std::cref(L), params.backend, b, e,
                        s.db.data(), s.noEvidence.data(), std::ref(done), std::cref(cancelled));
  }
  // The calling thread does the first share in slices so that it can report progress.
  const std::size_t firstEnd = std::min(s.frames, per);
  constexpr std::size_t kSlice = 8192;
  for (std::size_t b = 0; b < firstEnd && !cancelled; b += kSlice) {
    computeRange(samples, L, params.backend, b, std::min(firstEnd, b + kSlice), s.db.data(),
                 s.noEvidence.data(), done, cancelled);
    if (progress && !progress(double(done) / s.frames)) cancelled = true;
  }
  for (auto& th : pool) th.join();
  if (cancelled) throw Error("cancelled");
  for (std::uint8_t flag : s.noEvidence) s.noEvidenceFrames += flag;
  if (progress) progress(1.0);
  return s;
}

std::string toString(WindowKind w) {
  switch (w) {
    case WindowKind::Hann: return "hann";
    case WindowKind::Hamming: return "hamming";
    case WindowKind::Rectangular: return "rectangular";
  }
  return "hann";
}

WindowKind windowFromString(const std::string& s) {
  if (s == "hann") return WindowKind::Hann;
  if (s == "hamming") return WindowKind::Hamming;
  if (s == "rectangular" || s == "rect") return WindowKind::Rectangular;
  throw Error("unknown window '" + s + "' (hann, hamming, rectangular)");
}

}  // namespace actuate
