#!/usr/bin/env python3
"""Simulate a scene, calibrate it from perturbed starts, plot the errors: MFCalib-Sim in Python.

A notebook in script form (each "# %%" is a cell for Jupyter or VS Code). From the repository,
after `bash scripts/build.sh`:

    PYTHONPATH=build/python python3 docs/examples/simulate_calibrate_plot.py

writes out/python-demo/errors.png. docs/python.md shows what it prints; tests/python runs it on a
smaller capture (--small).
"""
# %% Settings
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mfcalib  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="out/python-demo")
parser.add_argument("--scene", default="office", help="a scene kind to generate (mfcalib.scene_kinds())")
parser.add_argument("--starts", type=int, default=6, help="perturbed starts to calibrate from")
parser.add_argument("--small", action="store_true", help="2 s at 640 x 512 instead of 10 s at 1280 x 1024")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

# %% Generate a scene (a .glb file with the sensor rig in it)
scene = mfcalib.generate_scene(args.scene, os.path.join(args.out, args.scene + ".glb"), seed=1)
print("scene: %s, %d triangles" % (scene["file"], scene["triangles"]))

# %% Simulate a Livox Avia and the camera: the capture has the exact extrinsic as ground truth
size = dict(time_s=2.0, width=640, height=512, sub_rays=8, samples_per_pixel=1) if args.small else \
    dict(time_s=10.0, width=1280, height=1024)
cap = mfcalib.simulate(scene["file"], os.path.join(args.out, "capture"), lidar_model="avia",
                       fields=["intensity"], **size)
cloud, T_gt = cap["cloud"], cap["ground_truth"]
print("capture: %d points (intensity %.0f-%.0f), image %s" % (len(cloud), cloud["intensity"].min(),
                                                             cloud["intensity"].max(), cap["image"].shape))

# %% Calibrate from starts 5 deg / 10 cm off the truth, in random directions
errors = []
for seed in range(args.starts):
    result = mfcalib.calibrate(cap["capture_dir"], initial=mfcalib.perturb(T_gt, 5.0, 10.0, seed=seed))
    rot, trans = mfcalib.pose_error(mfcalib.extrinsic(result), T_gt)
    errors.append((result["converged"], rot, trans))
    print("start %d: %s, %.3f deg / %.2f cm" % (seed, "converged" if result["converged"] else "NOT converged", rot, trans))

# %% Plot the error of every start
conv = np.array([e[0] for e in errors])
rot = np.array([e[1] for e in errors])
trans = np.array([e[2] for e in errors])
fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for ax, v, unit in ((a, rot, "deg"), (b, trans, "cm")):
    ax.bar(np.arange(len(v)), v, color=np.where(conv, "tab:blue", "tab:red"))
    ax.set_xlabel("start (seed)")
    ax.set_ylabel("error after calibration [%s]" % unit)
a.set_title("rotation (from 5 deg)")
b.set_title("translation (from 10 cm)")
fig.suptitle("MFCalib on a simulated %s capture: %d of %d starts converged" % (args.scene, conv.sum(), len(conv)))
fig.savefig(os.path.join(args.out, "errors.png"), dpi=100)
print("mean over converged starts: %.3f deg / %.2f cm; plot: %s" % (rot[conv].mean() if conv.any() else np.nan,
                                                                     trans[conv].mean() if conv.any() else np.nan,
                                                                     os.path.join(args.out, "errors.png")))
