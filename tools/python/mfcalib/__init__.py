"""MFCalib-Sim from Python: generate a scene, simulate a Livox LiDAR and a camera on it, calibrate
the extrinsic with MFCalib, run validation sweeps, import ROS bags. See docs/python.md.

    import mfcalib
    cap = mfcalib.simulate("office", "cap", time_s=2, width=640, height=512)
    res = mfcalib.calibrate("cap", perturb_deg=5, perturb_cm=10, seed=1)
    print(mfcalib.pose_error(mfcalib.extrinsic(res), cap["ground_truth"]))

Clouds are numpy structured arrays (fields x y z intensity and the file's others), images uint8
arrays (height, width, channels), poses 4x4 float64 arrays T_camera_lidar. Failures raise
mfcalib.Error with one line naming the file and the problem. The work runs without the GIL, so
threads can run several calls at once.
"""
import json
import os

import numpy as np

from . import _mfcalib
from ._mfcalib import Error, perturb, pose_error, read_point_cloud, scene_kinds, write_point_cloud
from .plots import plot_report

__version__ = _mfcalib.__version__
__all__ = ["Error", "bag_info", "bundled_scenes", "calibrate", "extrinsic", "generate_scene", "import_bag",
           "load_capture", "perturb", "plot_report", "pose_error", "read_point_cloud", "scene_kinds", "simulate",
           "validate", "write_point_cloud"]


def bundled_scenes():
    """Names of the bundled scenes (scenes/NAME.glb), sorted."""
    return sorted(f[:-4] for f in os.listdir(_mfcalib.scenes_dir) if f.endswith(".glb"))


def _scene_file(scene):
    if os.path.exists(scene):
        return scene
    bundled = os.path.join(_mfcalib.scenes_dir, scene + ".glb")
    if os.path.exists(bundled):
        return bundled
    raise Error("%s: neither a scene file nor a bundled scene (%s)" % (scene, ", ".join(bundled_scenes())))


def generate_scene(kind="office", path=None, seed=1, size=1.0, texture_size=256):
    """Generates a calibration scene (`mfcalib scene`) and writes it as a .glb file.

    Returns a dict: file, bytes, triangles, meshes, edges, T_camera_lidar (the rig's exact
    extrinsic, 4x4), image_width, image_height, camera_fx. Kinds: scene_kinds().
    """
    return _mfcalib._generate_scene(kind, path or kind + ".glb", seed, size, texture_size)


def simulate(scene, output, lidar_model="avia", time_s=10.0, sub_rays=32, edge_sub_rays=256, width=1280, height=1024,
             samples_per_pixel=4, distortion="plumb_bob", seed=1, image=True, load=True, fields=None):
    """Simulates a capture of `scene` (a .glb file or a bundled scene name) into the folder `output`.

    Returns a dict with "summary" (simulation.json: counts and timings) and, with load=True, what
    load_capture() returns (cloud, image, camera, ground_truth, ...). `fields` limits the cloud's
    fields besides x y z (the simulator writes label, x0 y0 z0, object, channel, time, ...).
    """
    summary = json.loads(_mfcalib._simulate(_scene_file(scene), str(output), lidar_model, time_s, sub_rays,
                                            edge_sub_rays, width, height, samples_per_pixel, distortion, seed, image))
    out = {"capture_dir": str(output), "summary": summary}
    if load:
        out.update(load_capture(output, fields))
    return out


def load_capture(capture, fields=None):
    """A capture folder's cloud, image, camera (dict), initial and ground-truth extrinsics (4x4 or
    None), LiDAR model and warnings."""
    return _mfcalib._load_capture(str(capture), None if fields is None else list(fields))


def _config_text(config):
    if config is None:
        return ""
    if os.path.isfile(str(config)):
        with open(str(config)) as f:
            return f.read()
    return str(config)


def calibrate(captures, initial=None, perturb_deg=0.0, perturb_cm=0.0, seed=0, config=None, output=None):
    """Calibrates T_camera_lidar from one or more capture folders of one rig (`mfcalib calibrate`).

    The start is `initial` (4x4), else the capture's initial extrinsic, else, with a perturbation,
    its ground truth; perturb_deg / perturb_cm move it by exactly that much (seeded). `config`: YAML
    text or a file of calibrator options (docs/calibrator.md). Returns result.json as a dict (and
    writes it to output/result.json when `output` is given); extrinsic(result) is the 4x4 pose.
    """
    if isinstance(captures, (str, os.PathLike)):
        captures = [captures]
    T0 = None if initial is None else np.asarray(initial, dtype=float)
    text = _mfcalib._calibrate([str(c) for c in captures], T0, perturb_deg, perturb_cm, seed, _config_text(config))
    if output is not None:
        os.makedirs(str(output), exist_ok=True)
        tmp = os.path.join(str(output), ".tmp-result.json")
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, os.path.join(str(output), "result.json"))
    return json.loads(text)


def extrinsic(result):
    """The calibrated T_camera_lidar (4x4) of a calibrate() result, converged or not."""
    return np.array(result["extrinsic"]["T_camera_lidar"], dtype=float)


def validate(scenes=None, output=None, trials=10, time_s=10.0, lidar_models=("avia",), configs=("all",), perturb_deg=5.0,
             perturb_cm=10.0, seed=1, max_rotation_deg=0.5, max_translation_cm=3.0, ablation=False, beam=False,
             basin=False, time_sweep=False, sub_rays=32, edge_sub_rays=256, width=1280, height=1024,
             samples_per_pixel=4, sim_seed=1, config=None, shard=None, threads=0, cache=None):
    """A validation sweep (`mfcalib validate`): simulated captures, perturbed starts, calibrations.

    Returns {"records": [one dict per trial, as trials.jsonl], "report": report.md or "",
    "figures_drawn": bool, "figures_note": why not}. With `output`, writes the report folder (plan,
    trials, tables, matplotlib figures); with shard="i/n" only plan.json and trials.jsonl, for
    `mfcalib merge`. Captures are cached in `cache` (default output/captures).
    """
    scenes = bundled_scenes() if scenes is None else [scenes] if isinstance(scenes, str) else list(scenes)
    if output is None and cache is None:
        raise Error("validate: give output= (the report folder) or cache= (where to simulate the captures)")
    text = _mfcalib._validate([str(s) for s in scenes], "" if output is None else str(output),
                              "" if cache is None else str(cache), _mfcalib.scenes_dir, list(lidar_models), list(configs),
                              trials, time_s, perturb_deg, perturb_cm, seed, max_rotation_deg, max_translation_cm,
                              ablation, beam, basin, time_sweep, sub_rays, edge_sub_rays, width, height,
                              samples_per_pixel, sim_seed, _config_text(config), shard or "", threads)
    return json.loads(text)


def import_bag(bag, output, lidar_topic=None, image_topic=None, camera_info_topic=None, seconds=10.0, start=0.0,
               image="nearest", max_image_shift_px=0.5, lidar_model=None):
    """A capture folder from a ROS 1 or ROS 2 bag (`mfcalib import`, docs/ros-bags.md); returns
    import.json as a dict (topics, counts, window, image chosen, LiDAR model and why)."""
    return json.loads(_mfcalib._import_bag(str(bag), str(output), lidar_topic or "", image_topic or "",
                                           camera_info_topic or "", seconds, start, image, max_image_shift_px,
                                           lidar_model or ""))


def bag_info(bag):
    """What a bag holds (`mfcalib info BAG`): format, duration, and per topic its type, role, count and rate."""
    return json.loads(_mfcalib._bag_info(str(bag)))
