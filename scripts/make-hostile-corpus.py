#!/usr/bin/env python3
"""Writes the hostile-input corpus of tests/hardening/test_input_limits.cpp into tests/hardening/hostile/.

Each case is a folder holding the files of one hostile input (a capture, a scene, a configuration)
and case.txt, which says how to run it and what must happen:
    run: calibrate {case} -o {out} --no-pictures -q      ({case}: the case folder, {out}: an output path)
    exit: 1                  (1 bad input, 2 bad command line, 0 success)
    file: camera.json        (a word the one-line message must hold, usually the file's name; '-' for none)
    problem: nested deeper   (words of the problem the message must state)
    special: fifo camera.yaml   (optional, repeatable: made by the test in its copy of the case, since
                                 git cannot hold them: fifo, devzero, loop, dangling, folder, link NAME TARGET,
                                 outfolder (an output folder that already holds other files))
Every run must end within 5 s of CPU time and 512 MB of peak memory, with one line naming the file.
Captures point at the good files in base/ except for the hostile one; scenes are variations of
base/scene.glb, a wall and a box in front of a lidar and a camera node. Only the Python standard
library is used; run `python3 scripts/make-hostile-corpus.py` after changing a case and commit the result.
"""
import base64
import importlib.util
import json
import math
import os
import shutil
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "tests", "hardening", "hostile")

_spec = importlib.util.spec_from_file_location("bad_corpus", os.path.join(HERE, "make-bad-corpus.py"))
bad = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bad)

CAL = "calibrate {case} -o {out} --no-pictures -q"
INFO = "info {case}"
SIM_FLAGS = {"--time": "0.05", "--width": "64", "--height": "48", "--spp": "1", "--sub-rays": "1", "--edge-sub-rays": "0"}


def sim(scene="scene.glb", **over):
    """`mfcalib simulate` on a case's scene, small and quick; `over` replaces flags (time="1e7")."""
    flags = dict(SIM_FLAGS)
    for k, v in over.items():
        flags["--" + k.replace("_", "-")] = v
    return "simulate {case}/" + scene + " -o {out} " + " ".join("%s %s" % kv for kv in flags.items()) + " -q"


SIM = sim()
SIM_GLTF = sim("scene.gltf")


# ---------------------------------------------------------------------------------------------
# Captures

def manifest(**over):
    return bad.manifest(**over)


def nested_json_list(depth):
    return "[" * depth + "]" * depth


def nested_json_object(depth):
    return '{"a":' * depth + "1" + "}" * depth


def nested_yaml_flow(depth):
    return "[" * depth + "1" + "]" * depth


def billion_laughs(key, levels=12, width=9):
    """YAML whose `key` refers to an anchor that refers to another `width` times, `levels` deep:
    a few hundred bytes that expand to width**levels nodes."""
    lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
    for i in range(1, levels):
        lines.append("a%d: &a%d [%s]" % (i, i, ", ".join(["*a%d" % (i - 1)] * width)))
    lines.append("%s: *a%d" % (key, levels - 1))
    return "\n".join(lines) + "\n"


def tiff_header(width, height, samples):
    """A little-endian baseline TIFF whose IFD declares width x height x samples of 8 bits, with one
    strip of a few bytes: the header lies about the pixel data."""
    entries = [(256, 4, 1, width), (257, 4, 1, height), (258, 3, 1, 8), (259, 3, 1, 1), (262, 3, 1, 1),
               (273, 4, 1, 8 + 2 + 12 * 11 + 4), (277, 3, 1, samples), (278, 4, 1, height), (279, 4, 1, 16),
               (284, 3, 1, 1), (339, 3, 1, 1)]
    ifd = struct.pack("<H", len(entries))
    for tag, typ, count, value in entries:
        ifd += struct.pack("<HHI", tag, typ, count) + (struct.pack("<HH", value, 0) if typ == 3 else struct.pack("<I", value))
    ifd += struct.pack("<I", 0)
    return b"II*\x00" + struct.pack("<I", 8) + ifd + b"\x00" * 16


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png_flat(width, height, colour_type=0, value=0):
    """A PNG of one flat colour: deflate makes it about 1000 times smaller than its pixels."""
    channels = {0: 1, 2: 3, 6: 4}[colour_type]
    row = b"\x00" + bytes([value]) * (width * channels)
    z = zlib.compressobj(9)
    data = b"".join(z.compress(row) for _ in range(height)) + z.flush()
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)) +
            png_chunk(b"IDAT", data) + png_chunk(b"IEND", b""))


