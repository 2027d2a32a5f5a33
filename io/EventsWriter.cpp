#include "io/EventsWriter.h"

#include <charconv>
#include <cmath>

#include "io/FieldCloud.h"
#include "io/SessionIoDetail.h"
#include "model/Error.h"

namespace actuate {

namespace {
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

void writeEventsCsv(const Session& session, const DetectionResult& result,
                    const std::filesystem::path& file) {
  std::string out = "trial,actuated,actuation_time";
  for (const auto& a : session.arrays) out += ",touch_" + a.name;
  // After the columns of the earlier layout, so that readers of it find them where they were.
  out += ",actuated_source";
  for (const auto& a : session.arrays) out += ",touch_" + a.name + "_source";
  out += ",excluded\n";
  for (const auto& t : result.trials) {
    out += std::to_string(t.trial) + (t.actuated ? ",1," : ",0,");
    if (t.actuated) out += number(t.actuationTime);
    for (const auto& touch : t.touches) {
      out += ",";
      if (touch.touched) out += number(touch.time);
    }
    out += t.actuatedManual ? ",manual" : ",detected";
    for (std::size_t a = 0; a < t.touches.size(); ++a)
      out += a < t.touchManual.size() && t.touchManual[a] ? ",manual" : ",detected";
    out += t.excluded ? ",1\n" : ",0\n";
  }
  detail::writeFileAtomically(file, [&](const std::filesystem::path& tmp) {
    detail::OutputFile f(tmp);
    f.write(out);
    f.close();
  });
}

}  // namespace actuate

namespace actuate {

void writeEventCloudPly(const std::vector<CloudPoint>& points, const Session& /*session*/,
                        const std::filesystem::path& file) {
  std::vector<Eigen::Vector3d> xyz;
  CloudField trial{"trial", CloudField::Type::Int32, {}};
  CloudField array{"array", CloudField::Type::Int32, {}};
  CloudField time{"time", CloudField::Type::Float64, {}};
  for (const auto& p : points) {
    xyz.push_back(p.position);
    trial.values.push_back(p.trial);
    array.values.push_back(p.array);
    time.values.push_back(p.time);
  }
  writeFieldCloud(xyz, {trial, array, time}, file);
}

}  // namespace actuate
