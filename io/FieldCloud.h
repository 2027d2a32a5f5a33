#pragma once
// Point clouds with named per-point fields (trial, array, time; F, n+, n-; colours), written as
// binary PLY or PCD through PCL so that CloudCompare, MeshLab, Open3D and PCL itself read them.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace actuate {

struct CloudField {
  enum class Type { Float32, Float64, Int32, UInt8 };
  std::string name;
  Type type = Type::Float32;
  std::vector<double> values;  // one per point; NaN allowed for float types
};

// Coordinates are written as float64 fields x, y, z (robot-frame coordinates keep their
// precision). Throws FileError naming the file on failure. The extension picks PLY or PCD.
void writeFieldCloud(const std::vector<Eigen::Vector3d>& points,
                     const std::vector<CloudField>& fields, const std::filesystem::path& file);

}  // namespace actuate
