#include <gtest/gtest.h>

#include <cmath>

#include "SyntheticSession.h"
#include "model/Error.h"
#include "model/Random.h"
#include "model/Spectrogram.h"

using namespace actuate;
using namespace actuate::testing;

namespace {
SpectrogramParams exactParams() {
  SpectrogramParams p;
  p.frameSeconds = kExactFrame / kExactRate;
  p.hopSeconds = kExactHop / kExactRate;
  p.window = WindowKind::Rectangular;
  return p;
}
}  // namespace

TEST(Spectrogram, PaperDefaultsAt44k1) {
  std::vector<float> x(44100, 0.0f);
  const Spectrogram s = computeSpectrogram(x, 44100, SpectrogramParams{});
  EXPECT_EQ(s.frameLength, 1173);  // 26.6 ms
  EXPECT_EQ(s.hop, 587);           // 13.3 ms
  EXPECT_EQ(s.fftSize, 1200);      // smallest 2^a 3^b 5^c >= 1173
  EXPECT_EQ(s.bins, 256);
  EXPECT_EQ(s.frames, (44100u - 1173u) / 587u + 1u);
  EXPECT_NEAR(s.frameTime(0), 1173 / 2.0 / 44100, 1e-12);
  EXPECT_NEAR(s.frameTime(10) - s.frameTime(9), 587 / 44100.0, 1e-12);
}

TEST(Spectrogram, ToneLandsInItsBandOnly) {
  for (int band : {3, 86, 200}) {
    std::vector<float> x(25600);
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * exactBinHz(band) * i / kExactRate));
    const Spectrogram s = computeSpectrogram(x, kExactRate, exactParams());
    ASSERT_EQ(s.fftSize, 512);
    for (std::size_t f = 0; f < s.frames; f += 7) {
      const float* row = s.frame(f);
      const int peak = static_cast<int>(std::max_element(row, row + 256) - row);
      EXPECT_EQ(peak, band);
      // A sine of amplitude a in one FFT bin: |X|^2 / sum(w^2) = a^2 * N / 4 (rectangular, N = 512).
      EXPECT_NEAR(row[band], 10 * std::log10(0.25 * 0.25 * 512), 0.01);
      for (int b = 0; b < 256; ++b) {
        if (b == band) continue;
        EXPECT_LT(row[b], row[band] - 60) << "band " << b;
      }
    }
  }
}

TEST(Spectrogram, WhiteNoiseLevelMatchesVariance) {
  Random rng(5);
  std::vector<float> x(44100 * 2);
  for (auto& v : x) v = static_cast<float>(0.1 * rng.normal());
  const Spectrogram s = computeSpectrogram(x, 44100, SpectrogramParams{});
  // Band power is normalised by the window energy, so white noise of variance v reads as v per
  // FFT bin on average (the DC and Nyquist bins differ; skip the edge bands).
  double meanPower = 0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < s.frames; ++f)
    for (int b = 2; b < 254; ++b, ++count) meanPower += std::pow(10.0, s.frame(f)[b] / 10.0);
  meanPower /= count;
  EXPECT_NEAR(10 * std::log10(meanPower), 10 * std::log10(0.01), 0.3);
}

TEST(Spectrogram, BackendsAgree) {
  Random rng(9);
  std::vector<float> x(44100);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = static_cast<float>(0.05 * rng.normal() + 0.2 * std::sin(i * 0.05));
  SpectrogramParams a, b;
  a.backend = FftBackend::OpenCV;
  b.backend = FftBackend::Fftw;
  const Spectrogram sa = computeSpectrogram(x, 44100, a), sb = computeSpectrogram(x, 44100, b);
  ASSERT_EQ(sa.db.size(), sb.db.size());
  double worst = 0;
  for (std::size_t i = 0; i < sa.db.size(); ++i) worst = std::max(worst, double(std::abs(sa.db[i] - sb.db[i])));
  EXPECT_LT(worst, 0.01);  // dB
}

