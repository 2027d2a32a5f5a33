// Meshes through assimp, the model loader that picks mesh or point cloud, and the header checks
// that guard both libraries. The PCL side lives in io/PointCloudIO.cpp, which keeps PCL's headers
// to itself.
#include "io/ModelIO.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/ProgressHandler.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include "io/IsolatedRead.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// assimp's and PCL's own messages for a missing or empty file are vague ("Unable to open file"),
// so these cases are reported plainly first.
std::uintmax_t requireNonEmptyFile(const fs::path& file) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) throw FileError(file.string(), 0, "", "no such file");
  if (!fs::is_regular_file(status)) throw FileError(file.string(), 0, "", "not a regular file");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw FileError(file.string(), 0, "", "cannot read the file size: " + ec.message());
  if (size == 0) throw FileError(file.string(), 0, "", "the file is empty");
  return size;
}

// Reads a PLY or PCD header line by line and fails naming the line. Every point and face takes at
// least one byte in every encoding but compressed PCD, which bounds the counts by the file size.
class HeaderCheck {
 public:
  HeaderCheck(const fs::path& file, std::uintmax_t fileSize)
      : file_(file), fileSize_(fileSize), in_(file, std::ios::binary) {}

  // Reads the next header line, split into words; false at the end of the file or past any
  // plausible header length.
  bool next(std::vector<std::string>& words) {
    if (line_ >= kMaxLines || !in_) return false;
    // Bounded, so that a binary file without line breaks is not read whole.
    std::string text;
    char c = 0;
    while (text.size() < kMaxLineLength && in_.get(c) && c != '\n') text.push_back(c);
    if (text.empty() && !in_) return false;
    ++line_;
    std::istringstream split(text);
    words.clear();
    for (std::string w; split >> w;) words.push_back(w);
    return true;
  }

  [[noreturn]] void fail(const std::string& problem) const {
    throw FileError(file_.string(), line_, "", problem);
  }

  // The count in words[index].
  std::uintmax_t count(const std::vector<std::string>& words, std::size_t index) const {
    if (words.size() <= index) fail("'" + words[0] + "' without a count");
    std::uintmax_t n = 0;
    std::istringstream value(words[index]);
    if (!(value >> n) || !value.eof()) fail("'" + words[index] + "' is not a count");
    return n;
  }

  // Fails when n entries of `what` could not fit in the file, each taking at least
  // 1 / entriesPerByte bytes.
  void bound(std::uintmax_t n, const std::string& what, std::uintmax_t entriesPerByte = 1) const {
    if (n / entriesPerByte > fileSize_)
      fail("the header claims " + std::to_string(n) + " " + what + " but the file has only " +
           std::to_string(fileSize_) + " bytes");
  }

  long line() const { return line_; }

 private:
  // Real headers have a dozen lines of a few words, and some comments.
  static constexpr long kMaxLines = 1000;
  static constexpr std::size_t kMaxLineLength = 4096;
  const fs::path& file_;
  std::uintmax_t fileSize_;
  std::ifstream in_;
  long line_ = 0;
};

void checkPcdHeader(const fs::path& file, std::uintmax_t fileSize) {
  HeaderCheck header(file, fileSize);
  const std::vector<std::string> keywords = {"VERSION", "FIELDS", "SIZE",      "TYPE",  "COUNT",
                                             "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS"};
  bool hasFields = false;
  std::uintmax_t points = 0, width = 0, height = 1;
  std::vector<std::string> words;
  while (header.next(words)) {
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& key = words[0];
    if (key == "DATA") {
      const std::string encoding = words.size() > 1 ? words[1] : "";
      if (encoding != "ascii" && encoding != "binary" && encoding != "binary_compressed")
        header.fail("unknown DATA encoding '" + encoding + "'");
      if (!hasFields) header.fail("the header has no FIELDS line");
      if (points == 0) {  // PCD 0.5 files may lack POINTS
        if (height != 0 && width > std::numeric_limits<std::uintmax_t>::max() / height)
          header.fail("WIDTH x HEIGHT overflows");
        points = width * height;
      }
      if (points == 0) header.fail("the header declares no points");
      // LZF compresses a run of equal values about 100:1, hence the looser bound there.
      header.bound(points, "points", encoding == "binary_compressed" ? 128 : 1);
      return;
    }
    if (std::find(keywords.begin(), keywords.end(), key) == keywords.end())
      header.fail("'" + key + "' is not a PCD header line: not a PCD file");
    if (key == "FIELDS") hasFields = words.size() > 1;
    if (key == "POINTS") points = header.count(words, 1);
    if (key == "WIDTH") width = header.count(words, 1);
    if (key == "HEIGHT") height = header.count(words, 1);
  }
  header.fail("no DATA line in the first " + std::to_string(header.line()) +
              " lines: not a PCD file");
}

