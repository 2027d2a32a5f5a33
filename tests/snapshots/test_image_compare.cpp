// The snapshot comparison (ImageCompare.h) on synthetic pictures whose answer is known: identical
// and flat images against SSIM's closed form, a render-like scene against itself with noise and
// with one thing changed, a small change in a large image, sizes and files that do not fit.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string>

#include "ImageCompare.h"
#include "SnapshotTestSupport.h"
#include "SyntheticScene.h"

using namespace actuate::snapshot;
using actuate::snapshot::test::testFolder;

namespace {

constexpr double kC1 = (0.01 * 255) * (0.01 * 255);
constexpr double kC2 = (0.03 * 255) * (0.03 * 255);
const SsimThresholds kDefaults;  // mean 0.97, worst tile 0.90

SyntheticScene scene(cv::Size size = {640, 480}) {
  SyntheticScene s;
  s.size = size;
  return s;
}

cv::Mat flat(cv::Size size, double grey) { return cv::Mat(size, CV_8UC3, cv::Scalar::all(grey)); }

// The figures, in the failure message of an expectation.
std::string figures(const ImageComparison& c) {
  return "mean " + std::to_string(c.meanSsim) + ", worst tile " + std::to_string(c.minTileSsim);
}

}  // namespace

TEST(Ssim, IdenticalImagesScoreOne) {
  const cv::Mat image = drawSyntheticScene(scene());
  const ImageComparison c = compareImages(image, image.clone());
  ASSERT_TRUE(c.comparable);
  EXPECT_NEAR(c.meanSsim, 1.0, 1e-12);
  EXPECT_NEAR(c.minTileSsim, 1.0, 1e-12);
  EXPECT_EQ(cv::countNonZero(c.difference.reshape(1)), 0);
  EXPECT_TRUE(c.passes({1.0, 1.0}));
}

// Two flat images: no variance, so SSIM is its luminance term alone, (2ab + C1) / (a² + b² + C1);
// this pins C1 and the dynamic range.
TEST(Ssim, FlatImagesFollowTheClosedForm) {
  for (const auto& [a, b] : {std::pair{200.0, 100.0}, {128.0, 120.0}, {10.0, 0.0}}) {
    const ImageComparison c = compareImages(flat({64, 48}, a), flat({64, 48}, b));
    const double expected = (2 * a * b + kC1) / (a * a + b * b + kC1);
    EXPECT_NEAR(c.meanSsim, expected, 1e-9) << a << " against " << b;
    EXPECT_NEAR(c.minTileSsim, expected, 1e-9) << a << " against " << b;
  }
}

// White noise of standard deviation s against the flat image it was added to: the luminance term
// is ~1, the covariance 0, so SSIM ~ C2 / (v + C2) with v the noise's variance as the Gaussian
// window sees it (s² less the window's bias, 1 - sum(w²) ~ 0.965); this pins C2 and the window.
TEST(Ssim, NoiseOnAFlatImageFollowsTheContrastTerm) {
  cv::Mat base = flat({400, 300}, 128), noise(base.size(), CV_16SC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(3.0));
  cv::Mat widened, image;
  base.convertTo(widened, CV_16SC3);
  widened += noise;
  widened.convertTo(image, CV_8UC3);
  // The variance of the rounded noise itself (rounding adds about 1/12).
  cv::Scalar mean, stddev;
  cv::meanStdDev(image.reshape(1), mean, stddev);
  const double v = stddev[0] * stddev[0] * 0.965;
  const ImageComparison c = compareImages(base, image);
  EXPECT_NEAR(c.meanSsim, kC2 / (v + kC2), 0.005) << figures(c);
}

TEST(Ssim, IsSymmetric) {
  SyntheticScene changed = scene();
  changed.changedDisc = 0;
  changed.shift = {7, -4};
  const cv::Mat a = drawSyntheticScene(scene()), b = drawSyntheticScene(changed);
  const ImageComparison ab = compareImages(a, b), ba = compareImages(b, a);
  EXPECT_NEAR(ab.meanSsim, ba.meanSsim, 1e-12);
  EXPECT_NEAR(ab.minTileSsim, ba.minTileSsim, 1e-12);
  EXPECT_EQ(ab.worstTile, ba.worstTile);
}

TEST(Ssim, GreyAndAlphaImagesCompareAsColour) {
  const cv::Mat colour = drawSyntheticScene(scene());
  cv::Mat grey, greyAsColour, withAlpha;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, greyAsColour, cv::COLOR_GRAY2BGR);
  cv::cvtColor(colour, withAlpha, cv::COLOR_BGR2BGRA);
  EXPECT_NEAR(compareImages(grey, greyAsColour).meanSsim, 1.0, 1e-12);
  EXPECT_NEAR(compareImages(colour, withAlpha).meanSsim, 1.0, 1e-12);
}

