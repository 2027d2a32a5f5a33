// Manual annotations through actuate-cli (issue 17): `process --annotations FILE` on the
// simulated drill session flips one trial's actuation, excludes one, removes one touch and adds
// one. The ground truth is the default run (processedFolder()) with those four edits applied by
// hand: events.csv must hold exactly that, the clouds exactly the points it implies, report.json
// the counts; `process --project P` with the same annotations in P gives the same bytes; a bad
// file is refused naming it and the key.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "CliTestSupport.h"

namespace actuate::test {

namespace {

// events.csv as rows of fields by column name, one row per trial id.
struct Events {
  std::vector<std::string> header;
  std::map<int, std::vector<std::string>> rows;  // by trial id
  std::map<int, std::string> lines;              // the row as written
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  }
  const std::string& at(int trial, const std::string& name) const {
    return rows.at(trial).at(col(name));
  }
};

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields(1);
  for (char c : line) {
    if (c == ',')
      fields.emplace_back();
    else
      fields.back() += c;
  }
  return fields;
}

Events readEvents(const fs::path& file) {
  Events e;
  std::istringstream in(readText(file));
  std::string line;
  std::getline(in, line);
  e.header = splitCsv(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    auto fields = splitCsv(line);
    EXPECT_EQ(fields.size(), e.header.size()) << line;
    const int trial = std::stoi(fields.at(0));
    e.rows[trial] = fields;
    e.lines[trial] = line;
  }
  return e;
}

// An event cloud PLY as process writes it (binary little-endian; x y z float64, trial and array
// int32, time float64), read from its header's property list.
struct CloudPoints {
  std::vector<Eigen::Vector3d> xyz;
  std::vector<int> trial, array;
};

CloudPoints readCloud(const fs::path& file) {
  const std::string text = readText(file);
  const std::string header = plyHeader(file);
  EXPECT_NE(header.find("format binary_little_endian"), std::string::npos) << file;
  std::istringstream lines(header);
  std::string line;
  std::size_t count = 0, stride = 0;
  bool inVertex = false;  // PCL writes an empty face element after the vertices
  std::map<std::string, std::pair<std::size_t, std::string>> props;  // name -> offset, type
  while (std::getline(lines, line)) {
    std::istringstream w(line);
    std::string word, type, name;
    w >> word;
    if (word == "element") {
      std::size_t n = 0;
      w >> name >> n;
      inVertex = name == "vertex";
      if (inVertex) count = n;
    } else if (word == "property" && inVertex) {
      w >> type >> name;
      props[name] = {stride, type};
      stride += type == "double" || type == "float64" ? 8 : 4;
    }
  }
  CloudPoints c;
  EXPECT_EQ(text.size(), header.size() + count * stride) << file;
  if (text.size() < header.size() + count * stride) return c;
  auto get = [&](std::size_t i, const std::string& name, auto v) {
    std::memcpy(&v, text.data() + header.size() + i * stride + props.at(name).first, sizeof v);
    return v;
  };
  for (std::size_t i = 0; i < count; ++i) {
    c.xyz.emplace_back(get(i, "x", 0.0), get(i, "y", 0.0), get(i, "z", 0.0));
    c.trial.push_back(get(i, "trial", std::int32_t{}));
    c.array.push_back(get(i, "array", std::int32_t{}));
  }
  return c;
}

std::multiset<int> trialsOf(const CloudPoints& c) { return {c.trial.begin(), c.trial.end()}; }

// Robot-frame position of a trial's single point in an A cloud (process writes them mapped by
// the run's transform, which the annotations change: T's points differ).
std::optional<Eigen::Vector3d> robotPoint(const CloudPoints& c, int trial,
                                          const Eigen::Matrix4d& modelFromRobot) {
  for (std::size_t i = 0; i < c.trial.size(); ++i)
    if (c.trial[i] == trial)
      return Eigen::Vector3d((modelFromRobot.inverse() * c.xyz[i].homogeneous()).head<3>());
  return std::nullopt;
}

