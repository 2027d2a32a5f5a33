#pragma once
// Tool models: meshes through assimp (OBJ, STL, PLY, DAE, glTF, ...) and point clouds through
// PCL (PCD, PLY). A mesh becomes the model cloud P by area-weighted surface sampling.
#include <filesystem>
#include <functional>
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
// Any numeric field type is accepted; normals are normalised. A point with a non-finite coordinate
// (an organised scan's missing return) is skipped, and so, in a file with normals, is one whose
// normal is non-finite or zero, so that every point kept has a normal.
// The parser runs in a child process (a file that crashes PCL is refused with a FileError);
// `progress` may return false to cancel (Error("cancelled")).
PointCloud readPointCloud(const std::filesystem::path& file,
                          const std::function<bool(double)>& progress = {});
// .pcd (binary) or .ply (binary), with normals when the cloud has them.
void writePointCloud(const PointCloud& cloud, const std::filesystem::path& file);

struct ModelLoadOptions {
  SamplingOptions sampling;  // used when the file is a mesh
  double scale = 1.0;        // applied to every coordinate after loading
  bool autoScaleMillimetres = false;  // scale by 0.001 when the model looks like millimetres
  // Fractions 0..1 while the file is parsed (in a child process: io/IsolatedRead.h) and
  // sampled; returning false cancels the load (Error("cancelled")).
  std::function<bool(double)> progress;
};

struct LoadedModel {
  PointCloud cloud;           // the model cloud P (model frame, metres after scaling)
  std::optional<Mesh> mesh;   // present when the file held triangles
  // The scale applied to the file's coordinates: options.scale, times 0.001 when the model still
  // looked like millimetres after it and options.autoScaleMillimetres was set (with a warning).
  double appliedScale = 1.0;
  bool looksLikeMillimetres = false;  // before scaling
  std::vector<std::string> warnings;
};

// Cheap checks made before assimp or PCL parse a file, and so by every reader here: the file
// exists and is not empty, and a .ply, .pcd or .off header (or a binary .stl's triangle count) is
// well formed with counts that could fit in the file. Both libraries size their buffers from
// the header's counts before reading the body (a corrupt count of billions would allocate
// gigabytes: the fuzzers found an OFF claiming 222 million faces in 400 bytes), and PCL 1.13
// crashes on a .pcd without a DATA line. Throws FileError naming the file (and the header line at fault).
void checkModelFile(const std::filesystem::path& file);

// A file with triangles is read as a mesh and sampled; one without (PCD, vertex-only PLY) is read
// as a point cloud as it is.
// A PLY counts as a mesh when its header declares faces. Notes for the user (a model that looks
// like millimetres, a PLY whose faces gave no triangles) go to LoadedModel::warnings.
LoadedModel loadModel(const std::filesystem::path& file, const ModelLoadOptions& options = {});

}  // namespace actuate
