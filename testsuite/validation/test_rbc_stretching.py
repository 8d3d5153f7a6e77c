"""Red blood cell optical-tweezers stretching against Mills et al. (2004): the relaxed axial and
transverse diameters lie within the experimental scatter (physics-reference.md 8.2) for every
force. Reduced size: three forces at 642 nodes; CORTEXFLOW_FULL_VALIDATION=1: all thirteen
forces of the data at 2562 nodes."""

import importlib.util
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("rbc_stretching", ROOT / "samples" / "rbc_stretching.py")
rbc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(rbc)

FULL = os.environ.get("CORTEXFLOW_FULL_VALIDATION") == "1"
ROWS = rbc.MILLS if FULL else [r for r in rbc.MILLS if r[0] in (0.0, 68.0, 192.7)]


@pytest.mark.parametrize("row", ROWS, ids=[f"{r[0]}pN" for r in ROWS])
def test_diameters_lie_within_the_measured_scatter(row):
    force, _, _, transverse_range, axial_range = row
    axial, transverse = rbc.stretch(force, subdivisions=4 if FULL else 3)
    # Measured at 642 nodes: 0 pN 7.88 / 7.88 um, 68 pN 11.71 / 6.02, 192.7 pN 15.50 / 4.90.
    assert axial_range[0] <= axial <= axial_range[1]
    assert transverse_range[0] <= transverse <= transverse_range[1]