TEST(Spectrogram, ThreadCountDoesNotChangeTheResult) {
  Random rng(2);
  std::vector<float> x(44100 * 3);
  for (auto& v : x) v = static_cast<float>(rng.normal(0, 0.1));
  SpectrogramParams one, many;
  one.threads = 1;
  many.threads = 4;
  EXPECT_EQ(computeSpectrogram(x, 44100, one).db, computeSpectrogram(x, 44100, many).db);
}

TEST(Spectrogram, FrameAtOrAfter) {
  std::vector<float> x(25600, 0.0f);
  const Spectrogram s = computeSpectrogram(x, kExactRate, exactParams());
  EXPECT_EQ(s.frameAtOrAfter(0.0), 0u);
  EXPECT_EQ(s.frameAtOrAfter(s.frameTime(17)), 17u);
  EXPECT_EQ(s.frameAtOrAfter(s.frameTime(17) + 1e-6), 18u);
  EXPECT_EQ(s.frameAtOrAfter(100.0), s.frames);
}

TEST(Spectrogram, ShortInputAndBadParameters) {
  std::vector<float> x(100, 0.0f);
  EXPECT_EQ(computeSpectrogram(x, 44100, SpectrogramParams{}).frames, 0u);
  SpectrogramParams bad;
  bad.bins = 0;
  EXPECT_THROW(computeSpectrogram(x, 44100, bad), Error);
  bad = {};
  bad.frameSeconds = -1;
  EXPECT_THROW(computeSpectrogram(x, 44100, bad), Error);
  EXPECT_THROW(computeSpectrogram(x, 0, SpectrogramParams{}), Error);
}

TEST(Spectrogram, CanBeCancelled) {
  std::vector<float> x(44100 * 20, 0.0f);
  SpectrogramParams p;
  p.threads = 1;
  int calls = 0;
  EXPECT_THROW(computeSpectrogram(x, 44100, p, [&](double) { return ++calls < 1; }), Error);
}

TEST(Spectrogram, FramesWithNonFiniteSamplesCarryNoEvidence) {
  // A NaN, an infinity and a finite sample whose power overflows a float (1e30): exactly the
  // frames holding them are flagged and read kNoEvidenceDb in every band; every other frame is
  // bit for bit what the clean signal gives; no value is NaN or infinite.
  Random rng(4);
  std::vector<float> clean(static_cast<std::size_t>(kExactRate));
  for (auto& v : clean) v = static_cast<float>(rng.normal(0, 0.1));
  std::vector<float> x = clean;
  const std::vector<std::size_t> bad = {10 * kExactHop + 300, 40 * kExactHop + 5, 70 * kExactHop + 511};
  x[bad[0]] = std::numeric_limits<float>::quiet_NaN();
  x[bad[1]] = -std::numeric_limits<float>::infinity();
  x[bad[2]] = 1e30f;
  for (const auto backend : {FftBackend::Fftw, FftBackend::OpenCV}) {
    SpectrogramParams p = exactParams();
    p.backend = backend;
    const Spectrogram a = computeSpectrogram(clean, kExactRate, p);
    const Spectrogram s = computeSpectrogram(x, kExactRate, p);
    ASSERT_EQ(s.noEvidence.size(), s.frames);
    EXPECT_EQ(a.noEvidenceFrames, 0u);
    std::size_t flagged = 0;
    for (std::size_t f = 0; f < s.frames; ++f) {
      bool holds = false;
      for (std::size_t i : bad) holds = holds || (i >= f * kExactHop && i < f * kExactHop + kExactFrame);
      EXPECT_EQ(s.noEvidence[f] != 0, holds) << "frame " << f;
      flagged += holds ? 1 : 0;
      for (int b = 0; b < s.bins; ++b) {
        ASSERT_TRUE(std::isfinite(s.frame(f)[b])) << "frame " << f << " band " << b;
        if (holds)
          ASSERT_EQ(s.frame(f)[b], kNoEvidenceDb);
        else
          ASSERT_EQ(s.frame(f)[b], a.frame(f)[b]) << "frame " << f << " band " << b;
      }
    }
    EXPECT_EQ(flagged, 6u);  // each sample lies in two frames
    EXPECT_EQ(s.noEvidenceFrames, flagged);
  }
}
