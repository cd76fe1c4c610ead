#!/usr/bin/env python3
"""Writes the bad-input corpus of tests/hardening/test_bad_corpus.cpp into tests/hardening/corpus/.

Every case is a capture folder whose capture.yaml points at the good files in base/ except for the
one file that is broken. expect.txt says what `mfcalib calibrate` must do with it:
    exit: 1                 (the exit code: 1 bad input, 3 ran but not converged)
    file: cloud.pcd         (the file the one-line message must name; '-' for none)
    problem: truncated      (a word of the problem the message must state)
    warning: ...            (optional: a warning line must say this)
The files are small and made here, not edited by hand: run `python3 scripts/make-bad-corpus.py`
after changing a case, and commit the result. Only the Python standard library is used.
"""
import math
import os
import shutil
import struct
import sys
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "hardening", "corpus")
W, H = 64, 48


def png(width, height, pixels):
    """8-bit greyscale PNG; pixels: rows of ints."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + bytes(row) for row in pixels)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def png_huge_header():
    """A PNG whose IHDR declares 100000 x 100000 pixels, with a few bytes of image data."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"\x00" * 1000)) + chunk(b"IEND", b""))


def base_points():
    """A wall 5 m ahead (LiDAR x forward) with a brighter box in front of it: 40 x 30 + 100 points
    (the calibrator wants at least 1000 valid points before it looks for edges)."""
    pts = []
    for i in range(40):
        for j in range(30):
            y, z = -2.0 + 0.1 * i, -1.5 + 0.1 * j
            pts.append((5.0, y, z, 20.0))
    for i in range(10):
        for j in range(10):
            pts.append((3.0, -0.3 + 0.1 * i, -0.3 + 0.1 * j, 80.0))
    return pts


def pcd_header(fields, sizes, types, counts, n, data, width=None):
    return ("VERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
            "POINTS %d\nDATA %s\n" % (" ".join(fields), " ".join(map(str, sizes)), " ".join(types),
                                       " ".join(map(str, counts)), n if width is None else width, n, data)).encode()


def pcd_ascii(pts):
    body = "".join("%g %g %g %g\n" % p for p in pts)
    return pcd_header("x y z intensity".split(), [4] * 4, ["F"] * 4, [1] * 4, len(pts), "ascii") + body.encode()


def pcd_binary(pts, declared=None):
    body = b"".join(struct.pack("<4f", *p) for p in pts)
    n = len(pts) if declared is None else declared
    return pcd_header("x y z intensity".split(), [4] * 4, ["F"] * 4, [1] * 4, n, "binary") + body


def ply_binary(pts, declared=None):
    n = len(pts) if declared is None else declared
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nproperty float intensity\nend_header\n" % n).encode()
    return head + b"".join(struct.pack("<4f", *p) for p in pts)


CAMERA = ("format: mfcalib-camera/1\nmodel: none\nwidth: %d\nheight: %d\nfx: 40\nfy: 40\ncx: 31.5\ncy: 23.5\n"
          "distortion: {}\n" % (W, H))
INITIAL = "# T_camera_lidar: LiDAR x forward -> camera z forward\n0 -1 0 0\n0 0 -1 0\n1 0 0 0\n0 0 0 1\n"


def image_pixels():
    return [[200 if 24 <= x < 40 and 16 <= y < 32 else 60 for x in range(W)] for y in range(H)]


def manifest(**over):
    keys = {"format": "mfcalib-capture/1", "lidar_model": "avia", "cloud": "../base/cloud.pcd",
            "image": "../base/image.png", "camera": "../base/camera.yaml", "initial_extrinsic": "../base/initial.txt"}
    keys.update(over)
    return "".join("%s: %s\n" % (k, v) for k, v in keys.items() if v is not None)


