#include "Spectrogram.h"

#include <fftw3.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <thread>

#include "Error.h"

namespace actuate {

namespace {

// Whether any of x[0..n) is NaN or infinite: its exponent bits all set. An OR over the test, so
// it vectorizes (std::isfinite in a loop with an early exit does not).
bool anyNonFinite(const float* x, std::size_t n) {
  std::uint32_t found = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, x + i, sizeof bits);
    found |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  return found != 0;
}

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
  // Band b holds FFT bins [bandStart[b], bandStart[b+1]): contiguous, so a band's sum is a run
  // of adds in a register (bins in increasing order, as a scatter into per-band sums would add them).
  std::vector<int> bandStart;  // bins + 1 entries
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
      float* row = in + static_cast<std::size_t>(r) * n_;
      // The new-array interface wants the planned array's alignment; a row without it is copied.
      if (fftwf_alignment_of(row) == fftwf_alignment_of(in_)) {
        fftwf_execute_dft_r2c(plan_, row, out_);
      } else {
        std::copy(row, row + n_, in_);
        fftwf_execute(plan_);
      }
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

// One thread's transformer and buffers: frames [begin, end) into db (their rows, from `db`)
// and their flags (from `flags`). A frame's values depend on its index alone (its samples
// start at index * hop), never on which other frames are computed with it.
class FrameWorker {
 public:
  FrameWorker(const Layout& L, FftBackend backend) : L_(L) {
    if (backend == FftBackend::OpenCV)
      fft_ = std::make_unique<OpenCvTransformer>(L.fftSize);
    else
      fft_ = std::make_unique<FftwTransformer>(L.fftSize);
    const int half = L.fftSize / 2;
    // FFTW's allocator: SIMD-aligned rows (fftSize * 4 bytes apart) go to FFTW without a copy.
    in_.reset(fftwf_alloc_real(static_cast<std::size_t>(kBatch) * L.fftSize));
    std::fill(in_.get(), in_.get() + static_cast<std::size_t>(kBatch) * L.fftSize, 0.0f);
    power_.resize(static_cast<std::size_t>(kBatch) * (half + 1));
    acc_.resize(static_cast<std::size_t>(L.bins));
  }

  void compute(const std::vector<float>& samples, std::size_t begin, std::size_t end, float* db,
               std::uint8_t* flags, const std::atomic<bool>& cancelled) {
    const Layout& L = L_;
    const int half = L.fftSize / 2;
    const float scale = static_cast<float>(1.0 / L.windowEnergy);
    const float* window = L.window.data();
    const auto len = static_cast<std::size_t>(L.frameLength);
    for (std::size_t f0 = begin; f0 < end && !cancelled; f0 += kBatch) {
      const int count = static_cast<int>(std::min<std::size_t>(kBatch, end - f0));
      for (int r = 0; r < count; ++r) {
        const float* src = samples.data() + (f0 + static_cast<std::size_t>(r)) * static_cast<std::size_t>(L.hop);
        float* dst = in_.get() + static_cast<std::size_t>(r) * L.fftSize;
        // Two plain loops the compiler vectorizes (this file is built with -O3). A windowed sample
        // is non-finite exactly when the sample is (|w| <= 1 cannot overflow; inf * 0 is NaN), so
        // the check reads the windowed frame: its exponent bits all set.
        for (std::size_t i = 0; i < len; ++i) dst[i] = src[i] * window[i];
        const bool nonFinite = anyNonFinite(dst, static_cast<std::size_t>(len));
        // A non-finite sample: no spectrum. The frame is transformed as silence and flagged below.
        if (nonFinite) std::fill(dst, dst + len, 0.0f);
        flags[f0 - begin + static_cast<std::size_t>(r)] = nonFinite ? 1 : 0;
        std::fill(dst + len, dst + L.fftSize, 0.0f);  // zero padding
      }
      fft_->transform(in_.get(), count, power_.data());
      for (int r = 0; r < count; ++r) {
        const float* p = power_.data() + static_cast<std::size_t>(r) * (half + 1);
        for (int b = 0; b < L.bins; ++b) {
          float sum = 0.0f;
          for (int j = L.bandStart[static_cast<std::size_t>(b)]; j < L.bandStart[static_cast<std::size_t>(b) + 1]; ++j)
            sum += p[j];
          acc_[static_cast<std::size_t>(b)] = sum * L.bandInv[static_cast<std::size_t>(b)] * scale + 1e-12f;
        }
        float* out = db + (f0 - begin + static_cast<std::size_t>(r)) * static_cast<std::size_t>(L.bins);
        // Eigen's vectorized float log (within 2 ulp of std::log; one call per frame is a third of
        // what 256 calls of log10f cost): 10 log10 x = (10 / ln 10) ln x. The same code for every
        // frame, so the whole and the ranged spectrogram stay bit-identical.
        Eigen::Map<Eigen::ArrayXf>(out, L.bins) =
            Eigen::Map<const Eigen::ArrayXf>(acc_.data(), L.bins).log() * kDbPerNeper;
        const bool nonFinite = anyNonFinite(out, static_cast<std::size_t>(L.bins));
        // Finite samples whose power overflows a float (beyond about 1e19) have no spectrum either.
        std::uint8_t& flag = flags[f0 - begin + static_cast<std::size_t>(r)];
        if (nonFinite) flag = 1;
        if (flag) std::fill(out, out + L.bins, kNoEvidenceDb);
      }
    }
  }

