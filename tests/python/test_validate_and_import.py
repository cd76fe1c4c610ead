"""mfcalib.validate writes the CLI's report (with matplotlib figures); mfcalib.import_bag reads a
ROS 2 bag written here with Python's own sqlite3 and CDR (a third encoder, independent of the C++
ones)."""
import json
import sqlite3
import struct

import numpy as np

import mfcalib


def test_validate_on_a_capture_folder(tmp_path, capture):
    out = tmp_path / "report"
    r = mfcalib.validate(capture["capture_dir"], output=str(out), trials=2, threads=2)
    assert len(r["records"]) == 2
    assert all(rec["ran"] for rec in r["records"])
    assert all(rec["converged"] for rec in r["records"]), [rec["reason"] for rec in r["records"]]
    assert r["figures_drawn"], r["figures_note"]
    report = (out / "report.md").read_text()
    assert "![converged extrinsics per axis](extrinsics_table.png)" in report
    assert (out / "extrinsics_table.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "figures.json").read_text())["figures"][0]["kind"] == "extrinsics"


def _cdr(parts):
    """Little-endian CDR: (format, value) pairs, each aligned to its size after the 4-byte header."""
    b = bytearray(b"\x00\x01\x00\x00")
    for fmt, v in parts:
        if fmt == "str":  # uint32 length with the terminating NUL, then the bytes
            data = v.encode() + b"\x00"
            while (len(b) - 4) % 4:
                b.append(0)
            b += struct.pack("<I", len(data)) + data
        elif fmt == "raw":
            b += v
        else:
            size = struct.calcsize("<" + fmt)
            while (len(b) - 4) % size:
                b.append(0)
            b += struct.pack("<" + fmt, v)
    return bytes(b)


def _header(t_ns, frame):
    return [("i", t_ns // 10**9), ("I", t_ns % 10**9), ("str", frame)]


def test_import_a_ros2_bag_written_in_python(tmp_path):
    # 3 frames of a Livox CustomMsg (20 points each, 6 lines), one rgb8 image and a CameraInfo.
    rng = np.random.default_rng(1)
    t0 = 1_700_000_000 * 10**9
    bag = tmp_path / "py_bag"
    bag.mkdir()
    db = sqlite3.connect(str(bag / "py_bag_0.db3"))
    db.executescript("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT, "
                     "offered_qos_profiles TEXT); CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, "
                     "timestamp INTEGER, data BLOB);")
    db.executemany("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", [
        (1, "/livox/lidar", "livox_ros_driver2/msg/CustomMsg"), (2, "/cam/image_raw", "sensor_msgs/msg/Image"),
        (3, "/cam/camera_info", "sensor_msgs/msg/CameraInfo")])
    points = []
    for k in range(3):
        pts = rng.uniform([2, -1, -1], [10, 1, 1], size=(20, 3)).astype(np.float32)
        refl = rng.integers(0, 256, size=20)
        parts = _header(t0 + k * 10**8, "livox_frame") + [("Q", t0 + k * 10**8), ("I", 20), ("B", 0), ("raw", b"\0\0\0"),
                                                          ("I", 20)]
        for i in range(20):
            parts += [("I", i * 1000), ("f", float(pts[i, 0])), ("f", float(pts[i, 1])), ("f", float(pts[i, 2])),
                      ("B", int(refl[i])), ("B", 0), ("B", i % 6)]
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (1, ?, ?)", (t0 + (k + 1) * 10**8, _cdr(parts)))
        points.append((pts, refl))
    img = rng.integers(0, 256, size=(8, 12, 3), dtype=np.uint8)
    db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (2, ?, ?)", (t0, _cdr(
        _header(t0, "cam") + [("I", 8), ("I", 12), ("str", "rgb8"), ("B", 0), ("I", 36), ("I", img.size),
                              ("raw", img.tobytes())])))
    K = [20.0, 0, 6.0, 0, 21.0, 4.0, 0, 0, 1]
    info = _header(t0, "cam") + [("I", 8), ("I", 12), ("str", "plumb_bob"), ("I", 5)]
    info += [("d", v) for v in [0.1, -0.01, 0.001, 0.002, 0.0]] + [("d", v) for v in K]
    info += [("d", v) for v in [1, 0, 0, 0, 1, 0, 0, 0, 1]] + [("d", 0.0)] * 12 + [("I", 0)] * 6 + [("B", 0)]
    db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (3, ?, ?)", (t0, _cdr(info)))
    db.commit()
    db.close()

    listing = mfcalib.bag_info(bag)
    assert [t["name"] for t in listing["topics"]] == ["/cam/camera_info", "/cam/image_raw", "/livox/lidar"]
    assert listing["topics"][2]["messages"] == 3 and listing["topics"][2]["role"] == "lidar"
    r = mfcalib.import_bag(bag, tmp_path / "cap", seconds=1.0, lidar_model="avia")
    assert r["lidar"]["points"] == 60 and r["lidar"]["messages"] == 3
    cap = mfcalib.load_capture(tmp_path / "cap")
    got = cap["cloud"]
    want = np.concatenate([p for p, _ in points])
    assert np.array_equal(np.stack([got["x"], got["y"], got["z"]], axis=1), want)
    assert np.array_equal(got["intensity"], np.concatenate([r for _, r in points]).astype(np.float32))
    assert np.array_equal(got["channel"], np.tile(np.arange(20) % 6, 3))
    assert np.array_equal(cap["image"], img)
    assert cap["camera"]["fx"] == 20.0 and cap["camera"]["distortion"] == [0.1, -0.01, 0.001, 0.002, 0.0]
