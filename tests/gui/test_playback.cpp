// Hearing a trial (issue 17): the PCM a range plays (against signals built with known values,
// WAVs written and read back, a stereo session whose detection channel is 1), the mapping from
// what the output consumed to session seconds, the player's states with a fake sink, and the
// window's Play action: disabled with the reason where there is no output (as here, under Xvfb
// with no sound card), Space plays and pauses, the cursor and the heatmaps follow, playback stops
// at the range's end and on a new session.
#include <QVTKOpenGLNativeWidget.h>
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QAudioDeviceInfo>
#include <QLineEdit>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QStatusBar>
#include <QSurfaceFormat>
#include <QTest>
#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include "app/gui/Application.h"
#include "app/gui/TrialPanel.h"
#include "app/gui/TrialPlayer.h"
#include "io/AudioFile.h"
#include "io/SessionReader.h"
#include "tests/gui/GuiTestSupport.h"
#include "widgets/TactileHeatmapView.h"
#include "widgets/TimelineView.h"

namespace actuate {
namespace {

// The int16 values of a pcm16() result.
std::vector<int> samplesOf(const QByteArray& pcm) {
  std::vector<int> v(static_cast<std::size_t>(pcm.size() / 2));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto lo = static_cast<std::uint8_t>(pcm[static_cast<int>(2 * i)]);
    const auto hi = static_cast<std::uint8_t>(pcm[static_cast<int>(2 * i + 1)]);
    v[i] = static_cast<std::int16_t>(static_cast<std::uint16_t>(lo | (hi << 8)));
  }
  return v;
}

// A known 16-bit pattern that visits the whole range (7919 is prime to 65536).
int pattern16(std::size_t i) { return static_cast<int>((i * 7919) % 65536) - 32768; }

AudioSignal pcm16Signal(std::size_t n, double rate) {
  AudioSignal a;
  a.sampleRate = rate;
  a.encoding = "pcm16";
  a.samples.resize(n);
  for (std::size_t i = 0; i < n; ++i) a.samples[i] = static_cast<float>(pattern16(i) / 32768.0);
  return a;
}

TEST(PlaybackPcm, TheRangeIsTheSamplesWhoseTimesLieInItAndTheirValuesAreExact) {
  const double rate = 44100;
  const AudioSignal a = pcm16Signal(3 * 44100, rate);
  // 0.55 s and 0.68 s are samples 24255 and 29988, though in doubles 0.55 * 44100 is
  // 24255.000000000004 and 0.68 * 44100 is 29988.000000000004 (a plain ceil would be one late).
  ASSERT_GT(0.55 * rate, 24255.0);
  ASSERT_GT(0.68 * rate, 29988.0);
  const SampleRange r = sampleRangeFor(a, 0.55, 0.68);
  EXPECT_EQ(r.first, 24255u);
  EXPECT_EQ(r.end, 29988u);
  const std::vector<int> v = samplesOf(pcm16(a, r));
  ASSERT_EQ(v.size(), 29988u - 24255u);
  EXPECT_EQ(v.front(), pattern16(24255));
  EXPECT_EQ(v.back(), pattern16(29987));
  for (std::size_t i = 0; i < v.size(); ++i)
    ASSERT_EQ(v[i], pattern16(24255 + i)) << "sample " << 24255 + i;
  // Between samples: the first sample at or after t0, up to the last before t1.
  const SampleRange between = sampleRangeFor(a, (100 + 0.4) / rate, (200 + 0.6) / rate);
  EXPECT_EQ(between.first, 101u);
  EXPECT_EQ(between.end, 201u);
  // Clipped to the recording; an empty or reversed range holds nothing.
  const SampleRange all = sampleRangeFor(a, -1.0, 10.0);
  EXPECT_EQ(all.first, 0u);
  EXPECT_EQ(all.end, a.samples.size());
  EXPECT_EQ(sampleRangeFor(a, 1.0, 1.0).size(), 0u);
  EXPECT_EQ(sampleRangeFor(a, 2.0, 1.0).size(), 0u);
  EXPECT_EQ(sampleRangeFor(a, 5.0, 6.0).size(), 0u);
  EXPECT_TRUE(pcm16(a, sampleRangeFor(a, 5.0, 6.0)).isEmpty());
}

TEST(PlaybackPcm, FloatSamplesRoundToTheNearestStepClipAndNonFiniteIsSilence) {
  AudioSignal a;
  a.sampleRate = 8000;
  a.encoding = "float32";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  a.samples = {0.0f, 1.0f, -1.0f, 1.5f, -1.5f, 100.4f / 32768, -100.6f / 32768,
               nan,  inf,  -inf,  0.5f};
  const std::vector<int> v = samplesOf(pcm16(a, {0, a.samples.size()}));
  const std::vector<int> want = {0, 32767, -32768, 32767, -32768, 100, -101, 0, 0, 0, 16384};
  EXPECT_EQ(v, want);
}

// pcm24 and pcm16 WAVs, written and read back as a session's reader does: a pcm16 file plays its
// own values; a pcm24 one its values rounded to 16 bits (x + r/256 with |r| < 128 rounds to x).
TEST(PlaybackPcm, AWavOfAnyEncodingPlaysItsSamplesAs16Bit) {
  const fs::path dir = workDir() / "pcm-wavs";
  fs::create_directories(dir);
  const std::size_t n = 4000;
  std::vector<float> x24(n);
  std::vector<int> want24(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = pattern16(i);
    const int r = static_cast<int>(i % 255) - 127;  // -127..127
    const long v24 = std::clamp<long>(256L * k + r, -8388608L, 8388607L);
    x24[i] = static_cast<float>(v24 / 8388608.0);
    want24[i] = std::clamp(static_cast<int>(std::lround(v24 / 256.0)), -32768, 32767);
  }
  x24[0] = static_cast<float>(8388607 / 8388608.0);  // the largest 24-bit value: clipped to 32767
  want24[0] = 32767;
  writeWav(dir / "a24.wav", x24, 1, 22050, "pcm24");
  AudioFileReader r24(dir / "a24.wav");
  const AudioSignal a24 = r24.readChannel(0);
  ASSERT_EQ(a24.encoding, "pcm24");
  ASSERT_EQ(a24.samples.size(), n);
  EXPECT_EQ(samplesOf(pcm16(a24, {0, n})), want24);
  // A range inside it: its first and last samples.
  const SampleRange r = sampleRangeFor(a24, 1000 / 22050.0, 3000 / 22050.0);
  const std::vector<int> part = samplesOf(pcm16(a24, r));
  ASSERT_EQ(part.size(), 2000u);
  EXPECT_EQ(part.front(), want24[1000]);
  EXPECT_EQ(part.back(), want24[2999]);

  const AudioSignal a16 = pcm16Signal(n, 22050);
  writeWav(dir / "a16.wav", a16, "pcm16");
  AudioFileReader r16(dir / "a16.wav");
  const std::vector<int> v16 = samplesOf(pcm16(r16.readChannel(0), {0, n}));
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v16[i], pattern16(i)) << i;
}