// OFF: a keyword line ("OFF", "COFF", "NOFF", ...), then the vertex, face and edge counts, on
// the same line or the next. assimp sizes its arrays from the counts before reading the body.
void checkOffHeader(const fs::path& file, std::uintmax_t fileSize) {
  HeaderCheck header(file, fileSize);
  std::vector<std::string> words, counts;
  bool keyword = false;
  while (counts.size() < 2 && header.next(words)) {
    std::size_t first = 0;
    if (words.empty() || words[0][0] == '#') continue;
    if (!keyword) {
      const std::string& w = words[0];
      if (w.size() < 3 || w.compare(w.size() - 3, 3, "OFF") != 0)
        header.fail("the file does not start with 'OFF': not an OFF file");
      keyword = true;
      first = 1;
    }
    for (std::size_t i = first; i < words.size(); ++i) counts.push_back(words[i]);
  }
  if (counts.size() < 2) header.fail("no vertex and face counts after 'OFF'");
  header.bound(header.count({"OFF", counts[0]}, 1), "vertices");
  header.bound(header.count({"OFF", counts[1]}, 1), "faces");
}

// Binary STL: an 80-byte header, a 32-bit triangle count and 50 bytes a triangle. A file that
// starts with "solid" may be ASCII (or a binary one whose header says solid: then its size
// matches the count exactly, which assimp checks).
void checkStlHeader(const fs::path& file, std::uintmax_t fileSize) {
  std::ifstream in(file, std::ios::binary);
  char head[84] = {};
  if (!in.read(head, sizeof head)) return;  // shorter than a binary header: ASCII or nothing
  if (std::string(head, 5) == "solid") return;
  std::uint32_t n = 0;
  std::memcpy(&n, head + 80, 4);
  if (84 + 50 * std::uintmax_t{n} > fileSize)
    throw FileError(file.string(), 0, "",
                    "the binary STL header claims " + std::to_string(n) +
                        " triangles but the file has only " + std::to_string(fileSize) + " bytes");
}

struct PlyHeader {
  std::uintmax_t vertices = 0;
  std::uintmax_t faces = 0;  // "face" and "tristrips" elements, the ones assimp reads
};

PlyHeader checkPlyHeader(const fs::path& file, std::uintmax_t fileSize) {
  HeaderCheck header(file, fileSize);
  std::vector<std::string> words;
  if (!header.next(words) || words.size() != 1 || words[0] != "ply")
    header.fail("the file does not start with 'ply': not a PLY file");
  PlyHeader counts;
  while (header.next(words)) {
    if (words.empty()) continue;
    if (words[0] == "end_header") {
      if (counts.vertices == 0) header.fail("the header declares no vertices");
      return counts;
    }
    if (words[0] == "element") {
      const std::uintmax_t n = header.count(words, 2);
      header.bound(n, words[1] + " entries");
      if (words[1] == "vertex") counts.vertices = n;
      if (words[1] == "face" || words[1] == "tristrips") counts.faces += n;
    }
  }
  header.fail("no end_header line: not a PLY file");
}

// "100", "5.5", "0.123": three significant digits without an exponent for sizes up to 1e30.
std::string formatMetres(double v) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, v >= 100 ? "%.0f" : "%.3g", v);
  return buffer;
}

// A mesh, or why assimp gave none (the caller may still read a PLY's vertices as a cloud). A mesh
// that assimp read but that is broken (non-finite vertices, absurd size) throws instead.
struct MeshImport {
  std::optional<Mesh> mesh;
  std::string problem;  // set when there is no mesh
};

// Hands assimp's progress to the isolated reader's pipe.
class ImportProgress : public Assimp::ProgressHandler {
 public:
  explicit ImportProgress(const detail::ChildProgress& progress) : progress_(progress) {}
  bool Update(float percentage) override {
    if (percentage >= 0) progress_(percentage);
    return true;  // the parent stops the child instead
  }

 private:
  const detail::ChildProgress& progress_;
};

