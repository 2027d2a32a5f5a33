// The researcher's annotations in files (issue 17): the actuate-annotations file and a project's
// "annotations" round-trip every key exactly; every refusal names the file and the key path;
// events.csv carries where each value came from and still reads without those columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "io/AnnotationsFile.h"
#include "io/EventsWriter.h"
#include "io/ProjectFile.h"
#include "io/ResultReader.h"
#include "model/Error.h"
#include "tests/io/SessionTestUtil.h"

namespace actuate::test {
namespace {

// Every key of the format once, times that need all 17 digits, a "no touch", a negative trial
// id (trials.csv allows them) and an "exclude": false, which is kept as given.
Annotations everyKey() {
  Annotations all;
  TrialAnnotation a;
  a.trial = 7;
  a.actuated = true;
  a.actuationTime = 12.25 + 1.0 / 3.0;
  a.exclude = true;
  a.touches = {{"f1", 3.5 + 1e-13}, {"palm", std::nullopt}};
  a.note = "cable \"tugged\", ünïcode";
  all[a.trial] = a;
  TrialAnnotation b;
  b.trial = -2;
  b.actuated = false;
  b.exclude = false;
  all[b.trial] = b;
  TrialAnnotation c;
  c.trial = 3;
  c.actuationTime = 0.1;  // an onset alone: means actuated, and is kept as given
  all[c.trial] = c;
  TrialAnnotation d;
  d.trial = 11;
  d.note = "only a note";
  all[d.trial] = d;
  return all;
}

nlohmann::json goodFile() {
  return {{"format", "actuate-annotations"},
          {"version", 1},
          {"annotations",
           {{{"trial", 0}, {"actuated", true}},
            {{"trial", 1}, {"touches", {{"f1", 2.0}}}},
            {{"trial", 2}, {"touches", {{"f1", 1.5}, {"palm", false}}}}}}};
}

std::string errorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(AnnotationsFile, RoundTripKeepsEveryKeyExactly) {
  const fs::path dir = scratchFolder();
  const Annotations all = everyKey();
  writeAnnotationsFile(all, dir / "a.json");
  const Annotations read = readAnnotationsFile(dir / "a.json");
  EXPECT_EQ(read, all);
  ASSERT_EQ(read.count(7), 1u);
  EXPECT_EQ(*read.at(7).actuationTime, 12.25 + 1.0 / 3.0) << "bit for bit";
  EXPECT_FALSE(read.at(7).touches.at("palm").has_value()) << "false is \"no touch\"";
  EXPECT_EQ(read.at(-2).exclude, std::optional<bool>(false));

  // Trials in id order, only the keys that are set, in the format's order.
  const nlohmann::json doc = nlohmann::json::parse(readText(dir / "a.json"));
  EXPECT_EQ(doc.at("format"), "actuate-annotations");
  EXPECT_EQ(doc.at("version"), 1);
  const auto& list = doc.at("annotations");
  ASSERT_EQ(list.size(), 4u);
  EXPECT_EQ(list[0].at("trial"), -2);
  EXPECT_EQ(list[1].at("trial"), 3);
  EXPECT_EQ(list[2].at("trial"), 7);
  EXPECT_EQ(list[3].at("trial"), 11);
  EXPECT_EQ(list[0].size(), 3u) << list[0];  // trial, actuated, exclude
  EXPECT_EQ(list[1].size(), 2u) << list[1];  // trial, actuation_time
  EXPECT_FALSE(list[1].contains("actuated"));
  EXPECT_EQ(list[3].size(), 2u) << list[3];  // trial, note
  EXPECT_EQ(list[2].at("touches").at("palm"), false);
  const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(readText(dir / "a.json"));
  std::vector<std::string> keys;
  for (auto it = ordered["annotations"][2].begin(); it != ordered["annotations"][2].end(); ++it)
    keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"trial", "actuated", "actuation_time", "exclude",
                                            "touches", "note"}));

  // Written again from what was read: the same bytes.
  writeAnnotationsFile(read, dir / "b.json");
  EXPECT_EQ(readText(dir / "b.json"), readText(dir / "a.json"));
  // Nothing left of a temporary file beside it (written through one, renamed over the target).
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2u);
}

