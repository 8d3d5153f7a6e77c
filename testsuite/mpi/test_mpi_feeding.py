"""Feeding an open pipe under `mpiexec -n 2` gives one rank's run: the same cells inserted and
removed, at positions equal to round-off, while the cells cross the ranks' boundaries."""

import pathlib

import numpy as np

from test_mpi_equivalence import run_scene

SCENE = pathlib.Path(__file__).resolve().parent / "feeding_scene.py"


def test_a_fed_pipe_on_two_ranks_is_one_ranks(tmp_path):
    # 4000 steps: 35 cells inserted, 16 removed at the outlet (measured).
    run_scene("pipe", 1, tmp_path / "one.npz", 4000, scene=SCENE)
    run_scene("pipe", 2, tmp_path / "two.npz", 4000, scene=SCENE)
    one, two = np.load(tmp_path / "one.npz"), np.load(tmp_path / "two.npz")
    assert int(one["removed"]) > 5 and int(one["inserted"]) > int(one["removed"])
    for key in ("inserted", "removed", "cells"):
        assert int(one[key]) == int(two[key]), key
    # The ranks add their parts of the interpolation in another order: round-off, measured
    # 7e-12 in the positions and 1e-15 in the zone's hematocrit; a different decision of the
    # feeding (another cell in or out, another place) would differ by lattice spacings.
    assert np.abs(one["positions"] - two["positions"]).max() < 1e-9
    assert np.abs(one["zone"] - two["zone"]).max() < 1e-12