// Runs in the isolated child: assimp's import and the conversion to a Mesh.
MeshImport importMeshHere(const fs::path& file, const detail::ChildProgress& progress) {
  Assimp::Importer importer;
  importer.SetProgressHandler(new ImportProgress(progress));  // the importer owns it
  // Only positions are kept, and dropping the other vertex attributes first lets
  // JoinIdenticalVertices merge by position alone: an STL corner has one normal per face and would
  // otherwise stay split into several vertices.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS);
  // PreTransformVertices bakes the node transforms into the vertices (a CAD export may place
  // its parts through the node hierarchy) and leaves one flat list of meshes.
  const unsigned flags = aiProcess_RemoveComponent | aiProcess_Triangulate |
                         aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices;
  const aiScene* scene = importer.ReadFile(file.string(), flags);
  if (scene == nullptr)
    return {std::nullopt, std::string("cannot read it as a mesh: ") + importer.GetErrorString()};

  // Sampling and every later step are linear in the face count; beyond this a file is either
  // corrupt or far finer than any tool model needs.
  constexpr std::size_t kMaxTriangles = 50'000'000;
  std::size_t triangleCount = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f)
      if (mesh->mFaces[f].mNumIndices == 3) ++triangleCount;
  }
  if (triangleCount == 0) return {std::nullopt, "the file holds no triangles"};
  if (triangleCount > kMaxTriangles)
    throw FileError(file.string(), 0, "",
                    "the mesh has " + std::to_string(triangleCount) +
                        " triangles, more than the limit of " + std::to_string(kMaxTriangles));

  // Only vertices used by a triangle are kept, so that stray points or line vertices in a mixed
  // file do not widen the bounds (which drive the millimetre check).
  Mesh out;
  out.triangles.reserve(triangleCount);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    std::vector<int> index(mesh->mNumVertices, -1);
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines have no surface to sample
      Eigen::Vector3i triangle;
      for (int k = 0; k < 3; ++k) {
        const unsigned v = face.mIndices[k];
        if (v >= mesh->mNumVertices)
          throw FileError(file.string(), 0, "",
                          "a face refers to vertex " + std::to_string(v) + " of " +
                              std::to_string(mesh->mNumVertices));
        if (index[v] < 0) {
          const aiVector3D& p = mesh->mVertices[v];
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw FileError(file.string(), 0, "",
                            "a vertex has a non-finite coordinate (" + std::to_string(p.x) +
                                ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")");
          index[v] = static_cast<int>(out.vertices.size());
          out.vertices.emplace_back(p.x, p.y, p.z);
        }
        triangle[k] = index[v];
      }
      out.triangles.push_back(triangle);
    }
  }
  return MeshImport{std::move(out), ""};
}

std::string serializeImport(const MeshImport& m) {
  std::string out;
  detail::appendValue(out, static_cast<char>(m.mesh ? 'M' : 'N'));
  if (!m.mesh) return out + m.problem;
  detail::appendVector(out, m.mesh->vertices);
  detail::appendVector(out, m.mesh->triangles);
  return out;
}

MeshImport deserializeImport(const std::string& bytes, const std::string& file) {
  detail::ByteReader in(bytes, file);
  MeshImport m;
  if (in.value<char>() == 'N') {
    m.problem = bytes.substr(1);
    return m;
  }
  Mesh mesh;
  mesh.vertices = in.vector<Eigen::Vector3d>();
  mesh.triangles = in.vector<Eigen::Vector3i>();
  m.mesh = std::move(mesh);
  return m;
}

// assimp in a child process (io/IsolatedRead.h): a file that crashes it is refused, not fatal.
MeshImport importMesh(const fs::path& file, const std::function<bool(double)>& progress = {}) {
  detail::IsolationOptions isolation;
  isolation.progress = progress;
  const std::string bytes = detail::runIsolated(
      file.string(), "assimp",
      [&](const detail::ChildProgress& childProgress) {
        return serializeImport(importMeshHere(file, childProgress));
      },
      isolation);
  return deserializeImport(bytes, file.string());
}