 private:
  static constexpr int kBatch = 128;
  static constexpr float kDbPerNeper = 4.342944819032518f;  // 10 / ln 10
  const Layout& L_;
  std::unique_ptr<FrameTransformer> fft_;
  struct FftwFree {
    void operator()(float* p) const { fftwf_free(p); }
  };
  std::unique_ptr<float[], FftwFree> in_;
  std::vector<float> power_, acc_;
};

Layout makeLayout(double sampleRate, const SpectrogramParams& params) {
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
  std::vector<int> counts(static_cast<std::size_t>(L.bins), 0);
  for (int j = 0; j <= half; ++j) {
    // Band of frequency j*rate/N: floor(j * 2 * bins / N), the Nyquist bin into the last band.
    // Non-decreasing in j, and fftSize >= 2*bins puts at least one bin in every band.
    const int b = std::min(L.bins - 1, static_cast<int>((static_cast<long long>(j) * 2 * L.bins) / L.fftSize));
    ++counts[static_cast<std::size_t>(b)];
  }
  L.bandStart.assign(static_cast<std::size_t>(L.bins) + 1, 0);
  for (int b = 0; b < L.bins; ++b)
    L.bandStart[static_cast<std::size_t>(b) + 1] = L.bandStart[static_cast<std::size_t>(b)] + counts[static_cast<std::size_t>(b)];
  L.bandInv.resize(static_cast<std::size_t>(L.bins));
  for (int b = 0; b < L.bins; ++b) L.bandInv[static_cast<std::size_t>(b)] = 1.0f / counts[static_cast<std::size_t>(b)];
  return L;
}

Spectrogram shapeOf(const Layout& L, std::size_t samples, double sampleRate) {
  Spectrogram s;
  s.sampleRate = sampleRate;
  s.frameLength = L.frameLength;
  s.hop = L.hop;
  s.fftSize = L.fftSize;
  s.bins = L.bins;
  s.frames = samples >= static_cast<std::size_t>(L.frameLength)
                 ? (samples - static_cast<std::size_t>(L.frameLength)) / static_cast<std::size_t>(L.hop) + 1
                 : 0;
  return s;
}

// Clipped to [0, frames), sorted, overlapping and adjacent ranges merged, empty ones dropped.
std::vector<FrameRange> normalized(std::vector<FrameRange> ranges, std::size_t frames) {
  for (auto& r : ranges) {
    r.first = std::min(r.first, frames);
    r.second = std::min(std::max(r.second, r.first), frames);
  }
  ranges.erase(std::remove_if(ranges.begin(), ranges.end(),
                              [](const FrameRange& r) { return r.second <= r.first; }),
               ranges.end());
  std::sort(ranges.begin(), ranges.end());
  std::vector<FrameRange> out;
  for (const auto& r : ranges) {
    if (!out.empty() && r.first <= out.back().second)
      out.back().second = std::max(out.back().second, r.second);
    else
      out.push_back(r);
  }
  return out;
}

// The span holding frame f, or nullptr.
const FrameSpan* spanOf(const std::vector<FrameSpan>& spans, std::size_t f) {
  auto it = std::upper_bound(spans.begin(), spans.end(), f,
                             [](std::size_t x, const FrameSpan& s) { return x < s.begin; });
  if (it == spans.begin()) return nullptr;
  --it;
  return f < it->end ? &*it : nullptr;
}

// Flags every frame that holds a non-finite sample (frames outside the spans are not
// transformed, so this is all they can be flagged for). A sample is non-finite exactly when its
// exponent bits are all set; the block's check is an OR of that test, which vectorizes: the
// blocks without one cost a read.
void flagNonFiniteFrames(const std::vector<float>& samples, const Layout& L, Spectrogram& s) {
  constexpr std::size_t kBlock = 4096;
  const std::size_t n = samples.size();
  const auto len = static_cast<std::size_t>(L.frameLength), hop = static_cast<std::size_t>(L.hop);
  for (std::size_t b0 = 0; b0 < n; b0 += kBlock) {
    const std::size_t b1 = std::min(n, b0 + kBlock);
    const bool nonFinite = anyNonFinite(samples.data() + b0, static_cast<std::size_t>(b1 - b0));
    if (!nonFinite) continue;
    for (std::size_t j = b0; j < b1; ++j) {
      if (std::isfinite(samples[j])) continue;
      // Frames f with f*hop <= j < f*hop + len.
      const std::size_t lo = j + 1 > len ? (j + 1 - len + hop - 1) / hop : 0;
      const std::size_t hi = std::min(s.frames, j / hop + 1);
      for (std::size_t f = lo; f < hi; ++f) s.noEvidence[f] = 1;
    }
  }
}

// Computes the frames of s.spans into s.db / s.noEvidence: chunks of frames handed out to the
// threads as they come free; the calling thread reports progress between its chunks.
void computeSpans(const std::vector<float>& samples, const Layout& L, const SpectrogramParams& params,
                  Spectrogram& s, const std::function<bool(double)>& progress) {
  std::vector<FrameSpan> chunks;  // begin, end, storage row
  constexpr std::size_t kChunk = 4096;
  std::size_t total = 0;
  for (const FrameSpan& sp : s.spans) {
    for (std::size_t b = sp.begin; b < sp.end; b += kChunk)
      chunks.push_back({b, std::min(sp.end, b + kChunk), sp.offset + (b - sp.begin)});
    total += sp.end - sp.begin;
  }
  if (total == 0) return;
  unsigned threads = params.threads > 0 ? static_cast<unsigned>(params.threads)
                                        : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, (total + 1023) / 1024));
  threads = std::max(1u, threads);
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> cancelled{false};
  const auto bins = static_cast<std::size_t>(L.bins);
  auto work = [&](bool reporting) {
    FrameWorker worker(L, params.backend);
    while (!cancelled) {
      const std::size_t i = next++;
      if (i >= chunks.size()) break;
      const FrameSpan& c = chunks[i];
      worker.compute(samples, c.begin, c.end, s.db.data() + c.offset * bins, s.noEvidence.data() + c.begin,
                     cancelled);
      done += c.end - c.begin;
      if (reporting && progress && !progress(double(done) / total)) cancelled = true;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& th : pool) th.join();
  if (cancelled) throw Error("cancelled");
}

}  // namespace

