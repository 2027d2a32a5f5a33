#include "ColorMap.h"

#include <algorithm>
#include <cmath>

#include "Error.h"

namespace actuate {

namespace {
// Evenly spaced stops, interpolated linearly in sRGB. Viridis and inferno are sampled at nine
// points of the published maps (their values are in the public domain); enough for a smooth
// ramp with monotonic lightness.
const std::vector<std::pair<std::string, std::vector<std::array<double, 3>>>>& table() {
  static const std::vector<std::pair<std::string, std::vector<std::array<double, 3>>>> t = {
      {"viridis",
       {{0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
        {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
        {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}}},
      {"paper", {{0.68, 0.85, 0.95}, {0.55, 0.70, 0.90}, {0.85, 0.45, 0.45}, {0.85, 0.15, 0.20}, {0.50, 0.05, 0.45}}},
      {"inferno",
       {{0.001, 0.000, 0.014}, {0.120, 0.047, 0.282}, {0.258, 0.039, 0.406}, {0.390, 0.100, 0.433},
        {0.522, 0.154, 0.411}, {0.659, 0.205, 0.360}, {0.788, 0.275, 0.277}, {0.894, 0.384, 0.172},
        {0.962, 0.522, 0.062}, {0.988, 0.683, 0.072}, {0.988, 0.998, 0.645}}},
      {"coolwarm", {{0.230, 0.299, 0.754}, {0.552, 0.690, 0.996}, {0.866, 0.866, 0.866}, {0.956, 0.604, 0.486}, {0.706, 0.016, 0.150}}},
      {"grey", {{0.1, 0.1, 0.1}, {0.95, 0.95, 0.95}}},
  };
  return t;
}
}  // namespace

ColorMap ColorMap::byName(const std::string& name) {
  for (const auto& [n, stops] : table())
    if (n == name) {
      ColorMap m;
      m.name_ = n;
      m.stops_ = stops;
      return m;
    }
  std::string known;
  for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown colour map '" + name + "' (" + known + ")");
}

std::vector<std::string> ColorMap::names() {
  std::vector<std::string> n;
  for (const auto& e : table()) n.push_back(e.first);
  return n;
}

Rgb ColorMap::at(double t) const {
  if (std::isnan(t)) return kNoEvidence;
  t = std::clamp(t, 0.0, 1.0) * (stops_.size() - 1);
  const std::size_t i = std::min(stops_.size() - 2, static_cast<std::size_t>(t));
  const double a = t - i;
  Rgb out;
  for (int c = 0; c < 3; ++c)
    out[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(
        std::lround(255.0 * ((1 - a) * stops_[i][static_cast<std::size_t>(c)] + a * stops_[i + 1][static_cast<std::size_t>(c)])));
  return out;
}

}  // namespace actuate
