#pragma once
// Hearing a trial (issue 17): plays a time range of the session's audio through Qt Multimedia and
// reports where the playback is, in session seconds, so that the timeline's cursor and the tactile
// heatmaps follow it.
//
// What is played is AudioSignal::samples, the channel the session names for detection
// (session.json's audio.channel; the reader keeps only that one): the researcher judges what the
// detector heard, and a mono mix would blend in a channel the detector never saw (and the session
// does not keep it). It goes out as 16-bit mono PCM at the session's rate, whatever the file's
// encoding, converted as io/AudioFile writes pcm16 (x 32768, nearest, clipped), so a pcm16
// session plays its own sample values.
//
// The device sits behind AudioSink, so that the conversion, the position mapping and the
// player's states run in tests without a sound card (free functions below; a fake sink). Without
// an output device, or when the output will not start, the player says why (unavailableReason)
// and stays stopped: the window disables its Play action with that reason as the tooltip.
#include <QByteArray>
#include <QObject>
#include <QString>
#include <cstddef>
#include <memory>
#include <optional>
#include <utility>

class QTimer;

namespace actuate {

struct AudioSignal;
class TimelineView;

// Samples [first, end) of a signal: those whose times i / rate lie in [t0, t1).
struct SampleRange {
  std::size_t first = 0, end = 0;
  std::size_t size() const { return end > first ? end - first : 0; }
};

// The samples of [t0, t1), clipped to the signal. A time that is a whole number of samples to
// within 1e-6 of one counts as that sample (0.55 s at 44.1 kHz is sample 24255, though
// 0.55 * 44100 is 24255.000000000004 in doubles).
SampleRange sampleRangeFor(const AudioSignal& audio, double t0, double t1);
// Samples [range.first, range.end) as 16-bit signed little-endian mono PCM: round(x * 32768)
// clipped to [-32768, 32767]; a non-finite sample (a float WAV's dropout) is silence.
QByteArray pcm16(const AudioSignal& audio, SampleRange range);
// The output plays at an integer rate (Qt's); this is it for the session's rate.
int outputRate(const AudioSignal& audio);

// Where playback is, in session seconds, once the output has consumed `bytes` of pcm16(range),
// or `processedUSecs` microseconds of it at `outputRate` Hz: the time of the next sample to
// sound, (range.first + whole samples played) / sessionRate, never past range.end / sessionRate.
// A session rate that is not an integer plays at outputRate, so a sample's place in the range,
// not the output's clock, gives its session time.
double positionAtBytes(double sessionRate, SampleRange range, qint64 bytes);
double positionAtUSecs(double sessionRate, int outputRate, SampleRange range,
                       qint64 processedUSecs);

// What the Play action plays from the timeline: its visible range when zoomed, else the span of
// the trial it shows (its stages, backgrounds included, to actuate_end), so one hears the silence
// the detector compared against and then the actuation. Empty without a timeline.
std::optional<std::pair<double, double>> playRangeOf(const TimelineView& timeline);

// The device side, so that tests can stand in for it.
class AudioSink {
 public:
  virtual ~AudioSink() = default;
  // Empty when the sink can play; else why not, for the user ("No audio output device: ...").
  virtual QString unavailableReason() const = 0;
  // Starts playing `pcm` (16-bit signed little-endian mono at `rate` Hz) from its start. Returns
  // empty, or why it failed (then nothing plays and the sink is stopped).
  virtual QString start(const QByteArray& pcm, int rate) = 0;
  virtual void suspend() = 0;
  virtual void resume() = 0;
  virtual void stop() = 0;
  // Microseconds of the pcm the output has consumed since start(), pauses excluded.
  virtual qint64 processedUSecs() const = 0;
  // Empty while all is well; after start(), why the output stopped if it failed on its own (a
  // device unplugged, the sound server gone).
  virtual QString error() const = 0;
};

// The real one: QAudioOutput on the default output device, reading from a QBuffer.
std::unique_ptr<AudioSink> makeQtAudioSink();

class TrialPlayer : public QObject {
  Q_OBJECT
 public:
  enum class State { Stopped, Playing, Paused };
  Q_ENUM(State)

  // `sink`: null takes the default output device (makeQtAudioSink), opened on the first play():
  // probing it loads Qt Multimedia's PulseAudio and ALSA plugins, which start threads and may wait
  // on a sound server, so a window that is never asked to play never touches them. Until then
  // the player counts as available; a device that is missing says so at the first play.
  explicit TrialPlayer(std::unique_ptr<AudioSink> sink = nullptr, QObject* parent = nullptr);
  ~TrialPlayer() override;

  // Replaces the device side (stops first; null: the default output, opened on the next play);
  // emits availabilityChanged.
  void setSink(std::unique_ptr<AudioSink> sink);

  bool available() const { return reason_.isEmpty(); }
  // Why the player cannot play (empty when it can): the sink's own reason, or the last start's
  // failure.
  QString unavailableReason() const { return reason_; }
  State state() const { return state_; }
  // The range playing or paused, in session seconds (first sample's time to the range's end).
  std::pair<double, double> range() const { return {start_, end_}; }

  // Plays [t0, t1) of `audio` from t0 (a copy of those samples: the session may go meanwhile).
  // Returns false, with nothing playing, when unavailable, when the range holds no samples, or
  // when the output fails to start (then unavailable, with that reason).
  bool play(const AudioSignal& audio, double t0, double t1);
  void pause();
  void resume();
  void stop();
  // Asks the sink again whether it can play (a new session: a device may have appeared, or a
  // start that failed may work now); emits availabilityChanged when that changes. The default
  // output is not probed: it is dropped, and the next play opens it again.
  void recheck();

  // What the ~30 Hz timer does while playing: reads the sink, emits positionChanged, and stops
  // at the range's end or on the sink's error. Public so that a test's fake clock can drive it.
  void poll();

 signals:
  void positionChanged(double seconds);
  void stateChanged(actuate::TrialPlayer::State state);
  void availabilityChanged(bool available, const QString& reason);
  // The output failed (to start, or while playing): why, for the status bar.
  void failed(const QString& message);

 private:
  void setState(State s);
  void setReason(const QString& reason);

  std::unique_ptr<AudioSink> sink_;  // null: the default output, not opened yet
  bool defaultSink_ = true;
  QTimer* timer_;
  State state_ = State::Stopped;
  QString reason_;
  // The range playing: its samples, the rates that map what has played to session time.
  SampleRange range_;
  double sessionRate_ = 0;
  int outputRate_ = 0;
  double start_ = 0, end_ = 0;
};

}  // namespace actuate