def png_short_idat():
    """The base image with its compressed data cut short, every chunk (CRC included) still valid."""
    raw = b"".join(b"\x00" + bytes(row) for row in bad.image_pixels())
    data = zlib.compress(raw, 9)[:-30]
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", bad.W, bad.H, 8, 0, 0, 0, 0)) +
            png_chunk(b"IDAT", data) + png_chunk(b"IEND", b""))


def pcd_nan_intensity():
    pts = [(x, y, z, float("nan")) for x, y, z, _ in bad.base_points()]
    body = b"".join(struct.pack("<4f", *p) for p in pts)
    return bad.pcd_header("x y z intensity".split(), [4] * 4, ["F"] * 4, [1] * 4, len(pts), "binary") + body


def pcd_count_lie(fields, count):
    names = ["x", "y", "z"] + ["f%d" % i for i in range(fields - 3)]
    counts = [1, 1, 1] + [count] * (fields - 3)
    return bad.pcd_header(names, [4] * fields, ["F"] * fields, counts, 1, "binary") + b"\x00" * 64


def capture_cases():
    c = []
    cap = lambda **kw: manifest(**kw)
    # Crashes: nesting.
    c.append(("camera_json_nested_30000", {"camera.json": nested_json_list(30000)}, cap(camera="camera.json"), CAL, 1,
              "camera.json", "nested deeper"))
    c.append(("camera_json_nested_30000_info", {"camera.json": nested_json_list(30000)}, cap(camera="camera.json"), INFO, 1,
              "camera.json", "nested deeper"))
    c.append(("extrinsic_json_nested_30000", {"initial.json": nested_json_object(30000)}, cap(initial_extrinsic="initial.json"),
              CAL, 1, "initial.json", "nested deeper"))
    c.append(("camera_yaml_nested_100", {"camera.yaml": "camera_matrix: " + nested_yaml_flow(100) + "\n"},
              cap(camera="camera.yaml"), CAL, 1, "camera.yaml", "nested deeper"))
    c.append(("camera_yaml_nested_30000", {"camera.yaml": "camera_matrix: " + nested_yaml_flow(30000) + "\n"},
              cap(camera="camera.yaml"), CAL, 1, "camera.yaml", "YAML"))
    c.append(("manifest_yaml_nested_1000", {"capture.yaml": manifest().replace("cloud: ../base/cloud.pcd",
                                                                                "cloud: " + nested_yaml_flow(1000))},
              None, INFO, 1, "capture.yaml", "nested deeper"))
    # Hangs and blow-ups: alias expansion.
    c.append(("camera_billion_laughs", {"camera.yaml": billion_laughs("camera_matrix") + "image_width: 64\nimage_height: 48\n"},
              cap(camera="camera.yaml"), CAL, 1, "camera.yaml", "expands to more than"))
    c.append(("extrinsic_billion_laughs", {"initial.yaml": billion_laughs("T_camera_lidar")},
              cap(initial_extrinsic="initial.yaml"), CAL, 1, "initial.yaml", "expands to more than"))
    c.append(("manifest_billion_laughs", {"capture.yaml": manifest() + billion_laughs("notes")}, None, INFO, 1,
              "capture.yaml", "expands to more than"))
    c.append(("config_billion_laughs", {"config.yaml": billion_laughs("matcher")}, cap(),
              CAL + " --config {case}/config.yaml", 1, "config.yaml", "expands to more than"))
    c.append(("config_json_nested_30000", {"config.yaml": nested_json_object(30000)}, cap(),
              CAL + " --config {case}/config.yaml", 1, "config.yaml", "YAML"))
    # Hangs: files that are not regular files (made by the test).
    for what, key, name in [("manifest", None, "capture.yaml"), ("camera", "camera", "camera.yaml"),
                            ("image", "image", "image.png"), ("cloud", "cloud", "cloud.pcd"),
                            ("extrinsic", "initial_extrinsic", "initial.txt")]:
        over = {key: name} if key else {}
        files = {} if key else {"capture.yaml": None}
        run = INFO if key is None else CAL
        c.append(("fifo_" + what, files, cap(**over) if key else None, run, 1, name, "named pipe", ["fifo " + name]))
        c.append(("devzero_" + what, files, cap(**over) if key else None, run, 1, name, "character device",
                  ["devzero " + name]))
        c.append(("loop_" + what, files, cap(**over) if key else None, run, 1, name, "symbolic link loop", ["loop " + name]))
        c.append(("folder_" + what, files, cap(**over) if key else None, run, 1, name, "is a folder", ["folder " + name]))
    c.append(("dangling_camera", {}, cap(camera="camera.yaml"), CAL, 1, "camera.yaml", "does not exist", ["dangling camera.yaml"]))
    c.append(("fifo_config", {}, cap(), CAL + " --config {case}/config.yaml", 1, "config.yaml", "named pipe", ["fifo config.yaml"]))
    c.append(("devzero_config", {}, cap(), CAL + " --config {case}/config.yaml", 1, "config.yaml", "character device",
              ["devzero config.yaml"]))
    c.append(("fifo_camera_info", {}, cap(camera="camera.yaml"), INFO, 1, "camera.yaml", "named pipe", ["fifo camera.yaml"]))
    c.append(("devzero_image_info", {}, cap(image="image.png"), INFO, 1, "image.png", "character device", ["devzero image.png"]))
    # Blow-ups: counts that no byte backs.
    c.append(("pcd_40_fields_count_1e6", {"cloud.pcd": pcd_count_lie(40, 1000000)}, cap(cloud="cloud.pcd"), CAL, 1,
              "cloud.pcd", "implausible"))
    c.append(("pcd_fields_4100_values", {"cloud.pcd": pcd_count_lie(5, 2050)}, cap(cloud="cloud.pcd"), CAL, 1,
              "cloud.pcd", "values per point"))
    c.append(("tiff_16384x16384x16", {"image.tif": tiff_header(16384, 16384, 16)}, cap(image="image.tif"), CAL, 1,
              "image.tif", "too large"))
    c.append(("tiff_16384x16384x16_info", {"image.tif": tiff_header(16384, 16384, 16)}, cap(image="image.tif"), INFO, 1,
              "image.tif", "too large"))
    c.append(("png_bomb_12288x12288", {"image.png": png_flat(12288, 12288)}, cap(image="image.png"), CAL, 1,
              "image.png", "decompression bomb"))
    c.append(("png_bomb_6144x6144_rgba_info", {"image.png": png_flat(6144, 6144, 6)}, cap(image="image.png"), INFO, 1,
              "image.png", "decompression bomb"))
    # Silent successes.
    c.append(("png_short_idat", {"image.png": png_short_idat()}, cap(image="image.png"), CAL, 1, "image.png",
              "truncated PNG"))
    c.append(("png_short_idat_info", {"image.png": png_short_idat()}, cap(image="image.png"), INFO, 1, "image.png",
              "truncated PNG"))
    # Messages that mislead.
    c.append(("cloud_nan_intensity", {"cloud.pcd": pcd_nan_intensity()}, cap(cloud="cloud.pcd"), CAL, 1, "cloud.pcd",
              "NaN or infinite intensity"))
    c.append(("pcd_header_over_64k", {"cloud.pcd": b"# .PCD v0.7\n" + b"# padding padding padding\n" * 3000 +
                                      bad.pcd_ascii(bad.base_points()[:20])}, cap(cloud="cloud.pcd"), CAL, 1, "cloud.pcd",
              "first 64 KB"))
    # Command lines.
    c.append(("perturb_nan", {}, cap(), CAL + " --perturb-deg nan", 2, "--perturb-deg", "finite"))
    c.append(("perturb_inf", {}, cap(), CAL + " --perturb-cm inf", 2, "--perturb-cm", "finite"))
    c.append(("perturb_negative", {}, cap(), CAL + " --perturb-deg -5", 2, "--perturb-deg", "finite"))
    c.append(("edges_unknown", {}, cap(), CAL + " --edges dc,xyz", 2, "xyz", "unknown edge type"))
    c.append(("flag_unknown", {}, cap(), CAL + " --no-such-flag", 2, "--no-such-flag", "usage error"))
    c.append(("flag_missing_output", {}, cap(), "calibrate {case}", 2, "output", "usage error"))
    c.append(("output_is_a_capture", {}, cap(), "calibrate {case} -o {case} --no-pictures -q", 2, "result.json",
              "other files"))
    c.append(("output_holds_other_files", {}, cap(), CAL, 2, "result.json", "other files", ["outfolder"]))
    return c


