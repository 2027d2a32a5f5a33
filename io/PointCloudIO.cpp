// Point clouds through PCL (PCD and vertex-only PLY). PCL's template-heavy headers are confined
// to this file.
#include <pcl/PCLPointCloud2.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/pcl_config.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "io/IsolatedRead.h"
#include "io/ModelIO.h"
#include "model/Error.h"

namespace actuate {

std::string pclVersion() { return PCL_VERSION_PRETTY; }

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// One scalar of a PCL field, whatever its stored type, as a double.
double scalarAt(const std::uint8_t* p, std::uint8_t datatype) {
  auto load = [p](auto value) {
    std::memcpy(&value, p, sizeof value);  // the data may be unaligned
    return static_cast<double>(value);
  };
  switch (datatype) {
    case pcl::PCLPointField::INT8: return load(std::int8_t{});
    case pcl::PCLPointField::UINT8: return load(std::uint8_t{});
    case pcl::PCLPointField::INT16: return load(std::int16_t{});
    case pcl::PCLPointField::UINT16: return load(std::uint16_t{});
    case pcl::PCLPointField::INT32: return load(std::int32_t{});
    case pcl::PCLPointField::UINT32: return load(std::uint32_t{});
    case pcl::PCLPointField::INT64: return load(std::int64_t{});
    case pcl::PCLPointField::UINT64: return load(std::uint64_t{});
    case pcl::PCLPointField::FLOAT32: return load(float{});
    case pcl::PCLPointField::FLOAT64: return load(double{});
    default: return std::nan("");
  }
}

std::size_t scalarSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32: return 4;
    case pcl::PCLPointField::INT64:
    case pcl::PCLPointField::UINT64:
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 0;
  }
}

// Three named fields of a point (x/y/z or normal_x/normal_y/normal_z), read straight from the
// blob. Reading the blob ourselves (rather than through pcl::fromPCLPointCloud2) accepts any
// numeric type, double included, and does not warn about fields we do not use.
class Vector3Field {
 public:
  static std::optional<Vector3Field> find(const pcl::PCLPointCloud2& blob,
                                          const std::string (&names)[3]) {
    Vector3Field f;
    for (int k = 0; k < 3; ++k) {
      const auto it = std::find_if(blob.fields.begin(), blob.fields.end(),
                                   [&](const pcl::PCLPointField& pf) { return pf.name == names[k]; });
      if (it == blob.fields.end()) return std::nullopt;
      const std::size_t size = scalarSize(it->datatype);
      if (size == 0 || it->offset + size > blob.point_step) return std::nullopt;
      f.offset_[k] = it->offset;
      f.type_[k] = it->datatype;
    }
    return f;
  }

  Eigen::Vector3d at(const std::uint8_t* point) const {
    return {scalarAt(point + offset_[0], type_[0]), scalarAt(point + offset_[1], type_[1]),
            scalarAt(point + offset_[2], type_[2])};
  }

 private:
  std::size_t offset_[3] = {0, 0, 0};
  std::uint8_t type_[3] = {0, 0, 0};
};

PointCloud fromBlob(const pcl::PCLPointCloud2& blob, const fs::path& file) {
  const std::string xyzNames[3] = {"x", "y", "z"};
  const std::string normalNames[3] = {"normal_x", "normal_y", "normal_z"};
  const auto xyz = Vector3Field::find(blob, xyzNames);
  if (!xyz) throw FileError(file.string(), 0, "", "the points have no numeric x, y and z fields");
  const auto normal = Vector3Field::find(blob, normalNames);

  const std::size_t width = blob.width, height = blob.height;
  if (width * height == 0) throw FileError(file.string(), 0, "", "the file holds no points");
  if (blob.row_step < width * blob.point_step || blob.data.size() < height * blob.row_step)
    throw FileError(file.string(), 0, "", "the point data is shorter than the header says");

  PointCloud cloud;
  cloud.points.reserve(width * height);
  if (normal) cloud.normals.reserve(width * height);
  for (std::size_t row = 0; row < height; ++row)
    for (std::size_t col = 0; col < width; ++col) {
      const std::uint8_t* point = blob.data.data() + row * blob.row_step + col * blob.point_step;
      const Eigen::Vector3d p = xyz->at(point);
      // Organised scans mark missing returns with NaN, and normal estimation marks points where
      // it found no plane the same way; such a point is left out (a cloud's normals are all or
      // nothing) rather than failing the file.
      if (!p.allFinite()) continue;
      if (normal) {
        const Eigen::Vector3d n = normal->at(point);
        const double length = n.norm();
        if (!std::isfinite(length) || length < 1e-12) continue;
        cloud.normals.push_back(n / length);
      }
      cloud.points.push_back(p);
    }
  if (cloud.points.empty())
    throw FileError(file.string(), 0, "", "none of the points has finite coordinates");
  return cloud;
}