// A recorded session whose WAV is stereo with the detection microphone on channel 1: what plays
// is channel 1, sample for sample, not channel 0 nor a mix.
TEST(PlaybackPcm, AStereoSessionPlaysItsDetectionChannel) {
  const fs::path folder = workDir() / "stereo";
  SimulatorParams p;
  p.trials = 3;
  p.seed = 5;
  writeSimulatedSession(makeDrill(), p, folder);
  const Session mono = readSession(folder);
  const std::size_t n = mono.audio.samples.size();
  ASSERT_GT(n, 0u);
  // Channel 1 the pattern, channel 0 its negation (distinct everywhere but at -32768 and 0).
  std::vector<float> stereo(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    stereo[2 * i] = static_cast<float>(std::min(32767, -pattern16(i)) / 32768.0);
    stereo[2 * i + 1] = static_cast<float>(pattern16(i) / 32768.0);
  }
  writeWav(folder / mono.files.audio, stereo, 2, mono.audio.sampleRate, "pcm16");
  std::string manifest;
  {
    std::ifstream in(folder / "session.json");
    std::stringstream s;
    s << in.rdbuf();
    manifest = s.str();
  }
  const std::regex channel0("\"channel\"\\s*:\\s*0");
  ASSERT_TRUE(std::regex_search(manifest, channel0)) << manifest;
  std::ofstream(folder / "session.json")
      << std::regex_replace(manifest, channel0, "\"channel\": 1");

  const Session s = readSession(folder);
  ASSERT_EQ(s.audio.channelCount, 2);
  ASSERT_EQ(s.audio.channel, 1);
  const Trial& t = s.trials.at(1);
  const SampleRange r = sampleRangeFor(s.audio, t.localizeStart, t.actuateEnd);
  const std::size_t first =
      static_cast<std::size_t>(std::ceil(t.localizeStart * s.audio.sampleRate - 1e-6));
  const std::size_t end =
      static_cast<std::size_t>(std::ceil(t.actuateEnd * s.audio.sampleRate - 1e-6));
  ASSERT_EQ(r.first, first);
  ASSERT_EQ(r.end, end);
  const std::vector<int> v = samplesOf(pcm16(s.audio, r));
  ASSERT_EQ(v.size(), end - first);
  EXPECT_EQ(v.front(), pattern16(first));
  EXPECT_EQ(v.back(), pattern16(end - 1));
  std::size_t differsFromChannel0 = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    ASSERT_EQ(v[i], pattern16(first + i)) << "sample " << first + i;
    differsFromChannel0 += v[i] != std::min(32767, -pattern16(first + i)) ? 1 : 0;
  }
  EXPECT_GT(differsFromChannel0, v.size() - 10) << "the range must tell the channels apart";
}

