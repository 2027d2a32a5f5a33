#!/usr/bin/python3
"""Writes ROS 1 bags for the tests from message definition text alone (issue 18).

No generated message packages are needed: classes come from genpy.dynamic.generate_dynamic over
the full definition text (the md5 is computed from that text), so a test can write a lab's custom
type the project has never seen. Needs Debian's python3-rosbag and python3-genpy; run it with
/usr/bin/python3.

As a module (tests/data on sys.path):

    import rosbag_writer as rw
    rw.define("acme_hand/TactileFrame", "Header header\\nint16[24] cells\\nfloat64[] pressure")
    Frame = rw.msg_class("acme_hand/TactileFrame")            # definition from the registry
    String = rw.msg_class("std_msgs/String", rw.full_definition("std_msgs/String"))
    with rw.open_bag("out.bag", compression="bz2") as bag:
        bag.write("/stage", rw.make("std_msgs/String", {"data": "localize_start"}), rw.ros_time(ns))

As a command: rosbag_writer.py SPEC.json OUT.bag (or SPEC "-" for stdin), SPEC being

    {
      "compression": "none" | "bz2" | "lz4",        # default none
      "chunk_threshold": 786432,                    # bytes per chunk before it is closed
      "definitions": {"acme_hand/TactileFrame": "Header header\\n..."},  # own text per type,
                                                    # added to the standard ones below
      "connections": [{"topic": "/t", "type": "pkg/Type",
                       "definition": "full text",  # optional: else built from the registry
                       "md5": "..."}],             # optional: else genpy's (or 32 x '0' for raw)
      "messages": [{"topic": "/t", "t": 1712345678000000001,     # record time, ns
                    "value": {"field": 1, "nested": {"x": 2.0}, "list": [{...}, ...],
                              "stamp": 1712345678123456789,     # time/duration fields: ns
                              "data": {"hex": "0102"} | {"zeros": 1000} | {"ramp": 1000}},
                    "count": 1, "period_ns": 0,  # repeat it `count` times, `period_ns` apart
                                                 # (header.seq, when present, counts up)
                    "raw_hex": "..."}],          # instead of value: these bytes, unchecked
      "unindexed": false,     # drop the index and zero the header's index fields, as a
                              # recorder killed mid-bag leaves it (`rosbag reindex` fixes it)
      "truncate": null        # cut the file to this many bytes (negative: that many off the end)
    }

Messages are written in the order given (record order is the bag reader's business). With a
connection's "definition" that does not parse (or "raw_hex" that does not match it), the
connection header carries the text as given, for the reader's error tests.
"""
import hashlib
import io
import json
import re
import struct
import sys

import genpy
import genpy.dynamic
import rosbag

SEPARATOR = "=" * 80

# Own text (no dependencies inlined) of the standard types the import reads: the public ROS
# definitions, comments included, as `rosbag record` stores them.
STANDARD = {
    "std_msgs/Header": """\
# Standard metadata for higher-level stamped data types.
# This is generally used to communicate timestamped data
# in a particular coordinate frame.
#
# sequence ID: consecutively increasing ID
uint32 seq
#Two-integer timestamp that is expressed as:
# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')
# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')
# time-handling sugar is provided by the client library
time stamp
#Frame this data is associated with
string frame_id
""",
    "std_msgs/String": "string data\n",
    "std_msgs/MultiArrayDimension": """\
string label   # label of given dimension
uint32 size    # size of given dimension (in type units)
uint32 stride  # stride of given dimension
""",
    "std_msgs/MultiArrayLayout": """\
# The multiarray declares a generic multi-dimensional array of a
# particular data type.  Dimensions are ordered from outer most
# to inner most.

MultiArrayDimension[] dim # Array of dimension properties
uint32 data_offset        # padding elements at front of data
""",
    "std_msgs/Float32MultiArray": """\
# Please look at the MultiArrayLayout message definition for
# documentation on all multiarrays.

MultiArrayLayout  layout        # specification of data layout
float32[]         data          # array of data

""",
    "audio_common_msgs/AudioData": "uint8[] data\n",
    "audio_common_msgs/AudioDataStamped": "std_msgs/Header header\naudio_common_msgs/AudioData audio\n",
    "audio_common_msgs/AudioInfo": """\
# This message contains the audio meta data

# Number of channels
uint8 channels
# Sampling rate [Hz]
uint32 sample_rate
# Audio format (e.g. S16LE)
string sample_format
# Amount of audio data per second [bits/s]
uint32 bitrate
# Audio coding format (e.g. WAVE, MP3)
string coding_format
""",
    "geometry_msgs/Point": """\
# This contains the position of a point in free space
float64 x
float64 y
float64 z
""",
    "geometry_msgs/Quaternion": """\
# This represents an orientation in free space in quaternion form.

float64 x
float64 y
float64 z
float64 w
""",
    "geometry_msgs/Pose": """\
# A representation of pose in free space, composed of position and orientation. 
Point position
Quaternion orientation
""",
    "geometry_msgs/PoseStamped": """\
# A Pose with reference coordinate frame and timestamp
Header header
Pose pose
""",
    "geometry_msgs/Vector3": """\
# This represents a vector in free space. 
# It is only meant to represent a direction. Therefore, it does not
# make sense to apply a translation to it (e.g., when applying a 
# generic rigid transformation to a Vector3, tf2 will only apply the
# rotation). If you want your data to be translatable too, use the
# geometry_msgs/Point message instead.

float64 x
float64 y
float64 z""",
    "geometry_msgs/Transform": """\
# This represents the transform between two coordinate frames in free space.

Vector3 translation
Quaternion rotation
""",
    "geometry_msgs/TransformStamped": """\
# This expresses a transform from coordinate frame header.frame_id
# to the coordinate frame child_frame_id
#
# This message is mostly used by the 
# <a href="http://wiki.ros.org/tf">tf</a> package. 
# See its documentation for more information.

Header header
string child_frame_id # the frame id of the child frame
Transform transform
""",
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
}

