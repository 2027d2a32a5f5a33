#!/usr/bin/env python3
"""A plain numpy implementation of the paper's audio rule, independent of Actuate's code, for
comparing decisions on the same session files (docs/detection.md, "Short sounds").

    reference_detector.py SESSION [options]

Reads SESSION/session.json, its trials.csv and WAV (PCM 16/24-bit or float32, the manifest's
channel), and ground_truth.json when present. Per trial it prints
`trial,truth,decision,time` (truth empty without ground truth; time of the first frame of the
confirming run, empty when none), then one summary line `# recall R precision P ...`.

The default is the plain reference: frames of round(0.0266 rate) samples every round(0.0133 rate),
a Hann window, a 2048-point FFT, power |X|^2 / sum(w^2), the first 1024 bins averaged in fours
into 256 bands, then 10 log10 (mean power + 1e-12); each band's mean and population standard
deviation over the frames whose centre lies in the 0.5 s before actuate_start, no floor; a frame
deviates when at least k = 86 bands are >= 2.5 standard deviations from their means (two-sided);
an event is 5 consecutive deviating frames whose centres lie in [actuate_start, actuate_end).
Each option switches one factor:

  --bands actuate     Actuate's bands: FFT of the smallest 2^a 3^b 5^c size >= max(L, 2 bins)
                      (1200 at 44.1 kHz), band b = FFT bins j with floor(j 2 bins / N) = b, the
                      Nyquist bin in the last band (model/Spectrogram.h)
  --std-floor X       raise standard deviations below X dB to X (Actuate: 0.5)
  --mean-of-db        a band's value is the mean of its bins' dB, not the dB of their mean power
  --window W          hann-symmetric (numpy.hanning, default), hann-periodic (Actuate), hamming,
                      rectangular
  --rule transient    n deviating frames among m consecutive ones (--tn 2 --tm 3)
  --n N --k K --sigma S
"""
import argparse
import csv
import json
import math
import os
import struct
import sys

import numpy as np


