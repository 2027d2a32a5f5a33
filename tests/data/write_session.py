#!/usr/bin/env python3
"""Writes a small recorded session as a third-party recorder would, following the format page
(shared/session-format.md) alone: CRLF CSVs (the csv module's default), a jittered tactile rate,
exponents, unnormalised quaternions, an extra pose frame, unknown manifest keys, and a stereo WAV
with the microphone on channel 1. Standard library only.

Usage: write_session.py OUTDIR [--encoding pcm16|pcm24|float32]

--encoding picks the WAV's sample format (16-bit PCM by default; 24-bit PCM; 32-bit IEEE float,
format tag 3 with a fact chunk, written by hand since the wave module writes only PCM). Every
encoding carries the same signal: the 16-bit file truncates it to 16-bit steps, the others keep
it at their own resolution, scaled so that every reader's full scale (2^15, 2^23, 1.0) is the
same level. Every other file is byte-identical across encodings.
"""
import argparse
import csv
import json
import math
import os
import random
import struct
import sys
import wave

parser = argparse.ArgumentParser(description="Writes a small third-party recorded session.")
parser.add_argument("out", help="the session folder to write")
parser.add_argument("--encoding", choices=["pcm16", "pcm24", "float32"], default="pcm16",
                    help="the WAV's sample format (default pcm16)")
args = parser.parse_args()
out = args.out
os.makedirs(out, exist_ok=True)
random.seed(7)
DURATION, RATE = 10.0, 16000
ARRAYS = ["f1", "f2", "f3", "palm"]
TRIALS = [(0, 1.5, 2.5, 2.5, 3.5), (1, 4.6, 5.5, 5.6, 6.8), (2, 7.9, 8.6, 8.6, 9.7)]


def path(name):
    return os.path.join(out, name)


def actuating(t):
    return any(a <= t < b for _, _, _, a, b in TRIALS)


def pressing(t):
    """The hand closes on the tool in the second half of each localization stage."""
    return any(ls + 0.5 * (le - ls) <= t < le for _, ls, le, _, _ in TRIALS)


manifest = {
    "format": "audio-tactile-session",
    "version": 1,
    "recorder": {"name": "write_session.py", "language": "python"},
    "object": "drill",
    "behavior": "squeeze",
    "audio": {"file": "mic.wav", "channel": 1, "gain_db": 6},
    "tactile": {
        "file": "tactile.csv",
        "arrays": [{"name": n, "rows": 4, "cols": 6, "pitch": [0.009 if n == "palm" else 0.0045] * 2}
                   for n in ARRAYS],
        "localization_arrays": ARRAYS,
        "actuation_array": "f3",
    },
    "poses": {"file": "poses.csv"},
    "trials": {"file": "trials.csv"},
    "notes": "written by tests/data/write_session.py",
}
with open(path("session.json"), "w") as f:
    json.dump(manifest, f, indent=1)

with open(path("trials.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["trial", "localize_start", "localize_end", "actuate_start", "actuate_end"])
    w.writerows(TRIALS)

# Tactile: about 100 Hz with jitter; some columns in exponent form.
with open(path("tactile.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["t"] + ["%s_%d" % (n, i) for n in ARRAYS for i in range(24)])
    t = 0.0
    while t < DURATION:
        base = 500 + (300 if actuating(t) else 0)
        values = [base + random.gauss(0, 5) for _ in range(96)]
        if pressing(t):  # a contact patch: half of each array's cells
            values = [v + (250 if i % 24 < 12 else 0) for i, v in enumerate(values)]
        w.writerow(["%.5f" % t] + [("%.4e" if i % 3 == 0 else "%.2f") % v for i, v in enumerate(values)])
        t += 0.01 + random.uniform(-0.003, 0.003)

# Poses: 50 Hz, frames in a shuffled order at each time, plus a frame the manifest does not know.
with open(path("poses.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["t", "frame", "x", "y", "z", "qx", "qy", "qz", "qw"])
    for k in range(int(DURATION * 50)):
        t = k / 50
        frames = ARRAYS + ["wrist"]
        random.shuffle(frames)
        for i, frame in enumerate(frames):
            angle = 0.2 * t + i
            scale = 2.5  # the reader normalises
            w.writerow([t, frame, 0.5 + 0.01 * i, -0.03 + 1e-3 * t, "%.6e" % (0.2 + 0.001 * i),
                        0.0, 0.0, scale * math.sin(angle / 2), scale * math.cos(angle / 2)])

# Audio: channel 0 another microphone's noise, channel 1 (the one named) the tool's motor while
# actuating: a tone with its harmonic over broadband noise, as a drill sounds.
frames = int(DURATION * RATE)
levels = []  # in 16-bit steps (full scale 32768), interleaved: channel 0, channel 1, ...
for n in range(frames):
    t = n / RATE
    tone = (0.4 * math.sin(2 * math.pi * 880 * t) + 0.15 * math.sin(2 * math.pi * 1760 * t)
            + 0.25 * random.uniform(-1, 1)) if actuating(t) else 0.0
    levels += [3000 * random.uniform(-1, 1), 32767 * (tone + random.uniform(-0.01, 0.01))]


def write_float_wav(file, channels, rate, values):
    """RIFF/WAVE with WAVE_FORMAT_IEEE_FLOAT (3): an 18-byte fmt chunk and a fact chunk."""
    data = struct.pack("<%df" % len(values), *values)
    fmt = struct.pack("<HHIIHHH", 3, channels, rate, rate * channels * 4, channels * 4, 32, 0)
    fact = struct.pack("<I", len(values) // channels)
    body = (b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"fact" + struct.pack("<I", 4)
            + fact + b"data" + struct.pack("<I", len(data)) + data)
    with open(file, "wb") as f:
        f.write(b"RIFF" + struct.pack("<I", len(body)) + body)


if args.encoding == "float32":
    write_float_wav(path("mic.wav"), 2, RATE, [v / 32768 for v in levels])
else:
    if args.encoding == "pcm16":
        width, data = 2, struct.pack("<%dh" % len(levels), *[int(v) for v in levels])
    else:  # pcm24: three little-endian bytes per sample, 2^23 full scale
        width = 3
        data = b"".join(struct.pack("<i", max(-(1 << 23), min((1 << 23) - 1, round(v * 256))))[:3]
                        for v in levels)
    with wave.open(path("mic.wav"), "wb") as f:
        f.setnchannels(2)
        f.setsampwidth(width)
        f.setframerate(RATE)
        f.writeframes(data)
