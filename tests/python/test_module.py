"""The mfcalib module: the demo's loop (generate, simulate, calibrate, error), numpy types, errors,
and the GIL released while the C++ works."""
import os
import threading
import time

import numpy as np
import pytest

import mfcalib


def test_generate_scene(tmp_path):
    kinds = [k["name"] for k in mfcalib.scene_kinds()]
    assert "office" in kinds and "street" in kinds
    s = mfcalib.generate_scene("office", str(tmp_path / "office.glb"), seed=3)
    assert (tmp_path / "office.glb").stat().st_size == s["bytes"]
    assert s["triangles"] > 100
    T = s["T_camera_lidar"]
    assert T.shape == (4, 4) and np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9)
    # The same options give the same file.
    again = mfcalib.generate_scene("office", str(tmp_path / "again.glb"), seed=3)
    assert (tmp_path / "again.glb").read_bytes() == (tmp_path / "office.glb").read_bytes()
    assert again["bytes"] == s["bytes"]


def test_simulate_gives_numpy_cloud_and_image(capture):
    cloud, image = capture["cloud"], capture["image"]
    assert cloud.dtype.names == ("x", "y", "z", "intensity", "channel", "time")
    assert cloud.dtype["x"] == np.float32 and cloud.dtype["channel"] == np.uint8 and cloud.dtype["time"] == np.float64
    assert len(cloud) == capture["summary"]["points"] > 100000
    assert set(np.unique(cloud["channel"])) == set(range(6))  # the Avia's six lines
    assert 0.0 <= cloud["time"].min() and cloud["time"].max() < 2.0
    assert image.shape == (512, 640, 3) and image.dtype == np.uint8
    assert capture["camera"]["width"] == 640 and capture["lidar_model"] == "avia"
    assert capture["ground_truth"].shape == (4, 4)


def test_demo_loop_calibrates_from_a_perturbed_start(capture):
    T_gt = capture["ground_truth"]
    start = mfcalib.perturb(T_gt, 5.0, 10.0, seed=2)
    assert mfcalib.pose_error(start, T_gt) == pytest.approx((5.0, 10.0), abs=1e-9)
    result = mfcalib.calibrate(capture["capture_dir"], initial=start)
    assert result["converged"], result["reason"]
    rot, trans = mfcalib.pose_error(mfcalib.extrinsic(result), T_gt)
    # The CI gates' scale (docs/validation.md): 2 s at half resolution is well within 0.3 deg / 3 cm.
    assert rot < 0.3 and trans < 3.0
    # The dict mirrors result.json.
    assert result["error_vs_ground_truth"]["rotation_deg"] == pytest.approx(rot, abs=1e-6)
    # perturb_deg on the ground truth gives the same start as perturb() with the same seed.
    again = mfcalib.calibrate(capture["capture_dir"], perturb_deg=5.0, perturb_cm=10.0, seed=2)
    assert again["extrinsic"] == result["extrinsic"]


def test_point_cloud_files_round_trip(tmp_path, capture):
    cloud = capture["cloud"][:1000]
    mfcalib.write_point_cloud(str(tmp_path / "c.pcd"), cloud)
    back = mfcalib.read_point_cloud(str(tmp_path / "c.pcd"))
    assert back.dtype.names == cloud.dtype.names
    for name in cloud.dtype.names:
        assert np.array_equal(back[name], cloud[name]), name


def test_errors_are_one_line_naming_the_file(tmp_path):
    with pytest.raises(mfcalib.Error) as e:
        mfcalib.load_capture(tmp_path / "missing")
    assert str(tmp_path / "missing") in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(mfcalib.Error):
        mfcalib.simulate("no-such-scene", tmp_path / "x")
    with pytest.raises(mfcalib.Error):
        mfcalib.pose_error(np.zeros((4, 4)), np.eye(4))


def test_the_gil_is_released_during_calibration(capture):
    # A Python thread keeps running while calibrate() works in C++.
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    start = time.monotonic()
    mfcalib.calibrate(capture["capture_dir"], perturb_deg=2.0, perturb_cm=5.0, seed=4)
    end = time.monotonic()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # Held GIL: at most a tick or two (at the switch interval); released: one per 10 ms.
    assert len(during) > 0.5 * (end - start) / 0.01 * 0.5, (len(during), end - start)


def test_the_documented_example_runs(tmp_path, source_dir):
    import subprocess
    import sys
    script = os.path.join(source_dir, "docs", "examples", "simulate_calibrate_plot.py")
    p = subprocess.run([sys.executable, script, "--small", "--starts", "2", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "start 1: converged" in p.stdout, p.stdout
    assert (tmp_path / "errors.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
