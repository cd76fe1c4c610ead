"""Shared fixtures: one small simulated capture per test session (2 s of Avia on the office scene,
640 x 512), which converges from 5 deg / 10 cm (docs/validation.md's CI gates use the same scene)."""
import os

import pytest


@pytest.fixture(scope="session")
def capture(tmp_path_factory):
    import mfcalib
    out = tmp_path_factory.mktemp("capture") / "office"
    return mfcalib.simulate("office", out, time_s=2.0, sub_rays=4, edge_sub_rays=0, width=640, height=512,
                            samples_per_pixel=1, fields=["intensity", "channel", "time"])


@pytest.fixture(scope="session")
def source_dir():
    return os.environ.get("MFCALIB_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
