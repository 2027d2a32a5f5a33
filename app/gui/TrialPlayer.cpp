#include "app/gui/TrialPlayer.h"

#include <QAudioDeviceInfo>
#include <QAudioFormat>
#include <QAudioOutput>
#include <QBuffer>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "model/Session.h"
#include "model/TrialTimeline.h"
#include "widgets/TimelineView.h"

namespace actuate {

namespace {

// The sample at or after `seconds`, a time within 1e-6 samples of a whole one counting as it
// (times in trials.csv are decimals that a product with the rate rarely hits exactly).
std::size_t sampleAtOrAfter(double seconds, double rate, std::size_t count) {
  const double x = seconds * rate;
  if (!(x > 0)) return 0;  // negative, zero or NaN
  const double i = std::ceil(x - 1e-6);
  return i >= static_cast<double>(count) ? count : static_cast<std::size_t>(i);
}

double positionOf(double sessionRate, SampleRange range, qint64 samplesPlayed) {
  if (!(sessionRate > 0)) return 0;
  const auto played = static_cast<std::size_t>(std::max<qint64>(0, samplesPlayed));
  return static_cast<double>(range.first + std::min(played, range.size())) / sessionRate;
}

QString audioErrorName(QAudio::Error e) {
  switch (e) {
    case QAudio::NoError:
      return "no error";
    case QAudio::OpenError:
      return "the device would not open";
    case QAudio::IOError:
      return "an input/output error";
    case QAudio::UnderrunError:
      return "an underrun";
    case QAudio::FatalError:
      return "a fatal error";
  }
  return "an unknown error";
}

// QAudioOutput in pull mode from a QBuffer over the range's PCM.
class QtAudioSink : public AudioSink {
 public:
  ~QtAudioSink() override { stop(); }

  QString unavailableReason() const override {
    if (QAudioDeviceInfo::defaultOutputDevice().isNull())
      return "No audio output device: Qt Multimedia finds none (no sound card or sound server "
             "here, or its plugins, libqt5multimedia5-plugins, are not installed)";
    return {};
  }

  QString start(const QByteArray& pcm, int rate) override {
    stop();
    const QAudioDeviceInfo device = QAudioDeviceInfo::defaultOutputDevice();
    if (device.isNull()) return unavailableReason();
    QAudioFormat format;
    format.setSampleRate(rate);
    format.setChannelCount(1);
    format.setSampleSize(16);
    format.setSampleType(QAudioFormat::SignedInt);
    format.setByteOrder(QAudioFormat::LittleEndian);
    format.setCodec("audio/pcm");
    if (!device.isFormatSupported(format))
      return QString(
                 "No audio output device: the default output (%1) cannot play 16-bit mono "
                 "PCM at %2 Hz")
          .arg(device.deviceName())
          .arg(rate);
    buffer_ = std::make_unique<QBuffer>();
    buffer_->setData(pcm);
    buffer_->open(QIODevice::ReadOnly);
    totalUSecs_ = static_cast<qint64>(pcm.size() / 2) * 1000000 / rate;
    output_ = std::make_unique<QAudioOutput>(device, format);
    error_.clear();
    drained_ = false;
    // Idle with the buffer read out is the end; stopped with an error is a failure (a device
    // that went away, a sound server that quit).
    QObject::connect(
        output_.get(), &QAudioOutput::stateChanged, output_.get(), [this](QAudio::State s) {
          if (s == QAudio::IdleState && buffer_ && buffer_->atEnd()) drained_ = true;
          if (s == QAudio::StoppedState && output_ && output_->error() != QAudio::NoError)
            error_ = "The audio output stopped: " + audioErrorName(output_->error());
        });
    output_->start(buffer_.get());
    if (output_->error() != QAudio::NoError || output_->state() == QAudio::StoppedState) {
      const QString why = QString(
                              "No audio output device: the default output (%1) would not start "
                              "(%2)")
                              .arg(device.deviceName(), audioErrorName(output_->error()));
      stop();
      return why;
    }
    return {};
  }

  void suspend() override {
    if (output_) output_->suspend();
  }
  void resume() override {
    if (output_) output_->resume();
  }
  void stop() override {
    if (output_) {
      output_->disconnect();
      output_->stop();
    }
    output_.reset();
    buffer_.reset();
    drained_ = false;
  }
  qint64 processedUSecs() const override {
    if (!output_) return 0;
    return drained_ ? totalUSecs_ : output_->processedUSecs();
  }
  QString error() const override { return error_; }

