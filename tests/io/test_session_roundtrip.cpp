// Writing a session and reading it back gives the same session; what the reader accepts beyond
// our own writer's output; pose interpolation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include "SessionTestUtil.h"
#include "io/AudioFile.h"

namespace actuate::test {
namespace {

using ::testing::HasSubstr;

void expectSameSession(const Session& a, const Session& b, double audioTolerance) {
  EXPECT_EQ(a.object, b.object);
  EXPECT_EQ(a.behavior, b.behavior);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.files.audio, b.files.audio);
  EXPECT_EQ(a.files.model, b.files.model);

  EXPECT_EQ(a.audio.sampleRate, b.audio.sampleRate);
  ASSERT_EQ(a.audio.samples.size(), b.audio.samples.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.audio.samples.size(); ++i)
    worst =
        std::max(worst, static_cast<double>(std::fabs(a.audio.samples[i] - b.audio.samples[i])));
  EXPECT_LE(worst, audioTolerance);

  ASSERT_EQ(a.arrays.size(), b.arrays.size());
  for (std::size_t i = 0; i < a.arrays.size(); ++i) {
    EXPECT_EQ(a.arrays[i].name, b.arrays[i].name);
    EXPECT_EQ(a.arrays[i].rows, b.arrays[i].rows);
    EXPECT_EQ(a.arrays[i].cols, b.arrays[i].cols);
    EXPECT_EQ(a.arrays[i].pitchX, b.arrays[i].pitchX);
    EXPECT_EQ(a.arrays[i].pitchY, b.arrays[i].pitchY);
  }
  EXPECT_EQ(a.localizationArrays, b.localizationArrays);
  EXPECT_EQ(a.actuationArray, b.actuationArray);

  EXPECT_EQ(a.tactile.totalCells, b.tactile.totalCells);
  EXPECT_EQ(a.tactile.times, b.tactile.times);    // exact: shortest round-trip text
  EXPECT_EQ(a.tactile.values, b.tactile.values);  // exact to float

  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (const auto& [name, track] : a.poses) {
    const PoseTrack& other = b.poses.at(name);
    ASSERT_EQ(track.size(), other.size()) << name;
    EXPECT_EQ(track.times(), other.times());
    for (std::size_t i = 0; i < track.size(); ++i) {
      EXPECT_LT((track.poses()[i].position - other.poses()[i].position).norm(), 1e-9);
      EXPECT_LT(track.poses()[i].rotation.angularDistance(other.poses()[i].rotation), 1e-9);
    }
  }

  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(a.trials[i].index, b.trials[i].index);
    EXPECT_EQ(a.trials[i].localizeStart, b.trials[i].localizeStart);
    EXPECT_EQ(a.trials[i].localizeEnd, b.trials[i].localizeEnd);
    EXPECT_EQ(a.trials[i].actuateStart, b.trials[i].actuateStart);
    EXPECT_EQ(a.trials[i].actuateEnd, b.trials[i].actuateEnd);
  }

  ASSERT_EQ(a.groundTruth.has_value(), b.groundTruth.has_value());
  if (a.groundTruth) {
    const GroundTruth& x = *a.groundTruth;
    const GroundTruth& y = *b.groundTruth;
    EXPECT_EQ(x.modelFromRobot, y.modelFromRobot);
    EXPECT_EQ(x.functionalPoint, y.functionalPoint);
    EXPECT_EQ(x.functionalRadius, y.functionalRadius);
    ASSERT_EQ(x.trials.size(), y.trials.size());
    for (std::size_t i = 0; i < x.trials.size(); ++i) {
      EXPECT_EQ(x.trials[i].trial, y.trials[i].trial);
      EXPECT_EQ(x.trials[i].actuated, y.trials[i].actuated);
      EXPECT_EQ(x.trials[i].touched, y.trials[i].touched);
      EXPECT_EQ(x.trials[i].contacts, y.trials[i].contacts);
      EXPECT_EQ(x.trials[i].actuationTime, y.trials[i].actuationTime);
      EXPECT_EQ(x.trials[i].touchTime, y.trials[i].touchTime);
    }
  }
}