struct TrialTimes {
  double localizeStart = 0, localizeEnd = 0, actuateStart = 0;
};

std::map<int, TrialTimes> readTrials(const fs::path& session) {
  std::istringstream in(readText(session / "trials.csv"));
  std::string line;
  std::getline(in, line);
  const auto header = splitCsv(line);
  auto col = [&](const char* n) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), n) - header.begin());
  };
  std::map<int, TrialTimes> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = splitCsv(line);
    out[std::stoi(f.at(col("trial")))] = {std::stod(f.at(col("localize_start"))),
                                          std::stod(f.at(col("localize_end"))),
                                          std::stod(f.at(col("actuate_start")))};
  }
  return out;
}

const std::vector<std::string> kArrays = {"f1", "f2", "f3", "palm"};  // the drill's, in order
const std::string kActuation = "f3";  // the drill's actuation array

// The four edits, chosen from the default run so that each changes something: a trial the
// detector called not actuated whose f3 touched is flipped to actuated (A- -> A+); another such
// trial is excluded; a third loses its f3 touch (its A point goes); a fourth gains a touch on an
// array the detector found untouched.
struct Edits {
  int flip = -1, exclude = -1, remove = -1, add = -1;
  std::string addArray;
  double flipTime = 0, addTime = 0;
  nlohmann::json annotations;
};

const Edits& edits() {
  static const Edits e = [] {
    Edits ed;
    const Events base = readEvents(processedFolder() / "events.csv");
    const auto times = readTrials(simulatedSession());
    std::vector<int> unactuatedWithA;
    for (const auto& [trial, row] : base.rows)
      if (base.at(trial, "actuated") == "0" && !base.at(trial, "touch_" + kActuation).empty())
        unactuatedWithA.push_back(trial);
    if (unactuatedWithA.size() < 3) return ed;
    ed.flip = unactuatedWithA[0];
    ed.exclude = unactuatedWithA[1];
    ed.remove = unactuatedWithA[2];
    for (const auto& [trial, row] : base.rows) {
      if (trial == ed.flip || trial == ed.exclude || trial == ed.remove) continue;
      for (const auto& a : kArrays)
        if (base.at(trial, "touch_" + a).empty()) {
          ed.add = trial;
          ed.addArray = a;
          break;
        }
      if (ed.add >= 0) break;
    }
    if (ed.add < 0) return ed;
    const TrialTimes& f = times.at(ed.flip);
    ed.flipTime = f.actuateStart + 0.125;
    const TrialTimes& a = times.at(ed.add);
    ed.addTime = a.localizeStart + 0.5 * (a.localizeEnd - a.localizeStart);
    ed.annotations = nlohmann::json::array();
    // Out of id order on purpose: the file's order does not matter.
    ed.annotations.push_back({{"trial", ed.add}, {"touches", {{ed.addArray, ed.addTime}}}});
    ed.annotations.push_back(
        {{"trial", ed.flip}, {"actuated", true}, {"actuation_time", ed.flipTime}});
    ed.annotations.push_back({{"trial", ed.exclude}, {"exclude", true}, {"note", "arm slipped"}});
    ed.annotations.push_back({{"trial", ed.remove}, {"touches", {{kActuation, false}}}});
    return ed;
  }();
  return e;
}

fs::path annotationsFile(const fs::path& dir) {
  const nlohmann::json doc = {
      {"format", "actuate-annotations"}, {"version", 1}, {"annotations", edits().annotations}};
  writeText(dir / "labels.json", doc.dump(2));
  return dir / "labels.json";
}