 private:
  // The output reads the buffer: declared first, so destroyed after it.
  std::unique_ptr<QBuffer> buffer_;
  std::unique_ptr<QAudioOutput> output_;
  qint64 totalUSecs_ = 0;
  bool drained_ = false;
  QString error_;
};

}  // namespace

SampleRange sampleRangeFor(const AudioSignal& audio, double t0, double t1) {
  const std::size_t n = audio.samples.size();
  if (!(audio.sampleRate > 0) || !(t1 > t0)) return {};
  SampleRange r;
  r.first = sampleAtOrAfter(t0, audio.sampleRate, n);
  r.end = std::max(r.first, sampleAtOrAfter(t1, audio.sampleRate, n));
  return r;
}

QByteArray pcm16(const AudioSignal& audio, SampleRange range) {
  range.end = std::min(range.end, audio.samples.size());
  QByteArray out(static_cast<int>(2 * range.size()), Qt::Uninitialized);
  char* p = out.data();
  for (std::size_t i = range.first; i < range.end; ++i) {
    const float x = audio.samples[i];
    const double v =
        std::isfinite(x) ? std::clamp(std::nearbyint(double(x) * 32768.0), -32768.0, 32767.0) : 0.0;
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
    *p++ = static_cast<char>(u & 0xff);  // little-endian, whatever the host
    *p++ = static_cast<char>(u >> 8);
  }
  return out;
}

int outputRate(const AudioSignal& audio) {
  return audio.sampleRate > 0 ? static_cast<int>(std::lround(audio.sampleRate)) : 0;
}

double positionAtBytes(double sessionRate, SampleRange range, qint64 bytes) {
  return positionOf(sessionRate, range, bytes / 2);
}

double positionAtUSecs(double sessionRate, int outputRate, SampleRange range,
                       qint64 processedUSecs) {
  if (outputRate <= 0) return positionOf(sessionRate, range, 0);
  // To the nearest whole sample: outputs count whole microseconds (Qt's processedUSecs truncates
  // samples * 1e6 / rate), so truncating here too would lose the last sample and never reach the
  // end. Integers, so that the boundaries are exact.
  return positionOf(sessionRate, range, (processedUSecs * outputRate + 500000) / 1000000);
}

std::optional<std::pair<double, double>> playRangeOf(const TimelineView& timeline) {
  if (!timeline.hasTimeline()) return std::nullopt;
  const TrialTimeline& tl = timeline.timeline();
  const auto [v0, v1] = timeline.viewRange();
  // Zoomed in (or panned while zoomed): what is on screen.
  if (v1 - v0 < (tl.t1 - tl.t0) * (1 - 1e-9)) return std::make_pair(v0, v1);
  const TimelineTrial& trial = tl.current();
  double start = trial.stage(StageKind::Actuation).start;
  for (const StageSpan& s : trial.stages) start = std::min(start, s.start);
  return std::make_pair(start, trial.stage(StageKind::Actuation).end);
}

std::unique_ptr<AudioSink> makeQtAudioSink() { return std::make_unique<QtAudioSink>(); }

TrialPlayer::TrialPlayer(std::unique_ptr<AudioSink> sink, QObject* parent)
    : QObject(parent), timer_(new QTimer(this)) {
  timer_->setInterval(33);  // ~30 Hz: the cursor moves smoothly, the heatmaps keep up
  connect(timer_, &QTimer::timeout, this, &TrialPlayer::poll);
  // No sink given: the default output is opened on the first play, not here (see the header).
  if (sink) {
    defaultSink_ = false;
    sink_ = std::move(sink);
    reason_ = sink_->unavailableReason();
  }
}

TrialPlayer::~TrialPlayer() {
  timer_->stop();
  if (sink_) sink_->stop();
}

void TrialPlayer::setSink(std::unique_ptr<AudioSink> sink) {
  stop();
  defaultSink_ = !sink;
  sink_ = std::move(sink);
  setReason(sink_ ? sink_->unavailableReason() : QString());
}

void TrialPlayer::recheck() {
  if (state_ != State::Stopped) return;
  if (defaultSink_) {
    // Forget the default output and its failure: the next play opens it afresh.
    sink_.reset();
    setReason({});
    return;
  }
  setReason(sink_->unavailableReason());
}

bool TrialPlayer::play(const AudioSignal& audio, double t0, double t1) {
  stop();
  if (!available()) return false;
  if (!sink_) {
    sink_ = makeQtAudioSink();
    if (const QString why = sink_->unavailableReason(); !why.isEmpty()) {
      setReason(why);
      emit failed(why);
      return false;
    }
  }
  const SampleRange r = sampleRangeFor(audio, t0, t1);
  const int rate = outputRate(audio);
  if (r.size() == 0 || rate <= 0) return false;
  const QString error = sink_->start(pcm16(audio, r), rate);
  if (!error.isEmpty()) {
    setReason(error);
    emit failed(error);
    return false;
  }
  range_ = r;
  sessionRate_ = audio.sampleRate;
  outputRate_ = rate;
  start_ = static_cast<double>(r.first) / sessionRate_;
  end_ = static_cast<double>(r.end) / sessionRate_;
  setState(State::Playing);
  timer_->start();
  emit positionChanged(start_);
  return true;
}

void TrialPlayer::pause() {
  if (state_ != State::Playing) return;
  poll();                                // the cursor where the sound stops
  if (state_ != State::Playing) return;  // it ended meanwhile
  timer_->stop();
  sink_->suspend();
  setState(State::Paused);
}

void TrialPlayer::resume() {
  if (state_ != State::Paused) return;
  sink_->resume();
  setState(State::Playing);
  timer_->start();
}

void TrialPlayer::stop() {
  timer_->stop();
  if (state_ == State::Stopped) return;
  if (sink_) sink_->stop();
  setState(State::Stopped);
}

void TrialPlayer::poll() {
  if (state_ != State::Playing) return;
  if (const QString error = sink_->error(); !error.isEmpty()) {
    stop();
    setReason(error);
    emit failed(error);
    return;
  }
  const double at = positionAtUSecs(sessionRate_, outputRate_, range_, sink_->processedUSecs());
  emit positionChanged(at);
  if (at >= end_) stop();
}

void TrialPlayer::setState(State s) {
  if (s == state_) return;
  state_ = s;
  emit stateChanged(s);
}

void TrialPlayer::setReason(const QString& reason) {
  if (reason == reason_) return;
  reason_ = reason;
  emit availabilityChanged(reason_.isEmpty(), reason_);
}

}  // namespace actuate
