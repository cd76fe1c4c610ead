"""The report's figures (mfcalib/plots.py): drawn from the CSV files validate writes, with
intervals, legends inside the image, measured and predicted told apart, the same bytes every time,
and a one-line refusal (exit 3) without matplotlib."""
import csv
import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("MFCALIB_SOURCE_DIR", os.path.join(HERE, "..", ".."))
PLOTS = os.path.join(SRC, "tools", "python", "mfcalib", "plots.py")
sys.path.insert(0, os.path.dirname(PLOTS))
import plots  # noqa: E402  (the file itself: it needs only numpy and matplotlib)

COLUMNS = ("study,scene,lidar_model,integration_s,config,trial,seed,perturb_deg,perturb_cm,ran,calibrator_converged,"
           "converged,initial_rotation_deg,initial_translation_cm,rotation_deg,translation_cm,d_rx_deg,d_ry_deg,"
           "d_rz_deg,d_tx_cm,d_ty_cm,d_tz_cm,edges_dc,edges_dd,edges_int,matches_dc,matches_dd,matches_int,"
           "iterations,time_s,reason").split(",")


def _report(folder):
    rows = []
    for scene, bias in (("office", 0.1), ("a-scene-with-a-long-name", -0.2)):
        for study, xs in (("table", [5.0]), ("basin", [1.0, 5.0, 15.0])):
            for x in xs:
                for t in range(4):
                    conv = "1" if (x < 15 or t == 0) else "0"
                    r = dict.fromkeys(COLUMNS, "0")
                    r.update(study=study, scene=scene, lidar_model="avia", integration_s="10", config="all", trial=str(t),
                             perturb_deg=str(x), perturb_cm="10", ran="1", converged=conv, calibrator_converged=conv,
                             rotation_deg=str(0.05 + 0.01 * t), translation_cm="0.5", reason="ok")
                    for k, c in enumerate(("d_rx_deg", "d_ry_deg", "d_rz_deg", "d_tx_cm", "d_ty_cm", "d_tz_cm")):
                        r[c] = str(bias * (k + 1) + 0.01 * t)
                    rows.append(r)
    with open(os.path.join(folder, "trials.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(folder, "beam_bins_lab_avia.csv"), "w") as f:
        f.write("angle_lo_deg,angle_hi_deg,range_lo_m,range_hi_m,points,weighted,measured_m,measured_se_m,predicted_m,"
                "ratio,ratio_se,measured_quantile_m,predicted_quantile_m\n")
        for a in (0, 30, 60):
            for r0 in (2, 4, 8):
                f.write("%d,%d,%d,%d,150,1,%g,%g,%g,1,0.05,0,0\n" % (a, a + 30, r0, 2 * r0, 0.001 * r0, 0.0001 * r0,
                                                                  0.0011 * r0))
    figures = [
        {"kind": "extrinsics", "title": "Converged extrinsics (table)", "data": "trials.csv", "output": "ext.png",
         "study": "table", "x": "", "log_x": False},
        {"kind": "sweep", "title": "Basin", "data": "trials.csv", "output": "basin.png", "study": "basin",
         "x": "perturb_deg", "log_x": False},
        {"kind": "beam", "title": "Inflation offset: lab (avia)", "data": "beam_bins_lab_avia.csv",
         "output": "beam.png", "study": "", "x": "", "log_x": False},
    ]
    with open(os.path.join(folder, "figures.json"), "w") as f:
        json.dump({"format": "mfcalib-figures/1", "figures": figures}, f)
    return figures


def test_statistics():
    assert plots.t975(1) == 12.706 and abs(plots.t975(100) - 1.984) < 0.001
    m, h = plots.mean_ci([1.0, 2.0, 3.0])
    assert m == 2.0 and abs(h - 4.303 * 1.0 / 3 ** 0.5) < 1e-9
    lo, hi = plots.wilson(10, 10)
    assert abs(lo - 0.7225) < 1e-3 and hi == 1.0
    assert plots.wilson(0, 4)[0] == 0.0


def test_figures_are_drawn_with_legends_inside_the_image(tmp_path):
    figures = _report(str(tmp_path))
    written = plots.draw(str(tmp_path / "figures.json"))
    assert [os.path.basename(w) for w in written] == ["ext.png", "basin.png", "beam.png"]
    import matplotlib.image
    for w in written:
        assert matplotlib.image.imread(w).shape[0] > 200
    # What the saved image holds is the figure's tight box: every legend must lie inside it.
    for spec in figures[1:]:
        fig = plots.FIGURES[spec["kind"]](spec, str(tmp_path))
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        box = fig.get_tightbbox(renderer).transformed(fig.dpi_scale_trans)
        legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()]
        assert legends, spec["kind"]
        for leg in legends:
            e = leg.get_window_extent(renderer)
            assert box.x0 - 1 <= e.x0 and e.x1 <= box.x1 + 1 and box.y0 - 1 <= e.y0 and e.y1 <= box.y1 + 1


def test_beam_figure_tells_measured_from_predicted(tmp_path):
    figures = _report(str(tmp_path))
    fig = plots.figure_beam(figures[2], str(tmp_path))
    leg = fig.axes[0].get_legend()
    labels = [t.get_text() for t in leg.get_texts()]
    assert labels[:2] == ["measured 0-30 deg", "predicted 0-30 deg"]
    ax = fig.axes[0]
    # measured: markers with error bars and no line; predicted: a dashed line. Different swatches.
    measured = [c for c in ax.containers if c.get_label().startswith("measured")]
    predicted = [ln for ln in ax.lines if ln.get_label().startswith("predicted")]
    assert len(measured) == 3 and len(predicted) == 3
    for c in measured:
        assert c.lines[0].get_linestyle() == "None" and c.lines[0].get_marker() == "o"
        assert c.has_yerr and c.has_xerr
    for ln in predicted:
        assert ln.get_linestyle() == "--"


def test_same_data_same_bytes(tmp_path):
    _report(str(tmp_path))
    first = [open(p, "rb").read() for p in plots.draw(str(tmp_path / "figures.json"))]
    second = [open(p, "rb").read() for p in plots.draw(str(tmp_path / "figures.json"))]
    assert first == second


def test_without_matplotlib_exits_3_with_one_line(tmp_path):
    _report(str(tmp_path))
    fake = tmp_path / "fake"
    (fake / "matplotlib").mkdir(parents=True)
    (fake / "matplotlib" / "__init__.py").write_text("raise ImportError('No module named matplotlib')\n")
    env = dict(os.environ, PYTHONPATH=str(fake))
    p = subprocess.run([sys.executable, PLOTS, str(tmp_path / "figures.json")], env=env, capture_output=True, text=True)
    assert p.returncode == 3
    assert p.stdout.strip().startswith("matplotlib is not installed (Debian: python3-matplotlib)")
    assert p.stdout.count("\n") == 1
    assert not (tmp_path / "ext.png").exists()