TEST(PlaybackPosition, BytesAndMicrosecondsMapToTheNextSampleToSoundInSessionSeconds) {
  const SampleRange r{52920, 66150};
  const double rate = 44100;
  EXPECT_DOUBLE_EQ(positionAtBytes(rate, r, 0), 52920 / rate);
  EXPECT_DOUBLE_EQ(positionAtBytes(rate, r, 2 * 441), (52920 + 441) / rate);
  EXPECT_DOUBLE_EQ(positionAtBytes(rate, r, 2 * 441 + 1), (52920 + 441) / rate) << "half a sample";
  EXPECT_DOUBLE_EQ(positionAtBytes(rate, r, 2 * 13230), 66150 / rate);
  EXPECT_DOUBLE_EQ(positionAtBytes(rate, r, 2 * 99999), 66150 / rate) << "never past the end";
  EXPECT_DOUBLE_EQ(positionAtBytes(rate, r, -4), 52920 / rate);
  // Qt counts whole microseconds, truncated: every sample count maps back to itself, the last
  // one included (else playback would never reach the end).
  for (qint64 k = 0; k <= 13230; ++k) {
    const qint64 us = k * 1000000 / 44100;
    ASSERT_DOUBLE_EQ(positionAtUSecs(rate, 44100, r, us), (52920 + k) / rate) << k << " samples";
  }
  // A rate that is not an integer plays at the nearest one; samples, not the clock, give time.
  const double odd = 44100.5;
  ASSERT_EQ(outputRate(AudioSignal{odd, 0, 1, "pcm16", {}}), 44101);
  for (qint64 k : {0, 1, 4410, 13229, 13230}) {
    const qint64 us = k * 1000000 / 44101;
    EXPECT_DOUBLE_EQ(positionAtUSecs(odd, 44101, r, us), (52920 + k) / odd) << k;
  }
}

// --- the player, with a sink the test drives ------------------------------------------------

struct FakeOutput {
  QString reason;        // unavailableReason()
  QString startError;    // what start() returns
  QString error;         // error() while playing
  qint64 processed = 0;  // the fake clock
  QByteArray pcm;
  int rate = 0;
  int starts = 0;
  bool suspended = false;
  bool running = false;
};

