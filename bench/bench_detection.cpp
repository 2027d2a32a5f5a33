// Spectrogram and detection on one hour of 44.1 kHz audio (ACTUATE_BENCH_HOURS to change).
//  - BM_FftFloor: the FFTs alone (frames copied in, no window, no bands): the floor to compare with.
//  - BM_Spectrogram/<backend>/<threads>: the full spectrogram, FFTW or OpenCV's cv::dft.
//  - BM_FftFloorDetectionFrames, BM_SpectrogramDetectionFrames/<threads>: the same over the frames
//    the detection computes (each trial's audio background window and actuation stage, issue 18).
//  - BM_SpectrogramDetectionBatches/<threads>: those frames computed as the detector computes them,
//    32 trials at a time; BM_NonFiniteScan: the detector's scan of every sample for NaN and inf.
//  - BM_FullDetection: spectrogram, backgrounds, sorted deviations, thresholds, clouds.
//  - BM_ThresholdChange: re-detection after changing sigma, k and n (precomputation reused).
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <cstdlib>
#include <opencv2/core.hpp>

#include "LongSession.h"
#include "model/EventDetector.h"

using namespace actuate;

namespace {

double hours() {
  const char* h = std::getenv("ACTUATE_BENCH_HOURS");
  return h ? std::atof(h) : 1.0;
}

const Session& longSession() {
  static const Session s = bench::makeLongSession(hours() * 3600.0);
  return s;
}

void BM_FftFloor(benchmark::State& state) {
  const auto& x = longSession().audio.samples;
  const int L = 1173, H = 587, N = 1200;
  const std::size_t frames = (x.size() - L) / H + 1;
  if (state.range(0) == 0) {
    float* in = fftwf_alloc_real(N);
    fftwf_complex* out = fftwf_alloc_complex(N / 2 + 1);
    fftwf_plan plan = fftwf_plan_dft_r2c_1d(N, in, out, FFTW_ESTIMATE);
    for (auto _ : state) {
      for (std::size_t f = 0; f < frames; ++f) {
        std::copy(x.data() + f * H, x.data() + f * H + L, in);
        std::fill(in + L, in + N, 0.0f);
        fftwf_execute(plan);
        benchmark::DoNotOptimize(out[1][0]);
      }
    }
    fftwf_destroy_plan(plan);
    fftwf_free(in);
    fftwf_free(out);
  } else {
    constexpr int batch = 128;
    cv::Mat rows(batch, N, CV_32F, cv::Scalar(0)), out;
    for (auto _ : state) {
      for (std::size_t f0 = 0; f0 < frames; f0 += batch) {
        const int count = static_cast<int>(std::min<std::size_t>(batch, frames - f0));
        for (int r = 0; r < count; ++r)
          std::copy(x.data() + (f0 + r) * H, x.data() + (f0 + r) * H + L, rows.ptr<float>(r));
        cv::dft(rows, out, cv::DFT_ROWS);
        benchmark::DoNotOptimize(out.data);
      }
    }
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["audio_hours"] = hours();
}
BENCHMARK(BM_FftFloor)->Arg(0)->Arg(1)->ArgNames({"opencv"})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Spectrogram(benchmark::State& state) {
  const Session& s = longSession();
  SpectrogramParams p;
  p.backend = state.range(0) == 0 ? FftBackend::Fftw : FftBackend::OpenCV;
  p.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    Spectrogram sp = computeSpectrogram(s.audio.samples, s.audio.sampleRate, p);
    benchmark::DoNotOptimize(sp.db.data());
  }
  state.counters["audio_hours"] = hours();
}
BENCHMARK(BM_Spectrogram)
    ->Args({0, 1})->Args({1, 1})->Args({0, 2})->Args({1, 2})
    ->ArgNames({"opencv", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();

// The frames the detector computes with the default parameters.
const std::vector<FrameRange>& detectionRanges() {
  static const std::vector<FrameRange> ranges = [] {
    const Session& s = longSession();
    const DetectionParams p;
    EventDetector d(s);
    return d.detectionFrames(spectrogramShape(s.audio.samples.size(), s.audio.sampleRate, p.spectrogram),
                             p.audio);
  }();
  return ranges;
}

std::size_t framesIn(const std::vector<FrameRange>& ranges) {
  std::size_t n = 0;
  for (const auto& r : ranges) n += r.second - r.first;  // disjoint: trials 7 s apart
  return n;
}

void BM_FftFloorDetectionFrames(benchmark::State& state) {
  const auto& x = longSession().audio.samples;
  const int L = 1173, H = 587, N = 1200;
  float* in = fftwf_alloc_real(N);
  fftwf_complex* out = fftwf_alloc_complex(N / 2 + 1);
  fftwf_plan plan = fftwf_plan_dft_r2c_1d(N, in, out, FFTW_ESTIMATE);
  for (auto _ : state) {
    for (const auto& [b, e] : detectionRanges())
      for (std::size_t f = b; f < e; ++f) {
        std::copy(x.data() + f * H, x.data() + f * H + L, in);
        std::fill(in + L, in + N, 0.0f);
        fftwf_execute(plan);
        benchmark::DoNotOptimize(out[1][0]);
      }
  }
  fftwf_destroy_plan(plan);
  fftwf_free(in);
  fftwf_free(out);
  state.counters["frames"] = static_cast<double>(framesIn(detectionRanges()));
}
BENCHMARK(BM_FftFloorDetectionFrames)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SpectrogramDetectionFrames(benchmark::State& state) {
  const Session& s = longSession();
  SpectrogramParams p;
  p.threads = static_cast<int>(state.range(0));
  std::size_t computed = 0;
  for (auto _ : state) {
    Spectrogram sp = computeSpectrogram(s.audio.samples, s.audio.sampleRate, p, detectionRanges());
    computed = sp.computedFrames();
    benchmark::DoNotOptimize(sp.db.data());
  }
  state.counters["frames"] = static_cast<double>(computed);
  state.counters["MB"] = computed * 256 * 4 / 1e6;
}
BENCHMARK(BM_SpectrogramDetectionFrames)->Arg(1)->Arg(2)->ArgNames({"threads"})->Unit(benchmark::kMillisecond)->UseRealTime();

// The same frames computed as the detector computes them (EventDetector::prepare): 32 trials'
// ranges at a time, each batch's frames dropped before the next (so the memory is reused, not
// faulted in again as BM_SpectrogramDetectionFrames's 99 MB are). The detector also scans the
// whole recording once for non-finite samples first: BM_NonFiniteScan.
void BM_SpectrogramDetectionBatches(benchmark::State& state) {
  const Session& s = longSession();
  SpectrogramParams p;
  p.threads = static_cast<int>(state.range(0));
  const auto& ranges = detectionRanges();
  std::size_t computed = 0;
  for (auto _ : state) {
    computed = 0;
    for (std::size_t b = 0; b < ranges.size(); b += 32) {
      const std::vector<FrameRange> batch(ranges.begin() + static_cast<std::ptrdiff_t>(b),
                                          ranges.begin() + static_cast<std::ptrdiff_t>(std::min(ranges.size(), b + 32)));
      Spectrogram sp = computeSpectrogram(s.audio.samples, s.audio.sampleRate, p, batch, {}, false);
      computed += sp.computedFrames();
      benchmark::DoNotOptimize(sp.db.data());
    }
  }
  state.counters["frames"] = static_cast<double>(computed);
}
BENCHMARK(BM_SpectrogramDetectionBatches)->Arg(1)->Arg(2)->ArgNames({"threads"})->Unit(benchmark::kMillisecond)->UseRealTime();

// The detector's first step: no frame computed, every frame that holds a non-finite sample
// flagged (a read of every sample: the report's frames_without_evidence covers the recording).
void BM_NonFiniteScan(benchmark::State& state) {
  const Session& s = longSession();
  for (auto _ : state) {
    Spectrogram flags = computeSpectrogram(s.audio.samples, s.audio.sampleRate, SpectrogramParams{},
                                           std::vector<FrameRange>{});
    benchmark::DoNotOptimize(flags.noEvidence.data());
  }
  state.counters["MB_read"] = s.audio.samples.size() * sizeof(float) / 1e6;
}
BENCHMARK(BM_NonFiniteScan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FullDetection(benchmark::State& state) {
  const Session& s = longSession();
  DetectionParams p;
  p.spectrogram.threads = static_cast<int>(state.range(0));
  std::size_t positives = 0;
  for (auto _ : state) {
    EventDetector detector(s);
    const DetectionResult r = detector.detect(p);
    positives = r.clouds.positive.size();
    benchmark::DoNotOptimize(r.trials.data());
  }
  state.counters["trials"] = static_cast<double>(s.trials.size());
  state.counters["A_plus"] = static_cast<double>(positives);
}
BENCHMARK(BM_FullDetection)->Arg(1)->Arg(2)->ArgNames({"threads"})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ThresholdChange(benchmark::State& state) {
  const Session& s = longSession();
  EventDetector detector(s);
  DetectionParams p;
  detector.prepare(p);
  int i = 0;
  for (auto _ : state) {
    p.audio.sigma = 2.0 + 0.1 * (i % 10);
    p.audio.k = 70 + (i % 30);
    p.tactile.sigma = 2.0 + 0.1 * (i % 7);
    ++i;
    const DetectionResult r = detector.detect(p);
    benchmark::DoNotOptimize(r.trials.data());
  }
  state.counters["spectrograms"] = detector.counters().spectrograms;
}
BENCHMARK(BM_ThresholdChange)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