# ---------------------------------------------------------------------------------------------
# Scenes

def box(cx, cy, cz, sx, sy, sz):
    """Positions (36 vertices, 12 triangles, non-indexed) of an axis-aligned box."""
    x0, x1, y0, y1, z0, z1 = cx - sx, cx + sx, cy - sy, cy + sy, cz - sz, cz + sz
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (3, 6, 2), (3, 7, 6), (0, 4, 7), (0, 7, 3),
             (1, 2, 6), (1, 6, 5)]
    return [v[i] for f in faces for i in f]


CAMERA_ROTATION = [0.0, -math.sqrt(0.5), 0.0, math.sqrt(0.5)]  # glTF camera (looks down -z) turned to look along +x


def scene(positions=None, extra_nodes=None, lidar=None, camera=None, mutate=None, images=None):
    """(glTF document, binary buffer) of the base scene: a wall 5 m ahead of the lidar (which looks
    along +x) and a box 3 m ahead, one mesh, a lidar and a camera node."""
    if positions is None:
        positions = box(5.0, 0.0, 0.0, 0.2, 4.0, 4.0) + box(3.0, 0.5, 0.3, 0.3, 0.5, 0.5)
    buf = b"".join(struct.pack("<3f", *p) for p in positions)
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    doc = {
        "asset": {"version": "2.0", "generator": "make-hostile-corpus.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [{"name": "walls", "mesh": 0},
                  dict({"name": "lidar"}, **(lidar or {})),
                  dict({"name": "camera", "camera": 0, "rotation": CAMERA_ROTATION}, **(camera or {}))],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1, "aspectRatio": 4 / 3}}],
        "meshes": [{"name": "walls", "primitives": [{"attributes": {"POSITION": 0}, "mode": 4}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3", "min": lo, "max": hi}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(buf)}],
        "buffers": [{"byteLength": len(buf)}],
    }
    if extra_nodes:
        for n in extra_nodes:
            doc["nodes"].append(n)
            doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)
    if images:
        doc.update(images)
    if mutate:
        mutate(doc)
    return doc, buf


def glb(doc, buf):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    buf = buf + b"\x00" * (-len(buf) % 4)
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if buf:
        chunks += struct.pack("<II", len(buf), 0x004E4942) + buf
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def gltf_text(doc, buf):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    return json.dumps(doc, separators=(",", ":"))


def deep_extras(depth):
    """JSON text of a node whose extras nest `depth` lists deep (spliced in as text: Python's json
    module would itself recurse)."""
    return "[" * depth + "]" * depth


def with_extras(doc_buf, depth, binary):
    doc, buf = doc_buf
    doc["nodes"][0]["extras"] = "@EXTRAS@"
    if binary:
        js = json.dumps(doc, separators=(",", ":")).replace('"@EXTRAS@"', deep_extras(depth)).encode()
        js += b" " * (-len(js) % 4)
        b = buf + b"\x00" * (-len(buf) % 4)
        chunks = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(b), 0x004E4942) + b
        return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks
    return gltf_text(doc, buf).replace('"@EXTRAS@"', deep_extras(depth))


