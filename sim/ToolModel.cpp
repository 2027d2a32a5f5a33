#include "sim/ToolModel.h"

#include <Eigen/Geometry>
#include <cmath>

#include "model/Error.h"

namespace actuate {

namespace {

// Closed box: 8 shared corners, 12 triangles wound counter-clockwise seen from outside.
// `rotation` turns the box's own axes (half-extents along x, y, z) into the model frame.
Mesh makeBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& halfExtents,
             const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  Mesh mesh;
  // Corner i has sign +1 along axis k where bit k of i is set.
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d sign((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    mesh.vertices.push_back(centre + rotation * sign.cwiseProduct(halfExtents));
  }
  auto corner = [](int axis, int s, int u, int su, int v, int sv) {
    int index = 0;
    if (s > 0) index |= 1 << axis;
    if (su > 0) index |= 1 << u;
    if (sv > 0) index |= 1 << v;
    return index;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int s = -1; s <= 1; s += 2) {
      // Tangent axes with u x v = s * e_axis, so that (u, v) runs counter-clockwise from outside.
      int u = (axis + 1) % 3, v = (axis + 2) % 3;
      if (s < 0) std::swap(u, v);
      const int c00 = corner(axis, s, u, -1, v, -1), c10 = corner(axis, s, u, 1, v, -1);
      const int c11 = corner(axis, s, u, 1, v, 1), c01 = corner(axis, s, u, -1, v, 1);
      mesh.triangles.emplace_back(c00, c10, c11);
      mesh.triangles.emplace_back(c00, c11, c01);
    }
  }
  return mesh;
}

// Closed cylinder from `base` along unit `axis` with both caps (a centre vertex each).
Mesh makeCylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                  double length, int segments = 32) {
  const Eigen::Vector3d a = axis.normalized();
  // e1 x e2 = a makes the angle run counter-clockwise seen from the top cap.
  const Eigen::Vector3d e1 = a.unitOrthogonal();
  const Eigen::Vector3d e2 = a.cross(e1);
  Mesh mesh;
  for (int k = 0; k < segments; ++k) {
    const double angle = 2.0 * M_PI * k / segments;
    const Eigen::Vector3d radial = radius * (std::cos(angle) * e1 + std::sin(angle) * e2);
    mesh.vertices.push_back(base + radial);               // bottom ring: 0 .. n-1
    mesh.vertices.push_back(base + radial + length * a);  // top ring interleaved: odd indices
  }
  const int bottomCentre = 2 * segments, topCentre = 2 * segments + 1;
  mesh.vertices.push_back(base);
  mesh.vertices.push_back(base + length * a);
  for (int k = 0; k < segments; ++k) {
    const int k1 = (k + 1) % segments;
    const int b0 = 2 * k, t0 = 2 * k + 1, b1 = 2 * k1, t1 = 2 * k1 + 1;
    mesh.triangles.emplace_back(b0, b1, t1);
    mesh.triangles.emplace_back(b0, t1, t0);
    mesh.triangles.emplace_back(bottomCentre, b1, b0);
    mesh.triangles.emplace_back(topCentre, t0, t1);
  }
  return mesh;
}

Eigen::Matrix3d rotationAboutY(double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

}  // namespace

ToolModel makeDrill() {
  // A cordless pistol drill standing on its battery; the chuck points to +x.
  ToolModel tool;
  tool.name = "drill";
  tool.behavior = "squeeze";
  Mesh& mesh = tool.mesh;

  // Battery pack on the table.
  mesh.append(makeBox({0.0, 0.0, 0.03}, {0.05, 0.04, 0.03}));

  // Handle: 0.045 (x) by 0.035 (y), 0.105 m visible, raked like a pistol grip (top leans forward).
  const double rake = 8.0 * M_PI / 180.0;
  const Eigen::Matrix3d handleRotation = rotationAboutY(rake);
  const Eigen::Vector3d handleBase(0.0, 0.0, 0.055);  // sunk 5 mm into the battery
  const Eigen::Vector3d handleAxis = handleRotation * Eigen::Vector3d::UnitZ();
  const double handleLength = 0.125;  // its top end is buried in the housing
  mesh.append(makeBox(handleBase + 0.5 * handleLength * handleAxis,
                      {0.0225, 0.0175, 0.5 * handleLength}, handleRotation));

  // Motor housing: a horizontal cylinder 0.20 m long, 0.065 m across, resting on the handle.
  const double bodyRadius = 0.0325;
  const double bodyAxisZ = 0.197;
  mesh.append(makeCylinder({-0.07, 0.0, bodyAxisZ}, Eigen::Vector3d::UnitX(), bodyRadius, 0.20));
  // Chuck at the front.
  mesh.append(makeCylinder({0.13, 0.0, bodyAxisZ}, Eigen::Vector3d::UnitX(), 0.018, 0.04, 24));

  // Trigger on the front of the handle just below the housing (its top 12 mm under it, room for
  // a fingertip), protruding forward 16 mm.
  const double triggerZ = 0.14;
  const double handleCentreX = handleBase.x() + (triggerZ - handleBase.z()) * std::tan(rake);
  const double handleFrontX = handleCentreX + 0.0225 / std::cos(rake);
  const double triggerBackX = handleFrontX - 0.006;  // sunk into the handle: the parts overlap
  const double triggerFrontX = handleFrontX + 0.016;
  const Eigen::Vector3d triggerCentre(0.5 * (triggerBackX + triggerFrontX), 0.0, triggerZ);
  mesh.append(makeBox(triggerCentre, {0.5 * (triggerFrontX - triggerBackX), 0.006, 0.0125}));

  tool.functionalPoint = {triggerFrontX, 0.0, triggerZ};  // centre of the trigger's front face
  tool.functionalRadius = 0.015;
  tool.exploreCentre = tool.functionalPoint;
  tool.exploreRadius = 0.05;
  return tool;
}

