#!/usr/bin/env python3
"""The validation report's figures, drawn with matplotlib from the files `mfcalib validate` writes.

`validate` lists the figures in OUT/figures.json and runs this file on it; run it again (or import
it as `mfcalib.plots`) to redraw a finished report:

    python3 tools/python/mfcalib/plots.py OUT/figures.json

Kinds of figure:
  extrinsics  converged extrinsics minus ground truth per axis and scene (the paper's Fig. 8): every
              run, and the mean with its 95% confidence interval (Student's t)
  sweep       convergence rate against the sweep's variable, with 95% Wilson intervals, and the
              converged runs' mean rotation error with its 95% interval
  beam        measured inflation offset (+-1 standard error) and the beam model's prediction per
              orientation bin, against range

Needs only numpy and matplotlib (Debian: python3-numpy, python3-matplotlib); exits with status 3
and one line saying what is missing when they cannot be imported. The PNGs depend only on the data
and the matplotlib version.
"""
import csv
import json
import math
import os
import sys

EXIT_MISSING = 3

# Student's t 0.975 quantiles for 1-30 degrees of freedom; beyond, a Cornish-Fisher expansion.
_T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
         2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]
_Z975 = 1.959964


def t975(df):
    """The 0.975 quantile of Student's t with df degrees of freedom (df >= 1)."""
    if df <= len(_T975):
        return _T975[df - 1]
    z = _Z975
    return z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df ** 2)


def mean_ci(values):
    """Mean and the half-width of its 95% confidence interval (0 for fewer than two values)."""
    n = len(values)
    if n == 0:
        return float("nan"), 0.0
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, t975(n - 1) * sd / math.sqrt(n)


def wilson(k, n, z=_Z975):
    """95% Wilson score interval of a proportion k/n, as (low, high) in [0, 1]."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    # All or none: the interval ends exactly at 1 or 0 (rounding would leave it a hair inside).
    return (0.0 if k == 0 else max(0.0, c - h)), (1.0 if k == n else min(1.0, c + h))


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.color": "0.9", "axes.axisbelow": True})
    return plt


def _save(fig, path):
    # Legends sit outside the axes; bbox_inches="tight" takes them into the image.
    tmp = os.path.join(os.path.dirname(path) or ".", ".tmp-" + os.path.basename(path))
    fig.savefig(tmp, dpi=110, bbox_inches="tight", metadata={"Software": None})
    os.replace(tmp, path)


def _converged(rows, study):
    return [r for r in rows if r["study"] == study and r["converged"] == "1"]


def _scenes(rows, study):
    out = []
    for r in rows:
        if r["study"] == study and r["scene"] not in out:
            out.append(r["scene"])
    return out


def _label(scene):
    """A bundled scene's name, or a capture folder's last part."""
    return os.path.basename(scene.rstrip("/")) or scene


def figure_extrinsics(spec, folder):
    """The paper's Fig. 8: per axis, each scene's converged runs and their mean's 95% interval."""
    plt = _pyplot()
    rows = read_csv(os.path.join(folder, spec["data"]))
    scenes = _scenes(rows, spec["study"])
    conv = _converged(rows, spec["study"])
    axes_names = [("d_rx_deg", "rx [deg]"), ("d_ry_deg", "ry [deg]"), ("d_rz_deg", "rz [deg]"),
                  ("d_tx_cm", "tx [cm]"), ("d_ty_cm", "ty [cm]"), ("d_tz_cm", "tz [cm]")]
    # Rotation on the first row, translation on the second; each panel about 0.45 in per scene.
    width = 3 * max(3.0, 0.45 * len(scenes) + 0.8)
    fig, grid = plt.subplots(2, 3, figsize=(width, 6.4), constrained_layout=True)
    axes = list(grid.flat)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (col, label) in zip(axes, axes_names):
        lim = 0.0
        for i, scene in enumerate(scenes):
            v = [float(r[col]) for r in conv if r["scene"] == scene]
            if not v:
                continue
            # A fixed spread of the runs across the category, so equal values stay visible.
            x = [i + 0.25 * ((k * 37) % 11 / 10.0 - 0.5) for k in range(len(v))]
            ax.plot(x, v, "o", ms=3, color=colours[i % len(colours)], alpha=0.7)
            m, h = mean_ci(v)
            ax.errorbar([i + 0.3], [m], yerr=[h], fmt="_", ms=10, color="black", capsize=3, lw=1)
            lim = max(lim, max(abs(t) for t in v), abs(m) + h)
        lim = 1.1 * lim if lim > 0 else 1.0
        ax.set_ylim(-lim, lim)  # symmetric about the truth
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_title(label)
        ax.set_xticks(range(len(scenes)))
        ax.set_xticklabels([_label(s) for s in scenes], rotation=60, ha="right")
        ax.set_xlim(-0.6, len(scenes) - 0.4)
    fig.suptitle(spec["title"] + " (dots: runs; bars: mean and 95% interval)")
    return fig


def _dodge(x, i, n, log_x, span):
    """x moved a little per series, so that equal cells of several scenes stay apart."""
    k = (i - (n - 1) / 2.0) * 0.006
    return x * (10 ** k) if log_x else x + k * span


