#pragma once
// Shared by the io tests: a small synthetic session, scratch folders and file surgery for making
// broken copies of a valid session.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/SessionReader.h"
#include "io/SessionWriter.h"
#include "model/Error.h"
#include "model/Session.h"

namespace actuate::test {

namespace fs = std::filesystem;

// A fresh, empty scratch folder for the running test, under the build tree.
inline fs::path scratchFolder(const std::string& suffix = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path folder = fs::path(ACTUATE_TEST_WORK_DIR) /
                    (std::string(info->test_suite_name()) + "." + info->name() + suffix);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

// Six seconds: a 440 Hz sine at 8 kHz, arrays f1 (2x3) and palm (3x2) at 100 Hz, poses at 50 and
// 20 Hz, two trials with full backgrounds, ground truth and unknown manifest keys.
inline Session makeSession() {
  Session s;
  s.object = "drill";
  s.behavior = "squeeze";
  s.notes = "unit test, \"quoted\" and\nmultiline";
  s.audio.sampleRate = 8000;
  s.audio.encoding = "pcm16";
  const int samples = 6 * 8000;
  s.audio.samples.resize(samples);
  for (int i = 0; i < samples; ++i)
    s.audio.samples[static_cast<std::size_t>(i)] =
        static_cast<float>(0.5 * std::sin(2 * M_PI * 440.0 * i / 8000.0));

  TactileArrayLayout f1{"f1", 2, 3, 0.0045, 0.0045};
  TactileArrayLayout palm{"palm", 3, 2, 0.009, 0.008};
  s.arrays = {f1, palm};
  s.localizationArrays = {"f1", "palm"};
  s.actuationArray = "f1";

  s.tactile.totalCells = 12;
  for (int i = 0; i < 590; ++i) {
    s.tactile.times.push_back(i * 0.01);  // not exact in binary: the round trip must keep it
    for (int c = 0; c < 12; ++c)
      s.tactile.values.push_back(
          static_cast<float>(500.0 + 37.1 * std::sin(0.05 * i + c) + c / 3.0));
  }

  const auto addTrack = [&](const std::string& name, double rate, double phase) {
    PoseTrack track;
    for (int i = 0; i * (1.0 / rate) < 6.0; ++i) {
      const double t = i / rate;
      Pose p;
      p.position = {0.5 + 0.01 * std::sin(t + phase), -0.03 * t, 0.2 + 1e-5 * i};
      p.rotation = Eigen::Quaterniond(
          Eigen::AngleAxisd(0.3 * t + phase, Eigen::Vector3d(1, 2, 3).normalized()));
      track.append(t, p);
    }
    s.poses[name] = track;
  };
  addTrack("f1", 50, 0.1);
  addTrack("palm", 20, 0.7);

  s.trials = {{0, 1.2, 2.0, 2.0, 3.0}, {1, 4.1, 4.8, 4.8, 5.6}};

  GroundTruth truth;
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  iso.translation() = Eigen::Vector3d(0.1, -0.2, 0.05);
  truth.modelFromRobot = iso.matrix();
  truth.functionalPoint = {0.01, 0.02, -0.03};
  truth.functionalRadius = 0.015;
  GroundTruthTrial t0;
  t0.trial = 0;
  t0.actuated = true;
  t0.touched = {"f1", "palm"};
  t0.contacts = {{"f1", {0.001, 0.002, 0.003}}, {"palm", {-0.01, 0.0, 0.02}}};
  t0.actuationTime = 2.25;
  t0.touchTime = 1.7;
  GroundTruthTrial t1;
  t1.trial = 1;
  t1.actuated = false;
  t1.touched = {"palm"};
  truth.trials = {t0, t1};
  s.groundTruth = truth;

  s.unknownManifestKeys = R"({"recorder":{"name":"unit","build":7},"audio":{"gain_db":12},)"
                          R"("tactile":{"arrays":{"palm":{"serial":"P-1"}}}})";
  return s;
}

inline std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void writeText(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

// Lines of a text file without their line endings (LF or CRLF).
inline std::vector<std::string> readLines(const fs::path& file) {
  std::vector<std::string> lines;
  std::istringstream in(readText(file));
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

inline void writeLines(const fs::path& file, const std::vector<std::string>& lines,
                       const char* ending = "\n") {
  std::string text;
  for (const auto& line : lines) text += line + ending;
  writeText(file, text);
}

inline std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

inline std::string joinCsv(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
  return line;
}

// Sets one field of a CSV file: `line` is 1-based (the header is line 1), `column` a header name.
inline void setCsvField(const fs::path& file, int line, const std::string& column,
                        const std::string& value) {
  auto lines = readLines(file);
  const auto header = splitCsv(lines.at(0));
  const auto it = std::find(header.begin(), header.end(), column);
  ASSERT_NE(it, header.end()) << column;
  auto fields = splitCsv(lines.at(static_cast<std::size_t>(line - 1)));
  fields.at(static_cast<std::size_t>(it - header.begin())) = value;
  lines[static_cast<std::size_t>(line - 1)] = joinCsv(fields);
  writeLines(file, lines);
}

inline void editJson(const fs::path& file,
                     const std::function<void(nlohmann::ordered_json&)>& edit) {
  auto doc = nlohmann::ordered_json::parse(readText(file));
  edit(doc);
  writeText(file, doc.dump(2));
}

// The message of the FileError that reading `folder` throws ("" and a test failure if none).
inline std::string readError(const fs::path& folder, const SessionReadOptions& options = {}) {
  try {
    readSession(folder, options);
  } catch (const FileError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error reading " << folder;
  return {};
}

}  // namespace actuate::test
