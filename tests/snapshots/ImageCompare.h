#pragma once
// Image comparison for the snapshot tests: SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) between a
// committed baseline and a fresh render, as a mean over the whole image and as the minimum over
// 16x16 tiles, plus an amplified difference image for review.
//
// Why two figures: the mean SSIM of a 1600x1200 image hardly moves when a 40x40 patch changes
// (0.08% of the pixels), so a small but real change (one point drawn in the wrong colour, a label
// gone) would pass on the mean alone. The worst tile sees it at full strength.
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace actuate::snapshot {

// A file that cannot be read as an image, or written; the message names the file.
class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SsimThresholds {
  // Mean SSIM over pixels and channels at or above which two renders are the same picture.
  double mean = 0.97;
  // Lowest acceptable SSIM of any 16x16 tile (see docs/testing.md for why 0.90).
  double tile = 0.90;
};

struct ImageComparison {
  // False when the two images differ in size (then `problem` gives both sizes) or one is not an
  // 8-bit image; the figures below are then left at 0.
  bool comparable = false;
  std::string problem;
  double meanSsim = 0.0;
  double minTileSsim = 0.0;
  // The tile with the lowest SSIM (pixel coordinates in the images).
  cv::Rect worstTile;
  // |output - baseline| per channel, times `differenceGain` (saturating at 255), CV_8UC3 (black
  // where the images agree); empty when the images are not comparable.
  cv::Mat difference;

  // Comparable, mean >= thresholds.mean and worst tile >= thresholds.tile.
  bool passes(const SsimThresholds& thresholds) const;
};

struct CompareOptions {
  // Side of the square tiles for the minimum (the last row and column of tiles are aligned to the
  // image's edge, so every tile is full size; an image smaller than a tile is one tile).
  int tileSize = 16;
  // How much the absolute difference is amplified in the difference image: a difference of one
  // grey level becomes 10, 26 levels or more saturate.
  double differenceGain = 10.0;
};

// Compares two 8-bit images of 1, 3 or 4 channels (4: the alpha channel is ignored; 1 against 3
// is compared as grey expanded to colour). `baseline` and `output` name only the roles: SSIM is
// symmetric, the difference image too.
ImageComparison compareImages(const cv::Mat& baseline, const cv::Mat& output,
                              const CompareOptions& options = {});

// Reads both files (PNG or anything imread reads, as 8-bit colour) and compares them.
// Throws ImageFileError naming the file that is missing or not an image.
ImageComparison compareImageFiles(const std::filesystem::path& baseline,
                                  const std::filesystem::path& output,
                                  const CompareOptions& options = {});

// The SSIM map of two same-sized 8-bit images of equal channel count: one CV_64F value per pixel,
// the mean over channels of the per-channel SSIM (Gaussian window 11x11, sigma 1.5,
// C1 = (0.01*255)^2, C2 = (0.03*255)^2; borders reflected).
cv::Mat ssimMap(const cv::Mat& a, const cv::Mat& b);

// Draws a one-pixel magenta frame just outside `tile` (clipped to the image), to point a reviewer
// at the worst tile in a difference image.
void outlineTile(cv::Mat& image, const cv::Rect& tile);

// Reads an image as 8-bit, 3-channel; throws ImageFileError naming the file.
cv::Mat readImage(const std::filesystem::path& file);
// Writes an image (PNG by the extension); throws ImageFileError naming the file.
void writeImage(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace actuate::snapshot