def dag(levels):
    """Nodes in `levels` levels of two, each node a parent of both nodes of the next level."""
    def mutate(doc):
        first = len(doc["nodes"])
        for level in range(levels):
            for k in range(2):
                node = {"name": "n%d_%d" % (level, k)}
                if level + 1 < levels:
                    node["children"] = [first + 2 * (level + 1), first + 2 * (level + 1) + 1]
                else:
                    node["mesh"] = 0
                doc["nodes"].append(node)
        doc["scenes"][0]["nodes"].append(first)
    return mutate


def set_accessor(**kw):
    def mutate(doc):
        doc["accessors"][0].update(kw)
        for k in [k for k, v in kw.items() if v is None]:
            del doc["accessors"][0][k]
    return mutate


def wrapping_accessor(doc):
    # byteStride 16 and count 2^60 + 1: 16 * (count - 1) + 12 wraps round 2^64 to 12, which an
    # unguarded check compares with the view's length and accepts.
    doc["bufferViews"][0]["byteStride"] = 16
    doc["accessors"][0]["count"] = 2 ** 60 + 1


def instances(n):
    def mutate(doc):
        for i in range(n):
            doc["nodes"].append({"mesh": 0, "translation": [0.0, 0.0, 0.001 * i]})
            doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)
    return mutate