class FakeSink : public AudioSink {
 public:
  explicit FakeSink(std::shared_ptr<FakeOutput> out) : out_(std::move(out)) {}
  QString unavailableReason() const override { return out_->reason; }
  QString start(const QByteArray& pcm, int rate) override {
    ++out_->starts;
    if (!out_->startError.isEmpty()) return out_->startError;
    out_->pcm = pcm;
    out_->rate = rate;
    out_->processed = 0;
    out_->running = true;
    return {};
  }
  void suspend() override { out_->suspended = true; }
  void resume() override { out_->suspended = false; }
  void stop() override { out_->running = false; }
  qint64 processedUSecs() const override { return out_->processed; }
  QString error() const override { return out_->error; }

 private:
  std::shared_ptr<FakeOutput> out_;
};

std::unique_ptr<AudioSink> fake(const std::shared_ptr<FakeOutput>& out) {
  return std::make_unique<FakeSink>(out);
}

// Microseconds an output reports after `samples` samples at `rate` (Qt truncates).
qint64 usOf(qint64 samples, int rate) { return samples * 1000000 / rate; }

TEST(PlaybackPlayer, PlaysPausesResumesAndStopsAtTheEndOfTheRange) {
  auto out = std::make_shared<FakeOutput>();
  TrialPlayer player(fake(out));
  ASSERT_TRUE(player.available());
  const AudioSignal a = pcm16Signal(44100, 44100);
  QSignalSpy positions(&player, &TrialPlayer::positionChanged);
  ASSERT_TRUE(player.play(a, 0.25, 0.75));
  EXPECT_EQ(player.state(), TrialPlayer::State::Playing);
  EXPECT_EQ(out->rate, 44100);
  EXPECT_EQ(out->pcm, pcm16(a, SampleRange{11025, 33075}));
  ASSERT_EQ(positions.count(), 1);
  EXPECT_DOUBLE_EQ(positions.last().at(0).toDouble(), 0.25) << "the cursor goes to the start";

  out->processed = usOf(4410, 44100);
  player.poll();
  EXPECT_DOUBLE_EQ(positions.last().at(0).toDouble(), (11025 + 4410) / 44100.0);
  player.pause();
  EXPECT_EQ(player.state(), TrialPlayer::State::Paused);
  EXPECT_TRUE(out->suspended);
  const int seen = positions.count();
  out->processed = usOf(8820, 44100);  // a clock that moved while paused is not read
  player.poll();
  EXPECT_EQ(positions.count(), seen);
  player.resume();
  EXPECT_EQ(player.state(), TrialPlayer::State::Playing);
  EXPECT_FALSE(out->suspended);
  player.poll();
  EXPECT_DOUBLE_EQ(positions.last().at(0).toDouble(), (11025 + 8820) / 44100.0);

  out->processed = usOf(33075 - 11025, 44100);  // the last sample has played
  player.poll();
  EXPECT_DOUBLE_EQ(positions.last().at(0).toDouble(), 0.75);
  EXPECT_EQ(player.state(), TrialPlayer::State::Stopped) << "stops at the range's end";
  EXPECT_FALSE(out->running);
  // The timer drives the same: a new play runs to the end by itself.
  out->processed = 0;
  ASSERT_TRUE(player.play(a, 0.5, 0.6));
  out->processed = usOf(4410, 44100);
  ASSERT_TRUE(waitFor([&] { return player.state() == TrialPlayer::State::Stopped; }, 10000));
  EXPECT_DOUBLE_EQ(positions.last().at(0).toDouble(), 0.6);
}

TEST(PlaybackPlayer, WithoutADeviceNothingStartsAndTheReasonIsKept) {
  auto out = std::make_shared<FakeOutput>();
  out->reason = "No audio output device: none in this test";
  TrialPlayer player(fake(out));
  EXPECT_FALSE(player.available());
  EXPECT_EQ(player.unavailableReason(), out->reason);
  EXPECT_FALSE(player.play(pcm16Signal(1000, 1000), 0, 0.5));
  EXPECT_EQ(out->starts, 0);
  EXPECT_EQ(player.state(), TrialPlayer::State::Stopped);
  // A device that appears is found at the next recheck (a new session).
  QSignalSpy availability(&player, &TrialPlayer::availabilityChanged);
  out->reason.clear();
  player.recheck();
  EXPECT_TRUE(player.available());
  ASSERT_EQ(availability.count(), 1);
  EXPECT_TRUE(availability.last().at(0).toBool());
}

