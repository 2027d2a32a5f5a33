// Project files, version 2: the stored transform and how it was made survive a save and a read
// digit for digit; version 1 files still read; what the format does not allow is refused with
// the key named.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "io/ProjectFile.h"
#include "model/Error.h"
#include "tests/io/SessionTestUtil.h"

namespace actuate::test {
namespace {

// A rigid transform whose entries need all 17 digits.
Eigen::Matrix4d awkwardTransform() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(2.0 / 3.0, Eigen::Vector3d(1, -2, std::sqrt(2.0)).normalized())
          .toRotationMatrix();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(0.1 / 3.0, -std::exp(-7.0), 1e-17 + 0.7);
  return m;
}

std::string errorOf(const fs::path& file) {
  try {
    readProject(file);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

nlohmann::json version1() {
  return {{"format", "actuate-project"},
          {"version", 1},
          {"session", "session"},
          {"seed",
           {{"transform", nullptr},
            {"pairs", {{0, 0, 0, 1, 0, 0}, {0.1, 0, 0, 1.1, 0, 0}, {0, 0.1, 0, 1, 0.1, 0}}}}}};
}

}  // namespace

TEST(ProjectFile, Version2RoundTripKeepsTheMatrixAndMadeByExactly) {
  const fs::path dir = scratchFolder();
  const Eigen::Matrix4d m = awkwardTransform();
  for (const std::string& origin : transformOrigins()) {
    Project p;
    p.session = dir / "session";
    p.transform = StoredTransform{m, origin};
    writeProject(p, dir / "p.actuate.json");
    const nlohmann::json doc = nlohmann::json::parse(readText(dir / "p.actuate.json"));
    EXPECT_EQ(doc.at("version"), 2);
    EXPECT_EQ(doc.at("transform").at("made_by"), origin);
    const Project read = readProject(dir / "p.actuate.json");
    EXPECT_EQ(read.version, 2);
    ASSERT_TRUE(read.transform.has_value()) << origin;
    EXPECT_EQ(read.transform->madeBy, origin);
    EXPECT_EQ(read.transform->matrix, m) << origin << "\n" << read.transform->matrix - m;
  }
  // Without a transform: null, and none read back.
  Project p;
  p.session = dir / "session";
  writeProject(p, dir / "none.actuate.json");
  EXPECT_TRUE(nlohmann::json::parse(readText(dir / "none.actuate.json")).at("transform").is_null());
  EXPECT_FALSE(readProject(dir / "none.actuate.json").transform.has_value());
}

TEST(ProjectFile, Version1StillReadsAndIsSavedAsVersion2) {
  const fs::path dir = scratchFolder();
  writeText(dir / "v1.actuate.json", version1().dump(2));
  const Project p = readProject(dir / "v1.actuate.json");
  EXPECT_EQ(p.version, 1);
  EXPECT_FALSE(p.transform.has_value()) << "a version 1 project is registered from its seed";
  ASSERT_EQ(p.seed.pairs.size(), 3u);
  EXPECT_EQ(p.seed.pairs[1].target, Eigen::Vector3d(1.1, 0, 0));
  writeProject(p, dir / "v2.actuate.json");
  const nlohmann::json doc = nlohmann::json::parse(readText(dir / "v2.actuate.json"));
  EXPECT_EQ(doc.at("version"), 2);
  EXPECT_TRUE(doc.at("transform").is_null());
  EXPECT_EQ(readProject(dir / "v2.actuate.json").seed.pairs.size(), 3u);
}

TEST(ProjectFile, BadTransformsAndVersionsAreRefusedNamingTheKey) {
  const fs::path dir = scratchFolder();
  const fs::path file = dir / "p.actuate.json";
  auto refuse = [&](const nlohmann::json& doc, const std::string& field,
                    const std::string& problem) {
    writeText(file, doc.dump());
    const std::string e = errorOf(file);
    EXPECT_NE(e.find("p.actuate.json: " + field + ": "), std::string::npos) << field << ": " << e;
    EXPECT_NE(e.find(problem), std::string::npos) << problem << ": " << e;
  };
  nlohmann::json good = version1();
  good["version"] = 2;
  good["transform"] = {{"matrix", {{1, 0, 0, 0.1}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}},
                       {"made_by", "pairs+icp"}};
  writeText(file, good.dump());
  EXPECT_EQ(errorOf(file), "no error");

  nlohmann::json doc = good;
  doc["transform"]["made_by"] = "magic";
  refuse(doc, "transform.made_by", "'magic', not one of registration, refinement, pairs");
  doc["transform"]["made_by"] = 3;
  refuse(doc, "transform.made_by", "expected a string");
  doc["transform"].erase("made_by");
  refuse(doc, "transform.made_by", "missing");
  doc = good;
  doc["transform"]["matrix"] = {{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  refuse(doc, "transform.matrix", "not orthonormal");
  doc["transform"]["matrix"] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}};
  refuse(doc, "transform.matrix[3]", "0 0 0 1");
  doc["transform"]["matrix"] = "identity";
  refuse(doc, "transform.matrix", "four rows");
  doc["transform"].erase("matrix");
  refuse(doc, "transform.matrix", "missing");
  doc = good;
  doc["transform"]["colour"] = "red";
  refuse(doc, "transform.colour", "unknown key");
  doc = good;
  doc["transform"] = "stored";
  refuse(doc, "transform", "expected an object");
  doc = good;
  doc["version"] = 1;
  refuse(doc, "transform", "not in a version 1 project");
  doc = good;
  doc["version"] = 3;
  refuse(doc, "version", "newer than this actuate reads (2)");
  doc["version"] = 0;
  refuse(doc, "version", "must be 1 or 2");
  doc = good;
  // Version 2 reads "annotations" (tests/io/test_annotations_file.cpp); version 1 has none.
  doc["version"] = 1;
  doc.erase("transform");
  doc["annotations"] = nlohmann::json::array();
  refuse(doc, "annotations", "not in a version 1 project");

  // The writer refuses what the reader would.
  Project p;
  p.session = dir / "session";
  p.transform = StoredTransform{Eigen::Matrix4d::Identity(), "guess"};
  try {
    writeProject(p, dir / "w.actuate.json");
    ADD_FAILURE() << "an unknown made_by was written";
  } catch (const FileError& e) {
    EXPECT_EQ(e.field(), "transform.made_by");
  }
}

}  // namespace actuate::test
