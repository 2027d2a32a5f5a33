#pragma once
// Tool models: meshes through assimp (OBJ, STL, PLY, DAE, glTF, ...) and point clouds through
// PCL (PCD, PLY). A mesh becomes the model cloud P by area-weighted surface sampling.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "model/Mesh.h"

namespace actuate {

// Throws FileError naming the file when it cannot be read or holds no triangles.
Mesh readMesh(const std::filesystem::path& file);
// Format from the extension: .ply, .stl, .obj. Deterministic output.
void writeMesh(const Mesh& mesh, const std::filesystem::path& file);

// PCD or PLY (vertices only; normals when the file has normal_x/normal_y/normal_z).
PointCloud readPointCloud(const std::filesystem::path& file);
// .pcd (binary) or .ply (binary), with normals when the cloud has them.
void writePointCloud(const PointCloud& cloud, const std::filesystem::path& file);

struct ModelLoadOptions {
  SamplingOptions sampling;  // used when the file is a mesh
  double scale = 1.0;        // applied to every coordinate after loading
  bool autoScaleMillimetres = false;  // scale by 0.001 when the model looks like millimetres
};

struct LoadedModel {
  PointCloud cloud;           // the model cloud P (model frame, metres after scaling)
  std::optional<Mesh> mesh;   // present when the file held triangles
  double appliedScale = 1.0;
  bool looksLikeMillimetres = false;  // before scaling
  std::vector<std::string> warnings;
};

// A file with triangles is read as a mesh and sampled; one without (PCD, vertex-only PLY) is read
// as a point cloud as it is.
LoadedModel loadModel(const std::filesystem::path& file, const ModelLoadOptions& options = {});

}  // namespace actuate