TEST(AnnotationsFile, AnEntryWithOnlyItsTrialIsDroppedAndNoneReadsEmpty) {
  const fs::path dir = scratchFolder();
  nlohmann::json doc = goodFile();
  doc["annotations"].push_back({{"trial", 9}});
  writeText(dir / "a.json", doc.dump());
  const Annotations read = readAnnotationsFile(dir / "a.json");
  EXPECT_EQ(read.size(), 3u);
  EXPECT_EQ(read.count(9), 0u);
  doc["annotations"] = nlohmann::json::array();
  writeText(dir / "a.json", doc.dump());
  EXPECT_TRUE(readAnnotationsFile(dir / "a.json").empty());
  writeAnnotationsFile({}, dir / "b.json");
  EXPECT_TRUE(nlohmann::json::parse(readText(dir / "b.json")).at("annotations").empty());
}

TEST(AnnotationsFile, EveryRefusalNamesTheFileAndTheKey) {
  const fs::path dir = scratchFolder();
  const fs::path file = dir / "labels.json";
  auto refuse = [&](const nlohmann::json& doc, const std::string& field,
                    const std::string& problem) {
    writeText(file, doc.dump());
    const std::string e = errorOf([&] { readAnnotationsFile(file); });
    EXPECT_NE(e.find(file.string() + ": " + field + ": "), std::string::npos)
        << field << ": " << e;
    EXPECT_NE(e.find(problem), std::string::npos) << problem << ": " << e;
  };
  const nlohmann::json good = goodFile();
  writeText(file, good.dump());
  EXPECT_EQ(errorOf([&] { readAnnotationsFile(file); }), "no error");

  nlohmann::json doc = good;
  doc["annotations"][2]["touches"]["f1"] = true;
  refuse(doc, "annotations[2].touches.f1", "expected a time in seconds or false");
  doc["annotations"][2]["touches"]["f1"] = "3.5";
  refuse(doc, "annotations[2].touches.f1", "expected a time in seconds or false");
  doc["annotations"][2]["touches"]["f1"] = nullptr;
  refuse(doc, "annotations[2].touches.f1", "expected a time in seconds or false");
  doc["annotations"][2]["touches"] = {2.0};
  refuse(doc, "annotations[2].touches", "expected an object");
  doc = good;
  doc["annotations"][1]["touch"] = {{"f1", 2.0}};
  refuse(doc, "annotations[1].touch", "unknown key");
  doc = good;
  doc["annotations"][0]["actuated"] = 1;
  refuse(doc, "annotations[0].actuated", "expected true or false");
  doc = good;
  doc["annotations"][0]["actuated"] = false;
  doc["annotations"][0]["actuation_time"] = 4.0;
  refuse(doc, "annotations[0].actuation_time", "\"actuated\": false");
  doc = good;
  doc["annotations"][0]["actuation_time"] = "soon";
  refuse(doc, "annotations[0].actuation_time", "expected a time in seconds");
  doc = good;
  doc["annotations"][0]["exclude"] = "yes";
  refuse(doc, "annotations[0].exclude", "expected true or false");
  doc = good;
  doc["annotations"][0]["note"] = 5;
  refuse(doc, "annotations[0].note", "expected a string");
  doc = good;
  doc["annotations"][2]["trial"] = 0;
  refuse(doc, "annotations[2].trial", "trial 0 is annotated twice (also annotations[0])");
  doc["annotations"][2]["trial"] = 2.5;
  refuse(doc, "annotations[2].trial", "expected an integer");
  doc["annotations"][2]["trial"] = 1e10;
  refuse(doc, "annotations[2].trial", "expected an integer");
  doc["annotations"][2]["trial"] = 4294967296LL;
  refuse(doc, "annotations[2].trial", "out of range");
  doc["annotations"][2].erase("trial");
  refuse(doc, "annotations[2].trial", "missing");
  doc = good;
  doc["annotations"][1] = 1;
  refuse(doc, "annotations[1]", "expected an object");
  doc = good;
  doc["annotations"] = {{"trial", 1}};
  refuse(doc, "annotations", "expected an array");
  doc = good;
  doc.erase("annotations");
  refuse(doc, "annotations", "missing");
  doc = good;
  doc["format"] = "actuate-project";
  refuse(doc, "format", "not \"actuate-annotations\"");
  doc = good;
  doc["version"] = 2;
  refuse(doc, "version", "newer than this actuate reads (1)");
  doc = good;
  doc["labels"] = nlohmann::json::array();
  refuse(doc, "labels", "unknown key");

  // A time beyond a double (JSON holds no NaN or infinity): refused with its line.
  writeText(file, "{\"format\": \"actuate-annotations\", \"version\": 1,\n\"annotations\": "
                  "[{\"trial\": 1,\n\"actuation_time\": 1e999}]}");
  const std::string e = errorOf([&] { readAnnotationsFile(file); });
  EXPECT_NE(e.find(file.string() + ":3"), std::string::npos) << e;
  // A missing file names it.
  EXPECT_NE(errorOf([&] { readAnnotationsFile(dir / "absent.json"); }).find("absent.json"),
            std::string::npos);

  // The writer refuses what the reader would: a non-finite time, an onset with actuated false.
  Annotations bad;
  TrialAnnotation a;
  a.trial = 4;
  a.touches["f1"] = std::numeric_limits<double>::quiet_NaN();
  bad[4] = a;
  const std::string w1 = errorOf([&] { writeAnnotationsFile(bad, dir / "w.json"); });
  EXPECT_NE(w1.find("annotations[0].touches.f1: is not finite"), std::string::npos) << w1;
  a.touches.clear();
  a.actuated = false;
  a.actuationTime = 2.0;
  bad[4] = a;
  const std::string w2 = errorOf([&] { writeAnnotationsFile(bad, dir / "w.json"); });
  EXPECT_NE(w2.find("annotations[0].actuation_time"), std::string::npos) << w2;
  EXPECT_FALSE(fs::exists(dir / "w.json"));
}