// What a render run on another machine (or driver) might differ by: noise of one grey level.
TEST(SnapshotComparison, SlightNoisePasses) {
  SyntheticScene noisy = scene();
  noisy.noiseSigma = 1.0;
  const ImageComparison c = compareImages(drawSyntheticScene(scene()), drawSyntheticScene(noisy));
  EXPECT_GE(c.meanSsim, 0.97) << figures(c);
  EXPECT_GE(c.minTileSsim, 0.90) << figures(c);
  EXPECT_TRUE(c.passes(kDefaults)) << figures(c);
}

// Antialiasing that differs a little: edges softened by a sub-pixel blur.
TEST(SnapshotComparison, SoftenedEdgesPass) {
  const cv::Mat image = drawSyntheticScene(scene());
  cv::Mat soft;
  cv::GaussianBlur(image, soft, cv::Size(3, 3), 0.5);
  const ImageComparison c = compareImages(image, soft);
  EXPECT_TRUE(c.passes(kDefaults)) << figures(c);
}

// The whole picture half a pixel over (a camera that rounds differently): tolerated.
TEST(SnapshotComparison, WholeImageHalfPixelShiftPasses) {
  const cv::Mat image = drawSyntheticScene(scene());
  cv::Mat shifted;
  const cv::Mat halfPixel = (cv::Mat_<double>(2, 3) << 1, 0, 0.5, 0, 1, 0);
  cv::warpAffine(image, shifted, halfPixel, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  const ImageComparison c = compareImages(image, shifted);
  EXPECT_TRUE(c.passes(kDefaults)) << figures(c);
}

// One object out of place by a single pixel while the rest stays: the scene changed.
TEST(SnapshotComparison, OneDiscMovedOnePixelFails) {
  SyntheticScene moved = scene();
  moved.changedDisc = 0;
  moved.shift = {1, 0};
  const ImageComparison c = compareImages(drawSyntheticScene(scene()), drawSyntheticScene(moved));
  EXPECT_GE(c.meanSsim, 0.97) << figures(c);
  EXPECT_LT(c.minTileSsim, 0.90) << figures(c);
}

TEST(SnapshotComparison, RecolouredDiscFails) {
  SyntheticScene recoloured = scene();
  recoloured.noiseSigma = 1.0;
  recoloured.changedDisc = 1;
  recoloured.recolour = true;
  const ImageComparison c =
      compareImages(drawSyntheticScene(scene()), drawSyntheticScene(recoloured));
  EXPECT_FALSE(c.passes(kDefaults)) << figures(c);
  EXPECT_LT(c.minTileSsim, 0.90) << figures(c);
}

TEST(SnapshotComparison, DiscShiftedTenPixelsFails) {
  for (const cv::Point shift : {cv::Point(10, 0), cv::Point(0, 10)}) {
    SyntheticScene shifted = scene();
    shifted.noiseSigma = 1.0;
    shifted.changedDisc = 2;
    shifted.shift = shift;
    const ImageComparison c =
        compareImages(drawSyntheticScene(scene()), drawSyntheticScene(shifted));
    EXPECT_FALSE(c.passes(kDefaults)) << shift << ": " << figures(c);
  }
}

// A 40x40 change in a 1600x1200 image is 0.08% of it: the mean hardly moves, the worst tile
// does. Placed off the tile grid, it still covers at least one whole 16x16 tile.
TEST(SnapshotComparison, SmallLocalChangeInALargeImageIsCaughtByTheTileMinimum) {
  const cv::Mat image = drawSyntheticScene(scene({1600, 1200}));
  const cv::Rect patch(1013, 377, 40, 40);
  for (const cv::Scalar& colour : {cv::Scalar(40, 40, 220), cv::Scalar(120, 120, 120)}) {
    cv::Mat changed = image.clone();
    cv::rectangle(changed, patch, colour, cv::FILLED);
    const ImageComparison c = compareImages(image, changed);
    EXPECT_GT(c.meanSsim, 0.99) << "the mean alone would pass: " << figures(c);
    EXPECT_LT(c.minTileSsim, 0.90) << figures(c);
    EXPECT_FALSE(c.passes(kDefaults));
    EXPECT_FALSE((c.worstTile & patch).empty())
        << "worst tile " << c.worstTile << " is not on the change " << patch;
  }
}

// Every tile is full size, so a change in the last, partial column of tiles counts fully too.
TEST(SnapshotComparison, ChangeAtTheImageEdgeIsCaught) {
  const cv::Mat image = drawSyntheticScene(scene({1000, 750}));  // 1000 = 62 * 16 + 8
  cv::Mat changed = image.clone();
  const cv::Rect patch(992, 740, 8, 10);
  cv::rectangle(changed, patch, cv::Scalar(0, 0, 0), cv::FILLED);
  const ImageComparison c = compareImages(image, changed);
  EXPECT_LT(c.minTileSsim, 0.90) << figures(c);
  EXPECT_EQ(c.worstTile.size(), cv::Size(16, 16));
  EXPECT_EQ(c.worstTile.br(), cv::Point(1000, 750));
}

TEST(SnapshotComparison, SizeMismatchIsReportedWithBothSizes) {
  const ImageComparison c =
      compareImages(drawSyntheticScene(scene({800, 600})), drawSyntheticScene(scene({1600, 1200})));
  EXPECT_FALSE(c.comparable);
  EXPECT_FALSE(c.passes({0.01, 0.01}));
  EXPECT_NE(c.problem.find("size mismatch"), std::string::npos) << c.problem;
  EXPECT_NE(c.problem.find("baseline is 800x600"), std::string::npos) << c.problem;
  EXPECT_NE(c.problem.find("output is 1600x1200"), std::string::npos) << c.problem;
  EXPECT_TRUE(c.difference.empty());
}

TEST(DifferenceImage, IsTheAbsoluteDifferenceAmplified) {
  const cv::Mat image = flat({64, 64}, 100);
  cv::Mat changed = image.clone();
  changed(cv::Rect(10, 10, 5, 5)).setTo(cv::Scalar(105, 97, 150));
  const ImageComparison c = compareImages(image, changed);
  ASSERT_EQ(c.difference.type(), CV_8UC3);
  EXPECT_EQ(c.difference.at<cv::Vec3b>(12, 12), cv::Vec3b(50, 30, 255));  // x10, saturated
  EXPECT_EQ(c.difference.at<cv::Vec3b>(40, 40), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(cv::countNonZero(c.difference.reshape(1)), 5 * 5 * 3);
}

TEST(DifferenceImage, OutlineFramesTheTile) {
  cv::Mat image = flat({64, 64}, 0);
  outlineTile(image, cv::Rect(16, 16, 16, 16));
  EXPECT_EQ(image.at<cv::Vec3b>(15, 15), cv::Vec3b(255, 0, 255));
  EXPECT_EQ(image.at<cv::Vec3b>(32, 20), cv::Vec3b(255, 0, 255));
  EXPECT_EQ(image.at<cv::Vec3b>(20, 20), cv::Vec3b(0, 0, 0));  // the tile itself untouched
}

TEST(ImageFiles, PngRoundTripIsExact) {
  const auto folder = testFolder();
  const cv::Mat image = drawSyntheticScene(scene());
  writeImage(folder / "a.png", image);
  writeImage(folder / "b.png", image);
  const cv::Mat different = readImage(folder / "a.png") != image;
  EXPECT_EQ(cv::countNonZero(different.reshape(1)), 0);
  const ImageComparison c = compareImageFiles(folder / "a.png", folder / "b.png");
  EXPECT_NEAR(c.meanSsim, 1.0, 1e-12);
}

TEST(ImageFiles, MissingFileErrorNamesIt) {
  const auto folder = testFolder();
  writeImage(folder / "present.png", drawSyntheticScene(scene()));
  const auto missing = folder / "absent.png";
  for (bool missingIsBaseline : {true, false}) {
    try {
      missingIsBaseline ? compareImageFiles(missing, folder / "present.png")
                        : compareImageFiles(folder / "present.png", missing);
      ADD_FAILURE() << "no error for a missing file";
    } catch (const ImageFileError& e) {
      EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
    }
  }
}

TEST(ImageFiles, FileThatIsNotAnImageErrorNamesIt) {
  const auto file = testFolder() / "notes.png";
  std::ofstream(file) << "not a PNG\n";
  try {
    readImage(file);
    ADD_FAILURE() << "no error for a file that is not an image";
  } catch (const ImageFileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

TEST(ImageFiles, UnwritableFileErrorNamesIt) {
  const auto folder = testFolder();
  std::ofstream(folder / "plain") << "a file, not a folder\n";
  const auto file = folder / "plain" / "out.png";
  try {
    writeImage(file, flat({8, 8}, 0));
    ADD_FAILURE() << "no error for a file that cannot be written";
  } catch (const ImageFileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}