// `process --annotations` on the drill session, once per test process.
const fs::path& annotatedFolder() {
  static const fs::path out = [] {
    const fs::path dir = workDir() / "annotated";
    fs::create_directories(dir);
    const CliRun run = runCli("process " + quoted(simulatedSession()) + " --quiet --annotations " +
                              quoted(annotationsFile(dir)) + " --save-project " +
                              quoted(dir / "saved.actuate.json") + " --out " +
                              quoted(dir / "out"));
    if (run.exitCode != 0) throw std::runtime_error("process --annotations failed: " + run.err);
    return dir / "out";
  }();
  return out;
}

}  // namespace

TEST(AnnotationsCli, EventsCsvHoldsTheManualValuesAndTheirSources) {
  const Edits& ed = edits();
  ASSERT_GE(ed.add, 0) << "the default run has no trials to edit as this test needs";
  const Events base = readEvents(processedFolder() / "events.csv");
  const Events got = readEvents(annotatedFolder() / "events.csv");
  EXPECT_EQ(got.header, base.header);
  ASSERT_EQ(got.rows.size(), base.rows.size());
  for (const auto& [trial, line] : base.lines) {
    if (trial == ed.flip || trial == ed.exclude || trial == ed.remove || trial == ed.add) continue;
    EXPECT_EQ(got.lines.at(trial), line) << "trial " << trial << " has no annotation";
  }
  auto expectSources = [&](int trial, const std::string& manualColumn) {
    for (const std::string& c : got.header) {
      if (c.size() > 7 && c.compare(c.size() - 7, 7, "_source") == 0) {
        EXPECT_EQ(got.at(trial, c), c == manualColumn ? "manual" : "detected")
            << "trial " << trial << " " << c;
      }
    }
  };
  // Flipped: actuated at the given onset, the rest as detected.
  EXPECT_EQ(got.at(ed.flip, "actuated"), "1");
  EXPECT_EQ(std::stod(got.at(ed.flip, "actuation_time")), ed.flipTime);
  for (const auto& a : kArrays)
    EXPECT_EQ(got.at(ed.flip, "touch_" + a), base.at(ed.flip, "touch_" + a)) << a;
  expectSources(ed.flip, "actuated_source");
  EXPECT_EQ(got.at(ed.flip, "excluded"), "0");
  // Excluded: the detector's values, flagged.
  EXPECT_EQ(got.at(ed.exclude, "excluded"), "1");
  expectSources(ed.exclude, "");
  for (const char* c : {"actuated", "actuation_time", "touch_f1", "touch_f2", "touch_f3",
                               "touch_palm"})
    EXPECT_EQ(got.at(ed.exclude, c), base.at(ed.exclude, c)) << c;
  // Touch removed: f3 empty and manual.
  EXPECT_EQ(got.at(ed.remove, "touch_" + kActuation), "");
  EXPECT_NE(base.at(ed.remove, "touch_" + kActuation), "");
  expectSources(ed.remove, "touch_" + kActuation + "_source");
  EXPECT_EQ(got.at(ed.remove, "actuated"), base.at(ed.remove, "actuated"));
  // Touch added: at the given time, manual.
  EXPECT_EQ(std::stod(got.at(ed.add, "touch_" + ed.addArray)), ed.addTime);
  expectSources(ed.add, "touch_" + ed.addArray + "_source");
  EXPECT_EQ(got.at(ed.add, "excluded"), "0");
}

