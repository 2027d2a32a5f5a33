#pragma once
// A picture that looks like one of our renders, for testing the snapshot comparison before (and
// independently of) the renderer: a vertical grey-blue gradient (VTK's default background style)
// with antialiased coloured discs, optionally with sensor-like noise or one disc changed.
#include <cstdint>
#include <opencv2/core.hpp>

namespace actuate::snapshot {

struct SyntheticScene {
  cv::Size size{640, 480};
  // Gaussian noise added to every channel of every pixel, in grey levels (0: none).
  double noiseSigma = 0.0;
  std::uint64_t noiseSeed = 1;
  // Disc `changedDisc` (0..3; -1: none) drawn in another colour, and/or moved by `shift` pixels.
  int changedDisc = -1;
  bool recolour = false;
  cv::Point shift{0, 0};
};

// The scene as an 8-bit BGR image. The discs are placed and sized relative to the image, so
// every size shows the same picture.
cv::Mat drawSyntheticScene(const SyntheticScene& scene);

}  // namespace actuate::snapshot