# The md5s ROS publishes for some of them: a check that the texts above are the real ones.
KNOWN_MD5 = {
    "std_msgs/Header": "2176decaecbce78abc3b96ef049fabed",
    "std_msgs/String": "992ce8a1687cec8c8bd883ec73ca41d1",
    "geometry_msgs/PoseStamped": "d3812c3cbc69362b77dc0b19b345f8f5",
    "geometry_msgs/TransformStamped": "b5764a33bfeb3588febc2682852579b0",
    "tf2_msgs/TFMessage": "94810edda583a504dfda3829e70d7eec",
    "std_msgs/Float32MultiArray": "6a40e0ffa6a17a503ac3f8616991b1f6",
}

BUILTINS = {"bool", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64",
            "float32", "float64", "string", "time", "duration", "byte", "char"}

_registry = dict(STANDARD)
_classes = {}


def define(type_name, own_text):
    """Adds (or replaces) a type's own definition text, for full_definition and msg_class."""
    _registry[type_name] = own_text
    _classes.clear()


def _field_types(own_text):
    for line in own_text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or "=" in line.split(None, 1)[1]:
            continue  # a constant (its type is builtin) or nothing
        yield re.sub(r"\[\d*\]$", "", parts[0])


def _resolve(name, package):
    if name in BUILTINS:
        return None
    if name == "Header":
        return "std_msgs/Header"
    return name if "/" in name else package + "/" + name


def full_definition(type_name):
    """The text `rosbag record` stores: the type's own text, then each type it uses (depth first,
    once) after a line of 80 '=' and `MSG: pkg/Type`."""
    order, seen = [], set()

    def visit(name):
        package = name.split("/", 1)[0]
        for field in _field_types(_registry[name]):
            dep = _resolve(field, package)
            if dep is not None and dep not in seen:
                if dep not in _registry:
                    raise KeyError("%s uses %s, which has no definition" % (name, dep))
                seen.add(dep)
                order.append(dep)
                visit(dep)

    visit(type_name)
    text = _registry[type_name]
    for dep in order:
        text += "\n" + SEPARATOR + "\nMSG: " + dep + "\n" + _registry[dep]
    return text


def classes(type_name, full_text=None):
    """Every genpy class generated from a full definition text (the registry's when None),
    keyed by pkg/Type."""
    text = full_text if full_text is not None else full_definition(type_name)
    key = (type_name, text)
    if key not in _classes:
        _classes[key] = genpy.dynamic.generate_dynamic(type_name, text)
    return _classes[key]


def msg_class(type_name, full_text=None):
    """A genpy message class for `type_name` generated from its full definition text (the
    registry's when None); its _md5sum is computed from that text."""
    return classes(type_name, full_text)[type_name]


def ros_time(ns, duration=False):
    secs, nsecs = divmod(int(ns), 1000000000)
    return genpy.Duration(secs, nsecs) if duration else genpy.Time(secs, nsecs)


def _array_bytes(spec):
    if isinstance(spec, dict):
        if "hex" in spec:
            return bytes.fromhex(spec["hex"])
        if "zeros" in spec:
            return bytes(int(spec["zeros"]))
        if "ramp" in spec:
            return bytes(i & 0xFF for i in range(int(spec["ramp"])))
        raise ValueError("byte array spec needs hex, zeros or ramp: %r" % (spec,))
    if isinstance(spec, str):
        return spec.encode("latin-1")
    return bytes(spec)


def _convert(slot_type, value, cls_module):
    """A JSON value as genpy wants it for a field of `slot_type`."""
    base = re.sub(r"\[\d*\]$", "", slot_type)
    is_array = slot_type != base
    if is_array:
        if base in ("uint8", "char", "byte"):
            return _array_bytes(value)
        return [_convert(base, v, cls_module) for v in value]
    if base in ("time", "duration"):
        if isinstance(value, dict):
            value = int(value.get("secs", 0)) * 1000000000 + int(value.get("nsecs", 0))
        return ros_time(value, base == "duration")
    if base in ("float32", "float64"):
        return float(value)
    if base == "bool":
        return bool(value)
    if base == "string":
        return str(value)
    if base in BUILTINS:
        return int(value)
    return _fill(cls_module(base)(), value, cls_module)