def figure_sweep(spec, folder):
    """Convergence rate (95% Wilson interval) and the converged runs' mean rotation error (95% interval)."""
    plt = _pyplot()
    rows = [r for r in read_csv(os.path.join(folder, spec["data"])) if r["study"] == spec["study"]]
    xcol = spec["x"]
    log_x = bool(spec.get("log_x"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10.5, 3.8), constrained_layout=True)
    scenes = _scenes(rows, spec["study"])
    all_x = [float(r[xcol]) for r in rows]
    span = (max(all_x) - min(all_x)) or 1.0
    any_converged = False
    for i, scene in enumerate(scenes):
        cells = {}
        for r in rows:
            if r["scene"] == scene:
                cells.setdefault(float(r[xcol]), []).append(r)
        xs = sorted(cells)
        rate, lo, hi, err_x, err_m, err_h = [], [], [], [], [], []
        for x in xs:
            n = len(cells[x])
            k = sum(1 for r in cells[x] if r["converged"] == "1")
            w = wilson(k, n)
            rate.append(100.0 * k / n)
            lo.append(max(0.0, 100.0 * (k / n - w[0])))
            hi.append(max(0.0, 100.0 * (w[1] - k / n)))
            v = [float(r["rotation_deg"]) for r in cells[x] if r["converged"] == "1"]
            if v:
                m, h = mean_ci(v)
                err_x.append(x)
                err_m.append(m)
                err_h.append(h)
        dx = [_dodge(x, i, len(scenes), log_x, span) for x in xs]
        a.errorbar(dx, rate, yerr=[lo, hi], fmt="o-", capsize=3, ms=4, label=_label(scene))
        b.errorbar([_dodge(x, i, len(scenes), log_x, span) for x in err_x], err_m, yerr=err_h, fmt="o-", capsize=3,
                   ms=4, label=_label(scene))
        any_converged |= bool(err_x)
    xlabel = "integration time [s]" if xcol == "integration_s" else "initial rotation error [deg]"
    for ax in (a, b):
        ax.set_xlabel(xlabel)
        if log_x:
            ax.set_xscale("log")
    a.set_title("converged runs (95% Wilson interval)")
    a.set_ylabel("converged [%]")
    a.set_ylim(-5, 105)
    b.set_title("their rotation error (mean, 95% interval)")
    b.set_ylabel("rotation error [deg]")
    if not any_converged:
        b.text(0.5, 0.5, "no run converged", transform=b.transAxes, ha="center", va="center", color="0.4")
        b.set_xlim(a.get_xlim())
    handles, labels = a.get_legend_handles_labels()
    b.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), title="scene")
    fig.suptitle(spec["title"])
    return fig


def figure_beam(spec, folder):
    """Measured inflation offset (+-1 s.e., over the range bin) and the model's prediction, per orientation."""
    plt = _pyplot()
    rows = read_csv(os.path.join(folder, spec["data"]))
    fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    bins, handles = [], []
    for r in rows:
        key = (float(r["angle_lo_deg"]), float(r["angle_hi_deg"]))
        if key not in bins:
            bins.append(key)
    for i, (lo_deg, hi_deg) in enumerate(sorted(bins)):
        sel = sorted((r for r in rows if float(r["angle_lo_deg"]) == lo_deg), key=lambda r: float(r["range_lo_m"]))
        mid = [0.5 * (float(r["range_lo_m"]) + float(r["range_hi_m"])) for r in sel]
        half = [0.5 * (float(r["range_hi_m"]) - float(r["range_lo_m"])) for r in sel]
        c = colours[i % len(colours)]
        name = "%.0f-%.0f deg" % (lo_deg, hi_deg)
        measured = ax.errorbar(mid, [1000 * float(r["measured_m"]) for r in sel], xerr=half,
                               yerr=[1000 * float(r["measured_se_m"]) for r in sel], fmt="o", ls="none", color=c, ms=5,
                               capsize=3, label="measured " + name)
        predicted, = ax.plot(mid, [1000 * float(r["predicted_m"]) for r in sel], ls="--", marker="x", color=c, ms=6,
                             label="predicted " + name)
        handles += [measured, predicted]
    ax.set_xlabel("range [m]")
    ax.set_ylabel("inflation offset [mm]")
    ax.set_ylim(bottom=0)
    # Each bin's measured (markers, error bars) and predicted (dashed line) entries side by side.
    ax.legend(handles, [h.get_label() for h in handles], loc="upper left", bbox_to_anchor=(1.02, 1.0),
              title="outward angle from vertical")
    ax.set_title(spec["title"])
    return fig


FIGURES = {"extrinsics": figure_extrinsics, "sweep": figure_sweep, "beam": figure_beam}


def draw(manifest):
    """Draws every figure of a figures.json; returns the files written."""
    plt = _pyplot()
    folder = os.path.dirname(os.path.abspath(manifest))
    with open(manifest) as f:
        spec = json.load(f)
    if spec.get("format") != "mfcalib-figures/1":
        raise ValueError("%s: not an mfcalib figure list (format %r)" % (manifest, spec.get("format")))
    written = []
    for fig_spec in spec["figures"]:
        kind = fig_spec["kind"]
        if kind not in FIGURES:
            raise ValueError("%s: unknown figure kind %r" % (manifest, kind))
        fig = FIGURES[kind](fig_spec, folder)
        path = os.path.join(folder, fig_spec["output"])
        _save(fig, path)
        plt.close(fig)
        written.append(path)
    return written


def plot_report(folder):
    """Redraws the figures of a validation report folder (its figures.json)."""
    return draw(os.path.join(folder, "figures.json"))


def main(argv):
    if len(argv) != 2:
        print("usage: plots.py FIGURES_JSON", file=sys.stderr)
        return 2
    try:
        import numpy  # noqa: F401  (matplotlib needs it; say so by name)
        import matplotlib  # noqa: F401
    except ImportError as e:
        print("matplotlib is not installed (Debian: python3-matplotlib): %s" % e)
        return EXIT_MISSING
    try:
        draw(argv[1])
    except (OSError, ValueError, KeyError) as e:
        print("plots.py: %s" % e)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
