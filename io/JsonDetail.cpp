#include "io/JsonDetail.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace actuate::detail {

Json parseJson(const std::string& text, const std::string& source) {
  checkJsonDepth(text, source);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann reports a byte offset; a line number is what an editor can jump to.
    const std::size_t upto = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + static_cast<long>(std::count(
                              text.begin(), text.begin() + static_cast<long>(upto), '\n'));
    throw FileError(source, line, "", std::string("invalid JSON: ") + e.what());
  } catch (const Json::exception& e) {
    throw jsonValueError(e, text, source);
  }
}

void checkKeys(const Json& obj, std::initializer_list<const char*> known, const std::string& prefix,
               const std::string& source, const char* unknownProblem) {
  if (!obj.is_object())
    throw FileError(source, 0, prefix.empty() ? "(top)" : prefix.substr(0, prefix.size() - 1),
                    "expected an object");
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const bool ok =
        std::any_of(known.begin(), known.end(), [&](const char* k) { return it.key() == k; });
    if (!ok) throw FileError(source, 0, prefix + it.key(), unknownProblem);
  }
}

Eigen::Matrix4d rigidTransformFromJson(const Json& value, const std::string& field,
                                       const std::string& source) {
  if (!value.is_array() || value.size() != 4)
    throw FileError(source, 0, field, "expected four rows of four numbers");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const Json& row = value[static_cast<std::size_t>(r)];
    const std::string rowField = field + "[" + std::to_string(r) + "]";
    if (!row.is_array() || row.size() != 4)
      throw FileError(source, 0, rowField, "expected a row of four numbers");
    for (int c = 0; c < 4; ++c) {
      const Json& v = row[static_cast<std::size_t>(c)];
      const std::string at = rowField + "[" + std::to_string(c) + "]";
      if (!v.is_number()) throw FileError(source, 0, at, "expected a number");
      m(r, c) = v.get<double>();
      if (!std::isfinite(m(r, c))) throw FileError(source, 0, at, "is not finite");
    }
  }
  if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw FileError(source, 0, field + "[3]", "the last row must be 0 0 0 1 (a rigid transform)");
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double offOrthonormal =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (offOrthonormal > 1e-6)
    throw FileError(source, 0, field,
                    "the rotation (top-left 3x3) is not orthonormal: R^T R differs from I by " +
                        std::to_string(offOrthonormal) + " (at most 1e-6; no scale or shear)");
  if (r.determinant() < 0)
    throw FileError(source, 0, field,
                    "the rotation has determinant -1: a reflection, not a rotation");
  return m;
}

Eigen::Matrix4d orthonormalized(const Eigen::Matrix4d& transform) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(transform.topLeftCorner<3, 3>(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = svd.matrixU() * d * svd.matrixV().transpose();
  out.topRightCorner<3, 1>() = transform.topRightCorner<3, 1>();
  return out;
}

Json rigidTransformToJson(const Eigen::Matrix4d& transform) {
  // Left alone when it is already orthonormal to rounding, so that a matrix read from a file is
  // written back digit for digit.
  const Eigen::Matrix3d rotation = transform.topLeftCorner<3, 3>();
  const bool exact =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <
          1e-12 &&
      transform.row(3) == Eigen::RowVector4d(0, 0, 0, 1);
  const Eigen::Matrix4d m = exact ? transform : orthonormalized(transform);
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

int formatVersion(const Json& doc, const char* format, int newest, const std::string& source) {
  std::string found;
  take(doc, "format", "", source, found);
  if (found != format)
    throw FileError(source, 0, "format",
                    found.empty() ? std::string("missing: \"") + format + "\""
                                  : "is '" + found + "', not \"" + format + "\"");
  if (!doc.contains("version")) throw FileError(source, 0, "version", "missing");
  int version = 0;
  take(doc, "version", "", source, version);
  if (version > newest)
    throw FileError(source, 0, "version",
                    "is " + std::to_string(version) + ": newer than this actuate reads (" +
                        std::to_string(newest) + ")");
  if (version < 1)
    throw FileError(source, 0, "version",
                    newest == 1   ? std::string("must be 1")
                    : newest == 2 ? std::string("must be 1 or 2")
                                  : "must be 1 to " + std::to_string(newest));
  return version;
}

}  // namespace actuate::detail