TEST(SessionRoundTrip, Pcm16) {
  const fs::path folder = scratchFolder();
  const Session written = makeSession();
  writeSession(written, folder);
  const Session read = readSession(folder);
  expectSameSession(written, read, 1.0 / 32768);
  EXPECT_EQ(read.audio.encoding, "pcm16");
  EXPECT_EQ(read.audio.channel, 0);
  EXPECT_EQ(read.audio.channelCount, 1);
  EXPECT_TRUE(read.warnings.empty()) << read.warnings.front();
  // Unknown keys survive, in the file's order.
  EXPECT_EQ(nlohmann::ordered_json::parse(read.unknownManifestKeys),
            nlohmann::ordered_json::parse(written.unknownManifestKeys));
}

TEST(SessionRoundTrip, Pcm24AndFloat32) {
  const Session written = makeSession();
  const std::pair<const char*, double> cases[] = {{"pcm24", 1.0 / 8388608}, {"float32", 0.0}};
  for (const auto& [encoding, tolerance] : cases) {
    SCOPED_TRACE(encoding);
    const fs::path folder = scratchFolder(encoding);
    writeSession(written, folder, {encoding});
    const Session read = readSession(folder);
    expectSameSession(written, read, tolerance);
    EXPECT_EQ(read.audio.encoding, encoding);
  }
}

TEST(SessionRoundTrip, RewriteKeepsUnknownKeysInPlace) {
  const fs::path folder = scratchFolder();
  writeSession(makeSession(), folder);
  const auto manifest = nlohmann::ordered_json::parse(readText(folder / "session.json"));
  EXPECT_EQ(manifest["recorder"]["build"], 7);
  EXPECT_EQ(manifest["audio"]["gain_db"], 12);
  EXPECT_EQ(manifest["tactile"]["arrays"][1]["serial"], "P-1");
  EXPECT_FALSE(manifest["tactile"]["arrays"][0].contains("serial"));
  // Our keys first, in the format page's order, then the unknown ones.
  std::vector<std::string> keys;
  for (const auto& [key, value] : manifest.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "version", "object", "behavior", "audio",
                                            "tactile", "poses", "trials", "notes", "recorder"}));
  // Read and written again: byte for byte the same manifest.
  const fs::path again = scratchFolder("again");
  writeSession(readSession(folder), again);
  EXPECT_EQ(readText(folder / "session.json"), readText(again / "session.json"));
}

