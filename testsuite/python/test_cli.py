"""The launchers: build/cortexflow (--version, run) and build/pycortexflow (also under mpiexec)."""

import json
import math
import os
import pathlib
import subprocess

BUILD = pathlib.Path(__file__).resolve().parents[2] / "build"
if os.environ.get("CORTEXFLOW_BUILD_DIR"):
    BUILD = pathlib.Path(os.environ["CORTEXFLOW_BUILD_DIR"])


def run(args, **kwargs):
    return subprocess.run(args, capture_output=True, text=True, timeout=300, **kwargs)


def test_version_lists_the_libraries():
    result = run([str(BUILD / "cortexflow"), "--version"])
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("cortexflow 0.")
    assert "hdf5:" in result.stdout and "fftw:" in result.stdout


def test_builtin_capsule_run_writes_h5md_vtk_plots_and_summary(tmp_path):
    # The built-in capsule in shear, shortened; the full run takes about 5 s.
    out = tmp_path / "out"
    result = run([str(BUILD / "cortexflow"), "run", "--builtin", "capsule", "--out", str(out), "--steps", "400",
                  "--no-progress"])
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 400 and summary["wall_time_s"] > 0
    assert summary["final"]["cell0_taylor_deformation_xy"] > 0.05  # the capsule deforms
    assert {"trajectory.h5", "vtk/membranes.pvd", "vtk/fluid.pvd", "taylor_deformation.png"} <= set(summary["files"])
    assert (out / "taylor_deformation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| effect | ms per step |" in result.stdout  # the table of time per effect


def test_builtin_channel_writes_profile_plot_and_summary(tmp_path):
    out = tmp_path / "out"
    result = run([str(BUILD / "cortexflow"), "run", "--builtin", "channel", "--out", str(out), "--width", "8",
                  "--no-progress"])
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] > 0 and summary["mlups"] > 0 and summary["wall_time_s"] > 0
    assert summary["l2_relative_error"] < 1e-8  # TRT, Lambda = 3/16: exact (see validation)
    assert (out / "profile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = (out / "profile.csv").read_text().splitlines()
    assert rows[0] == "y,u_simulated,u_analytic" and len(rows) == 1 + 10


def test_run_rejects_a_bad_width(tmp_path):
    result = run([str(BUILD / "cortexflow"), "run", "--builtin", "channel", "--out", str(tmp_path), "--width", "1"])
    assert result.returncode != 0
    assert "--width 1 is not allowed" in result.stderr


def test_pycortexflow_runs_a_script(tmp_path):
    script = tmp_path / "script.py"
    script.write_text("import cortexflow as cf\nprint('ok', cf.__version__)\n")
    result = run([str(BUILD / "pycortexflow"), str(script)], env={k: v for k, v in os.environ.items()
                                                                   if k != "PYTHONPATH"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("ok 0.")


def test_pycortexflow_under_mpiexec(tmp_path):
    # Each rank writes its own file: the ranks' stdout streams interleave.
    script = tmp_path / "mpi_script.py"
    script.write_text(
        "import pathlib, sys\n"
        "import cortexflow as cf\n"
        "s = cf.System(box_l=[4, 4, 4], time_step=1.0)\n"
        "s.lb = cf.LBFluid()\n"
        "s.integrator.run(5)\n"
        "out = pathlib.Path(sys.argv[1]) / f'rank{cf.mpi_rank()}.txt'\n"
        "out.write_text(f'{cf.mpi_size()} {s.step}')\n")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    result = run(["mpiexec", "-n", "2", str(BUILD / "pycortexflow"), str(script), str(tmp_path)],
                 env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    for rank in (0, 1):
        assert (tmp_path / f"rank{rank}.txt").read_text() == "2 5"


def test_without_mpiexec_the_process_is_rank_zero_of_one(tmp_path):
    script = tmp_path / "serial.py"
    script.write_text("import cortexflow as cf\nprint(cf.mpi_rank(), cf.mpi_size())\n")
    result = run([str(BUILD / "pycortexflow"), str(script)])
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["0", "1"]


def test_default_run_is_a_proplatelet_that_releases_a_fragment(tmp_path):
    # The main job (python_bindings/cortexflow/scenes/proplatelet_in_uniform_flow.toml): a
    # tethered proplatelet in uniform flow; its first cut comes at step 6100 of 8000 (about 45 s
    # on 2 cores, doc/platelet_biogenesis.md).
    out = tmp_path / "out"
    result = run([str(BUILD / "cortexflow"), "run", "--out", str(out), "--no-progress"])
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    fragments = summary["fragments"]
    assert len(fragments) >= 1
    for fragment in fragments:
        assert fragment["step"] > 0 and fragment["volume"] > 0
        # The equivalent-sphere diameter of the reported volume, to round-off.
        assert abs(fragment["diameter"] - (6 * fragment["volume"] / math.pi) ** (1 / 3)) < 1e-9 * fragment["diameter"]
    for event in summary["fragmentation_events"]:
        assert abs(event["volume_error"]) < 0.05  # the caps' height limit binds here (doc page); target 1 %
    for name in ("kymograph.png", "membranes.png", "trajectory.h5"):
        assert (out / name).read_bytes()[:4] in (b"\x89PNG", b"\x89HDF")
