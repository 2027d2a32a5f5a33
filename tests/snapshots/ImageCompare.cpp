#include "ImageCompare.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <vector>

namespace actuate::snapshot {

namespace fs = std::filesystem;

namespace {

// Wang et al. 2004, section III.C: an 11x11 circular-symmetric Gaussian window, sigma 1.5, and
// the stabilising constants for a dynamic range L = 255 (K1 = 0.01, K2 = 0.03).
constexpr int kWindow = 11;
constexpr double kSigma = 1.5;
constexpr double kC1 = (0.01 * 255) * (0.01 * 255);
constexpr double kC2 = (0.03 * 255) * (0.03 * 255);

std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

void blur(const cv::Mat& in, cv::Mat& out) {
  cv::GaussianBlur(in, out, cv::Size(kWindow, kWindow), kSigma, kSigma, cv::BORDER_REFLECT_101);
}

// 8-bit, 3 channels, so that grey, colour and colour-with-alpha images compare alike.
cv::Mat asColour(const cv::Mat& m) {
  if (m.channels() == 3) return m;
  cv::Mat out;
  cv::cvtColor(m, out, m.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
  return out;
}

// Tile origins along one axis: 0, t, 2t, ... and, when the length is not a multiple of t, one
// more tile ending at the edge (overlapping the one before), so that every tile is full size.
std::vector<int> tileOrigins(int length, int tile) {
  std::vector<int> origins;
  if (length <= tile) return {0};
  for (int o = 0; o + tile <= length; o += tile) origins.push_back(o);
  if (origins.back() + tile < length) origins.push_back(length - tile);
  return origins;
}

}  // namespace

bool ImageComparison::passes(const SsimThresholds& thresholds) const {
  return comparable && meanSsim >= thresholds.mean && minTileSsim >= thresholds.tile;
}

cv::Mat ssimMap(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == b.type() && a.depth() == CV_8U);
  // One plane at a time, in buffers reused across planes (a 1600x1200 plane is 15 MB in
  // doubles; fresh temporaries for every step would cost more than the arithmetic).
  std::vector<cv::Mat> planesA, planesB;
  cv::split(a, planesA);
  cv::split(b, planesB);
  const cv::Size size = a.size();
  cv::Mat x(size, CV_64F), y(size, CV_64F), muX(size, CV_64F), muY(size, CV_64F);
  cv::Mat sXX(size, CV_64F), sYY(size, CV_64F), sXY(size, CV_64F), t(size, CV_64F);
  cv::Mat sum = cv::Mat::zeros(size, CV_64F);
  for (std::size_t c = 0; c < planesA.size(); ++c) {
    planesA[c].convertTo(x, CV_64F);
    planesB[c].convertTo(y, CV_64F);
    blur(x, muX);
    blur(y, muY);
    cv::multiply(x, x, t);
    blur(t, sXX);
    cv::multiply(y, y, t);
    blur(t, sYY);
    cv::multiply(x, y, t);
    blur(t, sXY);
    // x, y and t are free from here on: x = muX*muY, y = muX² + muY², t = the numerator.
    cv::multiply(muX, muY, x);
    cv::multiply(muX, muX, muX);
    cv::multiply(muY, muY, muY);
    cv::add(muX, muY, y);
    // sigma = E[..] - mu..; numerator (2 muXY + C1)(2 sigmaXY + C2),
    // denominator (muX² + muY² + C1)(sigmaX² + sigmaY² + C2).
    cv::subtract(sXY, x, sXY);
    cv::add(sXX, sYY, sXX);
    cv::subtract(sXX, y, sXX);  // sigmaX² + sigmaY²
    x.convertTo(x, CV_64F, 2.0, kC1);
    sXY.convertTo(sXY, CV_64F, 2.0, kC2);
    cv::multiply(x, sXY, t);
    y.convertTo(y, CV_64F, 1.0, kC1);
    sXX.convertTo(sXX, CV_64F, 1.0, kC2);
    cv::multiply(y, sXX, y);
    cv::divide(t, y, t);
    sum += t;
  }
  sum /= static_cast<double>(planesA.size());
  return sum;
}

ImageComparison compareImages(const cv::Mat& baseline, const cv::Mat& output,
                              const CompareOptions& options) {
  ImageComparison result;
  for (const auto* m : {&baseline, &output}) {
    if (m->empty() || m->depth() != CV_8U || m->channels() == 2 || m->channels() > 4) {
      result.problem = std::string("the ") + (m == &baseline ? "baseline" : "output") +
                       " is not an 8-bit grey, colour or colour-with-alpha image";
      return result;
    }
  }
  if (baseline.size() != output.size()) {
    result.problem = "size mismatch: the baseline is " + sizeText(baseline) + ", the output is " +
                     sizeText(output);
    return result;
  }
  const cv::Mat a = asColour(baseline), b = asColour(output);

  const cv::Mat map = ssimMap(a, b);
  result.comparable = true;
  result.meanSsim = cv::mean(map)[0];

  const int tile = std::max(1, options.tileSize);
  result.minTileSsim = 2.0;  // above any SSIM; every image has at least one tile
  for (int y0 : tileOrigins(map.rows, tile)) {
    for (int x0 : tileOrigins(map.cols, tile)) {
      const cv::Rect r(x0, y0, std::min(tile, map.cols), std::min(tile, map.rows));
      const double s = cv::mean(map(r))[0];
      if (s < result.minTileSsim) {
        result.minTileSsim = s;
        result.worstTile = r;
      }
    }
  }

  cv::Mat difference;
  cv::absdiff(a, b, difference);
  difference.convertTo(result.difference, CV_8U, options.differenceGain);
  return result;
}

ImageComparison compareImageFiles(const fs::path& baseline, const fs::path& output,
                                  const CompareOptions& options) {
  return compareImages(readImage(baseline), readImage(output), options);
}

void outlineTile(cv::Mat& image, const cv::Rect& tile) {
  const cv::Rect frame(tile.x - 1, tile.y - 1, tile.width + 2, tile.height + 2);
  cv::rectangle(image, frame, cv::Scalar(255, 0, 255), 1, cv::LINE_8);
}

cv::Mat readImage(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw ImageFileError(file.string() + ": no such file");
  if (!fs::is_regular_file(file, ec)) throw ImageFileError(file.string() + ": not a file");
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw ImageFileError(file.string() + ": cannot be read as an image (" + e.msg + ")");
  }
  if (image.empty()) throw ImageFileError(file.string() + ": cannot be read as an image");
  return image;
}

void writeImage(const fs::path& file, const cv::Mat& image) {
  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  bool written = false;
  std::string why;
  try {
    written = cv::imwrite(file.string(), image);
  } catch (const cv::Exception& e) {
    why = " (" + e.msg + ")";
  }
  if (!written) throw ImageFileError(file.string() + ": cannot be written" + why);
}

}  // namespace actuate::snapshot
