// PCL's I/O headers are slow to compile; this is one of the two files that include them.
#include "io/FieldCloud.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cstring>

#include "io/SessionIoDetail.h"
#include "model/Error.h"

namespace actuate {

namespace {

std::uint8_t pclType(CloudField::Type t) {
  switch (t) {
    case CloudField::Type::Float32: return pcl::PCLPointField::FLOAT32;
    case CloudField::Type::Float64: return pcl::PCLPointField::FLOAT64;
    case CloudField::Type::Int32: return pcl::PCLPointField::INT32;
    case CloudField::Type::UInt8: return pcl::PCLPointField::UINT8;
  }
  return pcl::PCLPointField::FLOAT32;
}

const char* plyType(CloudField::Type t) {
  switch (t) {
    case CloudField::Type::Float32: return "float";
    case CloudField::Type::Float64: return "double";
    case CloudField::Type::Int32: return "int";
    case CloudField::Type::UInt8: return "uchar";
  }
  return "float";
}

std::size_t typeSize(CloudField::Type t) {
  switch (t) {
    case CloudField::Type::Float32: return 4;
    case CloudField::Type::Float64: return 8;
    case CloudField::Type::Int32: return 4;
    case CloudField::Type::UInt8: return 1;
  }
  return 4;
}

void store(std::uint8_t* at, CloudField::Type t, double v) {
  switch (t) {
    case CloudField::Type::Float32: { const float f = static_cast<float>(v); std::memcpy(at, &f, 4); break; }
    case CloudField::Type::Float64: std::memcpy(at, &v, 8); break;
    case CloudField::Type::Int32: { const std::int32_t i = static_cast<std::int32_t>(v); std::memcpy(at, &i, 4); break; }
    case CloudField::Type::UInt8: { const std::uint8_t u = static_cast<std::uint8_t>(v); *at = u; break; }
  }
}

}  // namespace

void writeFieldCloud(const std::vector<Eigen::Vector3d>& points,
                     const std::vector<CloudField>& fields, const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  const bool ply = ext == ".ply" || ext == ".PLY";
  if (!ply && ext != ".pcd" && ext != ".PCD")
    throw FileError(file.string(), 0, "", "cannot write a cloud as '" + ext + "': use .ply or .pcd");
  for (const auto& f : fields)
    if (f.values.size() != points.size())
      throw FileError(file.string(), 0, f.name, "has " + std::to_string(f.values.size()) +
                                                    " values for " + std::to_string(points.size()) + " points");
  pcl::PCLPointCloud2 blob;
  std::size_t offset = 0;
  auto addField = [&](const std::string& name, CloudField::Type type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = static_cast<pcl::uindex_t>(offset);
    f.datatype = pclType(type);
    f.count = 1;
    blob.fields.push_back(f);
    offset += typeSize(type);
  };
  for (const char* axis : {"x", "y", "z"}) addField(axis, CloudField::Type::Float64);
  for (const auto& f : fields) addField(f.name, f.type);
  blob.height = 1;
  blob.width = static_cast<pcl::uindex_t>(points.size());
  blob.point_step = static_cast<pcl::uindex_t>(offset);
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = false;  // fields may hold NaN (F without evidence)
  blob.data.assign(static_cast<std::size_t>(blob.row_step), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* row = blob.data.data() + i * blob.point_step;
    for (int k = 0; k < 3; ++k) store(row + 8 * k, CloudField::Type::Float64, points[i][k]);
    std::size_t at = 24;
    for (const auto& f : fields) {
      store(row + at, f.type, f.values[i]);
      at += typeSize(f.type);
    }
  }
  if (points.empty()) {
    // PCL refuses to write a cloud without points, but "no touch detected" is a valid result
    // that other tools should read as an empty cloud: write the bare header.
    std::string header;
    if (ply) {
      header = "ply\nformat binary_little_endian 1.0\nelement vertex 0\n";
      for (const char* axis : {"x", "y", "z"}) header += std::string("property double ") + axis + "\n";
      for (const auto& f : fields) header += std::string("property ") + plyType(f.type) + " " + f.name + "\n";
      header += "end_header\n";
    } else {
      std::string names, sizes, types, counts;
      for (const auto& f : blob.fields) {
        names += " " + f.name;
        sizes += " " + std::to_string(pcl::getFieldSize(f.datatype));
        types += std::string(" ") + pcl::getFieldType(f.datatype);
        counts += " 1";
      }
      header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names +
               "\nSIZE" + sizes + "\nTYPE" + types + "\nCOUNT" + counts +
               "\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA binary\n";
    }
    detail::writeFileAtomically(file, [&](const std::filesystem::path& tmp) {
      detail::OutputFile out(tmp);
      out.write(header);
      out.close();
    });
    return;
  }
  detail::writeFileAtomically(file, [&](const std::filesystem::path& tmp) {
    int status = -1;
    try {
      if (ply) {
        pcl::PLYWriter writer;
        // No camera element: PCL's own extension, which other PLY readers stumble on.
        status = writer.writeBinary(tmp.string(), blob, Eigen::Vector4f::Zero(),
                                    Eigen::Quaternionf::Identity(), false);
      } else {
        pcl::PCDWriter writer;
        status = writer.writeBinary(tmp.string(), blob);
      }
    } catch (const pcl::PCLException& e) {
      throw FileError(file.string(), 0, "", std::string("PCL cannot write it: ") + e.what());
    }
    if (status < 0) throw FileError(file.string(), 0, "", "PCL cannot write the file");
  });
}

}  // namespace actuate
