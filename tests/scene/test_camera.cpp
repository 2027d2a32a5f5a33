// Named views frame what they are given from the side they name; camera files round-trip
// exactly and refuse what cannot render, naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "io/CameraFile.h"
#include "model/Camera.h"
#include "model/Error.h"

namespace actuate {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(ACTUATE_TEST_WORK_DIR) / ("camera-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// The angle (degrees) between the view axis and the ray to p.
double offAxisDeg(const CameraSpec& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d axis = (c.focalPoint - c.position).normalized();
  const Eigen::Vector3d ray = (p - c.position).normalized();
  return std::acos(std::clamp(axis.dot(ray), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

TEST(Camera, NamedViewsLookFromTheSideTheyName) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.1, -0.03, 0.0), Eigen::Vector3d(0.15, 0.03, 0.2));
  struct Expect {
    const char* name;
    Eigen::Vector3d towardsCamera;
  };
  for (const Expect& e : {Expect{"front", {0, -1, 0}}, Expect{"back", {0, 1, 0}},
                          Expect{"left", {-1, 0, 0}}, Expect{"right", {1, 0, 0}},
                          Expect{"top", {0, 0, 1}}, Expect{"bottom", {0, 0, -1}}}) {
    const CameraSpec c = namedView(e.name, box);
    EXPECT_TRUE(c.focalPoint.isApprox(box.center(), 1e-12)) << e.name;
    const Eigen::Vector3d dir = (c.position - c.focalPoint).normalized();
    EXPECT_NEAR(dir.dot(e.towardsCamera), 1.0, 1e-12) << e.name;
    EXPECT_NO_THROW(c.validate()) << e.name;
  }
  // Front: +x runs to the right of the image (right = forward x up).
  const CameraSpec front = namedView("front", box);
  const Eigen::Vector3d right = (front.focalPoint - front.position).normalized().cross(front.viewUp);
  EXPECT_NEAR(right.x(), 1.0, 1e-12);
  // Iso sees the front, the right side and the top.
  const CameraSpec iso = namedView("iso", box);
  const Eigen::Vector3d d = iso.position - iso.focalPoint;
  EXPECT_GT(d.x(), 0);
  EXPECT_LT(d.y(), 0);
  EXPECT_GT(d.z(), 0);
}

TEST(Camera, EveryCornerOfTheBoxIsInsideTheViewport) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.1, -0.03, 0.0), Eigen::Vector3d(0.15, 0.03, 0.2));
  for (double aspect : {0.5, 1.0, 4.0 / 3.0, 2.0})
    for (const auto& name : viewNames()) {
      const CameraSpec c = namedView(name, box, aspect, 30.0, 1.0);
      const double halfV = 15.0;
      const double halfH = std::atan(std::tan(halfV * M_PI / 180) * aspect) * 180 / M_PI;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner));
        // Inside the cone of the narrower half-angle: inside the viewport.
        EXPECT_LE(offAxisDeg(c, p), std::min(halfV, halfH) + 1e-9) << name << " aspect " << aspect;
      }
      // And not much further than needed: the bounding sphere touches the cone.
      const double radius = 0.5 * box.diagonal().norm();
      const double dist = (c.position - c.focalPoint).norm();
      EXPECT_NEAR(std::asin(radius / dist) * 180 / M_PI, std::min(halfV, halfH), 1e-9) << name;
    }
}

TEST(Camera, UnknownViewAndEmptyBoxAreRefused) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  try {
    namedView("sideways", box);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sideways"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("iso"), std::string::npos);  // lists the known ones
  }
  EXPECT_THROW(namedView("iso", Eigen::AlignedBox3d()), Error);
  CameraSpec c;
  c.viewUp = {0, 1, 0};  // along the view direction (position -y, focal origin)
  EXPECT_THROW(c.validate(), Error);
  c = CameraSpec{};
  c.position = c.focalPoint;
  EXPECT_THROW(c.validate(), Error);
  c = CameraSpec{};
  c.viewAngle = 180;
  EXPECT_THROW(c.validate(), Error);
}

TEST(CameraFile, RoundTripsExactly) {
  CameraSpec c;
  c.position = {0.123456789012345, -0.9876543210987, 0.3333333333333333};
  c.focalPoint = {1e-17, 0.1, -0.2};
  c.viewUp = {0.1, 0.2, 0.97};
  c.viewAngle = 27.125;
  const fs::path file = scratch() / "camera.json";
  writeCameraFile(c, file);
  EXPECT_EQ(readCameraFile(file), c);
}

void expectRefused(const std::string& text, const std::string& field, const std::string& problem) {
  const fs::path file = scratch() / "bad.json";
  std::ofstream(file) << text;
  try {
    readCameraFile(file);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(e.problem().find(problem), std::string::npos) << e.what();
  }
}

TEST(CameraFile, RefusalsNameTheKey) {
  const std::string rest = R"("focal_point": [0, 0, 0], "view_up": [0, 0, 1], "view_angle": 30)";
  expectRefused("{" + rest + "}", "position", "missing");
  expectRefused(R"({"position": [0, -1], )" + rest + "}", "position", "three numbers");
  expectRefused(R"({"position": [0, "a", 1], )" + rest + "}", "position[1]", "number");
  expectRefused(R"({"position": [0, -1, 0], "focal_point": [0, 0, 0], "view_up": [0, 0, 1]})",
                "view_angle", "missing");
  expectRefused(R"({"position": [0, -1, 0], "zoom": 2, )" + rest + "}", "zoom", "unknown");
  expectRefused(R"({"format": "something", "position": [0, -1, 0], )" + rest + "}", "format",
                "actuate-camera");
  // A camera that cannot render: view-up along the view direction.
  expectRefused(R"({"position": [0, 0, -1], )" + rest + "}", "", "parallel");
}

}  // namespace
}  // namespace actuate