def escape_uri(uri, what="buffer"):
    def mutate(doc):
        if what == "buffer":
            doc["buffers"].append({"uri": uri, "byteLength": 16})
            doc["bufferViews"].append({"buffer": 1, "byteOffset": 0, "byteLength": 12})
            doc["accessors"].append({"bufferView": 1, "componentType": 5126, "count": 1, "type": "VEC3"})
        else:
            doc["images"] = [{"uri": uri}]
            doc["textures"] = [{"source": 0}]
            doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
            doc["meshes"][0]["primitives"][0]["material"] = 0
    return mutate


def texture(png_bytes, textures=1):
    """The scene's mesh textured by one PNG in the binary buffer, referenced by `textures` textures."""
    def build():
        doc, buf = scene()
        off = len(buf) + (-len(buf) % 4)
        buf = buf + b"\x00" * (-len(buf) % 4) + png_bytes
        doc["buffers"][0]["byteLength"] = len(buf)
        doc["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": len(png_bytes)})
        doc["images"] = [{"bufferView": 1, "mimeType": "image/png"}]
        doc["textures"] = [{"source": 0} for _ in range(textures)]
        doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}} for t in range(textures)]
        doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}, "material": t}]} for t in range(textures)]
        doc["nodes"][0]["mesh"] = 0
        for t in range(1, textures):
            doc["nodes"].append({"mesh": t})
            doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)
        return doc, buf
    return build()


