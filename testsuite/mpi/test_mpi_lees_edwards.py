"""Lees-Edwards boundary conditions under `mpiexec -n N` give one rank's results: the fluid bit
for bit (the sheared faces' rows and the moments next to them reach the same arithmetic), a
capsule straddling the sheared face to round-off (the routed coupling adds the ranks' parts of
an interpolation in rank order: 1e-12), and the face stress to round-off (a sum over ranks)."""

import pathlib
import subprocess

import numpy as np
import pytest

from test_mpi_equivalence import BUILD, MPI_ENV
from test_mpi_equivalence import run_scene as run_script

SCENE = pathlib.Path(__file__).resolve().parent / "lees_edwards_scene.py"


def run_scene(case, ranks, out, steps):
    run_script(case, ranks, out, steps, scene=SCENE)
    return np.load(out)


@pytest.mark.parametrize("ranks", [2, 3])
def test_sheared_fluid_on_ranks_is_one_ranks(tmp_path, ranks):
    one = run_scene("fluid", 1, tmp_path / "one.npz", 60)
    many = run_scene("fluid", ranks, tmp_path / "many.npz", 60)
    assert np.array_equal(one["velocity"], many["velocity"])
    assert float(many["stress"]) == pytest.approx(float(one["stress"]), rel=1e-12)


def test_capsule_on_the_sheared_face_on_two_ranks_is_one_ranks(tmp_path):
    one = run_scene("capsule", 1, tmp_path / "one.npz", 120)
    two = run_scene("capsule", 2, tmp_path / "two.npz", 120)
    assert np.abs(one["positions"] - two["positions"]).max() < 1e-10
    assert np.abs(one["velocity"] - two["velocity"]).max() < 1e-12


def test_shear_across_split_axes_is_refused(tmp_path):
    script = ("import cortexflow as cf\n"
              "s = cf.System(box_l=[8, 8, 8], time_step=1.0)\n"
              "s.lees_edwards.set_boundary_conditions(shear_direction='x', shear_plane_normal='y', "
              "protocol=cf.lees_edwards.LinearShear(shear_velocity=0.01))\n"
              "s.lb = cf.LBFluid(kinematic_viscosity=1/6)\n")
    result = subprocess.run(["mpiexec", "-n", "2", str(BUILD / "pycortexflow"), "-c", script],
                            capture_output=True, text=True, timeout=120, env=MPI_ENV)
    assert result.returncode != 0
    assert "Lees-Edwards" in result.stderr