TEST(AnnotationsFile, ProjectRoundTripWithAnnotations) {
  const fs::path dir = scratchFolder();
  Project p;
  p.session = dir / "session";
  p.annotations = everyKey();
  writeProject(p, dir / "p.actuate.json");
  const nlohmann::ordered_json doc =
      nlohmann::ordered_json::parse(readText(dir / "p.actuate.json"));
  ASSERT_TRUE(doc.contains("annotations"));
  EXPECT_EQ(doc.at("annotations").size(), 4u);
  // Where the header puts it: after "transform", before "output".
  std::vector<std::string> keys;
  for (auto it = doc.begin(); it != doc.end(); ++it) keys.push_back(it.key());
  const auto at = std::find(keys.begin(), keys.end(), "annotations");
  ASSERT_NE(at, keys.end());
  EXPECT_EQ(*(at - 1), "transform");
  EXPECT_EQ(*(at + 1), "output");
  const Project read = readProject(dir / "p.actuate.json");
  EXPECT_EQ(read.annotations, p.annotations);
  // The same objects as the annotations file holds.
  writeAnnotationsFile(p.annotations, dir / "a.json");
  EXPECT_EQ(nlohmann::ordered_json::parse(readText(dir / "a.json")).at("annotations"),
            doc.at("annotations"));
}

TEST(AnnotationsFile, AProjectWithoutAnnotationsWritesNoKey) {
  const fs::path dir = scratchFolder();
  Project p;
  p.session = dir / "session";
  writeProject(p, dir / "p.actuate.json");
  EXPECT_FALSE(nlohmann::json::parse(readText(dir / "p.actuate.json")).contains("annotations"));
  EXPECT_TRUE(readProject(dir / "p.actuate.json").annotations.empty());
}

TEST(AnnotationsFile, ProjectReadsAnnotationsAndRefusesBadOnesNamingTheKey) {
  const fs::path dir = scratchFolder();
  const fs::path file = dir / "p.actuate.json";
  nlohmann::json doc = {{"format", "actuate-project"},
                        {"version", 2},
                        {"session", "session"},
                        {"annotations", goodFile()["annotations"]}};
  writeText(file, doc.dump());
  // Version 2 reads them (an earlier actuate refused the key).
  const Project p = readProject(file);
  ASSERT_EQ(p.annotations.size(), 3u);
  EXPECT_EQ(p.annotations.at(0).actuated, std::optional<bool>(true));
  EXPECT_EQ(p.annotations.at(2).touches.at("f1"), std::optional<double>(1.5));
  EXPECT_FALSE(p.annotations.at(2).touches.at("palm").has_value());
  // An empty array is no annotations.
  doc["annotations"] = nlohmann::json::array();
  writeText(file, doc.dump());
  EXPECT_TRUE(readProject(file).annotations.empty());

  auto refuse = [&](const nlohmann::json& d, const std::string& field,
                    const std::string& problem) {
    writeText(file, d.dump());
    const std::string e = errorOf([&] { readProject(file); });
    EXPECT_NE(e.find("p.actuate.json: " + field + ": "), std::string::npos) << field << ": " << e;
    EXPECT_NE(e.find(problem), std::string::npos) << problem << ": " << e;
  };
  doc["annotations"] = goodFile()["annotations"];
  doc["annotations"][2]["touches"]["palm"] = true;
  refuse(doc, "annotations[2].touches.palm", "expected a time in seconds or false");
  doc["annotations"] = goodFile()["annotations"];
  doc["annotations"][1]["trial"] = 0;
  refuse(doc, "annotations[1].trial", "annotated twice");
  doc["annotations"] = "none";
  refuse(doc, "annotations", "expected an array");
  doc["annotations"] = goodFile()["annotations"];
  doc["version"] = 1;
  refuse(doc, "annotations", "not in a version 1 project");
}

