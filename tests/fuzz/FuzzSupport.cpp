#include "tests/fuzz/FuzzSupport.h"

#include <rosbag/bag.h>

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "io/AnnotationsFile.h"
#include "io/AudioFile.h"
#include "io/CameraFile.h"
#include "io/ResultWriter.h"
#include "model/ColorMap.h"
#include "io/ModelIO.h"
#include "io/ProjectFile.h"
#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "model/Error.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

// A message as bytes with its type, md5 and definition: what librosbag's writer needs to write
// a connection of any type (the seeds of fuzz_rosbag), as topic_tools' ShapeShifter does.
struct RawBagMessage {
  std::string type, md5, definition;
  std::vector<std::uint8_t> bytes;
};
namespace ros::message_traits {
template <>
struct MD5Sum<RawBagMessage> {
  static const char* value(const RawBagMessage& m) { return m.md5.c_str(); }
};
template <>
struct DataType<RawBagMessage> {
  static const char* value(const RawBagMessage& m) { return m.type.c_str(); }
};
template <>
struct Definition<RawBagMessage> {
  static const char* value(const RawBagMessage& m) { return m.definition.c_str(); }
};
}  // namespace ros::message_traits
namespace ros::serialization {
template <>
struct Serializer<RawBagMessage> {
  template <typename Stream>
  static void write(Stream& stream, const RawBagMessage& m) {
    std::memcpy(stream.advance(static_cast<std::uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  static std::uint32_t serializedLength(const RawBagMessage& m) { return static_cast<std::uint32_t>(m.bytes.size()); }
};
}  // namespace ros::serialization

namespace actuate::fuzz {

namespace fs = std::filesystem;

namespace {

fs::path makeScratch() {
  std::error_code ec;
  const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm")
                                                         : fs::temp_directory_path();
  std::string pattern = (base / "actuate-fuzz-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a scratch folder");
  return pattern;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A closed box of 12 triangles and the first triangles of the drill: small, so that the
// fuzzer's mutations stay fast, and real enough to reach the samplers.
Mesh smallMesh() {
  Mesh mesh;
  const ToolModel drill = makeDrill();
  std::vector<int> remap(drill.mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < drill.mesh.triangles.size() && t < 40; ++t) {
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t>(drill.mesh.triangles[t][k])];
      if (r < 0) {
        r = static_cast<int>(mesh.vertices.size());
        mesh.vertices.push_back(drill.mesh.vertices[static_cast<std::size_t>(drill.mesh.triangles[t][k])]);
      }
      tri[k] = r;
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

std::string writtenMesh(const Mesh& mesh, const std::string& ext) {
  const fs::path file = scratchDir() / ("seed-mesh." + ext);
  writeMesh(mesh, file);
  return slurp(file);
}

std::string writtenCloud(const PointCloud& cloud, const std::string& ext) {
  const fs::path file = scratchDir() / ("seed-cloud." + ext);
  writePointCloud(cloud, file);
  return slurp(file);
}

std::string writtenWav(int channels, const std::string& encoding) {
  std::vector<float> samples(static_cast<std::size_t>(400 * channels));
  for (std::size_t i = 0; i < samples.size(); ++i)
    samples[i] = 0.5f * static_cast<float>(((i * 7919) % 200) / 100.0 - 1.0);
  const fs::path file = scratchDir() / ("seed-" + std::to_string(channels) + encoding + ".wav");
  writeWav(file, samples, channels, 8000, encoding);
  return slurp(file);
}

// A small bag of the simulated session: its first audio samples as AudioDataStamped (int16 PCM),
// a tactile frame of a custom type with nested arrays, /tf with two transforms and the stage
// markers, in one chunk (compressed as asked) per few messages.
std::string writtenBag(const Session& session, rosbag::compression::CompressionType compression) {
  const fs::path file = scratchDir() / "seed.bag";
  const auto u32 = [](std::vector<std::uint8_t>& b, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  const auto f64 = [](std::vector<std::uint8_t>& b, double d) {
    std::uint8_t raw[8];
    std::memcpy(raw, &d, 8);
    b.insert(b.end(), raw, raw + 8);
  };
  const auto str = [&](std::vector<std::uint8_t>& b, const std::string& s) {
    u32(b, static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  };
  const std::string header = "uint32 seq\ntime stamp\nstring frame_id\n";
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  const auto headerBytes = [&](std::vector<std::uint8_t>& b, std::uint32_t seq, std::uint32_t sec, const std::string& frame) {
    u32(b, seq);
    u32(b, sec);
    u32(b, 5000 * seq);
    str(b, frame);
  };
  rosbag::Bag bag;
  bag.open(file.string(), rosbag::bagmode::Write);
  bag.setCompression(compression);
  bag.setChunkThreshold(2000);
  const std::uint32_t t0 = 1712345678;
  for (std::uint32_t k = 0; k < 4; ++k) {
    const ros::Time t(t0, 1000000 * k);
    RawBagMessage audio{"audio_common_msgs/AudioDataStamped", "3b44bf7ba4d1f8ec9c2b1a5c4c3a4f1e",
                        "std_msgs/Header header\naudio_common_msgs/AudioData audio" + sep + "std_msgs/Header\n" +
                            header + sep + "audio_common_msgs/AudioData\nuint8[] data\n",
                        {}};
    headerBytes(audio.bytes, k, t0, "mic");
    std::vector<std::uint8_t> pcm;
    for (std::size_t i = 0; i < 64 && 64 * k + i < session.audio.samples.size(); ++i) {
      const auto v = static_cast<std::int16_t>(32767.0f * std::max(-1.0f, std::min(1.0f, session.audio.samples[64 * k + i])));
      pcm.push_back(static_cast<std::uint8_t>(v & 0xFF));
      pcm.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
    }
    u32(audio.bytes, static_cast<std::uint32_t>(pcm.size()));
    audio.bytes.insert(audio.bytes.end(), pcm.begin(), pcm.end());
    bag.write("/mic/audio", t, audio);

    RawBagMessage tactile{"acme_hand/TactileFrame", "0123456789abcdef0123456789abcdef",
                          "Header header\nCell[] cells\nint16[4] raw\nfloat64[] pressure\nduration exposure\n" +
                              sep + "std_msgs/Header\n" + header + sep + "acme_hand/Cell\nuint8 id\nfloat32[3] xyz\n",
                          {}};
    headerBytes(tactile.bytes, k, t0, "f1_link");
    u32(tactile.bytes, 2);
    for (int c = 0; c < 2; ++c) {
      tactile.bytes.push_back(static_cast<std::uint8_t>(c));
      for (int i = 0; i < 3; ++i) {
        const float x = 0.5f * static_cast<float>(c + i);
        std::uint8_t raw[4];
        std::memcpy(raw, &x, 4);
        tactile.bytes.insert(tactile.bytes.end(), raw, raw + 4);
      }
    }
    for (int i = 0; i < 4; ++i) {
      tactile.bytes.push_back(static_cast<std::uint8_t>(i));
      tactile.bytes.push_back(0);
    }
    u32(tactile.bytes, 2);
    f64(tactile.bytes, k < session.tactile.values.size() ? session.tactile.values[k] : 0.0);
    f64(tactile.bytes, 1.5);
    u32(tactile.bytes, 0);
    u32(tactile.bytes, 250000000);
    bag.write("/hand/tactile", t, tactile);

    RawBagMessage tf{"tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec",
                     "geometry_msgs/TransformStamped[] transforms" + sep + "geometry_msgs/TransformStamped\n" +
                         "Header header\nstring child_frame_id\nTransform transform" + sep + "std_msgs/Header\n" +
                         header + sep + "geometry_msgs/Transform\nVector3 translation\nQuaternion rotation" + sep +
                         "geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z" + sep +
                         "geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
                     {}};
    u32(tf.bytes, 2);
    for (int i = 0; i < 2; ++i) {
      headerBytes(tf.bytes, k, t0, "base_link");
      str(tf.bytes, i ? "f1_link" : "palm_link");
      for (double v : {0.1 * i, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0}) f64(tf.bytes, v);
    }
    bag.write("/tf", t, tf);
  }
  for (std::size_t i = 0; i < session.trials.size() && i < 2; ++i) {
    RawBagMessage stage{"std_msgs/String", "992ce8a1687cec8c8bd883ec73ca41d1", "string data\n", {}};
    str(stage.bytes, i ? "actuate_start" : "localize_start");
    bag.write("/behavior/stage", ros::Time(t0 + 1 + static_cast<std::uint32_t>(i), 0), stage);
  }
  bag.close();
  return slurp(file);
}

}  // namespace

const fs::path& scratchDir() {
  static const fs::path dir = [] {
    fs::path d = makeScratch();
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(scratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

fs::path writeInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratchDir() / name;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + file.string());
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return file;
}

const fs::path& templateSession() {
  static const fs::path folder = [] {
    SimulatorParams p;
    p.trials = 2;
    p.seed = 7;
    p.audioRate = 8000;
    p.tactileRate = 20;
    p.poseRate = 10;
    p.startQuiet = 1.2;
    p.endQuiet = 0.3;
    p.candidatePoints = 4000;
    const Session session = simulateSession(makeDrill(), p);
    const fs::path dir = scratchDir() / "session";
    writeSession(session, dir);
    return dir;
  }();
  return folder;
}

namespace {
Tally counts;
}

const Tally& tally() { return counts; }

void expectRefusalOrSuccess(const std::function<void()>& read) {
  ++counts.read;
  try {
    read();
  } catch (const Error& e) {
    // FileError (and Error): the refusal the readers promise for a bad file.
    ++counts.refused;
    if (std::string(e.what()).find(" crashed reading the file (") != std::string::npos)
      ++counts.parserCrashed;
  }
}

std::map<std::string, std::string> seedsFor(const std::string& target) {
  std::map<std::string, std::string> seeds;
  const fs::path session = templateSession();
  if (target == "session_json") {
    seeds["session.json"] = slurp(session / "session.json");
  } else if (target == "tactile_csv") {
    // The whole file, and its first rows: a short seed mutates faster.
    const std::string all = slurp(session / "tactile.csv");
    seeds["tactile.csv"] = all;
    std::size_t cut = 0;
    for (int i = 0; i < 12 && cut != std::string::npos; ++i) cut = all.find('\n', cut + 1);
    seeds["tactile-head.csv"] = all.substr(0, cut == std::string::npos ? all.size() : cut + 1);
  } else if (target == "poses_csv") {
    seeds["poses.csv"] = slurp(session / "poses.csv");
  } else if (target == "trials_csv") {
    seeds["trials.csv"] = slurp(session / "trials.csv");
  } else if (target == "wav") {
    seeds["mono-pcm16.wav"] = writtenWav(1, "pcm16");
    seeds["mono-pcm24.wav"] = writtenWav(1, "pcm24");
    seeds["stereo-float32.wav"] = writtenWav(2, "float32");
  } else if (target == "project") {
    Project project;
    project.session = session;
    project.model = session / "model.ply";
    project.seed.pairs = {{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.01, 0.02, 0.03)},
                          {Eigen::Vector3d(0.4, 0.2, 0.1), Eigen::Vector3d(0.04, 0.0, 0.01)}};
    project.output = session / "out";
    const fs::path file = scratchDir() / "seed.actuate.json";
    writeProject(project, file);
    seeds["pairs.actuate.json"] = slurp(file);
    project.seed.pairs.clear();
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t(0, 3) = 0.5;
    project.seed.transform = t;
    project.model.clear();
    writeProject(project, file);
    seeds["transform.actuate.json"] = slurp(file);
  } else if (target == "ply" || target == "pcd") {
    const Mesh mesh = smallMesh();
    SamplingOptions so;
    so.count = 60;
    const PointCloud cloud = sampleSurface(mesh, so);
    PointCloud bare = cloud;
    bare.normals.clear();
    seeds["normals." + target] = writtenCloud(cloud, target);
    seeds["bare." + target] = writtenCloud(bare, target);
    if (target == "ply") {
      seeds["mesh.ply"] = writtenMesh(mesh, "ply");
      seeds["ascii.ply"] =
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    } else {
      seeds["ascii.pcd"] =
          "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
          "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0\n1 0 0\n0 1 0\n";
    }
  } else if (target == "mesh") {
    // The first byte picks the extension (see fuzz_mesh.cpp): 0 stl, 1 obj, 2 off, 3 dae.
    const Mesh mesh = smallMesh();
    seeds["binary.stl"] = std::string(1, '\0') + writtenMesh(mesh, "stl");
    seeds["mesh.obj"] = std::string(1, '\1') + writtenMesh(mesh, "obj");
    seeds["ascii.stl"] = std::string(1, '\0') +
                         "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                         "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    seeds["mesh.off"] = std::string(1, '\2') + "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n";
    seeds["mesh.dae"] =
        std::string(1, '\3') +
        "<?xml version=\"1.0\"?>\n<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" "
        "version=\"1.4.1\"><library_geometries><geometry id=\"g\"><mesh><source id=\"p\">"
        "<float_array id=\"pa\" count=\"9\">0 0 0 1 0 0 0 1 0</float_array><technique_common>"
        "<accessor source=\"#pa\" count=\"3\" stride=\"3\"><param name=\"X\" type=\"float\"/>"
        "<param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor>"
        "</technique_common></source><vertices id=\"v\"><input semantic=\"POSITION\" "
        "source=\"#p\"/></vertices><triangles count=\"1\"><input semantic=\"VERTEX\" "
        "source=\"#v\" offset=\"0\"/><p>0 1 2</p></triangles></mesh></geometry>"
        "</library_geometries><library_visual_scenes><visual_scene id=\"s\"><node><instance_geometry "
        "url=\"#g\"/></node></visual_scene></library_visual_scenes><scene><instance_visual_scene "
        "url=\"#s\"/></scene></COLLADA>\n";
  } else if (target == "ground_truth") {
    seeds["ground_truth.json"] = slurp(session / "ground_truth.json");
  } else if (target == "camera") {
    CameraSpec camera;
    camera.position = Eigen::Vector3d(0.3, -0.4, 0.2);
    camera.focalPoint = Eigen::Vector3d(0.01, 0.02, 0.0);
    const fs::path file = scratchDir() / "seed-camera.json";
    writeCameraFile(camera, file);
    seeds["camera.json"] = slurp(file);
  } else if (target == "result_ply") {
    // A density cloud as `process` writes it, and event clouds (ASCII, with and without the
    // trial and array properties).
    SamplingOptions so;
    so.count = 40;
    const PointCloud model = sampleSurface(smallMesh(), so);
    DensityResult density;
    for (std::size_t i = 0; i < model.size(); ++i) {
      density.nPlus.push_back(static_cast<std::uint32_t>(i % 3));
      density.nMinus.push_back(static_cast<std::uint32_t>(i % 2));
      const auto n = density.nPlus.back() + density.nMinus.back();
      density.F.push_back(n ? static_cast<float>(density.nPlus.back()) / n : NAN);
    }
    const fs::path file = scratchDir() / "seed-density.ply";
    writeDensityCloud(model, density, ColorMap::byName("viridis"), file);
    seeds["density.ply"] = slurp(file);
    seeds["events.ply"] =
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
        "property double z\nproperty int trial\nproperty uchar array\nproperty float time\n"
        "end_header\n0.1 0.2 0.3 0 1 2.5\n0.4 0.5 0.6 1 3 7.25\n";
    seeds["bare.ply"] =
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n1 2 3\n";
  } else if (target == "annotations") {
    // Every key, a touch time and a "no touch", and a bare trial beside them.
    Annotations all;
    TrialAnnotation a;
    a.trial = 0;
    a.actuated = true;
    a.actuationTime = 12.25;
    a.touches = {{"f1", 3.5}, {"palm", std::nullopt}};
    a.note = "cable";
    all[a.trial] = a;
    TrialAnnotation b;
    b.trial = 1;
    b.actuated = false;
    b.exclude = true;
    all[b.trial] = b;
    const fs::path file = scratchDir() / "seed.annotations.json";
    writeAnnotationsFile(all, file);
    seeds["annotations.json"] = slurp(file);
    seeds["empty.json"] =
        "{\"format\": \"actuate-annotations\", \"version\": 1, \"annotations\": []}\n";
  } else if (target == "rosbag") {
    const Session simulated = readSession(session);
    seeds["session.bag"] = writtenBag(simulated, rosbag::compression::Uncompressed);
    seeds["session-bz2.bag"] = writtenBag(simulated, rosbag::compression::BZ2);
    seeds["session-lz4.bag"] = writtenBag(simulated, rosbag::compression::LZ4);
  } else {
    throw std::invalid_argument("no such fuzz target: " + target);
  }
  return seeds;
}

const char* const* targetNames() {
  static const char* const names[] = {"session_json", "tactile_csv", "poses_csv", "trials_csv",
                                      "wav",          "project",     "ply",       "pcd",
                                      "mesh",         "ground_truth", "camera",    "result_ply",
                                      "annotations",  "rosbag",      nullptr};
  return names;
}

}  // namespace actuate::fuzz
