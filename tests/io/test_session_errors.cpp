// Every rule of the recorded-session format, broken one at a time in an otherwise valid session:
// the reader refuses it with a message naming the file, the line or key, and the problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <sndfile.h>

#include "SessionTestUtil.h"

namespace actuate::test {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

class SessionErrors : public ::testing::Test {
 protected:
  // One valid session written for all tests; each test breaks a copy of it (copies are cheaper
  // than writes, which sync every file to disk).
  static void TearDownTestSuite() { fs::remove_all(pristine_); }

  static void SetUpTestSuite() {
    // Per process: CTest runs each test case in its own process, in parallel.
    pristine_ = fs::path(ACTUATE_TEST_WORK_DIR) / ("SessionErrors.pristine." + std::to_string(getpid()));
    fs::remove_all(pristine_);
    writeSession(makeSession(), pristine_);
  }

  void SetUp() override {
    folder_ = scratchFolder();
    restore();
  }

  void restore() {
    fs::remove_all(folder_);
    fs::copy(pristine_, folder_, fs::copy_options::recursive);
  }

  fs::path file(const std::string& name) const { return folder_ / name; }

  // Reads the session and checks that the error begins with the full path of `name` followed by
  // `where` (":LINE: COLUMN" or ": KEY") and contains `problem`.
  void expectError(const std::string& name, const std::string& where, const std::string& problem) {
    const std::string message = readError(folder_);
    EXPECT_THAT(message, ::testing::StartsWith(file(name).string() + where)) << message;
    EXPECT_THAT(message, HasSubstr(problem)) << message;
  }

  void editManifest(const std::function<void(Json&)>& edit) {
    editJson(file("session.json"), edit);
  }

  // Runs `edit` on a fresh valid session, then expects the error.
  void expectAfter(const std::function<void()>& edit, const std::string& name,
                   const std::string& where, const std::string& problem) {
    SCOPED_TRACE(where + " " + problem);
    restore();
    edit();
    expectError(name, where, problem);
  }

  void editLines(const std::string& name,
                 const std::function<void(std::vector<std::string>&)>& edit) {
    auto lines = readLines(file(name));
    edit(lines);
    writeLines(file(name), lines);
  }

  // Removes a column (by header name) from every line of a CSV file.
  void dropColumn(const std::string& name, const std::string& column) {
    editLines(name, [&](auto& lines) {
      const auto header = splitCsv(lines[0]);
      const auto at = std::find(header.begin(), header.end(), column) - header.begin();
      for (auto& line : lines) {
        auto fields = splitCsv(line);
        fields.erase(fields.begin() + at);
        line = joinCsv(fields);
      }
    });
  }

  void writeWavAs(int format) {
    SF_INFO info{};
    info.samplerate = 8000;
    info.channels = 1;
    info.format = format;
    ASSERT_TRUE(sf_format_check(&info));
    SNDFILE* out = sf_open(file("audio.wav").c_str(), SFM_WRITE, &info);
    ASSERT_NE(out, nullptr) << sf_strerror(nullptr);
    std::vector<float> samples(48000, 0.25f);
    sf_writef_float(out, samples.data(), static_cast<sf_count_t>(samples.size()));
    sf_close(out);
  }

