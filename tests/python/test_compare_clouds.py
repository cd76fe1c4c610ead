"""scripts/compare-clouds.py on two captures of the same scan: the simulator's full and local edge
refinement (only the pulses across an edge differ), and a capture against itself (nothing does)."""
import os
import subprocess
import sys


def simulate(tmp_path, name, refinement):
    out = tmp_path / name
    subprocess.run([os.environ["MFCALIB_BINARY"], "simulate",
                    os.path.join(os.environ["MFCALIB_SOURCE_DIR"], "scenes", "office.glb"), "-o", str(out),
                    "--time", "0.5", "--no-image", "-q", "--edge-refinement", refinement], check=True)
    return str(out)


def compare(source_dir, a, b):
    return subprocess.run([sys.executable, os.path.join(source_dir, "scripts", "compare-clouds.py"), a, b],
                          check=True, capture_output=True, text=True).stdout


def test_full_against_local_refinement(tmp_path, source_dir):
    full = simulate(tmp_path, "full", "full")
    local = simulate(tmp_path, "local", "local")
    lines = compare(source_dir, full, local).splitlines()
    points, rest = lines[0].split(" points; ")
    differ = int(rest.split(" differ")[0])
    assert int(points) == 120000  # 0.5 s of Avia, one point per pulse on office's closed room
    assert 0 < differ < int(points) // 5  # the refined pulses, about 8 %
    assert [line.split(":")[0] for line in lines[1:]] == ["true", "inflation", "bleeding", "erosion"]
    same = compare(source_dir, full, full).splitlines()[0]
    assert " 0 differ (0.00 %)" in same


def test_refuses_a_missing_capture(tmp_path, source_dir):
    r = subprocess.run([sys.executable, os.path.join(source_dir, "scripts", "compare-clouds.py"),
                        str(tmp_path / "none"), str(tmp_path / "none")], capture_output=True, text=True)
    assert r.returncode != 0
    assert "cloud.pcd" in r.stderr and len(r.stderr.strip().splitlines()) == 1