TEST(AnnotationsCli, CloudsChangeExactlyAsTheAnnotationsSay) {
  const Edits& ed = edits();
  ASSERT_GE(ed.add, 0);
  const Events got = readEvents(annotatedFolder() / "events.csv");
  const CloudPoints basePlus = readCloud(processedFolder() / "A_plus.ply");
  const CloudPoints baseMinus = readCloud(processedFolder() / "A_minus.ply");
  const CloudPoints baseT = readCloud(processedFolder() / "T.ply");
  const CloudPoints plus = readCloud(annotatedFolder() / "A_plus.ply");
  const CloudPoints minus = readCloud(annotatedFolder() / "A_minus.ply");
  const CloudPoints tactile = readCloud(annotatedFolder() / "T.ply");

  // What events.csv implies (docs/detection.md): per trial not excluded, one A point when f3
  // touched, in A+ when actuated; one T point per touched array (all four localize).
  std::multiset<int> wantPlus, wantMinus, wantT;
  for (const auto& [trial, row] : got.rows) {
    if (got.at(trial, "excluded") == "1") continue;
    if (!got.at(trial, "touch_" + kActuation).empty())
      (got.at(trial, "actuated") == "1" ? wantPlus : wantMinus).insert(trial);
    for (const auto& a : kArrays)
      if (!got.at(trial, "touch_" + a).empty()) wantT.insert(trial);
  }
  EXPECT_EQ(trialsOf(plus), wantPlus);
  EXPECT_EQ(trialsOf(minus), wantMinus);
  EXPECT_EQ(trialsOf(tactile), wantT);

  // The same as counts against the default run: the flip moves one point from A- to A+; the
  // exclusion and the removed f3 touch take one A- point each; the added touch gives T a point
  // (and an A point when it is f3's). The excluded trial's T points go.
  const int addedA = ed.addArray == kActuation ? 1 : 0;
  const bool addActuated = got.at(ed.add, "actuated") == "1";
  EXPECT_EQ(plus.trial.size(), basePlus.trial.size() + 1 + (addActuated ? addedA : 0));
  EXPECT_EQ(minus.trial.size() + 3, baseMinus.trial.size() + (addActuated ? 0 : addedA));
  const auto excludedT = static_cast<std::size_t>(trialsOf(baseT).count(ed.exclude));
  EXPECT_GE(excludedT, 1u);
  EXPECT_EQ(tactile.trial.size(), baseT.trial.size() - excludedT - 1 + 1);
  EXPECT_EQ(trialsOf(minus).count(ed.flip), 0u);
  EXPECT_EQ(trialsOf(plus).count(ed.flip), 1u);
  EXPECT_EQ(trialsOf(tactile).count(ed.exclude), 0u);
  // The added touch is a point of its array.
  const int addIndex =
      static_cast<int>(std::find(kArrays.begin(), kArrays.end(), ed.addArray) - kArrays.begin());
  bool found = false;
  for (std::size_t i = 0; i < tactile.trial.size(); ++i)
    found = found || (tactile.trial[i] == ed.add && tactile.array[i] == addIndex);
  EXPECT_TRUE(found) << "no T point of trial " << ed.add << " on " << ed.addArray;

  // The flipped trial's point is the one it had in A-: only its side changed. Compared in the
  // robot frame (the annotations change T, so the registration and the written frame move).
  const Eigen::Matrix4d baseT4 =
      matrixFromJson(readJson(processedFolder() / "transform.json").at("matrix"));
  const Eigen::Matrix4d gotT4 =
      matrixFromJson(readJson(annotatedFolder() / "transform.json").at("matrix"));
  const auto before = robotPoint(baseMinus, ed.flip, baseT4);
  const auto after = robotPoint(plus, ed.flip, gotT4);
  ASSERT_TRUE(before && after);
  EXPECT_LT((*before - *after).norm(), 1e-9) << before->transpose() << " / " << after->transpose();
}