// Tiles of frames outside a spectrogram's spans: kept ones (frame()'s, whose pointers must stay
// valid) and a bounded LRU (forEachFrame()'s).
class SpectrogramSource {
 public:
  static constexpr std::size_t kTile = 256;  // frames: 3.4 s at the paper's hop

  SpectrogramSource(const std::vector<float>& samples, Layout L, FftBackend backend, std::size_t frames)
      : samples_(samples), L_(std::move(L)), backend_(backend), frames_(frames) {
    const std::size_t tileBytes = kTile * static_cast<std::size_t>(L_.bins) * sizeof(float);
    lruCapacity_ = std::max<std::size_t>(4, (32u << 20) / std::max<std::size_t>(1, tileBytes));
  }

  const float* keptFrame(std::size_t f) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t t = f / kTile;
    auto it = kept_.find(t);
    if (it == kept_.end()) it = kept_.emplace(t, lruTileLocked(t)).first;
    return it->second->data() + (f - t * kTile) * static_cast<std::size_t>(L_.bins);
  }

  std::shared_ptr<const std::vector<float>> tile(std::size_t t) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = kept_.find(t);
    return it != kept_.end() ? it->second : lruTileLocked(t);
  }

 private:
  std::shared_ptr<const std::vector<float>> lruTileLocked(std::size_t t) {
    for (auto it = lru_.begin(); it != lru_.end(); ++it)
      if (it->first == t) {
        lru_.splice(lru_.begin(), lru_, it);
        return lru_.front().second;
      }
    const std::size_t b = t * kTile, e = std::min(frames_, b + kTile);
    auto db = std::make_shared<std::vector<float>>((e - b) * static_cast<std::size_t>(L_.bins));
    std::vector<std::uint8_t> flags(e - b);
    const std::atomic<bool> never{false};
    FrameWorker(L_, backend_).compute(samples_, b, e, db->data(), flags.data(), never);
    lru_.emplace_front(t, db);
    if (lru_.size() > lruCapacity_) lru_.pop_back();
    return db;
  }

  const std::vector<float>& samples_;
  const Layout L_;
  const FftBackend backend_;
  const std::size_t frames_;
  std::mutex mutex_;
  std::map<std::size_t, std::shared_ptr<const std::vector<float>>> kept_;
  std::list<std::pair<std::size_t, std::shared_ptr<const std::vector<float>>>> lru_;
  std::size_t lruCapacity_ = 4;
};

