#!/usr/bin/env python3
"""How far a run's paint edge points lie from a painted line in the image, at the reference
extrinsic and at the run's pose (docs/real-data.md, "The reference is off along camera x").

The image side is measured here, not by the calibrator: for each LiDAR paint (intensity) edge point
projecting into the region at the reference, the nearest maximum of the luminance gradient across
the line (within 25 px) is taken as the line's border, and the signed offset of the projected point
from it is printed, at both poses. For a near-vertical line (--across u, the default) the gradient
runs along the point's image row (5 rows averaged) and the offset is horizontal; for a
near-horizontal one (--across v) it runs down the point's column (5 columns averaged) and the
offset is vertical.

Usage: scripts/paint-line-offsets.py RUN_DIR CAPTURE_DIR [--region U0 U1 V0 V1] [--across u|v]
                                     [--pose R00,R01,R02,T0,R10,R11,R12,T1,R20,R21,R22,T2]
  RUN_DIR      an `mfcalib calibrate` output folder written with pictures (lidar_edges.pcd,
               result.json)
  CAPTURE_DIR  its capture folder (capture.yaml names the image, the OpenCalib intrinsics JSON and
               the reference as ground_truth)
  --pose       measure at this T_camera_lidar (3x4, row-major) instead of the run's pose
Default region: road-b's yellow centre line (u 830-1130, v 850-1150 px). Needs oiiotool.
Pure Python (no numpy): about 10 s.
"""
import json
import math
import os
import subprocess
import sys
import tempfile


def fail(msg):
    sys.exit("paint-line-offsets.py: " + msg)


def manifest(capture_dir):
    path = os.path.join(capture_dir, "capture.yaml")
    if not os.path.exists(path):
        fail(path + ": not found")
    keys = {}
    for line in open(path):
        line = line.split("#", 1)[0].strip()
        if ":" in line:
            k, v = line.split(":", 1)
            keys[k.strip()] = v.strip()
    for k in ("image", "camera", "ground_truth"):
        if k not in keys:
            fail(path + ": no '" + k + "'")
    return {k: os.path.normpath(os.path.join(capture_dir, keys[k])) for k in ("image", "camera", "ground_truth")}


def opencalib_param(path):
    try:
        doc = json.load(open(path))
    except (OSError, ValueError) as e:
        fail(path + ": " + str(e))
    return next(iter(doc.values()))["param"]


def read_camera(path):
    p = opencalib_param(path)
    K = p["cam_K"]["data"]
    d = p["cam_dist"]["data"][0]
    if len(d) != 4:
        fail(path + ": expected 4 distortion terms (k1 k2 p1 p2)")
    return K[0][0], K[1][1], K[0][2], K[1][2], d


def read_reference(path):
    return opencalib_param(path)["sensor_calib"]["data"]


def read_result_pose(run_dir):
    path = os.path.join(run_dir, "result.json")
    try:
        r = json.load(open(path))
    except (OSError, ValueError) as e:
        fail(path + ": " + str(e))
    pose = r.get("extrinsic") if r.get("converged") else r.get("last_pose_not_a_result")
    if not pose:
        fail(path + ": no pose (the run stopped before it had one)")
    return pose["T_camera_lidar"], ("converged" if r.get("converged") else r.get("failure", "not converged"))


def read_paint_points(run_dir):
    path = os.path.join(run_dir, "lidar_edges.pcd")
    if not os.path.exists(path):
        fail(path + ": not found (run `mfcalib calibrate` without --no-pictures)")
    pts, fields, data = [], [], False
    for line in open(path):
        if data:
            v = line.split()
            if len(v) == len(fields) and int(float(v[fields.index("edge_type")])) == 2:
                pts.append(tuple(float(v[fields.index(a)]) for a in "xyz"))
        elif line.startswith("FIELDS"):
            fields = line.split()[1:]
        elif line.startswith("DATA"):
            if line.split()[1] != "ascii" or "edge_type" not in fields:
                fail(path + ": expected an ASCII PCD with an edge_type field")
            data = True
    return pts


def read_luminance(image):
    with tempfile.TemporaryDirectory() as tmp:
        ppm = os.path.join(tmp, "image.ppm")
        try:
            subprocess.run(["oiiotool", image, "--ch", "R,G,B", "-d", "uint8", "-o", ppm], check=True,
                           stdout=subprocess.DEVNULL)
        except (OSError, subprocess.CalledProcessError) as e:
            fail(image + ": could not convert it with oiiotool (" + str(e) + ")")
        raw = open(ppm, "rb").read()
    parts = raw.split(b"\n", 3)
    w, h = map(int, parts[1].split())
    pix = parts[3]
    return w, h, lambda u, v: 0.299 * pix[3 * (v * w + u)] + 0.587 * pix[3 * (v * w + u) + 1] + 0.114 * pix[3 * (v * w + u) + 2]