def cases():
    """(name, {file: bytes or str}, manifest overrides, exit, file named, problem word[, warning word])."""
    pts = base_points()
    few = pts[:60]  # the broken clouds need not be large
    nan = [(float("nan"),) * 3 + (1.0,)] * 10
    inf = [(float("inf"), 0.0, 0.0, 1.0)] * 10
    c = []
    # Point clouds.
    c.append(("cloud_empty_file", {"cloud.pcd": b""}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "empty"))
    c.append(("cloud_truncated_binary", {"cloud.pcd": pcd_binary(few)[:-100]}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "truncated"))
    c.append(("cloud_truncated_header", {"cloud.pcd": pcd_ascii(few)[:60]}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "DATA"))
    c.append(("cloud_truncated_ascii", {"cloud.pcd": pcd_ascii(few)[:-300].rsplit(b"\n", 1)[0] + b"\n1 2"},
              {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "header declares 4"))
    c.append(("cloud_wrong_field_type", {"cloud.pcd": pcd_header("x y z intensity".split(), [4] * 4, ["F", "F", "Q", "F"], [1] * 4,
              len(few), "ascii") + pcd_ascii(few).split(b"DATA ascii\n")[1]}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "TYPE"))
    c.append(("cloud_wrong_size_count", {"cloud.pcd": pcd_header("x y z intensity".split(), [4, 4, 4], ["F"] * 4, [1] * 4,
              len(few), "binary") + pcd_binary(few).split(b"DATA binary\n")[1]}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "SIZE"))
    c.append(("cloud_text_in_numbers", {"cloud.pcd": pcd_ascii(few).replace(b"\n5 -2 -1.5 20\n", b"\n5 minus2 -1.5 20\n")},
              {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "line"))
    c.append(("cloud_no_xyz", {"cloud.pcd": pcd_header("a b c intensity".split(), [4] * 4, ["F"] * 4, [1] * 4, len(few), "ascii") +
              pcd_ascii(few).split(b"DATA ascii\n")[1]}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "x"))
    c.append(("cloud_all_nan", {"cloud.pcd": pcd_binary(nan)}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "no valid points"))
    c.append(("cloud_all_inf", {"cloud.pcd": pcd_binary(inf)}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "no valid points"))
    c.append(("cloud_zero_points", {"cloud.pcd": pcd_binary([])}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "no valid points"))
    c.append(("cloud_huge_points", {"cloud.pcd": pcd_binary(few, declared=4000000000)}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "4000000000"))
    c.append(("cloud_huge_width", {"cloud.pcd": pcd_header("x y z intensity".split(), [4] * 4, ["F"] * 4, [1] * 4, len(few), "binary",
              width=2 ** 62) + pcd_binary(few).split(b"DATA binary\n")[1]}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "WIDTH"))
    c.append(("cloud_compressed_garbage", {"cloud.pcd": pcd_header("x y z intensity".split(), [4] * 4, ["F"] * 4, [1] * 4, len(few),
              "binary_compressed") + struct.pack("<II", 0xFFFFFF00, 0x7FFFFFFF) + b"\xff" * 64}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "compressed"))
    c.append(("cloud_not_pcd", {"cloud.pcd": png(W, H, image_pixels())}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "PCD"))
    c.append(("ply_truncated", {"cloud.ply": ply_binary(few)[:-10]}, {"cloud": "cloud.ply"}, 1, "cloud.ply", "truncated"))
    c.append(("ply_huge_vertex_count", {"cloud.ply": ply_binary(few, declared=2 ** 40)}, {"cloud": "cloud.ply"}, 1, "cloud.ply", "vertex"))
    c.append(("ply_wrong_property_type", {"cloud.ply": ply_binary(few).replace(b"property float y", b"property quux y")},
              {"cloud": "cloud.ply"}, 1, "cloud.ply", "quux"))
    c.append(("ply_no_header_end", {"cloud.ply": ply_binary(few).split(b"end_header")[0]}, {"cloud": "cloud.ply"}, 1, "cloud.ply", "end_header"))
    c.append(("kitti_bad_size", {"cloud.bin": b"\x00" * 17}, {"cloud": "cloud.bin"}, 1, "cloud.bin", "multiple of 16"))
    c.append(("kitti_empty", {"cloud.bin": b""}, {"cloud": "cloud.bin"}, 1, "cloud.bin", "empty"))
    c.append(("kitti_all_nan", {"cloud.bin": b"".join(struct.pack("<4f", *p) for p in nan)}, {"cloud": "cloud.bin"}, 1, "cloud.bin", "no valid points"))
    # Camera intrinsics.
    c.append(("camera_empty", {"camera.yaml": ""}, {"camera": "camera.yaml"}, 1, "camera.yaml", "empty"))
    c.append(("camera_missing_fx", {"camera.yaml": CAMERA.replace("fx: 40\n", "")}, {"camera": "camera.yaml"}, 1, "camera.yaml", "fx"))
    c.append(("camera_fx_text", {"camera.yaml": CAMERA.replace("fx: 40", "fx: forty")}, {"camera": "camera.yaml"}, 1, "camera.yaml", "fx"))
    c.append(("camera_fx_nan", {"camera.yaml": CAMERA.replace("fx: 40", "fx: .nan")}, {"camera": "camera.yaml"}, 1, "camera.yaml", "fx"))
    c.append(("camera_cx_inf", {"camera.yaml": CAMERA.replace("cx: 31.5", "cx: .inf")}, {"camera": "camera.yaml"}, 1, "camera.yaml", "cx"))
    c.append(("camera_huge_size", {"camera.yaml": CAMERA.replace("width: %d" % W, "width: 4000000000")}, {"camera": "camera.yaml"}, 1, "camera.yaml", "width"))
    c.append(("camera_wrong_coefficients", {"camera.yaml": CAMERA.replace("model: none", "model: plumb_bob")},
              {"camera": "camera.yaml"}, 1, "camera.yaml", "distortion.k1"))
    c.append(("camera_ros_matrix_3x2", {"camera.yaml": "image_width: 64\nimage_height: 48\ncamera_matrix:\n  rows: 3\n  cols: 2\n"
              "  data: [40, 0, 31.5, 0, 40, 23.5]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
              "  data: [0, 0, 0, 0, 0]\n"}, {"camera": "camera.yaml"}, 1, "camera.yaml", "3x3"))
    c.append(("camera_kitti_short_p2", {"camera.txt": "P2: 40 0 31.5 0 0 40 23.5\n"}, {"camera": "camera.txt"}, 1, "camera.txt", "P2"))
    c.append(("camera_is_an_extrinsic", {"camera.yaml": "T_camera_lidar: [0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1]\n"},
              {"camera": "camera.yaml"}, 1, "camera.yaml", "extrinsic"))
    c.append(("camera_size_not_image", {"camera.yaml": CAMERA.replace("width: %d" % W, "width: 1920").replace("height: %d" % H, "height: 1200")
              .replace("cx: 31.5", "cx: 959.5").replace("cy: 23.5", "cy: 599.5")}, {"camera": "camera.yaml"}, 1, "camera.yaml", "1920x1200"))
    # Extrinsics.
    c.append(("extrinsic_empty", {"initial.txt": ""}, {"initial_extrinsic": "initial.txt"}, 1, "initial.txt", "empty"))
    c.append(("extrinsic_not_rotation", {"initial.txt": INITIAL.replace("1 0 0 0\n0 0 0 1", "2 0 0 0\n0 0 0 1")},
              {"initial_extrinsic": "initial.txt"}, 1, "initial.txt", "rotation"))
    c.append(("extrinsic_nan", {"initial.txt": INITIAL.replace("0 -1 0 0\n", "0 -1 0 nan\n")}, {"initial_extrinsic": "initial.txt"}, 1, "initial.txt", "not finite"))
    c.append(("extrinsic_wrong_shape", {"initial.txt": "0 -1 0\n0 0 -1\n1 0 0\n"}, {"initial_extrinsic": "initial.txt"}, 1, "initial.txt", "3"))
    c.append(("extrinsic_keys_disagree", {"initial.yaml": "T_camera_lidar: [0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1]\n"
              "translation: {x: 1, y: 0, z: 0}\nquaternion: {w: 0.5, x: 0.5, y: -0.5, z: 0.5}\n"},
              {"initial_extrinsic": "initial.yaml"}, 1, "initial.yaml", "translation"))
    c.append(("extrinsic_last_row", {"initial.txt": INITIAL.replace("0 0 0 1", "0 0 1 1")}, {"initial_extrinsic": "initial.txt"}, 1, "initial.txt", "row"))
    # Manifests.
    c.append(("manifest_empty", {"capture.yaml": ""}, None, 1, "capture.yaml", "empty"))
    c.append(("manifest_not_a_map", {"capture.yaml": "- cloud.pcd\n- image.png\n"}, None, 1, "capture.yaml", "map"))
    c.append(("manifest_missing_cloud", {}, {"cloud": None}, 1, "capture.yaml", "cloud"))
    c.append(("manifest_cloud_is_a_list", {}, {"cloud": "[a.pcd, b.pcd]"}, 1, "capture.yaml", "cloud"))
    c.append(("manifest_newer_format", {}, {"format": "mfcalib-capture/9"}, 1, "capture.yaml", "mfcalib-capture/9"))
    c.append(("manifest_unknown_lidar", {}, {"lidar_model": "hal9000"}, 1, "capture.yaml", "hal9000"))
    c.append(("manifest_custom_beam_nan", {}, {"lidar_model": "custom", "beam": "{divergence_vertical_deg: .nan, divergence_horizontal_deg: 0.1}"},
              1, "capture.yaml", "divergence"))
    c.append(("manifest_missing_file", {}, {"cloud": "nothere.pcd"}, 1, "nothere.pcd", "exist"))
    c.append(("manifest_bad_yaml", {"capture.yaml": "cloud: [unclosed\nimage: {\n"}, None, 1, "capture.yaml", "YAML"))
    c.append(("manifest_no_image", {}, {"image": None}, 1, "manifest_no_image", "image"))
    # Images.
    c.append(("image_empty", {"image.png": b""}, {"image": "image.png"}, 1, "image.png", "image"))
    c.append(("image_not_decodable", {"image.png": b"\x89PNG\r\n\x1a\n" + b"\x13\x37" * 200}, {"image": "image.png"}, 1, "image.png", "corrupt PNG"))
    c.append(("image_truncated", {"image.png": png(W, H, image_pixels())[:40]}, {"image": "image.png"}, 1, "image.png", "truncated PNG"))
    c.append(("image_text", {"image.png": "this is not an image\n"}, {"image": "image.png"}, 1, "image.png", "image"))
    c.append(("image_wrong_size", {"image.png": png(W // 2, H // 2, [r[: W // 2] for r in image_pixels()[: H // 2]])},
              {"image": "image.png"}, 1, "camera.yaml", "32x24"))
    c.append(("image_bad_crc", {"image.png": png(W, H, image_pixels())[:-12] + b"\x00\x00\x00\x00IEND\x00\x00\x00\x00"},
              {"image": "image.png"}, 1, "image.png", "CRC"))
    c.append(("image_huge_declared_size", {"image.png": png_huge_header()}, {"image": "image.png"}, 1, "image.png", "image"))
    # Too few points for edges (the calibrator names the cloud file since 4a9d4ab).
    c.append(("cloud_too_few_points", {"cloud.pcd": pcd_ascii(pts[:300])}, {"cloud": "cloud.pcd"}, 1, "cloud.pcd", "at least 1000"))
    # Valid files that cannot calibrate: the cloud misses the camera's view entirely.
    c.append(("cloud_out_of_view", {"cloud.pcd": pcd_ascii([(-x, y, z, i) for x, y, z, i in pts])}, {"cloud": "cloud.pcd"}, 3, "-", "NOT CONVERGED",
              "land in the image"))
    return c


def write(path, data):
    with open(path, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def main():
    if os.path.isdir(ROOT):
        shutil.rmtree(ROOT)
    base = os.path.join(ROOT, "base")
    os.makedirs(base)
    write(os.path.join(base, "cloud.pcd"), pcd_ascii(base_points()))
    write(os.path.join(base, "image.png"), png(W, H, image_pixels()))
    write(os.path.join(base, "camera.yaml"), CAMERA)
    write(os.path.join(base, "initial.txt"), INITIAL)
    n = 0
    for name, files, over, code, named, problem, *warning in cases():
        d = os.path.join(ROOT, name)
        os.makedirs(d)
        if over is not None:
            write(os.path.join(d, "capture.yaml"), manifest(**over))
        for f, data in files.items():
            write(os.path.join(d, f), data)
        write(os.path.join(d, "expect.txt"), "exit: %d\nfile: %s\nproblem: %s\n" % (code, named, problem) +
              "".join("warning: %s\n" % w for w in warning))
        n += 1
    print("%d cases in %s" % (n, os.path.normpath(ROOT)))


if __name__ == "__main__":
    sys.exit(main())
