#pragma once
// Colour maps by name, for F in [0, 1]. "viridis" (perceptually uniform, the default), "paper"
// (light blue to red/purple, as the paper's figures), "inferno", "coolwarm", "grey".
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace actuate {

using Rgb = std::array<std::uint8_t, 3>;

class ColorMap {
 public:
  // Throws Error naming the known maps for an unknown name.
  static ColorMap byName(const std::string& name);
  static std::vector<std::string> names();
  // Colour at t (clamped to [0, 1]); NaN gives the no-evidence grey.
  Rgb at(double t) const;
  const std::string& name() const { return name_; }
  static constexpr Rgb kNoEvidence = {150, 150, 150};

 private:
  std::string name_;
  std::vector<std::array<double, 3>> stops_;  // evenly spaced, 0..1 per channel
};

}  // namespace actuate
