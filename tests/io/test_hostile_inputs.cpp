// Files built to take the machine: counts that would size huge buffers, endless nesting, endless
// lines, files that crash the third-party parsers, meshes big enough to need progress. Each must
// be refused (FileError naming the file and what is wrong) or read, never crash, hang or
// allocate what the header claims.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "io/AudioFile.h"
#include "io/IsolatedRead.h"
#include "io/ModelIO.h"
#include "io/ProjectFile.h"
#include "io/ResultReader.h"
#include "tests/GridStl.h"
#include "tests/io/SessionTestUtil.h"

#if defined(__SANITIZE_ADDRESS__)
#define ACTUATE_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ACTUATE_TEST_ASAN 1
#endif
#endif

namespace actuate::test {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

std::string bytesOf(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  out << bytes;
}

// ---- counts checked before allocation ----

TEST(HostileInputs, WavDataSizeOfFourGigabytesIsNotAllocated) {
  const fs::path dir = scratchFolder();
  const fs::path wav = dir / "audio.wav";
  writeWav(wav, std::vector<float>(500, 0.25f), 1, 8000, "pcm16");
  std::string bytes = bytesOf(wav);
  const std::size_t data = bytes.find("data");
  ASSERT_NE(data, std::string::npos);
  const std::uint32_t huge = 0xFFFFFFF0u;  // 2^31 samples claimed by a 1 KB file
  std::memcpy(&bytes[data + 4], &huge, 4);
  writeBytes(wav, bytes);
  // libsndfile may clamp the size to the file, or we refuse it; either way what is allocated is
  // bounded by the file, not by the header.
  try {
    AudioFileReader reader(wav);
    EXPECT_LE(reader.info().frames * 2, static_cast<std::int64_t>(fs::file_size(wav)));
    EXPECT_LE(reader.readChannel(0).samples.size(), 500u);
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the file's"), std::string::npos) << e.what();
  }
}

TEST(HostileInputs, JsonNestedWithoutEndIsRefusedWithTheLine) {
  const fs::path dir = scratchFolder();
  writeSession(makeSession(), dir / "s");
  writeText(dir / "s" / "session.json", "{\n\"notes\":\n" + std::string(100000, '[') + "\n");
  const std::string e = readError(dir / "s");
  EXPECT_NE(e.find("session.json"), std::string::npos) << e;
  EXPECT_NE(e.find("session.json:3: "), std::string::npos) << e;
  EXPECT_NE(e.find("nested deeper than 64 levels"), std::string::npos) << e;
  // A bracket inside a string is text, not nesting.
  writeText(dir / "p.actuate.json", "{\"format\": \"" + std::string(1000, '[') + "\"}");
  const std::string p = errorOf([&] { readProject(dir / "p.actuate.json"); });
  EXPECT_EQ(p.find("nested"), std::string::npos) << p;
}

// Found by fuzzing session.json and the project file: nlohmann's out_of_range for a number no
// double holds escaped the readers, which caught only its parse_error.
TEST(HostileInputs, JsonNumberBeyondADoubleIsRefusedWithTheLine) {
  const fs::path dir = scratchFolder();
  writeText(dir / "p.actuate.json",
            "{\n  \"format\": \"actuate-project\",\n  \"version\": 1,\n  \"parameters\": "
            "{\"density\": {\"radius\": 1e610}}\n}\n");
  const std::string e = errorOf([&] { readProject(dir / "p.actuate.json"); });
  EXPECT_NE(e.find("p.actuate.json:4: invalid JSON (number overflow parsing '1e610')"),
            std::string::npos) << e;
  writeSession(makeSession(), dir / "s");
  writeText(dir / "s" / "session.json", "{\"version\": -9e99999}");
  const std::string m = readError(dir / "s");
  EXPECT_NE(m.find("session.json:1: invalid JSON (number overflow"), std::string::npos) << m;
}

TEST(HostileInputs, HugeJsonIsRefusedBeforeReading) {
  const fs::path dir = scratchFolder();
  const fs::path file = dir / "big.actuate.json";
  writeText(file, "{}");
  fs::resize_file(file, std::uintmax_t{100} << 20);  // sparse: 100 MiB without writing them
  const std::string e = errorOf([&] { readProject(file); });
  EXPECT_NE(e.find("big.actuate.json"), std::string::npos) << e;
  EXPECT_NE(e.find("100 MiB, more than the 64 MiB"), std::string::npos) << e;
}

TEST(HostileInputs, CsvLineWithoutEndIsRefusedWithItsLine) {
  const fs::path dir = scratchFolder();
  writeSession(makeSession(), dir / "s");
  const fs::path csv = dir / "s" / "trials.csv";
  const std::string header = readLines(csv).front() + "\n";
  writeText(csv, header);
  fs::resize_file(csv, header.size() + (std::uintmax_t{40} << 20));  // 40 MiB of NULs, no newline
  const std::string e = readError(dir / "s");
  EXPECT_NE(e.find("trials.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("trials.csv:2: "), std::string::npos) << e;
  EXPECT_NE(e.find("longer than 16 MiB"), std::string::npos) << e;
}

TEST(HostileInputs, PlyClaimingATrillionVerticesIsRefusedFromTheHeader) {
  const fs::path file = scratchFolder() / "cloud.ply";
  writeText(file,
            "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
            "property float x\nproperty float y\nproperty float z\nend_header\n" +
                std::string(120, '\0'));
  const std::string e = errorOf([&] { loadModel(file); });
  EXPECT_NE(e.find("cloud.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("1000000000000"), std::string::npos) << e;
}

// Found by fuzzing meshes: assimp's OFF importer allocated 3.5 GB for a face count of 222
// million in a 400-byte file. The counts are now checked against the file size first, and a
// binary STL's triangle count likewise.
TEST(HostileInputs, OffAndStlCountsBeyondTheFileAreRefusedBeforeAssimp) {
  const fs::path dir = scratchFolder();
  writeText(dir / "m.off", "OFF\n# comment\n4 221998097 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n");
  std::string e = errorOf([&] { loadModel(dir / "m.off"); });
  EXPECT_NE(e.find("m.off:3: the header claims 221998097 faces but the file has only"),
            std::string::npos) << e;
  writeText(dir / "n.off", "OFF 9000000000 1 0\n");
  e = errorOf([&] { readMesh(dir / "n.off"); });
  EXPECT_NE(e.find("n.off:1: the header claims 9000000000 vertices"), std::string::npos) << e;
  std::string stl(84, '\0');
  const std::uint32_t n = 4000000000u;
  std::memcpy(&stl[80], &n, 4);
  writeBytes(dir / "m.stl", stl + std::string(100, '\0'));
  e = errorOf([&] { loadModel(dir / "m.stl"); });
  EXPECT_NE(e.find("m.stl: the binary STL header claims 4000000000 triangles but the file has only 184 bytes"),
            std::string::npos) << e;
  // A well-formed OFF still loads.
  writeText(dir / "ok.off", "OFF\n4 2 0\n0 0 0\n0.1 0 0\n0 0.1 0\n0.1 0.1 0\n3 0 1 2\n3 1 3 2\n");
  EXPECT_EQ(readMesh(dir / "ok.off").triangles.size(), 2u);
}

// Found by fuzzing the result folder's PLY reader: a trial of 7e223 was cast to int, which is
// undefined behaviour. Whole-number properties are now checked first.
TEST(HostileInputs, ResultPlyIntegersOutOfRangeAreRefused) {
  const fs::path dir = scratchFolder();
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nproperty double trial\nproperty int array\nend_header\n";
  writeText(dir / "T.ply", head + "0 0 0 3 1\n0 0 0 7e223 1\n");
  const std::string e = errorOf([&] { readEventCloudPly(dir / "T.ply"); });
  EXPECT_NE(e.find("T.ply: vertex 1: trial: expected a whole number from 0 to 2147483647"),
            std::string::npos) << e;
  writeText(dir / "U.ply", head + "0 0 0 3 1\n0 0 0 2.5 1\n");
  EXPECT_NE(errorOf([&] { readEventCloudPly(dir / "U.ply"); }).find("vertex 1: trial"),
            std::string::npos);
  writeText(dir / "V.ply", head + "0 0 0 3 1\n0 0 0 4 2\n");
  EXPECT_EQ(readEventCloudPly(dir / "V.ply").trial, (std::vector<int>{3, 4}));
}

// ---- files that crash the parsers (found by the fuzzers) ----

// The fuzzers' crash inputs: each is refused, and names the library that crashed.
TEST(HostileInputs, FilesThatCrashAssimpOrPclAreRefused) {
  const fs::path regressions = fs::path(ACTUATE_SOURCE_DIR) / "tests/fuzz/regressions";
  const fs::path dir = scratchFolder();
  struct Case {
    const char* target;
    const char* library;
  };
  int checked = 0;
  for (const Case c : {Case{"mesh", "assimp"}, Case{"ply", "assimp"}, Case{"pcd", "PCL"}}) {
    if (!fs::is_directory(regressions / c.target)) continue;
    for (const auto& entry : fs::directory_iterator(regressions / c.target)) {
      std::string bytes = bytesOf(entry.path());
      std::string ext = c.target;
      if (ext == "mesh") {  // the first byte picks the extension (tests/fuzz/fuzz_mesh.cpp)
        static const char* const kExtensions[] = {"stl", "obj", "off", "dae"};
        ext = kExtensions[static_cast<unsigned char>(bytes[0]) % 4];
        bytes.erase(0, 1);
      }
      const fs::path file = dir / (entry.path().filename().string() + "." + ext);
      writeBytes(file, bytes);
      try {
        loadModel(file);
      } catch (const FileError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(file.filename().string()), std::string::npos) << what;
        if (what.find("crashed") != std::string::npos) {
          EXPECT_NE(what.find(c.library), std::string::npos) << what;
        }
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 3);
}

// ---- the isolation itself ----

TEST(IsolatedRead, ACrashInTheParserIsAnErrorNamingTheFile) {
  const std::string e = errorOf([] {
    detail::runIsolated("/data/tool.stl", "assimp", [](const detail::ChildProgress&) -> std::string {
      ::raise(SIGSEGV);
      return "never";
    });
  });
  EXPECT_NE(e.find("/data/tool.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("assimp crashed reading the file (SIGSEGV"), std::string::npos) << e;
}

TEST(IsolatedRead, ResultsAndRefusalsComeBackWhole) {
  std::string big(10 << 20, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 31 % 251);
  EXPECT_EQ(detail::runIsolated("f", "lib", [&](const detail::ChildProgress&) { return big; }), big);
  const std::string e = errorOf([] {
    detail::runIsolated("f.pcd", "PCL", [](const detail::ChildProgress&) -> std::string {
      throw FileError("f.pcd", 0, "", "the header has no DATA line");
    });
  });
  EXPECT_EQ(e, FileError("f.pcd", 0, "", "the header has no DATA line").what());
}

TEST(IsolatedRead, AParserThatHangsIsStoppedAtTheDeadline) {
  detail::IsolationOptions options;
  options.timeoutSeconds = 0.5;
  const std::string e = errorOf([&] {
    detail::runIsolated("slow.obj", "assimp", [](const detail::ChildProgress&) -> std::string {
      for (;;) ::pause();
    }, options);
  });
  EXPECT_NE(e.find("assimp did not finish reading the file within 0.5 s"), std::string::npos) << e;
}

TEST(IsolatedRead, AParserThatEatsMemoryHitsTheLimit) {
#ifdef ACTUATE_TEST_ASAN
  GTEST_SKIP() << "no address-space limit under AddressSanitizer";
#else
  detail::IsolationOptions options;
  options.memoryLimitBytes = std::uint64_t{512} << 20;
  const std::string e = errorOf([&] {
    detail::runIsolated("huge.ply", "PCL", [](const detail::ChildProgress&) -> std::string {
      std::vector<std::string> hog;
      for (;;) hog.emplace_back(std::size_t{64} << 20, 'x');  // bad_alloc at the limit
    }, options);
  });
  EXPECT_NE(e.find("PCL ran out of memory reading the file (limit 512 MiB)"), std::string::npos) << e;
#endif
}

TEST(IsolatedRead, CancelStopsTheChild) {
  detail::IsolationOptions options;
  int calls = 0;
  options.progress = [&](double) { return ++calls < 3; };
  try {
    detail::runIsolated("f.stl", "assimp", [](const detail::ChildProgress& progress) -> std::string {
      for (int i = 0;; ++i) {
        progress(0.001 * i);
        ::usleep(20000);
      }
    }, options);
    ADD_FAILURE() << "not cancelled";
  } catch (const FileError& e) {
    ADD_FAILURE() << e.what();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cancelled");
  }
  EXPECT_EQ(calls, 3);
  // The child was reaped: no zombie left behind.
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
}

// ---- a large mesh reports progress and can be cancelled ----

TEST(HostileInputs, LargeMeshLoadsWithProgressAndCanBeCancelled) {
  const fs::path file = scratchFolder() / "grid.stl";
  writeGridStl(file, 400);  // 320,000 triangles, 16 MB
  std::vector<double> seen;
  ModelLoadOptions options;
  options.sampling.count = 5000;
  options.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  const LoadedModel model = loadModel(file, options);
  ASSERT_TRUE(model.mesh);
  EXPECT_EQ(model.mesh->triangles.size(), 320000u);
  EXPECT_EQ(model.cloud.size(), 5000u);
  ASSERT_FALSE(seen.empty());
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  for (double f : seen) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
  EXPECT_TRUE(std::any_of(seen.begin(), seen.end(), [](double f) { return f > 0 && f < 0.9; }))
      << "no progress from the import itself";

  int calls = 0;
  options.progress = [&](double) { return ++calls < 2; };
  try {
    loadModel(file, options);
    ADD_FAILURE() << "not cancelled";
  } catch (const FileError& e) {
    ADD_FAILURE() << e.what();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cancelled");
  }
}

}  // namespace
}  // namespace actuate::test
