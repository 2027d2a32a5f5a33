#!/usr/bin/python3
"""Records a session folder as a robot would have recorded it in a ROS 1 bag, with the map that
imports it back (docs/rosbag.md). For the import tests (issue 18): the session written directly
and the one imported from this bag must agree.

    session_to_bag.py SESSION OUT.bag OUT.map.json [options]

What goes into the bag (epoch-like times: T0 + the session time, in integer ns):
  - audio: audio_common_msgs/AudioData chunks of the WAV's PCM16 bytes on /mic/audio (record time
    = the chunk's first sample) and one audio_common_msgs/AudioInfo on /mic/audio_info just before;
    --audio stamped: AudioDataStamped with the header stamp; --audio mp3: the MP3 file given with
    --mp3 FILE, cut into chunks;
  - tactile: a custom acme_hand/TactileArray (Header, string name, float32[] pressure, uint32
    status) per array on /hand/tactile/NAME, or all on /hand/tactile (--tactile one-topic);
    --cells reversed stores each array's cells in reverse order (the map then gives `cells`);
  - poses: /tf with a two-level tree base_link -> arm_link -> NAME_link, the array frame NAME_pad
    a static child of NAME_link on /tf_static, which also puts world above base_link; or
    geometry_msgs/PoseStamped on /hand/pose/NAME (--poses posestamped);
  - trials: std_msgs/String markers on /behavior/stage (with a few other states in between), or
    trials.csv copied beside the bag (--trials csv).
Header stamps are the sample times and record times lag them by 2 ms; --stamp record makes the
record times the sample times and the header stamps meaningless (all at T0 - 1000 s), for a map
with "stamp": "record".
"""
import argparse
import csv
import heapq
import itertools
import json
import math
import os
import shutil
import sys
import wave

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rosbag_writer as rw  # noqa: E402

T0 = 1712345678000000000
LATENCY = 2000000  # ns: a message is recorded after its stamp

rw.define("acme_hand/TactileArray", """\
# One pad of the ACME hand (a type the project has never seen)
Header header
string name
float32[] pressure   # raw readings
uint32 status
""")


def ns_of(t):
    return T0 + int(round(float(t) * 1e9))


# Quaternions as (x, y, z, w); poses as (position, quaternion).
def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def qconj(q):
    return (-q[0], -q[1], -q[2], q[3])


def qrot(q, v):
    x, y, z, _ = qmul(qmul(q, (v[0], v[1], v[2], 0.0)), qconj(q))
    return (x, y, z)


def compose(a, b):
    pa, qa = a
    pb, qb = b
    r = qrot(qa, pb)
    return ((pa[0] + r[0], pa[1] + r[1], pa[2] + r[2]), qmul(qa, qb))


def inverse(a):
    p, q = a
    qi = qconj(q)
    r = qrot(qi, p)
    return ((-r[0], -r[1], -r[2]), qi)


def normalized(q):
    n = math.sqrt(sum(c * c for c in q))
    return tuple(c / n for c in q)


def arm_pose(t):
    """base_link -> arm_link: a moving arm, so that composing the tree matters."""
    a = 0.4 * math.sin(0.3 * t)
    return ((0.1 + 0.05 * math.sin(0.7 * t), -0.02 * t, 0.3),
            (0.0, 0.0, math.sin(a / 2), math.cos(a / 2)))


def pad_offset(i):
    """NAME_link -> NAME_pad: a fixed mount per array."""
    a = 0.2 + 0.1 * i
    return ((0.001 * (i + 1), -0.002, 0.01), (math.sin(a / 2), 0.0, 0.0, math.cos(a / 2)))


