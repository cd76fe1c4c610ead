#!/usr/bin/env python3
"""Times `mfcalib import` on a ROS 2 bag of a simulated capture (docs/ros-bags.md's figures).

    python3 scripts/bench-import.py CAPTURE_DIR [--mfcalib build/tools/mfcalib] [--out DIR]

Writes the capture's cloud as 10 Hz livox_ros_driver2/CustomMsg frames (CDR, numpy-packed), its
image as one sensor_msgs/Image per frame and a CameraInfo, into DIR/bench_bag (sqlite3), then runs
`mfcalib import` on it and prints the bag's size and the import's wall time. Needs numpy and a
capture whose cloud has the simulator's `channel` and `time` fields.
"""
import argparse
import os
import sqlite3
import struct
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "python"))


def cdr_header(t_ns, frame):
    f = frame.encode() + b"\0"
    return b"\x00\x01\x00\x00" + struct.pack("<iII", t_ns // 10**9, t_ns % 10**9, len(f)) + f


def pad(b, n):
    return b + b"\0" * ((-(len(b) - 4)) % n)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("capture")
    ap.add_argument("--mfcalib", default="build/tools/mfcalib")
    ap.add_argument("--out", default="out/bench-import")
    a = ap.parse_args()
    import mfcalib
    cap = mfcalib.load_capture(a.capture, fields=["intensity", "channel", "time"])
    cloud, img, cam = cap["cloud"], cap["image"], cap["camera"]
    os.makedirs(a.out, exist_ok=True)
    bag = os.path.join(a.out, "bench_bag")
    os.makedirs(bag, exist_ok=True)
    db_file = os.path.join(bag, "bench_bag_0.db3")
    if os.path.exists(db_file):
        os.remove(db_file)
    db = sqlite3.connect(db_file)
    db.executescript("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT, "
                     "offered_qos_profiles TEXT); CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, "
                     "timestamp INTEGER, data BLOB); CREATE INDEX timestamp_idx ON messages (timestamp ASC);")
    db.executemany("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", [
        (1, "/livox/lidar", "livox_ros_driver2/msg/CustomMsg"), (2, "/cam/image_raw", "sensor_msgs/msg/Image"),
        (3, "/cam/camera_info", "sensor_msgs/msg/CameraInfo")])
    t0 = 1_700_000_000 * 10**9
    point = np.dtype({"names": ["t", "x", "y", "z", "r", "tag", "line"], "formats": ["<u4", "<f4", "<f4", "<f4", "u1", "u1", "u1"],
                      "offsets": [0, 4, 8, 12, 16, 17, 18], "itemsize": 20})
    frame = np.floor(cloud["time"] / 0.1).astype(int)
    h, w = img.shape[:2]
    K = [cam["fx"], 0, cam["cx"], 0, cam["fy"], cam["cy"], 0, 0, 1]
    for k in range(frame.max() + 1):
        sel = cloud[frame == k]
        p = np.zeros(len(sel), point)
        p["t"] = np.round((sel["time"] - 0.1 * k) * 1e9)
        p["x"], p["y"], p["z"] = sel["x"], sel["y"], sel["z"]
        p["r"], p["line"] = sel["intensity"], sel["channel"]
        stamp = t0 + (k + 1) * 10**8
        m = pad(cdr_header(stamp, "livox_frame"), 8) + struct.pack("<QIB3xI", t0 + k * 10**8, len(p), 0, len(p))
        m = pad(m, 4) + p.tobytes()
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (1, ?, ?)", (stamp, m))
        im = pad(cdr_header(stamp, "cam"), 4) + struct.pack("<II", h, w)
        enc = b"rgb8\0"
        im += struct.pack("<I", len(enc)) + enc
        im = pad(im + b"\0", 4) + struct.pack("<II", 3 * w, img.size) + img.tobytes()
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (2, ?, ?)", (stamp, im))
        ci = pad(cdr_header(stamp, "cam"), 4) + struct.pack("<II", h, w)
        dm = cam["model"].encode() + b"\0"
        ci = pad(ci + struct.pack("<I", len(dm)) + dm, 4) + struct.pack("<I", len(cam["distortion"]))
        ci = pad(ci, 8) + struct.pack("<%dd" % len(cam["distortion"]), *cam["distortion"])
        ci += struct.pack("<9d", *K) + struct.pack("<9d", 1, 0, 0, 0, 1, 0, 0, 0, 1) + struct.pack("<12d", *([0.0] * 12))
        ci += struct.pack("<6IB", 0, 0, 0, 0, 0, 0, 0)
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (3, ?, ?)", (stamp, ci))
    db.commit()
    db.close()
    size = os.path.getsize(db_file)
    seconds = 0.1 * (frame.max() + 1)
    start = time.monotonic()
    subprocess.run([a.mfcalib, "-q", "import", bag, "-o", os.path.join(a.out, "capture"), "--seconds", str(seconds + 1)],
                   check=True)
    wall = time.monotonic() - start
    print("bag: %d frames, %d points, %.1f MB; import: %.2f s wall (%.1f MB/s)" % (frame.max() + 1, len(cloud), size / 1e6,
                                                                               wall, size / 1e6 / wall))


if __name__ == "__main__":
    main()