TEST(SessionRoundTrip, DeterministicBytes) {
  const Session session = makeSession();
  for (const char* encoding : {"pcm16", "float32"}) {
    SCOPED_TRACE(encoding);
    const fs::path a = scratchFolder(std::string("a") + encoding);
    const fs::path b = scratchFolder(std::string("b") + encoding);
    writeSession(session, a, {encoding});
    writeSession(session, b, {encoding});
    for (const char* file : {"session.json", "audio.wav", "tactile.csv", "poses.csv", "trials.csv",
                             "ground_truth.json"})
      EXPECT_EQ(readText(a / file), readText(b / file)) << file;
    // No temporary files are left behind.
    for (const auto& entry : fs::directory_iterator(a))
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST(SessionRoundTrip, WriterFormatIsTheDocumentedOne) {
  const fs::path folder = scratchFolder();
  writeSession(makeSession(), folder);
  const auto tactile = readLines(folder / "tactile.csv");
  EXPECT_EQ(tactile[0],
            "t,f1_0,f1_1,f1_2,f1_3,f1_4,f1_5,palm_0,palm_1,palm_2,palm_3,palm_4,palm_5");
  EXPECT_THAT(tactile[2], ::testing::StartsWith("0.01,"));
  const auto poses = readLines(folder / "poses.csv");
  EXPECT_EQ(poses[0], "t,frame,x,y,z,qx,qy,qz,qw");
  // Interleaved by time: at t = 0 both frames, f1 (manifest order) first.
  EXPECT_THAT(poses[1], ::testing::StartsWith("0,f1,"));
  EXPECT_THAT(poses[2], ::testing::StartsWith("0,palm,"));
  EXPECT_THAT(poses[3], ::testing::StartsWith("0.02,f1,"));
  EXPECT_EQ(readLines(folder / "trials.csv"),
            (std::vector<std::string>{"trial,localize_start,localize_end,actuate_start,actuate_end",
                                      "0,1.2,2,2,3", "1,4.1,4.8,4.8,5.6"}));
  const std::string manifest = readText(folder / "session.json");
  EXPECT_THAT(manifest, HasSubstr("\"pitch\": [0.0045, 0.0045]"));
  EXPECT_THAT(manifest, HasSubstr("\"format\": \"audio-tactile-session\""));
}

TEST(SessionRoundTrip, StaleGroundTruthIsRemoved) {
  const fs::path folder = scratchFolder();
  Session session = makeSession();
  writeSession(session, folder);
  ASSERT_TRUE(fs::exists(folder / "ground_truth.json"));
  session.groundTruth.reset();
  writeSession(session, folder);
  EXPECT_FALSE(fs::exists(folder / "ground_truth.json"));
  EXPECT_FALSE(readSession(folder).groundTruth);
}

TEST(SessionRoundTrip, GroundTruthCanBeSkipped) {
  const fs::path folder = scratchFolder();
  writeSession(makeSession(), folder);
  SessionReadOptions options;
  options.readGroundTruth = false;
  EXPECT_FALSE(readSession(folder, options).groundTruth);
}

TEST(SessionRoundTrip, OtherFileNamesAndSubfolders) {
  const fs::path folder = scratchFolder();
  Session session = makeSession();
  session.files.audio = "raw/mic.wav";
  session.files.tactile = "raw/skin.csv";
  session.files.poses = "./kinematics.csv";
  session.files.trials = "raw/../trials_v2.csv";  // stays inside the folder
  writeSession(session, folder);
  const Session read = readSession(folder);
  EXPECT_EQ(read.files.audio, "raw/mic.wav");
  EXPECT_EQ(read.files.trials, "raw/../trials_v2.csv");
  expectSameSession(session, read, 1.0 / 32768);
}

TEST(SessionRoundTrip, WriterRefusesWhatTheReaderWouldRefuse) {
  const fs::path folder = scratchFolder();
  Session session = makeSession();
  session.trials[1].localizeStart = 2.5;  // before trial 0 ends
  EXPECT_THROW(writeSession(session, folder), Error);
  session = makeSession();
  session.tactile.values[5] = std::nanf("");
  EXPECT_THROW(writeSession(session, folder), Error);
  session = makeSession();
  session.groundTruth->trials[0].touched.push_back("f7");
  EXPECT_THROW(writeSession(session, folder), Error);
  session = makeSession();
  session.groundTruth->functionalRadius = INFINITY;
  EXPECT_THROW(writeSession(session, folder), Error);
  session = makeSession();
  session.files.poses = "../poses.csv";
  EXPECT_THROW(writeSession(session, folder), Error);
  EXPECT_THROW(writeSession(makeSession(), folder, {"mp3"}), Error);
  // Refused before anything was written.
  EXPECT_TRUE(fs::is_empty(folder));
}

// A stereo recording written with libsndfile directly, the microphone on channel 1.
TEST(SessionRoundTrip, StereoWavChannelOne) {
  const fs::path folder = scratchFolder();
  Session session = makeSession();
  writeSession(session, folder);

  const std::size_t frames = session.audio.samples.size();
  std::vector<short> interleaved(2 * frames);
  for (std::size_t i = 0; i < frames; ++i) {
    interleaved[2 * i] = static_cast<short>((i % 200) * 100 - 10000);  // something else entirely
    interleaved[2 * i + 1] = static_cast<short>(std::lrint(session.audio.samples[i] * 32768.0));
  }
  SF_INFO info{};
  info.samplerate = 8000;
  info.channels = 2;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* out = sf_open((folder / "audio.wav").c_str(), SFM_WRITE, &info);
  ASSERT_NE(out, nullptr) << sf_strerror(nullptr);
  ASSERT_EQ(sf_writef_short(out, interleaved.data(), static_cast<sf_count_t>(frames)),
            static_cast<sf_count_t>(frames));
  sf_close(out);
  editJson(folder / "session.json", [](auto& doc) { doc["audio"]["channel"] = 1; });

  const Session read = readSession(folder);
  EXPECT_EQ(read.audio.channel, 1);
  EXPECT_EQ(read.audio.channelCount, 2);
  expectSameSession(session, read, 1.0 / 32768);

  editJson(folder / "session.json", [](auto& doc) { doc["audio"]["channel"] = 2; });
  const std::string message = readError(folder);
  EXPECT_THAT(message, HasSubstr("session.json: audio.channel: channel 2 does not exist"));
  EXPECT_THAT(message, HasSubstr("audio.wav has 2 channels"));
}

TEST(AudioFile, MultiChannelWriteAndRead) {
  const fs::path file = scratchFolder() / "three.wav";
  std::vector<float> interleaved;
  for (int i = 0; i < 50000; ++i)  // crosses the reader's block size
    for (int c = 0; c < 3; ++c) interleaved.push_back(static_cast<float>((c + 1) * 0.1 + i * 1e-6));
  writeWav(file, interleaved, 3, 22050, "pcm24");
  AudioFileReader reader(file);
  EXPECT_EQ(reader.info().channels, 3);
  EXPECT_EQ(reader.info().frames, 50000);
  EXPECT_EQ(reader.info().sampleRate, 22050);
  EXPECT_EQ(reader.info().encoding, "pcm24");
  const AudioSignal two = reader.readChannel(2);
  ASSERT_EQ(two.samples.size(), 50000u);
  for (std::size_t i = 0; i < two.samples.size(); i += 997)
    EXPECT_NEAR(two.samples[i], interleaved[3 * i + 2], 1.0 / 8388608);
  EXPECT_THROW(reader.readChannel(3), std::out_of_range);
}

TEST(AudioFile, PcmClipsAndRoundsSymmetrically) {
  const fs::path file = scratchFolder() / "clip.wav";
  writeWav(file, std::vector<float>{-1.5f, -1.0f, 0.5f, 1.0f, 2.0f}, 1, 8000, "pcm16");
  const AudioSignal s = AudioFileReader(file).readChannel(0);
  EXPECT_EQ(s.samples,
            (std::vector<float>{-1.0f, -1.0f, 0.5f, 32767.0f / 32768, 32767.0f / 32768}));
}

// What other recorders write and the format allows, beyond our writer's conventions.
TEST(SessionReaderLeniency, CrlfBomShuffledColumnsAndBlankLines) {
  const fs::path folder = scratchFolder();
  const Session session = makeSession();
  writeSession(session, folder);

  // tactile.csv: CRLF, a byte-order mark, palm's columns before f1's, no final line ending.
  auto lines = readLines(folder / "tactile.csv");
  std::string text = "\xEF\xBB\xBF";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    auto f = splitCsv(lines[i]);
    std::vector<std::string> shuffled = {f.begin() + 7, f.end()};
    shuffled.insert(shuffled.end(), f.begin(), f.begin() + 7);
    text += joinCsv(shuffled) + (i + 1 < lines.size() ? "\r\n" : "");
  }
  writeText(folder / "tactile.csv", text);

  // poses.csv: qw first, blank lines at the end.
  lines = readLines(folder / "poses.csv");
  for (auto& line : lines) {
    auto f = splitCsv(line);
    std::rotate(f.begin(), f.end() - 1, f.end());
    line = joinCsv(f);
  }
  lines.push_back("");
  lines.push_back("");
  writeLines(folder / "poses.csv", lines);

  // trials.csv: blanks around fields, decimals for the trial number, exponents, a leading '+'.
  writeLines(folder / "trials.csv",
             {"actuate_end, actuate_start,localize_end,localize_start,trial",
              "3e0, 2.0 ,2,+1.2,0.0", "5.6,4.8,4.8,41e-1,1"},
             "\r\n");
  editJson(folder / "session.json", [](auto& doc) {
    doc["version"] = 1.4;  // a newer minor version
    doc["model"] = nullptr;
    doc["future"] = {{"anything", {1, 2, 3}}};
  });

  const Session read = readSession(folder);
  expectSameSession(session, read, 1.0 / 32768);
  EXPECT_THAT(read.unknownManifestKeys, HasSubstr("\"future\""));
}

TEST(SessionReaderLeniency, OptionalSectionsDefault) {
  const fs::path folder = scratchFolder();
  writeSession(makeSession(), folder);
  editJson(folder / "session.json", [](auto& doc) {
    doc.erase("audio");
    doc.erase("poses");
    doc.erase("trials");
    doc.erase("object");
    doc.erase("notes");
    doc["tactile"].erase("file");
  });
  const Session read = readSession(folder);
  EXPECT_EQ(read.files.audio, "audio.wav");
  EXPECT_EQ(read.files.tactile, "tactile.csv");
  EXPECT_EQ(read.object, "");
  EXPECT_EQ(read.audio.channel, 0);
}

TEST(SessionReaderLeniency, MissingModelIsAWarning) {
  const fs::path folder = scratchFolder();
  Session session = makeSession();
  session.files.model = "models/drill.ply";
  writeSession(session, folder);
  const Session read = readSession(folder);
  EXPECT_EQ(read.files.model, "models/drill.ply");
  ASSERT_EQ(read.warnings.size(), 1u);
  EXPECT_THAT(read.warnings[0], HasSubstr("models/drill.ply"));
}

TEST(SessionWarnings, ShortBackgrounds) {
  const fs::path folder = scratchFolder();
  Session session = makeSession();
  session.trials = {{0, 0.3, 1.0, 1.0, 2.0}, {1, 2.1, 2.2, 2.3, 4.0}};
  writeSession(session, folder);
  const Session read = readSession(folder);
  ASSERT_EQ(read.warnings.size(), 3u);
  // Trial 0 starts 0.3 s into the recording: 0.3 s of the 1 s of tactile background.
  EXPECT_THAT(read.warnings[0], HasSubstr("trial 0: tactile background is 0.3 s"));
  EXPECT_THAT(read.warnings[0], HasSubstr("0.7 s short of 1 s"));
  EXPECT_THAT(read.warnings[0], HasSubstr("the recording starts at 0 s"));
  // Trial 1 starts 0.1 s after trial 0 ends; its audio background is 0.3 s of 0.5 s.
  EXPECT_THAT(read.warnings[1], HasSubstr("trial 1: tactile background is 0.1 s"));
  EXPECT_THAT(read.warnings[1], HasSubstr("trial 0 ends at 2 s"));
  EXPECT_THAT(read.warnings[2], HasSubstr("trial 1: audio background is 0.3 s"));
  EXPECT_THAT(read.warnings[2], HasSubstr("0.2 s short of 0.5 s"));

  // Other background lengths give other warnings.
  SessionReadOptions options;
  options.tactileBackground = 0.2;
  options.audioBackground = 1.5;
  const Session other = readSession(folder, options);
  ASSERT_EQ(other.warnings.size(), 3u);
  EXPECT_THAT(other.warnings[0], HasSubstr("trial 0: audio background is 1 s"));
  EXPECT_THAT(other.warnings[1], HasSubstr("trial 1: tactile background is 0.1 s"));
  EXPECT_THAT(other.warnings[2], HasSubstr("trial 1: audio background is 0.3 s"));
}

// PoseTrack: linear position, slerp rotation, nearest pose held outside the recorded range.
TEST(PoseTrack, InterpolatesAndClamps) {
  PoseTrack track;
  Pose a, b;
  a.position = {0, 0, 0};
  b.position = {1, 2, -4};
  b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  track.append(1.0, a);
  track.append(3.0, b);

  const Pose mid = track.at(2.0);
  EXPECT_LT((mid.position - Eigen::Vector3d(0.5, 1, -2)).norm(), 1e-12);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(mid.rotation.angularDistance(expected), 1e-12);

  const Pose quarter = track.at(1.5);
  EXPECT_LT((quarter.position - Eigen::Vector3d(0.25, 0.5, -1)).norm(), 1e-12);
  EXPECT_LT(quarter.rotation.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 8, Eigen::Vector3d::UnitZ()))),
            1e-12);
  // A point of the frame moves with the rotation: (1, 0, 0) turned 45 degrees about z.
  EXPECT_LT((mid.apply({1, 0, 0}) - Eigen::Vector3d(0.5 + M_SQRT1_2, 1 + M_SQRT1_2, -2)).norm(),
            1e-12);

  EXPECT_LT((track.at(-5.0).position - a.position).norm(), 1e-15);
  EXPECT_LT(track.at(0.0).rotation.angularDistance(a.rotation), 1e-15);
  EXPECT_LT((track.at(10.0).position - b.position).norm(), 1e-15);
  EXPECT_LT(track.at(10.0).rotation.angularDistance(b.rotation), 1e-15);
  EXPECT_LT((track.at(3.0).position - b.position).norm(), 1e-15);
}

TEST(PoseTrack, ReadQuaternionsAreNormalised) {
  const fs::path folder = scratchFolder();
  writeSession(makeSession(), folder);
  setCsvField(folder / "poses.csv", 2, "qx", "0");
  setCsvField(folder / "poses.csv", 2, "qy", "0");
  setCsvField(folder / "poses.csv", 2, "qz", "3");
  setCsvField(folder / "poses.csv", 2, "qw", "4");
  const Session read = readSession(folder);
  const Eigen::Quaterniond q = read.poses.at("f1").poses()[0].rotation;
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(q.z(), 0.6, 1e-15);
  EXPECT_NEAR(q.w(), 0.8, 1e-15);
}

}  // namespace
}  // namespace actuate::test
