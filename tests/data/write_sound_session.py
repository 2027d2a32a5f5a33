#!/usr/bin/env python3
"""Writes a recorded session whose microphone track is made of sounds this project did not make:
room-like background noise with recorded sounds that Debian ships (package
sound-theme-freedesktop) mixed in at known times inside some trials' actuation stages and absent
from the others. It follows the format page (shared/session-format.md) alone. Needs numpy and sox
(sox decodes the Ogg Vorbis files and makes the chirp); Debian's /usr/bin/python3.

Usage: write_sound_session.py OUTDIR [--snr-db 10,20] [--repeats 5] [--silent 20] [--seed 1]
                              [--background-dbfs -60] [--sounds DIR] [--sound NAME ...]

Writes OUTDIR/session/ (session.json, audio.wav, tactile.csv, poses.csv, trials.csv,
ground_truth.json with each trial's actuation_time) and OUTDIR/mix.csv, one row per trial:
trial, sound (empty for a background-only trial), onset, end (s), snr_db.

What the audio is:
- background: pink noise (1/f power, 20 Hz to Nyquist, seeded) at --background-dbfs RMS (-60 by
  default) plus a faint mains hum (50, 100, 150 Hz at 12, 18, 22 dB below it), over the whole
  recording; quantised to 16 bits with the rest (one step is -90 dBFS);
- each sound: decoded by sox to mono at 44.1 kHz, cut to at most MAX_SOUND_S with a 30 ms fade,
  its onset the first sample reaching 5% of its peak, its active span from there to the last such
  sample; scaled so that its RMS over the active span is the SNR above the background's RMS
  (the background's RMS over the whole recording, hum included), and added with its onset at
  actuate_start + U(0.15, 0.6) s. Besides the recorded sounds, two made here: "chirp" (sox: a
  sine sweep 300 Hz to 6 kHz in 0.5 s) and "click" (5 ms of seeded white noise, 1 ms fades);
- the trials: "repeats" trials per sound and SNR (--snr-db, a comma-separated list), in a
  shuffled order among "silent" background-only trials. Each trial: 1.1 s before localize_start
  (the tactile background), a 0.8 s localization stage, a 2.0 s actuation stage; a sound ends at
  least 0.1 s before actuate_end.
Tactile: one 4x6 array f3 (localization and actuation array) at 100 Hz, pressed on half its cells
in the second half of every localization stage and squeezed in every actuation stage.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import wave

import numpy as np

RATE = 44100
MAX_SOUND_S = 1.2
PRE_S, LOCALIZE_S, ACTUATE_S = 1.1, 0.8, 2.0
ONSET_RANGE_S = (0.15, 0.6)
DEFAULT_SOUNDS = ["camera-shutter", "bell", "complete", "dialog-warning", "alarm-clock-elapsed",
                  "message", "trash-empty", "chirp", "click"]

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("out")
parser.add_argument("--snr-db", default="10,20", help="SNRs (dB), comma-separated")
parser.add_argument("--repeats", type=int, default=5, help="trials per sound")
parser.add_argument("--silent", type=int, default=20, help="background-only trials")
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--background-dbfs", type=float, default=-60.0,
                    help="the pink noise's RMS (dBFS; the hum follows it)")
parser.add_argument("--sounds", default="/usr/share/sounds/freedesktop/stereo")
parser.add_argument("--sound", action="append", help="a sound (file stem or 'chirp'); repeatable")
args = parser.parse_args()
names = args.sound or DEFAULT_SOUNDS

if shutil.which("sox") is None:
    sys.exit("write_sound_session.py: sox not found (Debian package sox)")


def sox_samples(sox_args):
    """Runs sox with the output as raw mono 32-bit float at RATE on stdout."""
    command = ["sox"] + sox_args[:1] + ["-t", "raw", "-e", "floating-point", "-b", "32", "-c", "1",
                                        "-r", str(RATE), "-"] + sox_args[1:]
    result = subprocess.run(command, check=False, capture_output=True)
    if result.returncode != 0:
        sys.exit("write_sound_session.py: %s failed: %s" % (" ".join(command),
                                                            result.stderr.decode(errors="replace")))
    return np.frombuffer(result.stdout, dtype="<f4").astype(np.float64)


def load_sound(name):
    if name == "chirp":  # a sine sweep, 300 Hz to 6 kHz in 0.5 s, 10 ms fades
        x = sox_samples(["-n", "synth", "0.5", "sine", "300-6000", "fade", "0.01", "0.5", "0.01"])
    elif name == "click":  # 5 ms of white noise, 1 ms fades
        x = np.random.default_rng(5).uniform(-1, 1, int(0.005 * RATE))
        ramp = np.linspace(0, 1, int(0.001 * RATE))
        x[:len(ramp)] *= ramp
        x[len(x) - len(ramp):] *= ramp[::-1]
    else:
        file = os.path.join(args.sounds, name + ".oga")
        if not os.path.isfile(file):
            sys.exit("write_sound_session.py: %s not found (Debian package sound-theme-freedesktop)"
                     % file)
        x = sox_samples([file, "remix", "-"])  # "remix -": the channels' mean
    peak = np.max(np.abs(x))
    if peak <= 0:
        sys.exit("write_sound_session.py: %s is silent" % name)
    loud = np.nonzero(np.abs(x) >= 0.05 * peak)[0]
    onset = int(loud[0])
    x = x[onset:onset + int(MAX_SOUND_S * RATE)].copy()
    fade = min(len(x), int(0.03 * RATE))
    x[len(x) - fade:] *= np.linspace(1.0, 0.0, fade)
    loud = np.nonzero(np.abs(x) >= 0.05 * peak)[0]
    end = int(loud[-1]) + 1
    return x, end  # onset at sample 0; active span [0, end)


rng = np.random.default_rng(args.seed)
sounds = {name: load_sound(name) for name in names}
snrs = [float(v) for v in args.snr_db.split(",")]
plan = [(name, snr) for name in names for snr in snrs for _ in range(args.repeats)]
plan += [("", None)] * args.silent
order = rng.permutation(len(plan))
plan = [plan[k] for k in order]

trial_rows, mix_rows = [], []
t = 0.0
for i, name in enumerate(plan):
    ls = t + PRE_S
    le = ls + LOCALIZE_S
    ae = le + ACTUATE_S
    trial_rows.append((i, round(ls, 4), round(le, 4), round(le, 4), round(ae, 4)))
    t = ae
duration = t + 0.2
n = int(round(duration * RATE))

# Background: pink noise (shaped over a power-of-two length, for a fast FFT) and mains hum.
fft_length = 1 << (n - 1).bit_length()
spectrum = np.fft.rfft(rng.standard_normal(fft_length))
freqs = np.fft.rfftfreq(fft_length, 1.0 / RATE)
spectrum[freqs < 20] = 0
spectrum[freqs >= 20] /= np.sqrt(freqs[freqs >= 20])
background = np.fft.irfft(spectrum, fft_length)[:n]
background_rms = 10 ** (args.background_dbfs / 20)
background *= background_rms / np.sqrt(np.mean(background ** 2))
time = np.arange(n) / RATE
for f, below in ((50, 12), (100, 18), (150, 22)):
    phase = rng.uniform(0, 6.3)
    amplitude = np.sqrt(2) * background_rms * 10 ** (-below / 20)
    background += amplitude * np.sin(2 * np.pi * f * time + phase)
noise_rms = np.sqrt(np.mean(background ** 2))

audio = background.copy()
truth = []
for (i, ls, le, as_, ae), (name, snr) in zip(trial_rows, plan):
    if not name:
        truth.append({"trial": i, "actuated": False, "touched": ["f3"]})
        mix_rows.append((i, "", "", "", ""))
        continue
    x, end = sounds[name]
    latest = ae - 0.1 - len(x) / RATE
    onset = as_ + rng.uniform(ONSET_RANGE_S[0], min(ONSET_RANGE_S[1], latest - as_))
    gain = noise_rms * 10 ** (snr / 20) / np.sqrt(np.mean(x[:end] ** 2))
    start = int(round(onset * RATE))
    audio[start:start + len(x)] += gain * x
    onset = start / RATE
    truth.append({"trial": i, "actuated": True, "touched": ["f3"], "actuation_time": onset})
    mix_rows.append((i, name, "%.6f" % onset, "%.6f" % (onset + end / RATE), "%g" % snr))

peak = np.max(np.abs(audio))
if peak >= 1.0:
    sys.exit("write_sound_session.py: the mix clips (peak %.2f): lower --snr-db" % peak)

out = os.path.join(args.out, "session")
os.makedirs(out, exist_ok=True)


def path(name):
    return os.path.join(out, name)


with wave.open(path("audio.wav"), "wb") as f:
    f.setnchannels(1)
    f.setsampwidth(2)
    f.setframerate(RATE)
    f.writeframes(np.round(audio * 32767).astype("<i2").tobytes())

manifest = {
    "format": "audio-tactile-session",
    "version": 1,
    "object": "speaker",
    "behavior": "squeeze",
    "audio": {"file": "audio.wav", "channel": 0},
    "tactile": {
        "file": "tactile.csv",
        "arrays": [{"name": "f3", "rows": 4, "cols": 6, "pitch": [0.0045, 0.0045]}],
        "localization_arrays": ["f3"],
        "actuation_array": "f3",
    },
    "poses": {"file": "poses.csv"},
    "trials": {"file": "trials.csv"},
    "notes": "tests/data/write_sound_session.py: freedesktop sounds over pink noise at %s dB SNR"
             % args.snr_db,
}
with open(path("session.json"), "w") as f:
    json.dump(manifest, f, indent=1)

with open(path("trials.csv"), "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["trial", "localize_start", "localize_end", "actuate_start", "actuate_end"])
    w.writerows(trial_rows)

tactile_t = np.arange(0.0, duration, 0.01)
values = 500 + rng.normal(0, 5, (len(tactile_t), 24))
for _, ls, le, as_, ae in trial_rows:
    press = (tactile_t >= ls + 0.5 * (le - ls)) & (tactile_t < le)
    values[press, :12] += 250
    values[(tactile_t >= as_) & (tactile_t < ae)] += 300
with open(path("tactile.csv"), "w", newline="") as f:
    f.write(",".join(["t"] + ["f3_%d" % c for c in range(24)]) + "\n")
    for row_t, row in zip(tactile_t, values):
        f.write("%.3f," % row_t + ",".join("%.2f" % v for v in row) + "\n")

with open(path("poses.csv"), "w", newline="") as f:
    f.write("t,frame,x,y,z,qx,qy,qz,qw\n")
    for k in range(int(duration * 10) + 1):
        f.write("%.1f,f3,0.5,0.0,0.2,0,0,0,1\n" % (k / 10))

with open(path("ground_truth.json"), "w") as f:
    json.dump({"model_from_robot": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
               "functional_point": [0, 0, 0], "functional_radius": 0.01, "trials": truth}, f,
              indent=1)

with open(os.path.join(args.out, "mix.csv"), "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["trial", "sound", "onset", "end", "snr_db"])
    w.writerows(mix_rows)
