#!/usr/bin/env python3
"""Independent readers and a foreign writer of rosbag2 MCAP bags, for tests/bag_*.rs.

  check_bag.py read BAG_DIR
      Reads the bag twice and prints one JSON object:
      - "mcap": Foxglove's `mcap` reader on the .mcap file (header, summary statistics, chunk
        compression, channel metadata) with `mcap-ros2-support` decoding every message from the
        schema text stored in the file; messages in log-time order.
      - "rosbags": `rosbags.highlevel.AnyReader` on the bag directory (this reads metadata.yaml,
        then the MCAP storage; types are registered from the bag's own schemas).
  check_bag.py write-foreign BAG_DIR MSG_FILE CASES_JSON
      Writes a bag with rosbags' own rosbag2 writer (MCAP storage, format 9): topic
      /gearbox/operating_point of gearbox_twin_msgs/msg/OperatingPoint, registered from MSG_FILE,
      one message per case {"log_time": ns, "value": {...}}.

Exit code 0 on success, 2 when a package is missing (run scripts/setup and use its .venv).
"""

import json
import math
import sys
from pathlib import Path

try:
    import numpy
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import Nodetype
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg
except ImportError as e:
    print(f"bag check tooling missing ({e}): run scripts/setup and use its .venv", file=sys.stderr)
    sys.exit(2)


def plain(v):
    """A decoded value as JSON data (objects -> dicts, bytes and arrays -> lists)."""
    if isinstance(v, numpy.ndarray):
        return [plain(x) for x in v.tolist()]
    if isinstance(v, numpy.generic):
        return v.item()
    if hasattr(v, "__slots__") or hasattr(v, "__dict__"):
        names = getattr(v, "__slots__", None) or vars(v).keys()
        # rosbags' classes also carry `__msgtype__` and the constants (upper case, while
        # ROS field names are lower case): not fields.
        names = [n for n in names if not n.startswith("__") and not n.isupper()]
        return {n: plain(getattr(v, n)) for n in names}
    if isinstance(v, (bytes, bytearray)):
        return list(v)
    if isinstance(v, (list, tuple)) or type(v).__name__ == "array":
        return [plain(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    return v


def read_mcap(path):
    out = {"messages": []}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        out["profile"], out["library"] = header.profile, header.library
        summary = reader.get_summary()
        out["has_summary"] = summary is not None
        if summary is not None:
            s = summary.statistics
            out["statistics"] = {
                "message_count": s.message_count,
                "message_start_time": s.message_start_time,
                "message_end_time": s.message_end_time,
                "chunk_count": s.chunk_count,
            }
            out["chunk_compression"] = sorted({c.compression for c in summary.chunk_indexes})
            out["channels"] = {
                c.topic: {
                    "message_encoding": c.message_encoding,
                    "metadata": dict(c.metadata),
                    "schema_name": summary.schemas[c.schema_id].name,
                    "schema_encoding": summary.schemas[c.schema_id].encoding,
                }
                for c in summary.channels.values()
            }
        meta = list(reader.iter_metadata())
        out["metadata_records"] = [{"name": m.name, "keys": sorted(m.metadata)} for m in meta]
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out["messages"].append({
                "topic": channel.topic,
                "type": schema.name,
                "log_time": message.log_time,
                "publish_time": message.publish_time,
                "value": plain(decoded),
            })
    return out


def read_rosbags(bag):
    out = {"messages": []}
    with AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        out["duration"] = reader.duration
        out["start_time"] = reader.start_time
        out["end_time"] = reader.end_time
        out["message_count"] = reader.message_count
        out["topics"] = {
            c.topic: {
                "type": c.msgtype,
                "count": c.msgcount,
                "serialization_format": c.ext.serialization_format,
                # The hash metadata.yaml records, and the one rosbags computes itself from
                # the type it registered from the bag's schema text.
                "digest": c.digest,
                "rihs01": reader.typestore.hash_rihs01(c.msgtype),
                "qos": [
                    {
                        "history": q.history.name.lower(),
                        "depth": q.depth,
                        "reliability": q.reliability.name.lower(),
                        "durability": q.durability.name.lower(),
                    }
                    for q in c.ext.offered_qos_profiles
                ],
            }
            for c in reader.connections
        }
        for conn, timestamp, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            out["messages"].append({
                "topic": conn.topic,
                "type": conn.msgtype,
                "log_time": timestamp,
                "value": plain(msg),
            })
    return out


DTYPES = {
    "bool": "bool", "byte": "u1", "char": "u1", "uint8": "u1", "int8": "i1",
    "uint16": "u2", "int16": "i2", "uint32": "u4", "int32": "i4", "uint64": "u8",
    "int64": "i8", "float32": "f4", "float64": "f8",
}


def build(ts, msgtype, value):
    """A rosbags message of `msgtype` from its JSON form (as serde writes ours)."""
    _, fields = ts.fielddefs[msgtype]
    kwargs = {}
    for name, desc in fields:
        kwargs[name] = convert(ts, desc, value[name.rstrip("_")])
    return ts.types[msgtype](**kwargs)


def convert(ts, desc, v):
    kind, detail = desc
    if kind == Nodetype.BASE:
        return v
    if kind == Nodetype.NAME:
        return build(ts, detail, v)
    sub, _count = detail
    if sub[0] == Nodetype.BASE and sub[1][0] in DTYPES:
        return numpy.array(v, dtype=DTYPES[sub[1][0]])
    return [convert(ts, sub, x) for x in v]


def write_foreign(bag, msg_file, cases_file):
    ts = get_typestore(Stores.ROS2_JAZZY)
    name = "gearbox_twin_msgs/msg/OperatingPoint"
    ts.register(get_types_from_msg(Path(msg_file).read_text(), name))
    cases = json.load(open(cases_file))
    writer = Writer(Path(bag), version=9, storage_plugin=StoragePlugin.MCAP)
    # zstd chunks, as rosbag2's MCAP storage writes by default.
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        conn = writer.add_connection("/gearbox/operating_point", name, typestore=ts)
        for c in cases:
            data = ts.serialize_cdr(build(ts, name, c["value"]), name)
            writer.write(conn, c["log_time"], data)


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "read":
        bag = Path(sys.argv[2])
        # Split files in rosbag2's order: `name_0.mcap`, `name_1.mcap`, … `name_10.mcap`.
        files = sorted(bag.glob("*.mcap"), key=lambda p: (len(p.stem), p.stem))
        print(json.dumps({
            "mcap": [read_mcap(f) for f in files],
            "rosbags": read_rosbags(bag),
        }))
    elif len(sys.argv) == 5 and sys.argv[1] == "write-foreign":
        write_foreign(sys.argv[2], sys.argv[3], sys.argv[4])
        print("written")
    else:
        print(__doc__, file=sys.stderr)
        sys.exit(64)


if __name__ == "__main__":
    main()