TEST(AnnotationsFile, EventsCsvSaysWhereEachValueCameFromAndOldFilesStillRead) {
  const fs::path dir = scratchFolder();
  const Session session = makeSession();  // arrays f1 and palm
  ASSERT_EQ(session.arrays.size(), 2u);
  DetectionResult result;
  for (int i = 0; i < 3; ++i) {
    TrialDetection t;
    t.trial = i;
    t.touches.resize(2);
    t.touchManual.assign(2, 0);
    result.trials.push_back(t);
  }
  // Trial 0: detected, actuated, f1 touched. Trial 1: manual actuation, palm touch set by hand.
  // Trial 2: excluded, a manual "no touch" on f1.
  result.trials[0].actuated = true;
  result.trials[0].actuationTime = 1.25;
  result.trials[0].touches[0].touched = true;
  result.trials[0].touches[0].time = 0.5;
  result.trials[1].actuated = true;
  result.trials[1].actuationTime = 2.75;
  result.trials[1].actuatedManual = true;
  result.trials[1].touches[1].touched = true;
  result.trials[1].touches[1].time = 2.5;
  result.trials[1].touchManual[1] = 1;
  result.trials[2].excluded = true;
  result.trials[2].touchManual[0] = 1;
  writeEventsCsv(session, result, dir / "events.csv");
  const std::vector<std::string> lines = readLines(dir / "events.csv");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0],
            "trial,actuated,actuation_time,touch_f1,touch_palm,actuated_source,touch_f1_source,"
            "touch_palm_source,excluded");
  EXPECT_EQ(lines[1], "0,1,1.25,0.5,,detected,detected,detected,0");
  EXPECT_EQ(lines[2], "1,1,2.75,,2.5,manual,detected,manual,0");
  EXPECT_EQ(lines[3], "2,0,,,,detected,manual,detected,1");

  const DetectionResult read = readEventsCsv(session, dir / "events.csv");
  ASSERT_EQ(read.trials.size(), 3u);
  EXPECT_FALSE(read.trials[0].actuatedManual);
  EXPECT_TRUE(read.trials[1].actuatedManual);
  EXPECT_EQ(read.trials[1].touchManual, (std::vector<char>{0, 1}));
  EXPECT_EQ(read.trials[2].touchManual, (std::vector<char>{1, 0}));
  EXPECT_FALSE(read.trials[1].excluded);
  EXPECT_TRUE(read.trials[2].excluded);
  EXPECT_EQ(read.trials[1].touches[1].time, 2.5);

  // A file of the earlier layout (no source columns): all detected, none excluded.
  writeLines(dir / "old.csv", {"trial,actuated,actuation_time,touch_f1,touch_palm",
                               "0,1,1.25,0.5,", "1,0,,,2.5"});
  const DetectionResult old = readEventsCsv(session, dir / "old.csv");
  ASSERT_EQ(old.trials.size(), 2u);
  EXPECT_TRUE(old.trials[0].actuated);
  EXPECT_EQ(old.trials[1].touches[1].time, 2.5);
  for (const auto& t : old.trials) {
    EXPECT_FALSE(t.actuatedManual);
    EXPECT_FALSE(t.excluded);
    EXPECT_EQ(t.touchManual, (std::vector<char>{0, 0}));
  }

  // Half the new columns, or a bad value in one, is refused naming the column.
  writeLines(dir / "half.csv",
             {"trial,actuated,actuation_time,touch_f1,touch_palm,actuated_source,excluded",
              "0,1,1.25,0.5,,manual,0"});
  const std::string half = errorOf([&] { readEventsCsv(session, dir / "half.csv"); });
  EXPECT_NE(half.find("touch_f1_source"), std::string::npos) << half;
  setCsvField(dir / "events.csv", 2, "actuated_source", "hand");
  const std::string bad = errorOf([&] { readEventsCsv(session, dir / "events.csv"); });
  EXPECT_NE(bad.find("actuated_source"), std::string::npos) << bad;
  EXPECT_NE(bad.find("expected manual or detected"), std::string::npos) << bad;
}

}  // namespace actuate::test