// Checks what a writer is about to turn into a file, so that a bad mesh fails here with a clear
// message instead of producing a file that no reader accepts.
void requireWritableMesh(const Mesh& mesh, const fs::path& file) {
  if (mesh.triangles.empty()) throw FileError(file.string(), 0, "", "the mesh has no triangles");
  // assimp counts in unsigned int, and an OBJ is written with three vertices per triangle.
  const std::size_t limit = std::numeric_limits<unsigned>::max() / 3;
  if (mesh.vertices.size() > limit || mesh.triangles.size() > limit)
    throw FileError(file.string(), 0, "", "the mesh is too large to write");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite())
      throw FileError(file.string(), 0, "",
                      "vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[i][k];
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size())
        throw FileError(file.string(), 0, "",
                        "triangle " + std::to_string(i) + " refers to missing vertex " +
                            std::to_string(v));
    }
}

// One assimp mesh under the root node: the least scene every exporter accepts. The aiScene
// destructor frees everything allocated here with new / new[].
//
// With flatNormals, each triangle gets three vertices of its own carrying the face normal. The
// OBJ exporter needs that: it generates smooth normals for a mesh without any (and on shared
// vertices gets them wrong, one face's normal per corner), which would shade a CAD model's flat
// faces as curved. It merges equal positions and normals again, so the file stays compact.
std::unique_ptr<aiScene> toAssimpScene(const Mesh& mesh, bool flatNormals) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("model");
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};

  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1]{new aiMaterial()};

  auto* out = new aiMesh();
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh*[1]{out};
  out->mMaterialIndex = 0;
  out->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  auto toAssimp = [](const Eigen::Vector3d& v) {
    const Eigen::Vector3f f = v.cast<float>();
    return aiVector3D(f.x(), f.y(), f.z());
  };

  out->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  out->mFaces = new aiFace[out->mNumFaces];
  out->mNumVertices =
      flatNormals ? 3 * out->mNumFaces : static_cast<unsigned>(mesh.vertices.size());
  out->mVertices = new aiVector3D[out->mNumVertices];
  if (flatNormals) {
    out->mNormals = new aiVector3D[out->mNumVertices];
  } else {
    for (unsigned i = 0; i < out->mNumVertices; ++i) out->mVertices[i] = toAssimp(mesh.vertices[i]);
  }

  for (unsigned f = 0; f < out->mNumFaces; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    aiFace& face = out->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices = new unsigned[3];
    if (!flatNormals) {
      for (int k = 0; k < 3; ++k) face.mIndices[k] = static_cast<unsigned>(t[k]);
      continue;
    }
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const aiVector3D normal = toAssimp((b - a).cross(c - a).normalized());  // 0 if degenerate
    for (int k = 0; k < 3; ++k) {
      const unsigned v = 3 * f + static_cast<unsigned>(k);
      face.mIndices[k] = v;
      out->mVertices[v] = toAssimp(mesh.vertices[static_cast<std::size_t>(t[k])]);
      out->mNormals[v] = normal;
    }
  }
  return scene;
}

// Scales the loaded geometry and records the millimetre check in `model`.
void applyUnits(LoadedModel& model, const fs::path& file, const ModelLoadOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale))
    throw FileError(file.string(), 0, "",
                    "the scale must be a positive number, not " + std::to_string(options.scale));
  const Eigen::AlignedBox3d raw = model.mesh ? model.mesh->bounds() : model.cloud.bounds();
  model.looksLikeMillimetres = looksLikeMillimetres(raw);

  // The check that drives the warning and the automatic scale is made after the caller's own
  // scale: a caller who already passed 0.001 must not be told to do so, nor be scaled twice.
  double scale = options.scale;
  const Eigen::AlignedBox3d scaled(raw.min() * scale, raw.max() * scale);
  if (looksLikeMillimetres(scaled)) {
    const Eigen::Vector3d size = scaled.sizes();
    std::string warning = "model bounding box is " + formatMetres(size.x()) + " x " +
                          formatMetres(size.y()) + " x " + formatMetres(size.z()) +
                          " m: looks like millimetres; ";
    if (options.autoScaleMillimetres) {
      scale *= 0.001;
      warning += "scaled by 0.001";
    } else {
      warning += "use --scale 0.001";
    }
    model.warnings.push_back(std::move(warning));
  }

  model.appliedScale = scale;
  if (scale == 1.0) return;
  if (model.mesh) model.mesh->scale(scale);
  // A positive uniform scale leaves unit normals as they are.
  for (auto& p : model.cloud.points) p *= scale;
}

// The checks of formats whose counts only assimp reads (PLY and PCD have their own callers).
void checkMeshHeader(const fs::path& file, const std::string& ext, std::uintmax_t size) {
  if (ext == ".off") checkOffHeader(file, size);
  if (ext == ".stl") checkStlHeader(file, size);
}

}  // namespace

