"""Reading a simulator capture's cloud.pcd (binary PCD, the simulator's 56-byte point layout) for the
analysis scripts next to this file. No numpy."""
import struct
import sys

_FIELDS = b"FIELDS x y z intensity label x0 y0 z0 xs ys zs object"
_RECORD = struct.Struct("<ffffBffffffIBBBd")  # x y z intensity label x0 y0 z0 xs ys zs object echoes return channel time


def records(capture_dir, who):
    """Yields every point as (x, y, z, intensity, label, x0, y0, z0, xs, ys, zs, object, echoes,
    return_index, channel, time); exits with a message naming the file."""
    path = capture_dir.rstrip("/") + "/cloud.pcd"
    try:
        data = open(path, "rb").read()
    except OSError as e:
        sys.exit(f"{who}: {path}: {e.strerror}")
    head = b"DATA binary\n"
    if head not in data[:4096] or _FIELDS not in data[:4096]:
        sys.exit(f"{who}: {path}: not a simulator cloud in binary PCD (fields x y z intensity label x0 y0 z0 ... object)")
    start = data.index(head) + len(head)
    n = (len(data) - start) // _RECORD.size
    yield from _RECORD.iter_unpack(data[start:start + n * _RECORD.size])


def points(capture_dir, who):
    """Yields (label, x0, y0, z0, object, return_index) per point; exits with a message naming the file."""
    for (_, _, _, _, lab, x0, y0, z0, _, _, _, obj, _, ri, _, _) in records(capture_dir, who):
        yield lab, x0, y0, z0, obj, ri