def scene_cases():
    c = []
    g = lambda **kw: {"scene.glb": glb(*scene(**kw))}
    c.append(("scene_ok", g(), None, SIM, 0, "-", "-"))
    # Crashes.
    c.append(("gltf_extras_nested_100000", {"scene.gltf": with_extras(scene(), 100000, False)}, None, SIM_GLTF, 1,
              "scene.gltf", "nested deeper"))
    c.append(("glb_extras_nested_100000", {"scene.glb": with_extras(scene(), 100000, True)}, None, SIM, 1, "scene.glb",
              "nested deeper"))
    c.append(("lidar_at_1e30", g(lidar={"translation": [1e30, 0.0, 0.0]}), None, SIM, 1, "scene.glb", "from the origin"))
    c.append(("vertex_at_1e30", g(positions=box(1e30, 0, 0, 1, 1, 1) + box(5.0, 0.0, 0.0, 0.2, 4.0, 4.0)), None, SIM, 1,
              "scene.glb", "from the origin"))
    c.append(("mesh_node_scaled_1e30", g(mutate=lambda d: d["nodes"][0].update(scale=[1e30, 1e30, 1e30])), None, SIM, 1,
              "scene.glb", "from the origin"))
    c.append(("rig_lidar_at_1e30", dict(g(), **{"scene.rig.yaml": "lidar:\n  translation: [1e30, 0, 0]\n"}), None, SIM, 1,
              "scene.rig.yaml", "from the origin"))
    # Hangs and blow-ups.
    c.append(("gltf_dag_40_levels", g(mutate=dag(40)), None, SIM, 1, "scene.glb", "two parents"))
    c.append(("gltf_root_is_a_child", g(mutate=lambda d: d["nodes"][0].update(children=[2])), None, SIM, 1, "scene.glb",
              "also a child"))
    c.append(("gltf_root_listed_twice", g(mutate=lambda d: d["scenes"][0]["nodes"].append(0)), None, SIM, 1, "scene.glb",
              "twice"))
    c.append(("accessor_no_view_count_4e9", g(mutate=set_accessor(bufferView=None, count=4000000000)), None, SIM, 1,
              "scene.glb", "no bufferView"))
    c.append(("accessor_no_view_count_3e7", g(mutate=set_accessor(bufferView=None, count=30000000)), None, SIM, 1,
              "scene.glb", "no bufferView"))
    c.append(("accessor_count_1e9", g(mutate=set_accessor(count=1000000000)), None, SIM, 1, "scene.glb", "past the end"))
    c.append(("accessor_count_wraps", g(mutate=wrapping_accessor), None, SIM, 1, "scene.glb", "past the end"))
    c.append(("gltf_instances_3000", {"scene.glb": glb(*scene(positions=box(5.0, 0.0, 0.0, 0.2, 4.0, 4.0) * 84,
                                                             mutate=instances(3000)))}, None, SIM, 1, "scene.glb",
              "triangles, over the"))
    c.append(("gltf_instances_stacked_900", {"scene.glb": glb(*scene(positions=box(5.0, 0.0, 0.0, 0.2, 4.0, 4.0) * 84,
                                                                    mutate=instances(900)))}, None, SIM, 1, "scene.glb",
              "surfaces on average"))
    c.append(("rig_billion_laughs", dict(g(), **{"scene.rig.yaml": billion_laughs("lidar")}), None, SIM, 1, "scene.rig.yaml",
              "expands to more than"))
    c.append(("texture_bomb_8192", {"scene.glb": glb(*texture(png_flat(8192, 8192)))}, None, SIM, 0, "-", "-"))
    c.append(("texture_copies_400", {"scene.glb": glb(*texture(png_flat(2048, 2048, 6), textures=400))}, None, SIM, 0,
              "-", "-"))
    for kind, name in [("fifo", "named pipe"), ("devzero", "character device"), ("loop", "symbolic link loop"),
                       ("folder", "is a folder")]:
        c.append(("scene_" + kind, {}, None, SIM, 1, "scene.glb", name, [kind + " scene.glb"]))
    c.append(("rig_fifo", g(), None, SIM + " --rig {case}/rig.yaml", 1, "rig.yaml", "named pipe", ["fifo rig.yaml"]))
    # Silent successes.
    c.append(("degenerate_triangles", g(positions=[(5.0, 0.0, 0.0)] * 36), None, SIM, 1, "scene.glb", "degenerate"))
    c.append(("lidar_scaled_to_zero", g(lidar={"scale": [0.0, 0.0, 0.0]}), None, SIM, 1, "scene.glb", "scaled to zero"))
    c.append(("lidar_parent_scaled_to_zero", g(mutate=lambda d: (d["nodes"].append({"scale": [1.0, 0.0, 1.0], "children": [1]}),
                                                                 d["scenes"][0]["nodes"].remove(1),
                                                                 d["scenes"][0]["nodes"].append(3))),
              None, SIM, 1, "scene.glb", "scaled to zero"))
    c.append(("lidar_sees_nothing", g(lidar={"rotation": [0.0, 0.0, 1.0, 0.0]}), None, SIM, 1, "scene.glb", "saw nothing"))
    # Escapes.
    c.append(("buffer_uri_parent_dirs", g(mutate=escape_uri("../../../../../../../../etc/passwd")), None, SIM, 1, "scene.glb",
              "outside the scene's folder"))
    c.append(("image_uri_parent_dirs", g(mutate=escape_uri("../../../../../../../../etc/passwd", "image")), None, SIM, 1,
              "scene.glb", "outside the scene's folder"))
    c.append(("buffer_uri_absolute", g(mutate=escape_uri("/etc/passwd")), None, SIM, 1, "scene.glb", "not found"))
    c.append(("buffer_link_outside", g(mutate=escape_uri("outside.bin")), None, SIM, 1, "scene.glb",
              "outside the scene's folder", ["link outside.bin /etc/passwd"]))
    c.append(("buffer_fifo", g(mutate=escape_uri("pipe.bin")), None, SIM, 1, "pipe.bin", "named pipe", ["fifo pipe.bin"]))
    # Command lines.
    c.append(("sim_time_1e7", g(), None, sim(time="1e7"), 2, "integration_time_s", "limit"))
    c.append(("sim_time_nan", g(), None, sim(time="nan"), 2, "integration_time_s", "finite"))
    c.append(("sim_width_100000", g(), None, sim(width="100000"), 2, "width", "[1, 16384]"))
    c.append(("sim_width_zero", g(), None, sim(width="0"), 2, "width", "[1, 16384]"))
    c.append(("sim_spp_negative", g(), None, sim(spp="-1"), 2, "samples_per_pixel", "[1, 4096]"))
    c.append(("sim_unknown_lidar", g(), None, SIM + " --lidar hal9000", 2, "hal9000", "unknown"))
    c.append(("sim_unknown_return_mode", g(), None, SIM + " --return-mode loudest", 2, "loudest", "return"))
    c.append(("sim_output_holds_other_files", g(), None, SIM, 2, "capture.yaml", "other files", ["outfolder"]))
    c.append(("scene_output_is_a_folder", {}, None, "scene office -o {case}/x.glb", 2, "x.glb", "is a folder",
              ["folder x.glb"]))
    c.append(("scene_size_7", {}, None, "scene office -o {out}.glb --size 7", 2, "size", "[0.8, 1.25]"))
    return c


def write(path, data):
    with open(path, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def main():
    if os.path.isdir(ROOT):
        shutil.rmtree(ROOT)
    base = os.path.join(ROOT, "base")
    os.makedirs(base)
    write(os.path.join(base, "cloud.pcd"), bad.pcd_ascii(bad.base_points()))
    write(os.path.join(base, "image.png"), bad.png(bad.W, bad.H, bad.image_pixels()))
    write(os.path.join(base, "camera.yaml"), bad.CAMERA)
    write(os.path.join(base, "initial.txt"), bad.INITIAL)
    n = 0
    for name, files, man, run, code, named, problem, *special in capture_cases() + scene_cases():
        d = os.path.join(ROOT, name)
        os.makedirs(d)
        if man is not None:
            write(os.path.join(d, "capture.yaml"), man)
        for f, data in files.items():
            if data is not None:
                write(os.path.join(d, f), data)
        text = "run: %s\nexit: %d\nfile: %s\nproblem: %s\n" % (run, code, named, problem)
        for s in (special[0] if special else []):
            text += "special: %s\n" % s
        write(os.path.join(d, "case.txt"), text)
        n += 1
    print("%d cases in %s" % (n, os.path.normpath(ROOT)))


if __name__ == "__main__":
    sys.exit(main())
