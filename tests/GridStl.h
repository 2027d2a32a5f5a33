#pragma once
// A binary STL of a w x w grid of triangles (2 w^2 faces), 20 cm across: a large mesh for tests
// of progress and cancel, written in a fraction of a second.
#include <cstdint>
#include <filesystem>
#include <fstream>

namespace actuate::test {

inline void writeGridStl(const std::filesystem::path& file, int w) {
  std::ofstream out(file, std::ios::binary);
  char header[80] = {};
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(2 * w * w);
  out.write(reinterpret_cast<const char*>(&n), 4);
  auto tri = [&](float ax, float ay, float bx, float by, float cx, float cy) {
    const float v[12] = {0, 0, 1, ax, ay, 0, bx, by, 0, cx, cy, 0};
    out.write(reinterpret_cast<const char*>(v), sizeof v);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  };
  const float s = 0.2f / static_cast<float>(w);
  for (int i = 0; i < w; ++i)
    for (int j = 0; j < w; ++j) {
      const float x = i * s, y = j * s;
      tri(x, y, x + s, y, x + s, y + s);
      tri(x, y, x + s, y + s, x, y + s);
    }
}

}  // namespace actuate::test