pcl::PCLPointCloud2 toBlob(const PointCloud& cloud) {
  pcl::PCLPointCloud2 blob;
  const bool normals = cloud.hasNormals();
  const char* names[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  const int fieldCount = normals ? 6 : 3;
  for (int k = 0; k < fieldCount; ++k) {
    pcl::PCLPointField field;
    field.name = names[k];
    field.offset = static_cast<pcl::uindex_t>(4 * k);
    field.datatype = pcl::PCLPointField::FLOAT32;
    field.count = 1;
    blob.fields.push_back(field);
  }
  blob.height = 1;
  blob.width = static_cast<pcl::uindex_t>(cloud.size());
  blob.point_step = static_cast<pcl::uindex_t>(4 * fieldCount);
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = true;
  blob.data.resize(blob.row_step);
  std::uint8_t* out = blob.data.data();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    float values[6];
    for (int k = 0; k < 3; ++k) values[k] = static_cast<float>(cloud.points[i][k]);
    if (normals)
      for (int k = 0; k < 3; ++k) values[3 + k] = static_cast<float>(cloud.normals[i][k]);
    std::memcpy(out, values, blob.point_step);
    out += blob.point_step;
  }
  return blob;
}

}  // namespace

PointCloud readPointCloud(const fs::path& file, const std::function<bool(double)>& progress) {
  const std::string ext = lowerExtension(file);
  const bool ply = ext == ".ply";
  if (!ply && ext != ".pcd")
    throw FileError(file.string(), 0, "",
                    "cannot read a point cloud from '" + ext + "': use .pcd or .ply");
  checkModelFile(file);

  // PCL runs in a child process (io/IsolatedRead.h): PCL 1.13's PCD reader crashes on some
  // malformed headers that pass checkModelFile, and a crash must refuse the file, not end the
  // program.
  const std::string name = file.string();
  detail::IsolationOptions isolation;
  isolation.progress = progress;
  const std::string bytes = detail::runIsolated(name, "PCL", [&](const detail::ChildProgress&) {
    pcl::PCLPointCloud2 blob;
    int status = -1;
    try {
      // The readers report through a status and the PCL console, some failures by throwing.
      if (ply) {
        pcl::PLYReader reader;
        status = reader.read(name, blob);
      } else {
        pcl::PCDReader reader;
        status = reader.read(name, blob);
      }
    } catch (const pcl::PCLException& e) {
      throw FileError(name, 0, "", std::string("PCL cannot read it: ") + e.what());
    } catch (const std::bad_alloc&) {
      throw FileError(name, 0, "", "PCL ran out of memory reading it");
    }
    if (status < 0)
      throw FileError(name, 0, "",
                      std::string("PCL cannot read it as a ") + (ply ? "PLY" : "PCD") + " file");
    const PointCloud cloud = fromBlob(blob, file);
    std::string out;
    detail::appendVector(out, cloud.points);
    detail::appendVector(out, cloud.normals);
    return out;
  }, isolation);
  detail::ByteReader in(bytes, name);
  PointCloud cloud;
  cloud.points = in.vector<Eigen::Vector3d>();
  cloud.normals = in.vector<Eigen::Vector3d>();
  return cloud;
}

void writePointCloud(const PointCloud& cloud, const fs::path& file) {
  const std::string ext = lowerExtension(file);
  const bool ply = ext == ".ply";
  if (!ply && ext != ".pcd")
    throw FileError(file.string(), 0, "",
                    "cannot write a point cloud as '" + ext + "': use .pcd or .ply");
  if (cloud.empty()) throw FileError(file.string(), 0, "", "the cloud has no points");
  if (!cloud.normals.empty() && cloud.normals.size() != cloud.points.size())
    throw FileError(file.string(), 0, "",
                    "the cloud has " + std::to_string(cloud.normals.size()) + " normals for " +
                        std::to_string(cloud.points.size()) + " points");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.points[i].allFinite() || (cloud.hasNormals() && !cloud.normals[i].allFinite()))
      throw FileError(file.string(), 0, "",
                      "point " + std::to_string(i) + " has a non-finite coordinate or normal");

  const pcl::PCLPointCloud2 blob = toBlob(cloud);
  int status = -1;
  try {
    if (ply) {
      // No camera element: it is PCL's own extension, which other PLY readers do not expect.
      pcl::PLYWriter writer;
      status = writer.writeBinary(file.string(), blob, Eigen::Vector4f::Zero(),
                                  Eigen::Quaternionf::Identity(), false);
    } else {
      pcl::PCDWriter writer;
      status = writer.writeBinary(file.string(), blob);
    }
  } catch (const pcl::PCLException& e) {
    throw FileError(file.string(), 0, "", std::string("PCL cannot write it: ") + e.what());
  }
  if (status < 0) throw FileError(file.string(), 0, "", "PCL cannot write the file");
}

}  // namespace actuate
