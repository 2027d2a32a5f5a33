#include "SyntheticScene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace actuate::snapshot {

namespace {

struct Disc {
  double cx, cy, radius;  // fractions of the width, the height, and the shorter side
  cv::Scalar colour;      // BGR
};

const std::array<Disc, 4> kDiscs = {{
    {0.25, 0.30, 0.12, cv::Scalar(40, 40, 220)},   // red
    {0.62, 0.35, 0.09, cv::Scalar(60, 200, 60)},   // green
    {0.40, 0.72, 0.10, cv::Scalar(220, 120, 30)},  // blue
    {0.80, 0.70, 0.07, cv::Scalar(40, 200, 230)},  // yellow
}};
const cv::Scalar kChangedColour(200, 60, 200);  // magenta

}  // namespace

cv::Mat drawSyntheticScene(const SyntheticScene& scene) {
  const int w = scene.size.width, h = scene.size.height;
  cv::Mat image(h, w, CV_8UC3);
  // Gradient: dark blue-grey at the bottom to light grey at the top, as a VTK background.
  for (int y = 0; y < h; ++y) {
    const double t = h > 1 ? static_cast<double>(y) / (h - 1) : 0.0;
    const cv::Vec3b row(static_cast<uchar>(std::lround(230 - 150 * t)),
                        static_cast<uchar>(std::lround(220 - 160 * t)),
                        static_cast<uchar>(std::lround(215 - 170 * t)));
    image.row(y).setTo(row);
  }
  // Discs with antialiased edges at 1/16-pixel precision (as a renderer's multisampling).
  constexpr int kShiftBits = 4;
  constexpr double kScale = 1 << kShiftBits;
  const double shorter = std::min(w, h);
  for (std::size_t i = 0; i < kDiscs.size(); ++i) {
    const Disc& d = kDiscs[i];
    const bool changed = static_cast<int>(i) == scene.changedDisc;
    const double cx = d.cx * w + (changed ? scene.shift.x : 0);
    const double cy = d.cy * h + (changed ? scene.shift.y : 0);
    const cv::Point centre(static_cast<int>(std::lround(cx * kScale)),
                           static_cast<int>(std::lround(cy * kScale)));
    const int radius = static_cast<int>(std::lround(d.radius * shorter * kScale));
    cv::circle(image, centre, radius, changed && scene.recolour ? kChangedColour : d.colour,
               cv::FILLED, cv::LINE_AA, kShiftBits);
  }
  if (scene.noiseSigma > 0) {
    cv::Mat noise(image.size(), CV_16SC3);
    cv::RNG rng(scene.noiseSeed);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(scene.noiseSigma));
    cv::Mat widened;
    image.convertTo(widened, CV_16SC3);
    widened += noise;
    widened.convertTo(image, CV_8UC3);
  }
  return image;
}

}  // namespace actuate::snapshot