def transform(parent, child, stamp_ns, pose):
    (x, y, z), (qx, qy, qz, qw) = pose
    return {"header": {"stamp": stamp_ns, "frame_id": parent}, "child_frame_id": child,
            "transform": {"translation": {"x": x, "y": y, "z": z},
                          "rotation": {"x": qx, "y": qy, "z": qz, "w": qw}}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("session")
    ap.add_argument("bag")
    ap.add_argument("map")
    ap.add_argument("--tactile", choices=["per-array", "one-topic"], default="per-array")
    ap.add_argument("--cells", choices=["natural", "reversed"], default="natural")
    ap.add_argument("--poses", choices=["tf", "posestamped"], default="tf")
    ap.add_argument("--trials", choices=["markers", "csv"], default="markers")
    ap.add_argument("--stamp", choices=["header", "record"], default="header")
    ap.add_argument("--audio", choices=["data", "stamped", "mp3"], default="data")
    ap.add_argument("--mp3")
    ap.add_argument("--chunk", type=int, default=4410, help="audio frames per message")
    ap.add_argument("--compression", default="none")
    args = ap.parse_args()

    manifest = json.load(open(os.path.join(args.session, "session.json")))
    arrays = manifest["tactile"]["arrays"]
    names = [a["name"] for a in arrays]
    cells = {a["name"]: a["rows"] * a["cols"] for a in arrays}
    record_mode = args.stamp == "record"

    def stamps(t_ns):
        """(header stamp, record time) of a sample at t_ns."""
        return (T0 - 1000 * 10**9, t_ns) if record_mode else (t_ns, t_ns + LATENCY)

    String = "std_msgs/String"
    audio_file = os.path.join(args.session, manifest.get("audio", {}).get("file", "audio.wav"))
    w = wave.open(audio_file)
    rate, channels, width = w.getframerate(), w.getnchannels(), w.getsampwidth()
    assert width == 2, "the test sessions are pcm16"

    # Each stream yields (record ns, topic, message) in increasing record time; they are merged
    # (stably: equal times keep stream order, then their order within a stream) as they are
    # written, so that an hour's session never sits in memory as messages.
    def metadata():
        yield T0 - 2000000, "/mic/audio_info", rw.make("audio_common_msgs/AudioInfo", {
            "channels": channels, "sample_rate": rate, "sample_format": "S16LE",
            "bitrate": rate * 16 * channels, "coding_format": "mp3" if args.audio == "mp3" else "wave"})
        if args.poses == "tf":
            statics = [transform("world", "base_link", T0, ((0.0, 0.0, 0.75), (0.0, 0.0, 0.0, 1.0)))]
            for i, n in enumerate(names):
                statics.append(transform(n + "_link", n + "_pad", T0, pad_offset(i)))
            yield T0 - 1000000, "/tf_static", rw.make("tf2_msgs/TFMessage", {"transforms": statics})

    def audio():
        if args.audio == "mp3":
            payload = open(args.mp3, "rb").read()
            step = 4096
            for k, i in enumerate(range(0, len(payload), step)):
                yield T0 + k, "/mic/audio", rw.make("audio_common_msgs/AudioData",
                                                    {"data": payload[i:i + step]})
            return
        frame_bytes = 2 * channels
        total = w.getnframes()
        for i in range(0, total, args.chunk):
            t = T0 + (i * 10**9 + rate // 2) // rate
            data = w.readframes(min(args.chunk, total - i))
            if args.audio == "stamped":
                header, record = stamps(t)
                msg = rw.make("audio_common_msgs/AudioDataStamped", {
                    "header": {"stamp": header, "frame_id": "mic"}, "audio": {"data": data}})
            else:
                msg, record = rw.make("audio_common_msgs/AudioData", {"data": data}), t
            yield record, "/mic/audio", msg
        assert frame_bytes

    def tactile():
        tactile_file = os.path.join(args.session, manifest["tactile"].get("file", "tactile.csv"))
        TactileArray = rw.msg_class("acme_hand/TactileArray")
        with open(tactile_file) as f:
            reader = csv.reader(f)
            header = next(reader)
            cols = {n: [header.index("%s_%d" % (n, c)) for c in range(cells[n])] for n in names}
            for seq, row in enumerate(reader):
                t = ns_of(row[0])
                stamp, record = stamps(t)
                for n in names:
                    values = [float(row[c]) for c in cols[n]]
                    if args.cells == "reversed":
                        values = values[::-1]
                    msg = TactileArray()
                    msg.header.seq = seq
                    msg.header.stamp = rw.ros_time(stamp)
                    msg.header.frame_id = n + "_pad"
                    msg.name = n
                    msg.pressure = values
                    topic = "/hand/tactile" if args.tactile == "one-topic" else "/hand/tactile/" + n
                    yield record, topic, msg
                if seq == 0 and args.tactile == "one-topic":
                    # A pad the session does not use: the one-topic import must skip it.
                    extra = TactileArray()
                    extra.header.stamp = rw.ros_time(stamp)
                    extra.name = "thumb_base"
                    extra.pressure = [1.0, 2.0]
                    yield record, "/hand/tactile", extra

    def poses():
        poses_file = os.path.join(args.session, manifest.get("poses", {}).get("file", "poses.csv"))
        with open(poses_file) as f:
            group, group_t = [], None
            for row in itertools.chain(csv.DictReader(f), [None]):
                if row is not None and row["frame"] not in names:
                    continue
                if group and (row is None or row["t"] != group_t):
                    yield from pose_messages(group_t, group)
                    group = []
                if row is None:
                    break
                group_t = row["t"]
                q = normalized(tuple(float(row[k]) for k in ("qx", "qy", "qz", "qw")))
                p = tuple(float(row[k]) for k in ("x", "y", "z"))
                group.append((row["frame"], (p, q)))

    def pose_messages(t_text, frames_at):
        t = ns_of(t_text)
        stamp, record = stamps(t)
        if args.poses == "tf":
            arm = arm_pose(float(t_text))
            transforms = [transform("base_link", "arm_link", stamp, arm)]
            for n, pose in frames_at:
                i = names.index(n)
                # arm -> link = arm^-1 * pose * pad^-1, so that base -> arm -> link -> pad is pose.
                link = compose(compose(inverse(arm), pose), inverse(pad_offset(i)))
                transforms.append(transform("arm_link", n + "_link", stamp, link))
            yield record, "/tf", rw.make("tf2_msgs/TFMessage", {"transforms": transforms})
        else:
            for n, ((x, y, z), (qx, qy, qz, qw)) in frames_at:
                yield record, "/hand/pose/" + n, rw.make("geometry_msgs/PoseStamped", {
                    "header": {"stamp": stamp, "frame_id": "base_link"},
                    "pose": {"position": {"x": x, "y": y, "z": z},
                             "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}})

    trials_file = os.path.join(args.session, manifest.get("trials", {}).get("file", "trials.csv"))

    def markers():
        if args.trials != "markers":
            return
        with open(trials_file) as f:
            for row in csv.DictReader(f):
                for stage in ("localize_start", "localize_end", "actuate_start", "actuate_end"):
                    yield ns_of(row[stage]), "/behavior/stage", rw.make(String, {"data": stage})
                yield ns_of(row["actuate_end"]) + 1000, "/behavior/stage", rw.make(String, {"data": "retract"})

    if args.trials == "csv":
        shutil.copy(trials_file, os.path.join(os.path.dirname(os.path.abspath(args.bag)), "trials.csv"))
    with rw.open_bag(args.bag, compression=args.compression) as bag:
        for record, topic, msg in heapq.merge(metadata(), audio(), tactile(), poses(), markers(),
                                              key=lambda e: e[0]):
            bag.write(topic, msg, rw.ros_time(record))

    # --- the map ---
    ros = {"stamp": args.stamp, "time_zero": "first_message"}
    ros["audio"] = {"topic": "/mic/audio", "info_topic": "/mic/audio_info"}
    order = None
    if args.cells == "reversed":
        order = {n: list(range(cells[n] - 1, -1, -1)) for n in names}
    if args.tactile == "one-topic":
        ros["tactile"] = {"topic": "/hand/tactile", "field": "pressure", "name_field": "name"}
        if order:
            ros["tactile"]["cells"] = order[names[0]]
    else:
        ros["tactile"] = {}
        for n in names:
            ros["tactile"][n] = {"topic": "/hand/tactile/" + n, "field": "pressure"}
            if order:
                ros["tactile"][n]["cells"] = order[n]
    if args.poses == "tf":
        ros["poses"] = {"topic": "/tf", "static_topic": "/tf_static", "base_frame": "base_link",
                        "frames": {n: n + "_pad" for n in names}}
    else:
        ros["poses"] = {n: {"topic": "/hand/pose/" + n} for n in names}
        ros["poses"]["base_frame"] = "base_link"
    if args.trials == "markers":
        ros["trials"] = {"topic": "/behavior/stage", "field": "data"}
    else:
        ros["trials"] = {"csv": "trials.csv"}
    manifest["ros"] = ros
    with open(args.map, "w") as f:
        json.dump(manifest, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