  static fs::path pristine_;
  fs::path folder_;
};

fs::path SessionErrors::pristine_;

// ---- session.json ----------------------------------------------------------------------------

TEST_F(SessionErrors, MissingFolderOrManifest) {
  EXPECT_THAT(readError(folder_ / "nowhere"), HasSubstr("nowhere: session folder not found"));
  fs::remove(file("session.json"));
  expectError("session.json", ": ", "file not found");
}

TEST_F(SessionErrors, JsonSyntaxErrorNamesTheLine) {
  writeText(file("session.json"),
            "{\n  \"format\": \"audio-tactile-session\",\n  \"version\": 1,,\n}\n");
  expectError("session.json", ":3: ", "invalid JSON");
  writeText(file("session.json"), "");
  expectError("session.json", ":1: ", "invalid JSON");
  writeText(file("session.json"), "[1, 2]");
  expectError("session.json", ": ", "expected a JSON object at the top level");
}

TEST_F(SessionErrors, MissingRequiredKey) {
  const std::pair<std::function<void(Json&)>, std::string> cases[] = {
      {[](Json& d) { d.erase("format"); }, "format"},
      {[](Json& d) { d.erase("version"); }, "version"},
      {[](Json& d) { d.erase("behavior"); }, "behavior"},
      {[](Json& d) { d.erase("tactile"); }, "tactile"},
      {[](Json& d) { d["tactile"].erase("arrays"); }, "tactile.arrays"},
      {[](Json& d) { d["tactile"]["arrays"][1].erase("pitch"); }, "tactile.arrays[1].pitch"},
      {[](Json& d) { d["tactile"]["arrays"][0].erase("name"); }, "tactile.arrays[0].name"},
      {[](Json& d) { d["tactile"].erase("localization_arrays"); }, "tactile.localization_arrays"},
      {[](Json& d) { d["tactile"].erase("actuation_array"); }, "tactile.actuation_array"},
  };
  for (const auto& [edit, key] : cases)
    expectAfter([&] { editManifest(edit); }, "session.json", ": " + key + ": ",
                "missing required key");
}

TEST_F(SessionErrors, WrongType) {
  expectAfter([&] { editManifest([](Json& d) { d["tactile"]["arrays"][1]["rows"] = "3"; }); },
              "session.json",
              ": tactile.arrays[1].rows: ", "expected an integer, found string \"3\"");
  expectAfter([&] { editManifest([](Json& d) { d["version"] = "1"; }); }, "session.json",
              ": version: ", "expected a number, found string");
  expectAfter([&] { editManifest([](Json& d) { d["audio"]["channel"] = 0.5; }); }, "session.json",
              ": audio.channel: ", "expected an integer, found number 0.5");
  expectAfter([&] { editManifest([](Json& d) { d["tactile"] = Json::array(); }); }, "session.json",
              ": tactile: ", "expected an object, found array");
  expectAfter([&] { editManifest([](Json& d) { d["notes"] = 3; }); }, "session.json",
              ": notes: ", "expected a string, found number 3");
}

TEST_F(SessionErrors, FormatAndVersion) {
  expectAfter([&] { editManifest([](Json& d) { d["format"] = "audio-session"; }); }, "session.json",
              ": format: ", "'audio-session' is not \"audio-tactile-session\"");
  expectAfter([&] { editManifest([](Json& d) { d["version"] = 2; }); }, "session.json",
              ": version: ", "version 2 is newer than this reader supports (1)");
  expectAfter([&] { editManifest([](Json& d) { d["version"] = 3.1; }); }, "session.json",
              ": version: ", "version 3.1 is newer than this reader supports (1)");
  expectAfter([&] { editManifest([](Json& d) { d["version"] = 0; }); }, "session.json",
              ": version: ", "not a valid version");
}

TEST_F(SessionErrors, Behavior) {
  editManifest([](Json& d) { d["behavior"] = "grip"; });
  expectError("session.json", ": behavior: ", "'grip' is neither \"squeeze\" nor \"press\"");
}

TEST_F(SessionErrors, Arrays) {
  const auto arrays = [&](const std::function<void(Json&)>& edit) {
    return [=] { editManifest([&](Json& d) { edit(d["tactile"]["arrays"]); }); };
  };
  expectAfter(arrays([](Json& a) { a = Json::array(); }), "session.json",
              ": tactile.arrays: ", "no arrays");
  expectAfter(arrays([](Json& a) { a[1]["name"] = "f1"; }), "session.json",
              ": tactile.arrays[1].name: ", "duplicate array name 'f1'");
  expectAfter(arrays([](Json& a) { a[0]["rows"] = 0; }), "session.json",
              ": tactile.arrays[0].rows: ", "0 is not a size from 1 to 1024");
  expectAfter(arrays([](Json& a) { a[1]["cols"] = 2000; }), "session.json",
              ": tactile.arrays[1].cols: ", "2000 is not a size from 1 to 1024");
  expectAfter(arrays([](Json& a) { a[1]["cols"] = -2; }), "session.json",
              ": tactile.arrays[1].cols: ", "-2 is not a size");
  expectAfter(arrays([](Json& a) { a[1]["pitch"] = {0.004}; }), "session.json",
              ": tactile.arrays[1].pitch: ", "expected 2 positive numbers");
  expectAfter(arrays([](Json& a) {
                a[0]["pitch"] = {0.004, 0};
              }),
              "session.json",
              ": tactile.arrays[0].pitch: ", "expected 2 positive numbers [x, y], found [0.004,0]");
  expectAfter(arrays([](Json& a) { a[0]["pitch"] = 0.004; }), "session.json",
              ": tactile.arrays[0].pitch: ", "expected 2 positive numbers");
  expectAfter(arrays([](Json& a) { a[0]["name"] = "f,1"; }), "session.json",
              ": tactile.arrays[0].name: ", "comma");
}

TEST_F(SessionErrors, UnknownArraysNamed) {
  expectAfter(
      [&] { editManifest([](Json& d) {
              d["tactile"]["localization_arrays"] = {"f1", "f9"};
            }); },
      "session.json",
      ": tactile.localization_arrays[1]: ", "unknown array 'f9' (tactile.arrays has f1, palm)");
  expectAfter([&] { editManifest([](Json& d) { d["tactile"]["actuation_array"] = "f3"; }); },
              "session.json", ": tactile.actuation_array: ", "unknown array 'f3'");
  expectAfter(
      [&] { editManifest([](Json& d) {
              d["tactile"]["localization_arrays"] = {"f1", "f1"};
            }); },
      "session.json", ": tactile.localization_arrays[1]: ", "listed twice");
}

TEST_F(SessionErrors, PathsMustStayInsideTheFolder) {
  const std::pair<const char*, const char*> keys[] = {{"audio", "file"},
                                                      {"tactile", "file"},
                                                      {"poses", "file"},
                                                      {"trials", "file"},
                                                      {"model", nullptr}};
  for (const auto& [section, key] : keys) {
    const std::string keyPath = key ? std::string(section) + "." + key : section;
    const auto set = [&, section = section, key = key](const std::string& value) {
      return [&, section, key, value] {
        editManifest([&](Json& d) { (key ? d[section][key] : d[section]) = value; });
      };
    };
    expectAfter(set("/tmp/x.csv"), "session.json", ": " + keyPath + ": ",
                "'/tmp/x.csv' is an absolute path");
    expectAfter(set("../x.csv"), "session.json", ": " + keyPath + ": ",
                "'../x.csv' leaves the session folder");
    expectAfter(set("a/../../x.csv"), "session.json", ": " + keyPath + ": ",
                "'a/../../x.csv' leaves the session folder");
    expectAfter(set(""), "session.json", ": " + keyPath + ": ", "empty path");
  }
}

TEST_F(SessionErrors, AudioChannel) {
  expectAfter([&] { editManifest([](Json& d) { d["audio"]["channel"] = -1; }); }, "session.json",
              ": audio.channel: ", "channel -1 is negative");
  expectAfter([&] { editManifest([](Json& d) { d["audio"]["channel"] = 1; }); }, "session.json",
              ": audio.channel: ", "channel 1 does not exist: audio.wav has 1 channel (0)");
}

// ---- tactile.csv -----------------------------------------------------------------------------

TEST_F(SessionErrors, TactileHeader) {
  expectAfter([&] { dropColumn("tactile.csv", "f1_3"); }, "tactile.csv",
              ":1: ", "missing column f1_3");
  expectAfter([&] { dropColumn("tactile.csv", "t"); }, "tactile.csv", ":1: ", "missing column t");
  expectAfter([&] { setCsvField(file("tactile.csv"), 1, "f1_5", "f9_5"); }, "tactile.csv",
              ":1: f9_5: ", "unknown column");
  expectAfter([&] { setCsvField(file("tactile.csv"), 1, "f1_5", "pressure"); }, "tactile.csv",
              ":1: pressure: ", "unknown column");
  expectAfter([&] { setCsvField(file("tactile.csv"), 1, "f1_5", "f1_6"); }, "tactile.csv",
              ":1: f1_6: ", "array f1 has 6 cells (f1_0 to f1_5)");
  expectAfter([&] { setCsvField(file("tactile.csv"), 1, "palm_0", "f1_0"); }, "tactile.csv",
              ":1: f1_0: ", "duplicate column");
  expectAfter(
      [&] {
        editLines("tactile.csv", [](auto& lines) {
          for (auto& line : lines) line += ",";
        });
      },
      "tactile.csv", ":1: ", "column 14 has an empty name (a trailing comma?)");
}

TEST_F(SessionErrors, TactileFieldCounts) {
  expectAfter(
      [&] { editLines("tactile.csv", [](auto& l) { l[6] = l[6].substr(0, l[6].rfind(',')); }); },
      "tactile.csv", ":7: ", "too few fields: 12, but the header has 13 columns");
  expectAfter([&] { editLines("tactile.csv", [](auto& l) { l[8] += ",1"; }); }, "tactile.csv",
              ":9: ", "too many fields: 14, but the header has 13 columns");
}

TEST_F(SessionErrors, TactileValues) {
  const std::pair<const char*, const char*> cases[] = {
      {"abc", "'abc' is not a number"},
      {"1.5x", "'1.5x' is not a number"},
      {"nan", "'nan' is not a finite number"},
      {"-inf", "'-inf' is not a finite number"},
      {"Infinity", "'Infinity' is not a finite number"},
      {"1e999", "'1e999' is out of range"},
      {"", "empty value"},
      {"0x10", "'0x10' is not a number"},
  };
  for (const auto& [value, problem] : cases)
    expectAfter([&] { setCsvField(file("tactile.csv"), 7, "f1_3", value); }, "tactile.csv",
                ":7: f1_3: ", problem);
}

TEST_F(SessionErrors, TactileRowsAndTimes) {
  expectAfter([&] { writeText(file("tactile.csv"), ""); }, "tactile.csv",
              ":1: ", "empty file: no header row");
  expectAfter([&] { editLines("tactile.csv", [](auto& l) { l.resize(1); }); }, "tactile.csv", ": ",
              "no data rows after the header");
  expectAfter([&] { setCsvField(file("tactile.csv"), 8, "t", "0.05"); }, "tactile.csv",
              ":8: t: ", "time 0.05 is not after that of line 7 (0.05): t must strictly increase");
  expectAfter([&] { setCsvField(file("tactile.csv"), 8, "t", "0.01"); }, "tactile.csv",
              ":8: t: ", "is not after that of line 7");
  expectAfter([&] { setCsvField(file("tactile.csv"), 2, "t", "-0.01"); }, "tactile.csv",
              ":2: t: ", "negative time -0.01");
  expectAfter([&] { fs::remove(file("tactile.csv")); }, "tactile.csv", ": ", "file not found");
}

// ---- poses.csv -------------------------------------------------------------------------------
// Lines 2 to 5: 0 f1, 0 palm, 0.02 f1, 0.04 f1.

TEST_F(SessionErrors, PosesHeader) {
  expectAfter([&] { dropColumn("poses.csv", "qw"); }, "poses.csv", ":1: ", "missing column qw");
  expectAfter([&] { setCsvField(file("poses.csv"), 1, "z", "speed"); }, "poses.csv",
              ":1: speed: ", "unknown column (expected t, frame, x, y, z, qx, qy, qz, qw)");
  expectAfter([&] { setCsvField(file("poses.csv"), 1, "z", "x"); }, "poses.csv",
              ":1: x: ", "duplicate column");
}

TEST_F(SessionErrors, PosesRows) {
  expectAfter([&] { editLines("poses.csv", [](auto& l) { l[3] += ",0"; }); }, "poses.csv",
              ":4: ", "too many fields: 10, but the header has 9 columns");
  expectAfter([&] { setCsvField(file("poses.csv"), 4, "x", "left"); }, "poses.csv",
              ":4: x: ", "'left' is not a number");
  expectAfter([&] { setCsvField(file("poses.csv"), 4, "qz", "NaN"); }, "poses.csv",
              ":4: qz: ", "'NaN' is not a finite number");
  expectAfter(
      [&] {
        for (const char* q : {"qx", "qy", "qz", "qw"}) setCsvField(file("poses.csv"), 4, q, "0");
      },
      "poses.csv", ":4: qx,qy,qz,qw: ", "zero quaternion");
  expectAfter([&] { setCsvField(file("poses.csv"), 4, "t", "0"); }, "poses.csv",
              ":4: t: ", "time 0 of frame f1 is not after that of its previous row (line 2, 0)");
  expectAfter([&] { setCsvField(file("poses.csv"), 2, "t", "-1"); }, "poses.csv",
              ":2: t: ", "negative time -1");
  expectAfter([&] { writeText(file("poses.csv"), ""); }, "poses.csv", ":1: ", "empty file");
}

TEST_F(SessionErrors, PosesEveryArrayNeedsRows) {
  editLines("poses.csv", [](auto& lines) {
    lines.erase(
        std::remove_if(lines.begin(), lines.end(),
                       [](const std::string& l) { return l.find(",palm,") != std::string::npos; }),
        lines.end());
  });
  expectError("poses.csv", ": frame: ", "no rows for array palm");
}

// ---- trials.csv ------------------------------------------------------------------------------
// Line 2: 0,1.2,2,2,3   line 3: 1,4.1,4.8,4.8,5.6   recording: 6 s.

TEST_F(SessionErrors, TrialsHeader) {
  expectAfter([&] { dropColumn("trials.csv", "actuate_start"); }, "trials.csv",
              ":1: ", "missing column actuate_start");
  expectAfter([&] { setCsvField(file("trials.csv"), 1, "trial", "notes"); }, "trials.csv",
              ":1: notes: ", "unknown column");
  expectAfter([&] { editLines("trials.csv", [](auto& l) { l.resize(1); }); }, "trials.csv", ": ",
              "no trials");
  expectAfter([&] { editLines("trials.csv", [](auto& l) { l[1] += ",9"; }); }, "trials.csv",
              ":2: ", "too many fields");
}

TEST_F(SessionErrors, TrialNumbers) {
  expectAfter([&] { setCsvField(file("trials.csv"), 3, "trial", "1.5"); }, "trials.csv",
              ":3: trial: ", "'1.5' is not an integer");
  expectAfter([&] { setCsvField(file("trials.csv"), 3, "trial", "one"); }, "trials.csv",
              ":3: trial: ", "'one' is not a number");
  expectAfter([&] { setCsvField(file("trials.csv"), 3, "trial", "0"); }, "trials.csv",
              ":3: trial: ", "trial 0 appears twice");
}

TEST_F(SessionErrors, TrialStageOrder) {
  expectAfter([&] { setCsvField(file("trials.csv"), 2, "localize_end", "1.2"); }, "trials.csv",
              ":2: localize_end: ", "localize_end (1.2) must be after localize_start (1.2)");
  expectAfter([&] { setCsvField(file("trials.csv"), 2, "actuate_start", "1.9"); }, "trials.csv",
              ":2: actuate_start: ", "actuate_start (1.9) must not be before localize_end (2)");
  expectAfter([&] { setCsvField(file("trials.csv"), 3, "actuate_end", "4.7"); }, "trials.csv",
              ":3: actuate_end: ", "actuate_end (4.7) must be after actuate_start (4.8)");
  expectAfter([&] { setCsvField(file("trials.csv"), 3, "localize_start", "2.9"); }, "trials.csv",
              ":3: localize_start: ",
              "trial 1 starts at 2.9 s, before trial 0 ends (3 s): overlaps trial 0");
}

TEST_F(SessionErrors, TrialsInsideTheRecording) {
  expectAfter([&] { setCsvField(file("trials.csv"), 3, "actuate_end", "7.5"); }, "trials.csv",
              ":3: actuate_end: ", "7.5 s is outside the recording (0 to 6 s)");
  expectAfter([&] { setCsvField(file("trials.csv"), 2, "localize_start", "-0.5"); }, "trials.csv",
              ":2: localize_start: ", "-0.5 s is outside the recording (0 to 6 s)");
}

// ---- audio.wav -------------------------------------------------------------------------------

TEST_F(SessionErrors, WavMissingOrNotAWav) {
  expectAfter([&] { fs::remove(file("audio.wav")); }, "audio.wav", ": ", "file not found");
  expectAfter([&] { writeText(file("audio.wav"), "this is not a sound file at all, just text\n"); },
              "audio.wav", ": ", "not a readable RIFF/WAVE file");
  expectAfter([&] { writeWavAs(SF_FORMAT_AIFF | SF_FORMAT_PCM_16); }, "audio.wav", ": ",
              "not a RIFF/WAVE file: it is AIFF");
  expectAfter(
      [&] {
        fs::create_directory(file("sub.wav"));
        editManifest([](Json& d) { d["audio"]["file"] = "sub.wav"; });
      },
      "sub.wav", ": ", "is a folder, not a file");
}

TEST_F(SessionErrors, WavSampleFormats) {
  const std::pair<int, const char*> cases[] = {
      {SF_FORMAT_PCM_U8, "Unsigned 8 bit PCM"},
      {SF_FORMAT_ULAW, "U-Law"},
      {SF_FORMAT_DOUBLE, "64 bit float"},
      {SF_FORMAT_PCM_32, "Signed 32 bit PCM"},
  };
  for (const auto& [subtype, name] : cases)
    expectAfter([&] { writeWavAs(SF_FORMAT_WAV | subtype); }, "audio.wav", ": ",
                std::string("WAV that is not PCM 16/24-bit or 32-bit float: ") + name);
}

TEST_F(SessionErrors, WavFloatAndWavexAreAccepted) {
  writeWavAs(SF_FORMAT_WAVEX | SF_FORMAT_PCM_24);
  EXPECT_EQ(readSession(folder_).audio.encoding, "pcm24");
  writeWavAs(SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  EXPECT_EQ(readSession(folder_).audio.samples[100], 0.25f);
}

// ---- ground_truth.json -----------------------------------------------------------------------

TEST_F(SessionErrors, GroundTruth) {
  const auto truth = [&](const std::function<void(Json&)>& edit) {
    return [=] { editJson(file("ground_truth.json"), edit); };
  };
  expectAfter([&] { writeText(file("ground_truth.json"), "{\n  \"model_from_robot\": [\n}"); },
              "ground_truth.json", ":3: ", "invalid JSON");
  expectAfter(truth([](Json& d) { d["model_from_robot"].erase(3); }), "ground_truth.json",
              ": model_from_robot: ", "expected 4 rows of 4 numbers");
  expectAfter(truth([](Json& d) { d["model_from_robot"][1][2] = "x"; }), "ground_truth.json",
              ": model_from_robot[1][2]: ", "expected a number, found string");
  expectAfter(truth([](Json& d) { d["model_from_robot"][3][0] = 1; }), "ground_truth.json",
              ": model_from_robot[3]: ", "last row");
  expectAfter(truth([](Json& d) {
                d["functional_point"] = {1, 2};
              }),
              "ground_truth.json", ": functional_point: ", "expected an array of 3 numbers");
  expectAfter(truth([](Json& d) { d.erase("functional_radius"); }), "ground_truth.json",
              ": functional_radius: ", "missing required key");
  expectAfter(truth([](Json& d) { d["trials"][1]["actuated"] = "yes"; }), "ground_truth.json",
              ": trials[1].actuated: ", "expected true or false");
  expectAfter(truth([](Json& d) { d["trials"][0]["touched"][1] = "f9"; }), "ground_truth.json",
              ": trials[0].touched[1]: ", "unknown array 'f9'");
  expectAfter(truth([](Json& d) { d["trials"][1]["trial"] = 5; }), "ground_truth.json",
              ": trials[1].trial: ", "trial 5 is not in trials.csv");
  expectAfter(truth([](Json& d) {
                d["trials"][0]["contacts"]["palm"] = {1, 2};
              }),
              "ground_truth.json", ": trials[0].contacts.palm: ", "expected an array of 3 numbers");
  expectAfter(truth([](Json& d) { d["trials"][0]["actuation_time"] = "soon"; }),
              "ground_truth.json", ": trials[0].actuation_time: ", "expected a number");
}

}  // namespace
}  // namespace actuate::test