def project(T, p, cam):
    fx, fy, cx, cy, (k1, k2, p1, p2) = cam
    X = [sum(T[i][j] * p[j] for j in range(3)) + T[i][3] for i in range(3)]
    if X[2] <= 0.5:
        return None
    x, y = X[0] / X[2], X[1] / X[2]
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2 * r2
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return fx * xd + cx, fy * yd + cy, X[2]


def borders(sample, at, lo, hi):
    """Local maxima of |d luminance / ds| along s in [lo, hi), at `at` across (5 lines averaged)."""
    line = [sum(sample(s, a) for a in range(at - 2, at + 3)) / 5 for s in range(lo, hi)]
    g = [0.0, 0.0] + [(line[i + 2] - line[i - 2]) / 4 for i in range(2, len(line) - 2)] + [0.0, 0.0]
    return [lo + i for i in range(1, len(g) - 1) if abs(g[i]) > 3 and abs(g[i]) >= abs(g[i - 1]) and abs(g[i]) >= abs(g[i + 1])]


def main(argv):
    usage = ("usage: paint-line-offsets.py RUN_DIR CAPTURE_DIR [--region U0 U1 V0 V1] [--across u|v] "
             "[--pose 12 comma-separated numbers]")
    if len(argv) < 2:
        fail(usage)
    run_dir, capture_dir = argv[0], argv[1]
    u0, u1, v0, v1 = 830, 1130, 850, 1150
    across = "u"
    pose = None
    rest = argv[2:]
    while rest:
        if rest[0] == "--region" and len(rest) >= 5:
            try:
                u0, u1, v0, v1 = map(int, rest[1:5])
            except ValueError:
                fail("--region takes four integers (pixels)")
            rest = rest[5:]
        elif rest[0] == "--across" and len(rest) >= 2 and rest[1] in ("u", "v"):
            across = rest[1]
            rest = rest[2:]
        elif rest[0] == "--pose" and len(rest) >= 2:
            try:
                v = [float(x) for x in rest[1].split(",")]
            except ValueError:
                fail("--pose takes 12 comma-separated numbers")
            if len(v) != 12:
                fail("--pose takes 12 comma-separated numbers (a 3x4 T_camera_lidar, row-major)")
            pose = [v[0:4], v[4:8], v[8:12]]
            rest = rest[2:]
        else:
            fail(usage)
    m = manifest(capture_dir)
    cam = read_camera(m["camera"])
    T_ref = read_reference(m["ground_truth"])
    T_run, verdict = read_result_pose(run_dir) if pose is None else (pose, "given")
    pts = read_paint_points(run_dir)
    w, h, lum = read_luminance(m["image"])
    if across == "u":  # along rows: s = u, a = v
        sample, s_lo, s_hi, a_lo, a_hi = (lambda s, a: lum(s, a)), max(u0 - 30, 0), min(u1 + 30, w), 2, h - 2
    else:  # down columns: s = v, a = u
        sample, s_lo, s_hi, a_lo, a_hi = (lambda s, a: lum(a, s)), max(v0 - 30, 0), min(v1 + 30, h), 2, w - 2
    chosen = []
    for p in pts:
        q = project(T_ref, p, cam)
        if q and u0 <= q[0] <= u1 and v0 <= q[1] <= v1:
            chosen.append(p)
    if not chosen:
        fail("no paint edge point projects into the region at the reference")
    for name, T in (("reference", T_ref), (("run (" + verdict + ")") if pose is None else "--pose", T_run)):
        offsets = []
        print(name + ":")
        for p in chosen:
            u, v, depth = project(T, p, cam)
            s_pos, a_pos = (u, v) if across == "u" else (v, u)
            ai = int(round(a_pos))
            if not a_lo <= ai < a_hi:
                continue
            near = [b for b in borders(sample, ai, s_lo, s_hi) if abs(b - s_pos) < 25]
            if not near:
                print("  u %7.1f  v %7.1f  depth %5.1f m  no border within 25 px" % (u, v, depth))
                continue
            b = min(near, key=lambda b: abs(b - s_pos))
            off = s_pos - b
            offsets.append(off)
            focal = cam[0] if across == "u" else cam[1]
            print("  u %7.1f  v %7.1f  border %s %4d  offset %+5.1f px (%+4.1f cm at %4.1f m)"
                  % (u, v, across, b, off, 100 * off * depth / focal, depth))
        if offsets:
            mean = sum(offsets) / len(offsets)
            print("  mean offset %+.1f px over %d points (median |offset| %.1f px)"
                  % (mean, len(offsets), sorted(abs(o) for o in offsets)[len(offsets) // 2]))


if __name__ == "__main__":
    main(sys.argv[1:])