TEST(AnnotationsCli, ReportCountsTheAnnotationsAndTheirFile) {
  ASSERT_GE(edits().add, 0);
  const nlohmann::json report = readJson(annotatedFolder() / "report.json");
  const nlohmann::json& a = report.at("annotations");
  EXPECT_EQ(a.at("from"), "file");
  EXPECT_EQ(a.at("path"), fs::absolute(workDir() / "annotated" / "labels.json")
                              .lexically_normal()
                              .string());
  EXPECT_EQ(a.at("trials"), 4);
  EXPECT_EQ(a.at("actuated"), 1);
  EXPECT_EQ(a.at("touches"), 2);
  EXPECT_EQ(a.at("excluded"), 1);
  EXPECT_EQ(a.at("notes"), 1);
  // The flip, the removed and the added touch contradict the detector; the exclusion does not.
  EXPECT_EQ(a.at("disagreements"), 3);
  EXPECT_EQ(report.at("inputs").at("annotations").at("sha256"),
            sha256sum(workDir() / "annotated" / "labels.json"));
  EXPECT_EQ(readJson(processedFolder() / "report.json").at("annotations").at("from"), "none");
  EXPECT_EQ(readJson(processedFolder() / "report.json").at("annotations").at("trials"), 0);
  // The counts of the clouds are the files'.
  EXPECT_EQ(report.at("counts").at("A_plus"),
            readCloud(annotatedFolder() / "A_plus.ply").trial.size());
  // --save-project kept them: the same objects as the file (in id order).
  const nlohmann::json saved = readJson(workDir() / "annotated" / "saved.actuate.json");
  ASSERT_TRUE(saved.contains("annotations"));
  std::vector<int> ids;
  for (const auto& e : saved.at("annotations")) ids.push_back(e.at("trial").get<int>());
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  for (const auto& e : edits().annotations) {
    const auto it = std::find_if(saved.at("annotations").begin(), saved.at("annotations").end(),
                                 [&](const nlohmann::json& s) { return s.at("trial") == e.at("trial"); });
    ASSERT_NE(it, saved.at("annotations").end()) << e;
    EXPECT_EQ(*it, e);
  }
}

TEST(AnnotationsCli, ProjectAnnotationsGiveTheSameResultsAsTheFile) {
  ASSERT_GE(edits().add, 0);
  const fs::path dir = testFolder();
  const nlohmann::json project = {{"format", "actuate-project"},
                                  {"version", 2},
                                  {"session", simulatedSession().string()},
                                  {"annotations", edits().annotations}};
  writeText(dir / "p.actuate.json", project.dump(2));
  const CliRun run = runCli("process --quiet --project " + quoted(dir / "p.actuate.json") +
                            " --out " + quoted(dir / "out"));
  ASSERT_EQ(run.exitCode, 0) << run.err;
  for (const char* name : {"events.csv", "T.ply", "A_plus.ply", "A_minus.ply", "density.ply"})
    EXPECT_EQ(sha256sum(dir / "out" / name), sha256sum(annotatedFolder() / name)) << name;
  EXPECT_EQ(readJson(dir / "out" / "transform.json").at("matrix"),
            readJson(annotatedFolder() / "transform.json").at("matrix"));
  const nlohmann::json a = readJson(dir / "out" / "report.json").at("annotations");
  EXPECT_EQ(a.at("from"), "project");
  EXPECT_EQ(a.at("trials"), 4);
  EXPECT_EQ(a.at("disagreements"), 3);

  // `detect --annotations` applies them as process does: the same events.csv.
  const CliRun detect = runCli("detect --quiet " + quoted(simulatedSession()) +
                               " --annotations " + quoted(workDir() / "annotated" / "labels.json") +
                               " --out " + quoted(dir / "detect"));
  ASSERT_EQ(detect.exitCode, 0) << detect.err;
  EXPECT_EQ(readText(dir / "detect" / "events.csv"), readText(annotatedFolder() / "events.csv"));
  EXPECT_NE(detect.out.find("annotations 4 trial(s)"), std::string::npos) << detect.out;
}