def read_wav(path, channel):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        sys.exit("%s: not a RIFF/WAVE file" % path)
    pos, fmt, payload, sub = 12, None, None, None
    while pos + 8 <= len(data):
        cid, size = data[pos:pos + 4], struct.unpack("<I", data[pos + 4:pos + 8])[0]
        body = data[pos + 8:pos + 8 + size]
        if cid == b"fmt ":
            fmt = struct.unpack("<HHIIHH", body[:16])
            if len(body) >= 26:
                sub = struct.unpack("<H", body[24:26])[0]
        elif cid == b"data":
            payload = body
        pos += 8 + size + (size & 1)
    if fmt is None or payload is None:
        sys.exit("%s: no fmt or data chunk" % path)
    tag, channels, rate, _, _, bits = fmt
    if tag == 0xFFFE and sub is not None:  # WAVE_FORMAT_EXTENSIBLE: the sub-format GUID's first two bytes
        tag = sub
    if tag == 3 and bits == 32:
        x = np.frombuffer(payload, dtype="<f4").astype(np.float64)
    elif tag == 1 and bits == 16:
        x = np.frombuffer(payload, dtype="<i2").astype(np.float64) / 32768.0
    elif tag == 1 and bits == 24:
        b = np.frombuffer(payload[:len(payload) // 3 * 3], dtype=np.uint8).reshape(-1, 3).astype(np.int32)
        v = b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16)
        v = np.where(v >= 1 << 23, v - (1 << 24), v)
        x = v.astype(np.float64) / float(1 << 23)
    else:
        sys.exit("%s: unsupported encoding (format %d, %d bits)" % (path, tag, bits))
    n = len(x) // channels
    if not 0 <= channel < channels:
        sys.exit("%s: no channel %d (%d channels)" % (path, channel, channels))
    return x[:n * channels].reshape(n, channels)[:, channel], float(rate)


def window(kind, length):
    i = np.arange(length)
    if kind == "hann-symmetric":
        return np.hanning(length)
    if kind == "hann-periodic":
        return 0.5 - 0.5 * np.cos(2 * np.pi * i / length)
    if kind == "hamming":
        return 0.54 - 0.46 * np.cos(2 * np.pi * i / length)
    if kind == "rectangular":
        return np.ones(length)
    sys.exit("unknown window " + kind)


def smooth_size(minimum):
    n = max(minimum, 1)
    while True:
        m = n
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        if m == 1:
            return n
        n += 1


def spectrogram(x, rate, args):
    L, hop, bins = int(round(0.0266 * rate)), int(round(0.0133 * rate)), 256
    frames = (len(x) - L) // hop + 1
    w = window(args.window, L)
    if args.bands == "fours":
        N = 2048
        band_of = np.minimum(np.arange(1024) // 4, bins - 1)
        used = 1024
    else:
        N = smooth_size(max(L, 2 * bins))
        j = np.arange(N // 2 + 1)
        band_of = np.minimum(j * 2 * bins // N, bins - 1)
        used = N // 2 + 1
    counts = np.bincount(band_of, minlength=bins).astype(np.float64)
    out = np.empty((frames, bins))
    energy = np.sum(w * w)
    chunk = 4096
    for f0 in range(0, frames, chunk):
        f1 = min(frames, f0 + chunk)
        idx = (np.arange(f0, f1) * hop)[:, None] + np.arange(L)[None, :]
        p = np.abs(np.fft.rfft(x[idx] * w, N, axis=1)) ** 2 / energy
        p = p[:, :used]
        if args.mean_of_db:
            out[f0:f1] = (10 * np.log10(p + 1e-12)) @ np.eye(bins)[band_of] / counts
        else:
            acc = (p @ np.eye(bins)[band_of]) / counts
            out[f0:f1] = 10 * np.log10(acc + 1e-12)
    times = (np.arange(frames) * hop + L / 2.0) / rate
    return out, times


def first_run(dev, n):
    run = 0
    for i, d in enumerate(dev):
        run = run + 1 if d else 0
        if run >= n:
            return i + 1 - n
    return None


def first_window(dev, n, m):
    hits = []
    for i, d in enumerate(dev):
        if d:
            hits.append(i)
            if len(hits) >= n and i - hits[-n] < m:
                return hits[-n]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("session")
    ap.add_argument("--bands", choices=["fours", "actuate"], default="fours")
    ap.add_argument("--std-floor", type=float, default=0.0)
    ap.add_argument("--mean-of-db", action="store_true")
    ap.add_argument("--window", default="hann-symmetric")
    ap.add_argument("--rule", choices=["paper", "transient"], default="paper")
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--tn", type=int, default=2)
    ap.add_argument("--tm", type=int, default=3)
    ap.add_argument("--k", type=int, default=86)
    ap.add_argument("--sigma", type=float, default=2.5)
    ap.add_argument("--background", type=float, default=0.5)
    ap.add_argument("--quiet", action="store_true", help="print the summary line only")
    args = ap.parse_args()

    with open(os.path.join(args.session, "session.json")) as f:
        manifest = json.load(f)
    audio = manifest.get("audio", {})
    x, rate = read_wav(os.path.join(args.session, audio.get("file", "audio.wav")), int(audio.get("channel", 0)))
    with open(os.path.join(args.session, manifest.get("trials", {}).get("file", "trials.csv")), newline="") as f:
        trials = [(int(r["trial"]), float(r["actuate_start"]), float(r["actuate_end"])) for r in csv.DictReader(f)]
    truth = {}
    gt_path = os.path.join(args.session, "ground_truth.json")
    if os.path.exists(gt_path):
        with open(gt_path) as f:
            truth = {t["trial"]: bool(t["actuated"]) for t in json.load(f)["trials"]}

    S, times = spectrogram(x, rate, args)
    tp = fp = fn = tn = 0
    rows = []
    for trial, a0, a1 in trials:
        bg = (times >= a0 - args.background) & (times < a0)
        stage = (times >= a0) & (times < a1)
        decision, when = False, ""
        if bg.any():
            mean = S[bg].mean(axis=0)
            std = np.maximum(S[bg].std(axis=0), args.std_floor)
            with np.errstate(divide="ignore", invalid="ignore"):
                z = np.abs(S[stage] - mean) / std
            dev = (z >= args.sigma).sum(axis=1) >= args.k
            first = first_run(dev, args.n) if args.rule == "paper" else first_window(dev, args.tn, args.tm)
            if first is not None:
                decision, when = True, "%.4f" % times[stage][first]
        t = truth.get(trial)
        if t is not None:
            tp += t and decision
            fn += t and not decision
            fp += (not t) and decision
            tn += (not t) and not decision
        rows.append("%d,%s,%d,%s" % (trial, "" if t is None else int(t), int(decision), when))
    if not args.quiet:
        print("trial,truth,decision,time")
        print("\n".join(rows))
    recall = tp / (tp + fn) if tp + fn else float("nan")
    precision = tp / (tp + fp) if tp + fp else float("nan")
    print("# recall %.3f precision %.3f tp %d fn %d fp %d tn %d" % (recall, precision, tp, fn, fp, tn))


if __name__ == "__main__":
    main()