bool Spectrogram::computed(std::size_t f) const { return spanOf(spans, f) != nullptr; }

std::size_t Spectrogram::computedFrames() const {
  std::size_t n = 0;
  for (const FrameSpan& s : spans) n += s.end - s.begin;
  return n;
}

const float* Spectrogram::frameOutsideFirstSpan(std::size_t f) const {
  if (const FrameSpan* sp = spanOf(spans, f))
    return db.data() + (f - sp->begin + sp->offset) * static_cast<std::size_t>(bins);
  if (f >= frames || !source)
    throw Error("spectrogram: frame " + std::to_string(f) + " of " + std::to_string(frames) +
                " is not computed");
  return source->keptFrame(f);
}

void Spectrogram::forEachFrame(std::size_t f0, std::size_t f1,
                               const std::function<void(std::size_t, const float*)>& fn) const {
  f1 = std::min(f1, frames);
  const auto ub = static_cast<std::size_t>(bins);
  std::size_t f = f0;
  while (f < f1) {
    if (const FrameSpan* sp = spanOf(spans, f)) {
      const std::size_t e = std::min(f1, sp->end);
      for (; f < e; ++f) fn(f, db.data() + (f - sp->begin + sp->offset) * ub);
      continue;
    }
    // A gap: up to the next span (or f1), tile by tile.
    auto next = std::upper_bound(spans.begin(), spans.end(), f,
                                 [](std::size_t x, const FrameSpan& s) { return x < s.begin; });
    const std::size_t gapEnd = std::min(f1, next != spans.end() ? next->begin : frames);
    if (!source) throw Error("spectrogram: frame " + std::to_string(f) + " is not computed");
    while (f < gapEnd) {
      const std::size_t t = f / SpectrogramSource::kTile, tb = t * SpectrogramSource::kTile;
      const auto tile = source->tile(t);
      const std::size_t e = std::min(gapEnd, tb + SpectrogramSource::kTile);
      for (; f < e; ++f) fn(f, tile->data() + (f - tb) * ub);
    }
  }
}

std::size_t Spectrogram::frameAtOrAfter(double t) const {
  if (frames == 0 || sampleRate <= 0) return 0;
  // centre(f) >= t  <=>  f >= (t*rate - frameLength/2) / hop
  const double f = std::ceil((t * sampleRate - frameLength / 2.0) / hop - 1e-9);
  if (f <= 0) return 0;
  return std::min(frames, static_cast<std::size_t>(f));
}

Spectrogram spectrogramShape(std::size_t samples, double sampleRate, const SpectrogramParams& params) {
  const Layout L = makeLayout(sampleRate, params);
  return shapeOf(L, samples, sampleRate);
}

Spectrogram computeSpectrogram(const std::vector<float>& samples, double sampleRate,
                               const SpectrogramParams& params,
                               const std::vector<FrameRange>& ranges,
                               const std::function<bool(double)>& progress, bool flagOtherFrames) {
  Layout L = makeLayout(sampleRate, params);
  Spectrogram s = shapeOf(L, samples.size(), sampleRate);
  std::size_t rows = 0;
  for (const FrameRange& r : normalized(ranges, s.frames)) {
    s.spans.push_back({r.first, r.second, rows});
    rows += r.second - r.first;
  }
  s.db.resize(rows * static_cast<std::size_t>(L.bins));
  s.noEvidence.assign(s.frames, 0);
  computeSpans(samples, L, params, s, progress);
  if (rows < s.frames) {
    if (flagOtherFrames) flagNonFiniteFrames(samples, L, s);
    s.source = std::make_shared<SpectrogramSource>(samples, std::move(L), params.backend, s.frames);
  }
  for (std::uint8_t flag : s.noEvidence) s.noEvidenceFrames += flag;
  if (progress && s.frames > 0) progress(1.0);
  return s;
}

Spectrogram computeSpectrogram(const std::vector<float>& samples, double sampleRate,
                               const SpectrogramParams& params,
                               const std::function<bool(double)>& progress) {
  const Spectrogram shape = spectrogramShape(samples.size(), sampleRate, params);
  return computeSpectrogram(samples, sampleRate, params, {{0, shape.frames}}, progress);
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