TEST(AnnotationsCli, AnnotationsFileReplacesTheProjectsWhole) {
  ASSERT_GE(edits().add, 0);
  const fs::path dir = testFolder();
  const nlohmann::json project = {{"format", "actuate-project"},
                                  {"version", 2},
                                  {"session", simulatedSession().string()},
                                  {"annotations", edits().annotations}};
  writeText(dir / "p.actuate.json", project.dump(2));
  // Only the exclusion, from the file: the project's other three edits are not applied.
  const nlohmann::json file = {{"format", "actuate-annotations"},
                               {"version", 1},
                               {"annotations", {{{"trial", edits().exclude}, {"exclude", true}}}}};
  writeText(dir / "only.json", file.dump());
  const CliRun both = runCli("process --quiet --project " + quoted(dir / "p.actuate.json") +
                             " --annotations " + quoted(dir / "only.json") + " --out " +
                             quoted(dir / "out"));
  ASSERT_EQ(both.exitCode, 0) << both.err;
  EXPECT_NE(both.err.find("--annotations replaces the 4 annotation(s) of the project"),
            std::string::npos)
      << both.err;
  const Events base = readEvents(processedFolder() / "events.csv");
  const Events got = readEvents(dir / "out" / "events.csv");
  for (const auto& [trial, line] : base.lines) {
    if (trial == edits().exclude) continue;
    EXPECT_EQ(got.lines.at(trial), line) << "trial " << trial;
  }
  EXPECT_EQ(got.at(edits().exclude, "excluded"), "1");
  const nlohmann::json a = readJson(dir / "out" / "report.json").at("annotations");
  EXPECT_EQ(a.at("from"), "file");
  EXPECT_EQ(a.at("trials"), 1);
  EXPECT_EQ(a.at("excluded"), 1);
  EXPECT_EQ(a.at("actuated"), 0);
}

TEST(AnnotationsCli, BadAnnotationsAreRefusedNamingTheFileAndTheKey) {
  const fs::path dir = testFolder();
  auto refused = [&](const std::string& command, const fs::path& file,
                     const std::vector<std::string>& parts) {
    const CliRun run = runCli(command);
    EXPECT_NE(run.exitCode, 0) << command;
    EXPECT_NE(run.err.find(file.string()), std::string::npos) << run.err;
    for (const auto& p : parts) EXPECT_NE(run.err.find(p), std::string::npos) << p << ": " << run.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "events.csv")) << "nothing written on a refusal";
  };
  auto write = [&](const std::string& name, const nlohmann::json& annotations) {
    writeText(dir / name, nlohmann::json({{"format", "actuate-annotations"},
                                          {"version", 1},
                                          {"annotations", annotations}})
                              .dump());
    return dir / name;
  };
  const std::string session = quoted(simulatedSession());
  const std::string out = " --out " + quoted(dir / "out");
  // The format: caught by the reader.
  const fs::path typed = write("typed.json", {{{"trial", 1}, {"touches", {{"f1", true}}}}});
  for (const char* cmd : {"process ", "detect "})
    refused(std::string(cmd) + "--quiet " + session + " --annotations " + quoted(typed) + out,
            typed, {"annotations[0].touches.f1", "expected a time in seconds or false"});
  // The session: no such trial, no such array.
  const fs::path trial = write("trial.json", {{{"trial", 999}, {"exclude", true}}});
  refused("process --quiet " + session + " --annotations " + quoted(trial) + out, trial,
          {"annotation of trial 999", "no trial 999"});
  const fs::path array = write("array.json", {{{"trial", 1}, {"touches", {{"f9", 2.0}}}}});
  refused("detect --quiet " + session + " --annotations " + quoted(array) + out, array,
          {"annotation of trial 1", "touches.f9", "no array f9"});
  // In a project: the project file is named.
  const nlohmann::json project = {{"format", "actuate-project"},
                                  {"version", 2},
                                  {"session", simulatedSession().string()},
                                  {"annotations", {{{"trial", 999}, {"exclude", true}}}}};
  writeText(dir / "bad.actuate.json", project.dump());
  refused("process --quiet --project " + quoted(dir / "bad.actuate.json") + out,
          dir / "bad.actuate.json", {"annotation of trial 999"});
  // A file that does not exist.
  const CliRun missing = runCli("process --quiet " + session + " --annotations " +
                                quoted(dir / "absent.json") + out);
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.err.find("absent.json"), std::string::npos) << missing.err;
}

}  // namespace actuate::test