TEST(PlaybackPlayer, AStartThatFailsOrAnOutputThatDiesMakesThePlayerUnavailable) {
  auto out = std::make_shared<FakeOutput>();
  out->startError =
      "No audio output device: the default output (fake) would not start (open error)";
  TrialPlayer player(fake(out));
  QSignalSpy failed(&player, &TrialPlayer::failed);
  QSignalSpy availability(&player, &TrialPlayer::availabilityChanged);
  EXPECT_FALSE(player.play(pcm16Signal(1000, 1000), 0, 0.5));
  EXPECT_EQ(player.state(), TrialPlayer::State::Stopped);
  EXPECT_FALSE(player.available());
  EXPECT_EQ(player.unavailableReason(), out->startError);
  ASSERT_EQ(failed.count(), 1);
  ASSERT_EQ(availability.count(), 1);
  EXPECT_FALSE(player.play(pcm16Signal(1000, 1000), 0, 0.5));
  EXPECT_EQ(out->starts, 1) << "not tried again until a recheck";

  auto dying = std::make_shared<FakeOutput>();
  player.setSink(fake(dying));
  ASSERT_TRUE(player.available());
  ASSERT_TRUE(player.play(pcm16Signal(1000, 1000), 0, 0.5));
  dying->error = "The audio output stopped: an input/output error";
  player.poll();
  EXPECT_EQ(player.state(), TrialPlayer::State::Stopped);
  EXPECT_EQ(player.unavailableReason(), dying->error);
  EXPECT_FALSE(dying->running);
}

// The real output here: Qt's own answer decides what the player must say.
TEST(PlaybackPlayer, TheQtOutputSaysWhyWhenThereIsNoDevice) {
  TrialPlayer player;
  // Not opened yet: a player that was never asked to play has not touched Qt Multimedia.
  EXPECT_TRUE(player.available());
  const bool noDevice = QAudioDeviceInfo::defaultOutputDevice().isNull();
  std::cout << "Qt Multimedia's default output here: "
            << (noDevice ? "none"
                         : QAudioDeviceInfo::defaultOutputDevice().deviceName().toStdString())
            << "; player: "
            << "\n";
  if (noDevice) {
    QSignalSpy failed(&player, &TrialPlayer::failed);
    EXPECT_FALSE(player.play(pcm16Signal(8000, 8000), 0, 0.5));
    EXPECT_FALSE(player.available());
    EXPECT_TRUE(player.unavailableReason().startsWith("No audio output device: "))
        << player.unavailableReason().toStdString();
    ASSERT_EQ(failed.count(), 1);
    EXPECT_EQ(failed.last().at(0).toString(), player.unavailableReason());
    // A new session forgets the failure: the next play tries the device again.
    player.recheck();
    EXPECT_TRUE(player.available());
  } else {
    // A device Qt lists may still refuse to open (a container's ALSA default): either it plays
    // or the player says why; neither crashes.
    if (!player.play(pcm16Signal(8000, 8000), 0, 0.2)) {
      EXPECT_TRUE(player.unavailableReason().startsWith("No audio output device: "))
          << player.unavailableReason().toStdString();
    }
    player.stop();
  }
  EXPECT_EQ(player.state(), TrialPlayer::State::Stopped);
}

// --- the window ------------------------------------------------------------------------------

const fs::path& smallSession() {
  static const fs::path folder = simulateDrill(6, "drill6");
  return folder;
}