void checkModelFile(const fs::path& file) {
  const std::uintmax_t size = requireNonEmptyFile(file);
  const std::string ext = lowerExtension(file);
  if (ext == ".ply") checkPlyHeader(file, size);
  if (ext == ".pcd") checkPcdHeader(file, size);
  checkMeshHeader(file, ext, size);
}

Mesh readMesh(const fs::path& file) {
  const std::uintmax_t size = requireNonEmptyFile(file);
  checkMeshHeader(file, lowerExtension(file), size);
  // assimp's message for a PLY without faces ("all meshes are orphaned") does not say that.
  if (lowerExtension(file) == ".ply" && checkPlyHeader(file, size).faces == 0)
    throw FileError(file.string(), 0, "", "the PLY declares no faces: a point cloud, not a mesh");
  MeshImport imported = importMesh(file);
  if (!imported.mesh) throw FileError(file.string(), 0, "", imported.problem);
  return std::move(*imported.mesh);
}

void writeMesh(const Mesh& mesh, const fs::path& file) {
  // Binary PLY and STL are smaller and exact for float; OBJ without its .mtl side file, since
  // the mesh has no materials to put there.
  const std::string ext = lowerExtension(file);
  const char* format = ext == ".ply"   ? "plyb"
                       : ext == ".stl" ? "stlb"
                       : ext == ".obj" ? "objnomtl"
                                       : nullptr;
  if (format == nullptr)
    throw FileError(file.string(), 0, "",
                    "cannot write a mesh as '" + ext + "': use .ply, .stl or .obj");
  requireWritableMesh(mesh, file);

  const std::unique_ptr<aiScene> scene = toAssimpScene(mesh, ext == ".obj");
  Assimp::Exporter exporter;
  // No post-processing: the exporter writes the vertices and faces in the order given, which is
  // what makes the output the same bytes for the same mesh.
  if (exporter.Export(scene.get(), format, file.string(), 0u) != AI_SUCCESS)
    throw FileError(file.string(), 0, "",
                    std::string("cannot write the mesh: ") + exporter.GetErrorString());
}

LoadedModel loadModel(const fs::path& file, const ModelLoadOptions& options) {
  LoadedModel model;
  const std::string ext = lowerExtension(file);
  const std::uintmax_t size = requireNonEmptyFile(file);
  // PLY's header is checked just below, PCD's in readPointCloud.
  checkMeshHeader(file, ext, size);
  // A PLY is a mesh or a scan, and its header says which. A scan goes to PCL, which keeps its
  // normals (assimp refuses a PLY without faces: "all meshes are orphaned").
  const bool isCloud =
      ext == ".pcd" || (ext == ".ply" && checkPlyHeader(file, size).faces == 0);
  if (isCloud) {
    model.cloud = readPointCloud(file, options.progress);
  } else {
    // The import is the long part; sampling (linear in the faces) follows at 90 %.
    const auto importProgress = [&](double f) {
      return !options.progress || options.progress(0.9 * f);
    };
    MeshImport imported = importMesh(file, importProgress);
    if (imported.mesh) {
      model.mesh = std::move(imported.mesh);
    } else if (ext == ".ply") {
      // Faces assimp cannot use (lines, or a layout it rejects): the vertices are still a cloud.
      try {
        model.cloud = readPointCloud(file, options.progress);
      } catch (const FileError& e) {
        throw FileError(file.string(), 0, "",
                        imported.problem + "; nor as a point cloud: " + e.problem());
      }
      model.warnings.push_back(file.filename().string() +
                               " declares faces but gave no triangles (" + imported.problem +
                               "): its vertices are used as the model cloud");
    } else {
      throw FileError(file.string(), 0, "", imported.problem);
    }
  }

  applyUnits(model, file, options);
  // Sampling comes after scaling so that a spacing means metres on the final model.
  if (model.mesh) {
    if (options.progress && !options.progress(0.9)) throw Error("cancelled");
    try {
      model.cloud = sampleSurface(*model.mesh, options.sampling);
    } catch (const Error& e) {  // e.g. a mesh of zero area: say which file it was
      throw FileError(file.string(), 0, "", e.what());
    }
  }
  if (options.progress) options.progress(1.0);
  return model;
}

}  // namespace actuate