ToolModel makeFlashlight() {
  // A flashlight standing on its head (lens down), so that a hand can squeeze the barrel from any
  // side; the switch is a button on the barrel near the tail (+x side).
  ToolModel tool;
  tool.name = "flashlight";
  tool.behavior = "squeeze";
  Mesh& mesh = tool.mesh;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();

  mesh.append(makeCylinder({0, 0, 0}, up, 0.025, 0.045));      // head, 50 mm across
  mesh.append(makeCylinder({0, 0, 0.044}, up, 0.021, 0.012));  // neck
  mesh.append(makeCylinder({0, 0, 0.055}, up, 0.017, 0.14));   // barrel, 34 mm across
  mesh.append(makeCylinder({0, 0, 0.194}, up, 0.018, 0.010));  // tail cap

  // Button: radius 5 mm, its base 2 mm inside the (faceted) barrel, protruding 3.5 mm.
  const double switchZ = 0.165;
  const double barrelRadius = 0.017;
  const double buttonBase = barrelRadius - 0.002;
  const double buttonTop = barrelRadius + 0.0035;
  mesh.append(makeCylinder({buttonBase, 0, switchZ}, Eigen::Vector3d::UnitX(), 0.005,
                           buttonTop - buttonBase, 16));

  tool.functionalPoint = {buttonTop, 0.0, switchZ};  // centre of the button's top (a vertex)
  tool.functionalRadius = 0.01;
  tool.exploreCentre = tool.functionalPoint;
  tool.exploreRadius = 0.05;
  return tool;
}

ToolModel makeStapler() {
  // A desk stapler: base on the table, arm hinged at the back (-x), front end at +x.
  ToolModel tool;
  tool.name = "stapler";
  tool.behavior = "press";
  Mesh& mesh = tool.mesh;

  mesh.append(makeBox({0.0, 0.0, 0.0075}, {0.075, 0.02, 0.0075}));  // base 0.15 x 0.04 x 0.015
  // Hinge pin across the back.
  mesh.append(makeCylinder({-0.065, -0.015, 0.022}, Eigen::Vector3d::UnitY(), 0.008, 0.03, 20));

  // Arm 0.14 x 0.035 x 0.025, rising 3 degrees from the hinge towards the front.
  const double incline = 3.0 * M_PI / 180.0;
  const Eigen::Matrix3d armRotation = rotationAboutY(-incline);  // takes +x up towards +z
  const Eigen::Vector3d half(0.07, 0.0175, 0.0125);
  const Eigen::Vector3d backBottom(-0.072, 0.0, 0.017);  // rests on the hinge, above the base
  const Eigen::Vector3d armCentre =
      backBottom - armRotation * Eigen::Vector3d(-half.x(), 0, -half.z());
  mesh.append(makeBox(armCentre, half, armRotation));

  // On the arm's top face, 1 cm behind its front edge.
  tool.functionalPoint = armCentre + armRotation * Eigen::Vector3d(half.x() - 0.01, 0, half.z());
  tool.functionalRadius = 0.02;
  tool.exploreCentre = armCentre + armRotation * Eigen::Vector3d(0, 0, half.z());
  tool.exploreRadius = 0.08;  // reaches the arm's top corners (0.072 m away)
  return tool;
}

std::vector<std::string> builtinToolNames() { return {"drill", "flashlight", "stapler"}; }

ToolModel builtinToolModel(const std::string& name) {
  if (name == "drill") return makeDrill();
  if (name == "flashlight") return makeFlashlight();
  if (name == "stapler") return makeStapler();
  throw Error("unknown object '" + name + "' (built-in: drill, flashlight, stapler)");
}

}  // namespace actuate