struct PlaybackWindow : ::testing::Test {
  void SetUp() override {
    w.setInteractive(false);
    w.resize(1200, 800);
    w.show();
    openAndWait(w, smallSession());
    ASSERT_TRUE(waitFor([&] { return w.timeline()->hasTimeline() && w.heatmap()->hasFrame(); }));
    w.activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(&w)) << "a window shortcut needs the active window";
  }
  // Space where the focus is: the timeline unless told.
  void space(QWidget* target = nullptr) {
    QWidget* to = target ? target : w.timeline();
    to->setFocus();
    waitFor([&] { return to->hasFocus(); }, 5000);
    QTest::keyClick(to, Qt::Key_Space);
    QCoreApplication::processEvents();
  }
  // The trial the timeline shows, and the range the Play action must play for it (ground truth
  // from trials.csv and the background parameters, not from the timeline).
  std::pair<double, double> trialSpan() {
    const Session* s = w.document()->session();
    const Trial& t = s->trials.at(w.timeline()->timeline().trial);
    const DetectionParams& p = w.document()->params().detection;
    const double start = std::max(0.0, std::min(t.localizeStart - p.tactile.backgroundSeconds,
                                                t.actuateStart - p.audio.backgroundSeconds));
    return {start, t.actuateEnd};
  }
  MainWindow w;
};

TEST_F(PlaybackWindow, WithoutAnOutputThePlayActionIsDisabledAndSaysWhy) {
  QAction* play = w.playAction();
  ASSERT_NE(play, nullptr);
  EXPECT_EQ(play->shortcut(), QKeySequence(Qt::Key_Space));
  // The real output is opened at the first play only (PlaybackPlayer tests it), so a session
  // open enables the action; a sink that says it has no device disables it.
  EXPECT_TRUE(play->isEnabled());
  auto out = std::make_shared<FakeOutput>();
  out->reason = "No audio output device: none in this test";
  w.player()->setSink(fake(out));
  EXPECT_FALSE(play->isEnabled());
  EXPECT_EQ(play->toolTip(), out->reason);
  const double cursor = w.timeline()->cursorTime();
  const double frame = w.heatmap()->frame().time;
  space();
  space();
  EXPECT_EQ(out->starts, 0);
  EXPECT_EQ(w.player()->state(), TrialPlayer::State::Stopped);
  EXPECT_EQ(w.timeline()->cursorTime(), cursor);
  EXPECT_EQ(w.heatmap()->frame().time, frame);
}

TEST_F(PlaybackWindow, AnOutputThatWillNotStartDisablesTheActionWithItsReason) {
  auto out = std::make_shared<FakeOutput>();
  out->startError =
      "No audio output device: the default output (fake) would not start (open error)";
  w.player()->setSink(fake(out));
  QAction* play = w.playAction();
  ASSERT_TRUE(play->isEnabled());
  const double cursor = w.timeline()->cursorTime();
  space();
  EXPECT_EQ(out->starts, 1);
  EXPECT_FALSE(play->isEnabled());
  EXPECT_EQ(play->toolTip(), out->startError);
  EXPECT_EQ(w.statusBar()->currentMessage(), out->startError);
  EXPECT_EQ(w.timeline()->cursorTime(), cursor);
  space();  // disabled now: nothing more
  EXPECT_EQ(out->starts, 1);
}

TEST_F(PlaybackWindow, SpacePlaysTheTrialTheCursorAndHeatmapsFollowAndItStopsAtTheEnd) {
  auto out = std::make_shared<FakeOutput>();
  w.player()->setSink(fake(out));
  ASSERT_TRUE(w.playAction()->isEnabled());
  const Session* s = w.document()->session();
  const double rate = s->audio.sampleRate;
  const auto [t0, t1] = trialSpan();
  space();
  ASSERT_EQ(w.player()->state(), TrialPlayer::State::Playing);
  const SampleRange r = sampleRangeFor(s->audio, t0, t1);
  ASSERT_GT(r.size(), 0u);
  EXPECT_EQ(out->pcm, pcm16(s->audio, r))
      << "the trial's span, stages and backgrounds to actuate_end";
  EXPECT_EQ(out->rate, outputRate(s->audio));
  EXPECT_DOUBLE_EQ(w.timeline()->cursorTime(), r.first / rate);

  // Half a second in: the cursor and the heatmaps' frame are there.
  const qint64 half = static_cast<qint64>(rate / 2);
  out->processed = usOf(half, out->rate);
  w.player()->poll();
  const double at = (r.first + half) / rate;
  EXPECT_DOUBLE_EQ(w.timeline()->cursorTime(), at);
  EXPECT_DOUBLE_EQ(w.heatmap()->frame().time, at);
  // Space pauses and plays on.
  space();
  EXPECT_EQ(w.player()->state(), TrialPlayer::State::Paused);
  EXPECT_TRUE(out->suspended);
  space();
  EXPECT_EQ(w.player()->state(), TrialPlayer::State::Playing);
  EXPECT_EQ(out->starts, 1) << "a resume, not a restart";
  // To the end, by the window's own timer.
  out->processed = usOf(static_cast<qint64>(r.size()), out->rate);
  ASSERT_TRUE(waitFor([&] { return w.player()->state() == TrialPlayer::State::Stopped; }, 10000));
  EXPECT_DOUBLE_EQ(w.timeline()->cursorTime(), r.end / rate);
  EXPECT_DOUBLE_EQ(w.heatmap()->frame().time, r.end / rate);
  EXPECT_FALSE(out->running);
}

