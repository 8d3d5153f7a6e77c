"""What a rank sends (cf.mpi_traffic) under weak scaling (issue 16, item 5): the box of
maintainer/benchmarks/weak_scaling_benchmark.py, one 32^3 block and 8 capsules per rank, with
the cells crossing the ranks' boundaries: the same cells as one rank's run, and per rank and
step (the end of a run left out) a halo of exactly the populations that cross a face, an
all-to-all exchange and neighbour messages that do not grow with the rank count, and
reductions of a few scalars (doc/parallel.md's model)."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

from test_mpi_equivalence import BUILD, MPI_ENV

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "maintainer" / "benchmarks" / "weak_scaling_benchmark.py"


def run(blocks, ranks, out):
    command = [str(BUILD / "pycortexflow"), str(SCRIPT), str(blocks), str(out)]
    if ranks > 1:
        command = ["mpiexec", "-n", str(ranks)] + command
    result = subprocess.run(command, capture_output=True, text=True, timeout=600, env=MPI_ENV)
    assert result.returncode == 0, result.stdout + result.stderr
    return json.loads(out.read_text()), np.load(str(out).replace(".json", ".npy"))


def test_weak_scaling_traffic_and_equality_with_one_rank(tmp_path):
    one, one_positions = run(2, 1, tmp_path / "one.json")
    two, two_positions = run(2, 2, tmp_path / "two.json")
    four, _ = run(4, 4, tmp_path / "four.json")
    assert one["per_step"]["halo_bytes"] == 0 and one["per_step"]["reduce_bytes"] == 0  # one rank sends nothing
    # The cells crossed the boundary between the two blocks and end where one rank puts them
    # (round-off of the interpolation sums over two ranks: measured 3e-14).
    assert two["migrations"] > 0
    assert np.abs(two_positions - one_positions).max() < 1e-10
    # The halo: each block sends its neighbour on both sides of x the 5 populations that cross
    # the face, for the face's 32 x (32 + 2 halo) rows of nodes, in doubles: two messages.
    face = 5 * 32 * (32 + 2) * 8
    for run_ in (two, four):
        assert run_["per_step"]["halo_bytes"] == pytest.approx(2 * face)
        assert run_["per_step"]["halo_messages"] == pytest.approx(2)
    # Fixed work per rank: the all-to-all of the IBM routing stays within 20 % (measured 7.0 kB
    # on 2 and 4 ranks). The reductions still grow with the total cell count (1.5 and 3.1 kB):
    # doc/parallel.md.
    assert four["per_step"]["exchange_bytes"] == pytest.approx(two["per_step"]["exchange_bytes"], rel=0.2)
    # The cells' boxes and migrations go to the neighbour blocks only: one neighbour on 2 ranks
    # (the same block on both sides of the periodic x), two on 4 (measured 0.63 and 1.10 kB).
    assert 0 < four["per_step"]["neighbour_bytes"] <= 2 * 1.2 * two["per_step"]["neighbour_bytes"]
    # The reductions are four scalars per step (measured 32 bytes on 2 and 4 ranks), not a
    # box and an owner per cell (16 and 32 cells: 0.9 and 1.8 kB before).
    for run_ in (two, four):
        assert run_["per_step"]["reduce_bytes"] <= 8 * 8
