// Mesh and point-cloud files (io/ModelIO.h): round trips through every written format, bad
// files, units, and the third-party models in the shared data folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "io/ModelIO.h"
#include "model/Error.h"
#include "model/Random.h"

namespace actuate {
namespace {

namespace fs = std::filesystem;

// Every test writes files of its own name here, so that CTest may run them in parallel.
fs::path workDir() {
  const fs::path dir = fs::path(ACTUATE_TEST_WORK_DIR) / "models";
  fs::create_directories(dir);
  return dir;
}

std::string readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

std::string randomBytes(std::size_t n, std::uint64_t seed) {
  Random rng(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(rng.next() & 0xff);
  return s;
}

// An axis-aligned cube, faces counter-clockwise seen from outside.
Mesh cube(double side, const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(origin + side * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

// Positive for outward-facing (counter-clockwise) triangles.
double signedVolume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices[static_cast<std::size_t>(t[0])].dot(
             m.vertices[static_cast<std::size_t>(t[1])].cross(
                 m.vertices[static_cast<std::size_t>(t[2])])) / 6.0;
  return v;
}

// Expects `action` to throw a FileError that names `file`.
template <typename Action>
void expectFileError(const fs::path& file, Action action) {
  try {
    action();
    ADD_FAILURE() << "no FileError for " << file;
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError for " << file << ": " << e.what();
  }
}

// --- meshes -------------------------------------------------------------------------------------

class MeshRoundTrip : public testing::TestWithParam<std::string> {};

TEST_P(MeshRoundTrip, PreservesTheCube) {
  // Offsets that float cannot hold exactly, so the comparison is to float precision, not exact.
  const Eigen::Vector3d origin(0.1, -0.2, 0.3);
  const Mesh original = cube(1.0, origin);
  const fs::path file = workDir() / ("cube" + GetParam());
  writeMesh(original, file);
  const Mesh read = readMesh(file);

  EXPECT_EQ(read.triangles.size(), 12u);
  EXPECT_EQ(read.vertices.size(), 8u);  // shared again after JoinIdenticalVertices
  EXPECT_NEAR(read.surfaceArea(), 6.0, 1e-6);
  EXPECT_NEAR(signedVolume(read), 1.0, 1e-6);  // winding kept
  const Eigen::AlignedBox3d box = read.bounds();
  EXPECT_LT((box.min() - origin).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((box.max() - origin - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff(), 1e-7);
  // Every vertex written comes back within float rounding (half an ulp at 1.3 is 6e-8).
  for (const auto& v : original.vertices) {
    double best = 1e9;
    for (const auto& w : read.vertices) best = std::min(best, (v - w).cwiseAbs().maxCoeff());
    EXPECT_LT(best, 1e-7) << v.transpose();
  }
}

TEST_P(MeshRoundTrip, WritesTheSameBytesTwice) {
  const Mesh mesh = cube(1.0);
  const fs::path a = workDir() / ("twice_a" + GetParam());
  const fs::path b = workDir() / ("twice_b" + GetParam());
  writeMesh(mesh, a);
  writeMesh(mesh, b);
  const std::string bytesA = readBytes(a);
  EXPECT_FALSE(bytesA.empty());
  EXPECT_EQ(bytesA, readBytes(b));
}

TEST_P(MeshRoundTrip, LoadModelSamplesTheMesh) {
  const fs::path file = workDir() / ("sampled" + GetParam());
  writeMesh(cube(1.0), file);
  ModelLoadOptions options;
  options.sampling.count = 3000;
  const LoadedModel model = loadModel(file, options);
  ASSERT_TRUE(model.mesh.has_value());
  EXPECT_EQ(model.mesh->triangles.size(), 12u);
  EXPECT_EQ(model.cloud.size(), 3000u);
  EXPECT_TRUE(model.cloud.hasNormals());
  EXPECT_FALSE(model.looksLikeMillimetres);
  EXPECT_TRUE(model.warnings.empty());
  EXPECT_EQ(model.appliedScale, 1.0);
  for (const auto& p : model.cloud.points) ASSERT_LT(distanceToSurface(*model.mesh, p), 1e-9);
  // The same seed gives the same model cloud.
  EXPECT_EQ(loadModel(file, options).cloud.points, model.cloud.points);
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshRoundTrip, testing::Values(".ply", ".stl", ".obj"),
                         [](const auto& test) { return test.param.substr(1); });

TEST(WriteMesh, RejectsWhatItCannotWrite) {
  const fs::path dir = workDir();
  expectFileError(dir / "cube.xyz", [&] { writeMesh(cube(1.0), dir / "cube.xyz"); });
  expectFileError(dir / "no_triangles.stl", [&] { writeMesh(Mesh{}, dir / "no_triangles.stl"); });
  Mesh broken = cube(1.0);
  broken.triangles.emplace_back(0, 1, 8);
  expectFileError(dir / "broken.stl", [&] { writeMesh(broken, dir / "broken.stl"); });
  Mesh notFinite = cube(1.0);
  notFinite.vertices[3].x() = std::nan("");
  expectFileError(dir / "nan.stl", [&] { writeMesh(notFinite, dir / "nan.stl"); });
}

TEST(ReadMesh, AppliesNodeTransforms) {
  // STL, PLY and OBJ have no node hierarchy; COLLADA does, and here places the triangle by a
  // translation on its node, which readMesh must bake into the vertices.
  const fs::path file = workDir() / "moved.dae";
  writeBytes(file, R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries><geometry id="tri"><mesh>
    <source id="pos"><float_array id="pos-array" count="9">0 0 0 1 0 0 0 1 0</float_array>
      <technique_common><accessor source="#pos-array" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="verts"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#verts" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="part">
    <translate>10 20 30</translate>
    <instance_geometry url="#tri"/>
  </node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)");
  const Mesh mesh = readMesh(file);
  ASSERT_EQ(mesh.triangles.size(), 1u);
  const Eigen::AlignedBox3d box = mesh.bounds();
  EXPECT_LT((box.min() - Eigen::Vector3d(10, 20, 30)).norm(), 1e-6);
  EXPECT_LT((box.max() - Eigen::Vector3d(11, 21, 30)).norm(), 1e-6);
}

TEST(ReadMesh, RejectsNonFiniteVertices) {
  const fs::path file = workDir() / "nan.obj";
  writeBytes(file, "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  expectFileError(file, [&] { readMesh(file); });
}

// --- point clouds -------------------------------------------------------------------------------

PointCloud randomCloud(std::size_t n, bool normals) {
  Random rng(11);
  PointCloud cloud;
  for (std::size_t i = 0; i < n; ++i) {
    cloud.points.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (normals)
      cloud.normals.push_back(Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized());
  }
  return cloud;
}

struct CloudCase {
  std::string extension;
  bool normals;
};
// Names the case in test listings (gtest would print the struct's bytes).
void PrintTo(const CloudCase& c, std::ostream* os) {
  *os << c.extension << (c.normals ? " with normals" : "");
}

class CloudRoundTrip : public testing::TestWithParam<CloudCase> {};

TEST_P(CloudRoundTrip, PreservesPointsAndNormals) {
  const CloudCase c = GetParam();
  const PointCloud original = randomCloud(500, c.normals);
  const fs::path file =
      workDir() / ("cloud" + std::string(c.normals ? "_normals" : "") + c.extension);
  writePointCloud(original, file);

  const PointCloud read = readPointCloud(file);
  ASSERT_EQ(read.size(), original.size());
  EXPECT_EQ(read.hasNormals(), c.normals);
  // Stored as float: coordinates in [-1, 1] come back within 6e-8.
  for (std::size_t i = 0; i < read.size(); ++i) {
    ASSERT_LT((read.points[i] - original.points[i]).cwiseAbs().maxCoeff(), 1e-7) << i;
    if (c.normals) {
      ASSERT_LT((read.normals[i] - original.normals[i]).norm(), 1e-6) << i;
    }
  }

  // loadModel sees a file without faces and keeps the cloud as it is.
  const LoadedModel model = loadModel(file);
  EXPECT_FALSE(model.mesh.has_value());
  EXPECT_TRUE(model.warnings.empty()) << model.warnings.front();
  ASSERT_EQ(model.cloud.size(), original.size());
  EXPECT_EQ(model.cloud.hasNormals(), c.normals);
  EXPECT_EQ(model.cloud.points, read.points);

  // A point cloud is no mesh.
  if (c.extension == ".ply") expectFileError(file, [&] { readMesh(file); });
}

INSTANTIATE_TEST_SUITE_P(Formats, CloudRoundTrip,
                         testing::Values(CloudCase{".pcd", false}, CloudCase{".pcd", true},
                                         CloudCase{".ply", false}, CloudCase{".ply", true}),
                         [](const auto& test) {
                           return test.param.extension.substr(1) +
                                  (test.param.normals ? "_normals" : "");
                         });

TEST(ReadPointCloud, SkipsPointsWithoutCoordinates) {
  // An organised scan marks missing returns with NaN.
  const fs::path file = workDir() / "organised.pcd";
  writeBytes(file,
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
             "0 0 1\nnan nan nan\n1 0 1\n0 1 1\n");
  const PointCloud cloud = readPointCloud(file);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_FALSE(cloud.hasNormals());
  EXPECT_EQ(cloud.points[1], Eigen::Vector3d(1, 0, 1));
}

TEST(LoadModel, PlyWithoutTrianglesGivesItsVertices) {
  // Faces of two vertices are lines: nothing to sample, so the vertices become the cloud.
  const fs::path file = workDir() / "lines.ply";
  writeBytes(file,
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n2 1 2\n");
  const LoadedModel model = loadModel(file);
  EXPECT_FALSE(model.mesh.has_value());
  EXPECT_EQ(model.cloud.size(), 3u);
  ASSERT_EQ(model.warnings.size(), 1u);
  EXPECT_NE(model.warnings[0].find("no triangles"), std::string::npos) << model.warnings[0];
  expectFileError(file, [&] { readMesh(file); });
}

TEST(LoadModel, ScalesPointClouds) {
  const fs::path file = workDir() / "scaled.pcd";
  const PointCloud original = randomCloud(50, true);
  writePointCloud(original, file);
  ModelLoadOptions options;
  options.scale = 2.0;
  const LoadedModel model = loadModel(file, options);
  EXPECT_EQ(model.appliedScale, 2.0);
  ASSERT_EQ(model.cloud.size(), 50u);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_LT((model.cloud.points[i] - 2.0 * original.points[i]).norm(), 1e-6);
    EXPECT_LT((model.cloud.normals[i] - original.normals[i]).norm(), 1e-6);
  }
  options.scale = -1.0;
  expectFileError(file, [&] { loadModel(file, options); });
}

// --- bad files ----------------------------------------------------------------------------------

TEST(BadFiles, MissingFile) {
  for (const char* name : {"missing.stl", "missing.ply", "missing.obj", "missing.pcd"}) {
    const fs::path file = workDir() / name;
    fs::remove(file);
    expectFileError(file, [&] { loadModel(file); });
  }
  const fs::path mesh = workDir() / "missing.stl";
  expectFileError(mesh, [&] { readMesh(mesh); });
  const fs::path cloud = workDir() / "missing.pcd";
  expectFileError(cloud, [&] { readPointCloud(cloud); });
}

TEST(BadFiles, GarbageBytes) {
  for (const char* name : {"garbage.stl", "garbage.ply", "garbage.obj"}) {
    const fs::path file = workDir() / name;
    writeBytes(file, randomBytes(4096, 5));
    expectFileError(file, [&] { readMesh(file); });
    expectFileError(file, [&] { loadModel(file); });
  }
  const fs::path ply = workDir() / "garbage.ply";
  expectFileError(ply, [&] { readPointCloud(ply); });
}

TEST(BadFiles, EmptyFile) {
  for (const char* name : {"empty.stl", "empty.ply", "empty.obj", "empty.pcd"}) {
    const fs::path file = workDir() / name;
    writeBytes(file, "");
    expectFileError(file, [&] { loadModel(file); });
  }
  const fs::path mesh = workDir() / "empty.stl";
  expectFileError(mesh, [&] { readMesh(mesh); });
  const fs::path cloud = workDir() / "empty.pcd";
  expectFileError(cloud, [&] { readPointCloud(cloud); });
}

TEST(BadFiles, TextRenamedPcd) {
  const fs::path file = workDir() / "notes.pcd";
  writeBytes(file, "Shopping list\n- milk\n- a cordless drill\n");
  expectFileError(file, [&] { readPointCloud(file); });
  expectFileError(file, [&] { loadModel(file); });
  // PCL 1.13 itself crashes on this file; the header check stops it at the first line.
  try {
    checkModelFile(file);
    ADD_FAILURE() << "no FileError";
  } catch (const FileError& e) {
    EXPECT_EQ(e.line(), 1) << e.what();
  }
}

TEST(BadFiles, HugeClaimedCountsAreRefusedBeforeReading) {
  // A binary STL header that claims four billion triangles, followed by one.
  std::string stl(80, ' ');
  const std::uint32_t claimed = 4000000000u;
  stl.append(reinterpret_cast<const char*>(&claimed), 4);
  stl.append(50, '\0');
  const fs::path stlFile = workDir() / "huge.stl";
  writeBytes(stlFile, stl);
  expectFileError(stlFile, [&] { readMesh(stlFile); });

  // PLY headers that claim two billion vertices (and faces), followed by a few bytes.
  const std::string vertices =
      "element vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 2000000000\nproperty list uchar int vertex_indices\n";
  for (const std::string& format : {std::string("binary_little_endian"), std::string("ascii")}) {
    const fs::path cloudFile = workDir() / ("huge_cloud_" + format + ".ply");
    writeBytes(cloudFile, "ply\nformat " + format + " 1.0\n" + vertices + "end_header\n" +
                              std::string(24, '\0'));
    expectFileError(cloudFile, [&] { readPointCloud(cloudFile); });
    expectFileError(cloudFile, [&] { loadModel(cloudFile); });

    const fs::path meshFile = workDir() / ("huge_mesh_" + format + ".ply");
    writeBytes(meshFile, "ply\nformat " + format + " 1.0\n" + vertices + faces + "end_header\n" +
                             std::string(24, '\0'));
    expectFileError(meshFile, [&] { readMesh(meshFile); });
    expectFileError(meshFile, [&] { loadModel(meshFile); });
  }

  const fs::path pcdFile = workDir() / "huge.pcd";
  writeBytes(pcdFile,
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2000000000\n"
             "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2000000000\nDATA binary\n" +
                 std::string(24, '\0'));
  expectFileError(pcdFile, [&] { readPointCloud(pcdFile); });

}

// --- units --------------------------------------------------------------------------------------

TEST(Units, FlagsMillimetreModels) {
  const fs::path file = workDir() / "cube_mm_flagged.stl";
  writeMesh(cube(100.0), file);  // a 10 cm cube drawn in millimetres
  const LoadedModel model = loadModel(file);
  EXPECT_TRUE(model.looksLikeMillimetres);
  ASSERT_EQ(model.warnings.size(), 1u);
  EXPECT_NE(model.warnings[0].find("model bounding box is 100 x 100 x 100 m"), std::string::npos)
      << model.warnings[0];
  EXPECT_NE(model.warnings[0].find("looks like millimetres; use --scale 0.001"),
            std::string::npos)
      << model.warnings[0];
  EXPECT_EQ(model.appliedScale, 1.0);
  EXPECT_NEAR(model.mesh->bounds().sizes().maxCoeff(), 100.0, 1e-4);
}

TEST(Units, AutoScalesMillimetreModels) {
  const fs::path file = workDir() / "cube_mm_auto.stl";
  writeMesh(cube(100.0), file);
  ModelLoadOptions options;
  options.autoScaleMillimetres = true;
  const LoadedModel model = loadModel(file, options);
  EXPECT_TRUE(model.looksLikeMillimetres);  // describes the file, before scaling
  EXPECT_EQ(model.appliedScale, 0.001);
  ASSERT_EQ(model.warnings.size(), 1u);
  ASSERT_TRUE(model.mesh.has_value());
  const Eigen::Vector3d size = model.mesh->bounds().sizes();
  EXPECT_LT((size - Eigen::Vector3d::Constant(0.1)).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::AlignedBox3d cloudBox = model.cloud.bounds();
  EXPECT_GT(cloudBox.min().minCoeff(), -1e-9);
  EXPECT_LT(cloudBox.max().maxCoeff(), 0.1 + 1e-9);
}

TEST(Units, ExplicitScaleIsNotDoubled) {
  const fs::path file = workDir() / "cube_mm_explicit.stl";
  writeMesh(cube(100.0), file);
  ModelLoadOptions options;
  options.scale = 0.001;
  options.autoScaleMillimetres = true;
  const LoadedModel model = loadModel(file, options);
  EXPECT_TRUE(model.looksLikeMillimetres);
  EXPECT_TRUE(model.warnings.empty());
  EXPECT_EQ(model.appliedScale, 0.001);
  EXPECT_NEAR(model.mesh->bounds().sizes().maxCoeff(), 0.1, 1e-9);
}

// --- third-party data (absent outside the development machine) --------------------------------

fs::path sharedData() { return fs::path(ACTUATE_SHARED_DATA_DIR); }

#define SKIP_WITHOUT_SHARED_DATA()                                                   \
  if (!fs::exists(sharedData() / "meshes" / "drill.stl"))                            \
    GTEST_SKIP() << "no shared data at " << sharedData()

struct RealMesh {
  std::string name;
  std::size_t triangles;
  Eigen::Vector3d size;  // metres, from SOURCES.md
};
void PrintTo(const RealMesh& m, std::ostream* os) { *os << m.name; }

class RealMeshes : public testing::TestWithParam<RealMesh> {};

TEST_P(RealMeshes, LoadWithTheirStatedSize) {
  SKIP_WITHOUT_SHARED_DATA();
  const RealMesh m = GetParam();
  ModelLoadOptions options;
  options.sampling.count = 20000;
  const LoadedModel model = loadModel(sharedData() / "meshes" / m.name, options);
  ASSERT_TRUE(model.mesh.has_value());
  EXPECT_EQ(model.mesh->triangles.size(), m.triangles);
  const Eigen::Vector3d size = model.mesh->bounds().sizes();
  EXPECT_LT((size - m.size).cwiseAbs().maxCoeff(), 0.005) << size.transpose();
  EXPECT_FALSE(model.looksLikeMillimetres);
  EXPECT_TRUE(model.warnings.empty());
  ASSERT_EQ(model.cloud.size(), 20000u);
  // Every 10th point: the brute-force distance costs a pass over all faces per point.
  for (std::size_t i = 0; i < model.cloud.size(); i += 10)
    ASSERT_LT(distanceToSurface(*model.mesh, model.cloud.points[i]), 1e-9) << i;
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, RealMeshes,
    testing::Values(RealMesh{"drill.stl", 1126, {0.18, 0.23, 0.25}},
                    RealMesh{"flashlight.stl", 2000, {0.034, 0.034, 0.139}},
                    RealMesh{"stapler.stl", 3998, {0.123, 0.030, 0.041}}),
    [](const auto& test) { return test.param.name.substr(0, test.param.name.find('.')); });

TEST(RealClouds, BunnyScansLoadWithTheirCounts) {
  SKIP_WITHOUT_SHARED_DATA();
  for (const auto& [name, count] : {std::pair<std::string, std::size_t>{"bun0.pcd", 397},
                                    std::pair<std::string, std::size_t>{"bun4.pcd", 361}}) {
    const fs::path file = sharedData() / "pcl_bunny" / name;
    const LoadedModel model = loadModel(file);
    EXPECT_FALSE(model.mesh.has_value()) << name;
    EXPECT_EQ(model.cloud.size(), count) << name;
    EXPECT_EQ(readPointCloud(file).size(), count) << name;
    EXPECT_EQ(model.cloud.hasNormals(), name == "bun0.pcd") << name;  // only bun0 stores them
    EXPECT_FALSE(model.looksLikeMillimetres) << name;
    // A bunny scan is about 15 cm across.
    EXPECT_LT(model.cloud.bounds().sizes().maxCoeff(), 0.3) << name;
  }
}

}  // namespace
}  // namespace actuate
