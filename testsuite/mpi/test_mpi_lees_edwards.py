"""Lees-Edwards boundary conditions under `mpiexec -n N` give one rank's results: the fluid bit
for bit (the sheared faces' rows and the moments next to them reach the same arithmetic), a
capsule straddling the sheared face to round-off (the routed coupling adds the ranks' parts of
an interpolation in rank order: 1e-12), and the face stress to round-off (a sum over ranks)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

HERE = pathlib.Path(__file__).resolve().parent
BUILD = pathlib.Path(os.environ.get("CORTEXFLOW_BUILD_DIR", HERE.parents[1] / "build"))
SCENE = HERE / "lees_edwards_scene.py"


def run_scene(case, ranks, out, steps):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")
    command = [str(BUILD / "pycortexflow"), str(SCENE), case, str(steps), str(out)]
    if ranks > 1:
        command = ["mpiexec", "-n", str(ranks)] + command
    result = subprocess.run(command, capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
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
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1")
    script = ("import cortexflow as cf\n"
              "s = cf.System(box_l=[8, 8, 8], time_step=1.0)\n"
              "s.lees_edwards.set_boundary_conditions(shear_direction='x', shear_plane_normal='y', "
              "protocol=cf.lees_edwards.LinearShear(shear_velocity=0.01))\n"
              "s.lb = cf.LBFluid(kinematic_viscosity=1/6)\n")
    result = subprocess.run(["mpiexec", "-n", "2", str(BUILD / "pycortexflow"), "-c", script],
                            capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode != 0
    assert "Lees-Edwards" in result.stderr