def _fill(msg, values, cls_module):
    for name, slot_type in zip(msg.__slots__, msg._slot_types):
        if name in values:
            setattr(msg, name, _convert(slot_type, values[name], cls_module))
    unknown = set(values) - set(msg.__slots__)
    if unknown:
        raise KeyError("%s has no field(s) %s" % (msg._type, ", ".join(sorted(unknown))))
    return msg


def make(type_name, values, full_text=None):
    """A message of `type_name` with `values` (a dict as in the JSON spec) set."""
    generated = classes(type_name, full_text)  # nested slot types are resolved pkg/Type names
    return _fill(generated[type_name](), values, generated.__getitem__)


def open_bag(path, compression="none", chunk_threshold=768 * 1024):
    return rosbag.Bag(path, "w", compression=compression, chunk_threshold=chunk_threshold)


def _read_header_fields(data):
    fields, pos = {}, 0
    while pos < len(data):
        (length,) = struct.unpack_from("<I", data, pos)
        name, value = data[pos + 4:pos + 4 + length].split(b"=", 1)
        fields[name] = (pos + 4 + len(name) + 1, value)
        pos += 4 + length
    return fields


def unindex(path):
    """Cuts the index (connection and chunk info records after index_pos) and zeroes the bag
    header's index_pos, conn_count and chunk_count: what a recorder killed mid-bag leaves."""
    with open(path, "r+b") as f:
        magic = f.readline()
        assert magic == b"#ROSBAG V2.0\n", magic
        start = f.tell()
        (header_len,) = struct.unpack("<I", f.read(4))
        header = f.read(header_len)
        fields = _read_header_fields(header)
        index_pos = struct.unpack("<Q", fields[b"index_pos"][1])[0]
        for name, fmt in ((b"index_pos", "<Q"), (b"conn_count", "<I"), (b"chunk_count", "<I")):
            offset = fields[name][0]
            f.seek(start + 4 + offset)
            f.write(struct.pack(fmt, 0))
        f.truncate(index_pos)


def truncate(path, size):
    with open(path, "r+b") as f:
        f.seek(0, 2)
        end = f.tell()
        f.truncate(size if size >= 0 else max(0, end + size))


class _RawType:
    """Stands in for a class when a connection's definition does not parse."""

    def __init__(self, md5):
        self._md5sum = md5


def write_spec(spec, out):
    for name, text in spec.get("definitions", {}).items():
        define(name, text)
    bag = open_bag(out, spec.get("compression", "none"), int(spec.get("chunk_threshold", 768 * 1024)))
    conns = {}
    try:
        for c in spec.get("connections", []):
            text = c.get("definition")
            if text is None:
                text = full_definition(c["type"])
            try:
                cls = msg_class(c["type"], text)
                md5 = c.get("md5", cls._md5sum)
            except Exception:
                cls = None
                md5 = c.get("md5", "0" * 32)
            header = {"topic": c["topic"], "type": c["type"], "md5sum": md5,
                      "message_definition": text}
            if "callerid" in c:
                header["callerid"] = c["callerid"]
            conns[c["topic"]] = (c["type"], text, cls, md5, header)
        for m in spec.get("messages", []):
            type_name, text, cls, md5, header = conns[m["topic"]]
            count, period = int(m.get("count", 1)), int(m.get("period_ns", 0))
            if "raw_hex" in m:
                data = bytes.fromhex(m["raw_hex"])
            else:
                msg = make(type_name, m.get("value", {}), text)
                buf = io.BytesIO()
                msg.serialize(buf)
                data = buf.getvalue()
                has_seq = "header" in msg.__slots__ and hasattr(msg.header, "seq")
            for i in range(count):
                t = ros_time(int(m["t"]) + i * period)
                if "raw_hex" not in m and has_seq and i > 0:
                    msg.header.seq += 1
                    buf = io.BytesIO()
                    msg.serialize(buf)
                    data = buf.getvalue()
                bag.write(m["topic"], (type_name, data, md5, cls or _RawType(md5)), t, raw=True,
                          connection_header=header)
    finally:
        bag.close()
    if spec.get("unindexed"):
        unindex(out)
    if spec.get("truncate") is not None:
        truncate(out, int(spec["truncate"]))


def _check_standard():
    bad = []
    for name, md5 in KNOWN_MD5.items():
        got = msg_class(name)._md5sum
        if got != md5:
            bad.append("%s: %s, ROS publishes %s" % (name, got, md5))
    return bad


def main(argv):
    if len(argv) == 2 and argv[1] == "--check":
        bad = _check_standard()
        print("\n".join(bad) if bad else "standard definitions match ROS's md5s")
        return 1 if bad else 0
    if len(argv) != 3:
        print("usage: rosbag_writer.py SPEC.json|- OUT.bag   (or --check)", file=sys.stderr)
        return 2
    spec = json.load(sys.stdin if argv[1] == "-" else open(argv[1]))
    write_spec(spec, argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
