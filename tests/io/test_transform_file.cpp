// transform.json and the parameters JSON with the keys of issues 14 and 15: hypotheses, unconstrained
// directions, confidence, next touches and the global search and suggestion parameters survive a write and a read; a file
// without them still reads; a bad value is refused with its key named.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <functional>
#include <nlohmann/json.hpp>
#include <tuple>

#include "io/ParamsJson.h"
#include "io/ProjectFile.h"
#include "io/TransformFile.h"
#include "model/Error.h"
#include "tests/io/SessionTestUtil.h"

namespace actuate::test {
namespace {

Eigen::Matrix4d rigid(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

TransformRecord analysedRecord() {
  TransformRecord record;
  RegistrationResult& r = record.result;
  r.transform = rigid(0.7, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.1, -0.2, 0.3));
  r.cost = 4.6e-6;
  r.noise = 1.25e-6;
  PoseHypothesis a, b;
  a.transform = r.transform;
  a.cost = 4.6e-6;
  a.inlierFraction = 0.9375;
  a.objective = 5.5e-6;
  a.normalCost = 0.125;
  a.freeSpaceCost = 2.5e-7;
  b.transform = rigid(2.1, Eigen::Vector3d(-1, 0, 1), Eigen::Vector3d(0, 0.05, 0));
  b.cost = 5.3e-6;
  b.inlierFraction = 0.75;
  b.objective = 6e-6;
  r.hypotheses = {a, b};
  UnconstrainedDirection roll, slide;
  roll.type = UnconstrainedDirection::Type::Rotation;
  roll.axis = Eigen::Vector3d(0, 0.6, 0.8);
  roll.point = Eigen::Vector3d(0.01, 0.02, -0.03);
  roll.range = 35.5;
  slide.type = UnconstrainedDirection::Type::Translation;
  slide.axis = Eigen::Vector3d(1, 0, 0);
  r.unconstrained = {roll, slide};  // the slide unbounded: range null
  r.confident = false;
  r.usedNormals = true;
  r.usedFreeSpace = true;
  r.freeSpacePoints = 123;
  r.fieldSeconds = 0.5;
  r.message = "two hypotheses";
  record.initialFrom = "global search";
  record.madeBy = "registration";
  record.params.method = RegistrationParams::Method::Global;
  return record;
}

std::string errorOf(const fs::path& file) {
  try {
    readTransformRecord(file);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

// The record's file with one edit applied.
fs::path editedFile(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
  const fs::path file = scratchFolder("transform") / name;
  writeTransformFile(analysedRecord(), file);
  nlohmann::json j = nlohmann::json::parse(readText(file));
  edit(j);
  writeText(file, j.dump(2));
  return file;
}

}  // namespace

TEST(TransformFile, HypothesesUnconstrainedAndConfidenceRoundTrip) {
  const fs::path file = scratchFolder("transform") / "transform.json";
  const TransformRecord written = analysedRecord();
  writeTransformFile(written, file);
  const nlohmann::json j = nlohmann::json::parse(readText(file));
  EXPECT_EQ(j.at("method"), "global");
  EXPECT_EQ(j.at("initial_from"), "global search");
  EXPECT_EQ(j.at("confident"), false);
  ASSERT_EQ(j.at("hypotheses").size(), 2u);
  EXPECT_EQ(j.at("hypotheses")[0].at("matrix"), j.at("matrix"));  // the top one is the matrix
  EXPECT_TRUE(j.at("unconstrained")[1].at("range").is_null());
  EXPECT_FALSE(j.at("unconstrained")[1].contains("point"));  // translations have none
  EXPECT_TRUE(j.at("sac_iterations").is_null());  // SAC-IA did not run
  EXPECT_EQ(j.at("params").at("method"), "global");

  const TransformRecord read = readTransformRecord(file);
  const RegistrationResult& r = read.result;
  const RegistrationResult& w = written.result;
  EXPECT_LT((r.transform - w.transform).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(read.initialFrom, "global search");
  EXPECT_EQ(read.madeBy, "registration");
  EXPECT_EQ(r.message, w.message);
  EXPECT_EQ(r.confident, false);
  EXPECT_DOUBLE_EQ(r.cost, w.cost);
  EXPECT_DOUBLE_EQ(r.noise, w.noise);
  EXPECT_TRUE(r.usedNormals);
  EXPECT_TRUE(r.usedFreeSpace);
  EXPECT_EQ(r.freeSpacePoints, 123);
  EXPECT_DOUBLE_EQ(r.fieldSeconds, 0.5);
  ASSERT_EQ(r.hypotheses.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const PoseHypothesis &a = r.hypotheses[i], &b = w.hypotheses[i];
    EXPECT_LT((a.transform - b.transform).cwiseAbs().maxCoeff(), 1e-15) << i;
    EXPECT_DOUBLE_EQ(a.cost, b.cost) << i;
    EXPECT_DOUBLE_EQ(a.inlierFraction, b.inlierFraction) << i;
    EXPECT_DOUBLE_EQ(a.objective, b.objective) << i;
    EXPECT_DOUBLE_EQ(a.normalCost, b.normalCost) << i;
    EXPECT_DOUBLE_EQ(a.freeSpaceCost, b.freeSpaceCost) << i;
  }
  ASSERT_EQ(r.unconstrained.size(), 2u);
  EXPECT_EQ(r.unconstrained[0].type, UnconstrainedDirection::Type::Rotation);
  EXPECT_LT((r.unconstrained[0].axis - w.unconstrained[0].axis).norm(), 1e-15);
  EXPECT_LT((r.unconstrained[0].point - w.unconstrained[0].point).norm(), 1e-15);
  ASSERT_TRUE(r.unconstrained[0].range.has_value());
  EXPECT_DOUBLE_EQ(*r.unconstrained[0].range, 35.5);
  EXPECT_EQ(r.unconstrained[1].type, UnconstrainedDirection::Type::Translation);
  EXPECT_FALSE(r.unconstrained[1].range.has_value());
  EXPECT_LT((readTransformFile(file) - w.transform).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(TransformFile, MethodSaysWhatRan) {
  TransformRecord record;
  for (const auto& [from, method] :
       std::vector<std::pair<std::string, std::string>>{{"global search", "global"},
                                                        {"sac-ia", "sac-ia+icp"},
                                                        {"fpcs", "fpcs+icp"},
                                                        {"seed transform", "icp"},
                                                        {"seed pairs", "icp"},
                                                        {"identity", "icp"},
                                                        {"project", "stored"}}) {
    record.initialFrom = from;
    EXPECT_EQ(methodRan(record), method) << from;
    const nlohmann::json j = nlohmann::json::parse(transformRecordToJson(record));
    EXPECT_EQ(j.at("method"), method) << from;
    EXPECT_EQ(j.at("sac_iterations").is_null(), from != "sac-ia") << from;
    EXPECT_EQ(j.at("icp_iterations").is_null(), from == "project") << from;
  }
}

TEST(TransformFile, AFileWithoutTheNewKeysStillReads) {
  const fs::path file = scratchFolder("transform") / "old.json";
  const Eigen::Matrix4d m = rigid(0.3, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 2, 3));
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  // As the transform files of the previous version: "method" "sac-ia+icp", no analysis.
  writeText(file, nlohmann::json{{"matrix", rows},
                                 {"fitness", 1e-5},
                                 {"method", "sac-ia+icp"},
                                 {"initial_from", "sac-ia"},
                                 {"sac_iterations", 1500},
                                 {"converged", true}}
                      .dump());
  const TransformRecord read = readTransformRecord(file);
  EXPECT_LT((read.result.transform - m).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(read.initialFrom, "sac-ia");
  EXPECT_FALSE(read.result.confident);
  EXPECT_TRUE(read.result.hypotheses.empty());
  EXPECT_TRUE(read.result.unconstrained.empty());
  writeText(file, nlohmann::json{{"matrix", rows}}.dump());
  EXPECT_LT((readTransformFile(file) - m).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(TransformFile, BadNewKeysAreRefusedWithTheKeyNamed) {
  using J = nlohmann::json;
  const std::vector<std::tuple<std::string, std::function<void(J&)>, std::string>> cases = {
      {"confident", [](J& j) { j["confident"] = "yes"; }, "confident"},
      {"cost", [](J& j) { j["cost"] = -1; }, "cost"},
      {"noise", [](J& j) { j["noise"] = "x"; }, "noise"},
      {"hypotheses", [](J& j) { j["hypotheses"] = 3; }, "hypotheses"},
      {"h_cost", [](J& j) { j["hypotheses"][1]["cost"] = -2e-6; }, "hypotheses[1].cost"},
      {"h_cost_missing", [](J& j) { j["hypotheses"][0].erase("cost"); }, "hypotheses[0].cost"},
      {"h_inliers", [](J& j) { j["hypotheses"][1]["inlier_fraction"] = 1.5; },
       "hypotheses[1].inlier_fraction"},
      {"h_matrix", [](J& j) { j["hypotheses"][1]["matrix"][3][0] = 1; }, "hypotheses[1].matrix"},
      {"h_key", [](J& j) { j["hypotheses"][0]["costs"] = 1; }, "hypotheses[0].costs"},
      {"u_type", [](J& j) { j["unconstrained"][0]["type"] = "twist"; }, "unconstrained[0].type"},
      {"u_axis", [](J& j) { j["unconstrained"][1]["axis"] = {1, 1, 0}; }, "unconstrained[1].axis"},
      {"u_axis_entry", [](J& j) { j["unconstrained"][1]["axis"][2] = "z"; },
       "unconstrained[1].axis[2]"},
      {"u_point", [](J& j) { j["unconstrained"][0].erase("point"); }, "unconstrained[0].point"},
      {"u_point_translation", [](J& j) { j["unconstrained"][1]["point"] = {0, 0, 0}; },
       "unconstrained[1].point"},
      {"u_range", [](J& j) { j["unconstrained"][0]["range"] = -5; }, "unconstrained[0].range"},
      {"used_normals", [](J& j) { j["used_normals"] = 1; }, "used_normals"},
      {"free_space_points", [](J& j) { j["free_space_points"] = -3; }, "free_space_points"},
      {"initial_from", [](J& j) { j["initial_from"] = 7; }, "initial_from"},
  };
  for (const auto& [name, edit, key] : cases) {
    const fs::path file = editedFile(name + ".json", edit);
    const std::string message = errorOf(file);
    EXPECT_NE(message.find(file.string()), std::string::npos) << name << ": " << message;
    EXPECT_NE(message.find(key), std::string::npos) << name << ": " << message;
    EXPECT_THROW(readTransformFile(file), FileError) << name;
  }
}

TEST(ParamsJson, GlobalSearchKeysRoundTripAndCarryThroughProjects) {
  PipelineParams p;
  RegistrationParams& r = p.registration;
  r.method = RegistrationParams::Method::FpcsIcp;
  r.globalRotations = 777;
  r.globalTranslationStep = 0.0125;
  r.globalCandidates = 3;
  r.fieldVoxel = 0.0045;
  r.useNormals = false;
  r.useFreeSpace = false;
  r.normalWeight = 0.75;
  r.freeSpaceWeight = 2.5;
  r.unconstrainedRotationDeg = 7.5;
  r.unconstrainedTranslation = 0.02;
  r.maxHypotheses = 4;
  auto check = [&](const RegistrationParams& q, const std::string& where) {
    EXPECT_EQ(q.method, r.method) << where;
    EXPECT_EQ(q.globalRotations, 777) << where;
    EXPECT_DOUBLE_EQ(q.globalTranslationStep, 0.0125) << where;
    EXPECT_EQ(q.globalCandidates, 3) << where;
    EXPECT_DOUBLE_EQ(q.fieldVoxel, 0.0045) << where;
    EXPECT_FALSE(q.useNormals) << where;
    EXPECT_FALSE(q.useFreeSpace) << where;
    EXPECT_DOUBLE_EQ(q.normalWeight, 0.75) << where;
    EXPECT_DOUBLE_EQ(q.freeSpaceWeight, 2.5) << where;
    EXPECT_DOUBLE_EQ(q.unconstrainedRotationDeg, 7.5) << where;
    EXPECT_DOUBLE_EQ(q.unconstrainedTranslation, 0.02) << where;
    EXPECT_EQ(q.maxHypotheses, 4) << where;
  };
  PipelineParams read;
  pipelineParamsFromJson(pipelineParamsToJson(p), "test", read);
  check(read.registration, "params JSON");
  r.method = RegistrationParams::Method::Global;
  read = {};
  pipelineParamsFromJson(pipelineParamsToJson(p), "test", read);
  EXPECT_EQ(read.registration.method, RegistrationParams::Method::Global);
  check(read.registration, "params JSON, global");

  const fs::path dir = scratchFolder("project");
  Project project;
  project.session = dir / "session";
  project.parameters = p;
  writeProject(project, dir / "p.actuate.json");
  check(readProject(dir / "p.actuate.json").parameters.registration, "project file");
}

TEST(ParamsJson, BadGlobalSearchValuesAreRefusedWithTheKeyNamed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"registration": {"method": "global-search"}})", "registration.method"},
      {R"({"registration": {"global_rotations": 0}})", "registration.global_rotations"},
      {R"({"registration": {"global_rotations": 1.5}})", "registration.global_rotations"},
      {R"({"registration": {"global_translation_step": 0}})",
       "registration.global_translation_step"},
      {R"({"registration": {"global_candidates": 0}})", "registration.global_candidates"},
      {R"({"registration": {"field_voxel": -0.003}})", "registration.field_voxel"},
      {R"({"registration": {"use_normals": "no"}})", "registration.use_normals"},
      {R"({"registration": {"use_free_space": 0}})", "registration.use_free_space"},
      {R"({"registration": {"normal_weight": -1}})", "registration.normal_weight"},
      {R"({"registration": {"free_space_weight": "x"}})", "registration.free_space_weight"},
      {R"({"registration": {"unconstrained_rotation_deg": 0}})",
       "registration.unconstrained_rotation_deg"},
      {R"({"registration": {"unconstrained_translation": -0.01}})",
       "registration.unconstrained_translation"},
      {R"({"registration": {"max_hypotheses": 0}})", "registration.max_hypotheses"},
      {R"({"registration": {"use_normal": false}})", "registration.use_normal"},
  };
  for (const auto& [text, key] : cases) {
    PipelineParams p;
    try {
      pipelineParamsFromJson(text, "params.json", p);
      ADD_FAILURE() << "accepted " << text;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << text << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("params.json"), std::string::npos) << e.what();
    }
  }
  // Zero weights switch a term off and are fine.
  PipelineParams p;
  pipelineParamsFromJson(R"({"registration": {"normal_weight": 0, "free_space_weight": 0,
                         "method": "fpcs+icp"}})",
                         "params.json", p);
  EXPECT_EQ(p.registration.normalWeight, 0);
  EXPECT_EQ(p.registration.method, RegistrationParams::Method::FpcsIcp);
}

// Issue 15: where to touch next survives transform.json; a file without it reads as none; a bad
// entry is refused naming it; the suggest parameters group round-trips and is validated.
TEST(TransformFile, NextTouchesRoundTripAndABadEntryIsNamed) {
  const fs::path dir = scratchFolder("next-touches");
  TransformRecord written = analysedRecord();
  NextTouch t;
  t.modelPoint = {0.01, -0.02, 0.03};
  t.modelNormal = Eigen::Vector3d(0.0, 0.6, 0.8);
  t.robotPoint = {0.5, 0.1, 0.2};
  t.robotApproach = Eigen::Vector3d(0.0, -0.8, -0.6);
  t.array = "palm";
  t.gain = 0.0123;
  t.gainKind = "hypothesis_separation_m";
  written.nextTouches = {t, t};
  written.nextTouches[1].array = "f3";
  written.nextTouches[1].gainKind = "min_eigenvalue";
  written.suggestCount = 5;
  writeTransformFile(written, dir / "transform.json");
  const TransformRecord read = readTransformRecord(dir / "transform.json");
  ASSERT_EQ(read.nextTouches.size(), 2u);
  EXPECT_EQ(read.suggestCount, 5);
  for (std::size_t i = 0; i < 2; ++i) {
    const NextTouch& a = read.nextTouches[i];
    const NextTouch& b = written.nextTouches[i];
    EXPECT_LT((a.modelPoint - b.modelPoint).norm(), 1e-15);
    EXPECT_LT((a.modelNormal - b.modelNormal).norm(), 1e-15);
    EXPECT_LT((a.robotPoint - b.robotPoint).norm(), 1e-15);
    EXPECT_LT((a.robotApproach - b.robotApproach).norm(), 1e-15);
    EXPECT_EQ(a.array, b.array);
    EXPECT_EQ(a.gainKind, b.gainKind);
    EXPECT_DOUBLE_EQ(a.gain, b.gain);
  }

  nlohmann::json j = nlohmann::json::parse(readText(dir / "transform.json"));
  j.erase("next_touches");
  j.erase("next_touches_count");
  writeText(dir / "old.json", j.dump());
  const TransformRecord old = readTransformRecord(dir / "old.json");
  EXPECT_TRUE(old.nextTouches.empty());
  EXPECT_EQ(old.suggestCount, -1);

  j = nlohmann::json::parse(readText(dir / "transform.json"));
  j["next_touches"][1].erase("robot_approach");
  writeText(dir / "bad.json", j.dump());
  try {
    readTransformRecord(dir / "bad.json");
    ADD_FAILURE() << "a touch without its approach was accepted";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.json"), std::string::npos) << what;
    EXPECT_NE(what.find("next_touches[1]"), std::string::npos) << what;
    EXPECT_NE(what.find("robot_approach"), std::string::npos) << what;
  }
  j = nlohmann::json::parse(readText(dir / "transform.json"));
  j["next_touches_count"] = -2;
  writeText(dir / "count.json", j.dump());
  EXPECT_THROW(readTransformRecord(dir / "count.json"), FileError);
}

TEST(ParamsJson, SuggestGroupRoundTripsAndBadValuesAreNamed) {
  PipelineParams p;
  p.suggest.count = 7;
  p.suggest.standoff = 0.08;
  p.suggest.clearance = 0.004;
  p.suggest.tableClearance = 0.015;
  p.suggest.touchedRadius = 0.012;
  p.suggest.spacing = 0.03;
  p.suggest.candidates = 1234;
  p.suggest.missDistance = 0.04;
  p.suggest.maxBelowHorizontalDeg = 20;
  p.suggest.evidence = 3.5;
  PipelineParams read;
  pipelineParamsFromJson(pipelineParamsToJson(p), "test", read);
  EXPECT_EQ(read.suggest.count, 7);
  EXPECT_DOUBLE_EQ(read.suggest.standoff, 0.08);
  EXPECT_DOUBLE_EQ(read.suggest.clearance, 0.004);
  EXPECT_DOUBLE_EQ(read.suggest.tableClearance, 0.015);
  EXPECT_DOUBLE_EQ(read.suggest.touchedRadius, 0.012);
  EXPECT_DOUBLE_EQ(read.suggest.spacing, 0.03);
  EXPECT_EQ(read.suggest.candidates, 1234);
  EXPECT_DOUBLE_EQ(read.suggest.missDistance, 0.04);
  EXPECT_DOUBLE_EQ(read.suggest.maxBelowHorizontalDeg, 20);
  EXPECT_DOUBLE_EQ(read.suggest.evidence, 3.5);
  // A file with only the group is a grouped file (not a bare detection object).
  PipelineParams only;
  pipelineParamsFromJson(R"({"suggest": {"count": 2}})", "params.json", only);
  EXPECT_EQ(only.suggest.count, 2);

  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"suggest": {"count": -1}})", "suggest.count"},
      {R"({"suggest": {"count": 1.5}})", "suggest.count"},
      {R"({"suggest": {"standoff": 0}})", "suggest.standoff"},
      {R"({"suggest": {"clearance": -0.001}})", "suggest.clearance"},
      {R"({"suggest": {"candidates": 0}})", "suggest.candidates"},
      {R"({"suggest": {"evidence": 0}})", "suggest.evidence"},
      {R"({"suggest": {"max_below_horizontal_deg": 95}})", "suggest.max_below_horizontal_deg"},
      {R"({"suggest": {"spacingg": 0.02}})", "suggest.spacingg"},
  };
  for (const auto& [text, key] : cases) {
    PipelineParams q;
    try {
      pipelineParamsFromJson(text, "params.json", q);
      ADD_FAILURE() << "accepted " << text;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << text << ": " << e.what();
    }
  }
}

}  // namespace actuate::test