TEST_F(PlaybackWindow, AZoomedTimelinePlaysWhatIsOnScreen) {
  auto out = std::make_shared<FakeOutput>();
  w.player()->setSink(fake(out));
  const auto [t0, t1] = trialSpan();
  const double a = t0 + 0.3 * (t1 - t0), b = t0 + 0.5 * (t1 - t0);
  w.timeline()->setViewRange(a, b);
  const auto [v0, v1] = w.timeline()->viewRange();
  ASSERT_LT(v1 - v0, t1 - t0);
  space();
  ASSERT_EQ(w.player()->state(), TrialPlayer::State::Playing);
  const Session* s = w.document()->session();
  EXPECT_EQ(out->pcm, pcm16(s->audio, sampleRangeFor(s->audio, v0, v1)));
  EXPECT_NEAR(w.player()->range().first, v0, 1 / s->audio.sampleRate);
}

TEST_F(PlaybackWindow, SpaceInALineEditTypesASpace) {
  auto out = std::make_shared<FakeOutput>();
  w.player()->setSink(fake(out));
  auto* filter = w.trialPanel()->findChild<QLineEdit*>();
  ASSERT_NE(filter, nullptr);
  filter->clear();
  space(filter);
  EXPECT_EQ(filter->text(), " ");
  EXPECT_EQ(out->starts, 0);
  EXPECT_EQ(w.player()->state(), TrialPlayer::State::Stopped);
  filter->clear();
}

TEST_F(PlaybackWindow, ANewSessionOrAnotherTrialStopsPlayback) {
  auto out = std::make_shared<FakeOutput>();
  w.player()->setSink(fake(out));
  space();
  ASSERT_EQ(w.player()->state(), TrialPlayer::State::Playing);
  const std::vector<int> selected = w.selectedTrials();
  const auto& trials = w.document()->session()->trials;
  const int other = !selected.empty() && selected.front() == trials.at(0).index
                        ? trials.at(1).index
                        : trials.at(0).index;
  w.selectTrial(other);  // as a click in the table does, it emits TrialPanel::selectionChanged
  ASSERT_EQ(w.selectedTrials(), std::vector<int>{other});
  EXPECT_EQ(w.player()->state(), TrialPlayer::State::Stopped);
  EXPECT_FALSE(out->running);

  space();
  ASSERT_EQ(w.player()->state(), TrialPlayer::State::Playing);
  QSignalSpy loaded(&w, &MainWindow::sessionLoaded);
  w.openSession(QString::fromStdString(smallSession().string()));
  ASSERT_TRUE(waitFor([&] { return loaded.count() > 0; }));
  EXPECT_EQ(w.player()->state(), TrialPlayer::State::Stopped);
  EXPECT_TRUE(w.playAction()->isEnabled());
}

}  // namespace
}  // namespace actuate

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QStandardPaths::setTestModeEnabled(true);
  actuate::Application app(argc, argv);
  QApplication::setOrganizationName("ActuateTests");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
