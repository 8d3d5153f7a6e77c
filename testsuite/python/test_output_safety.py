"""Output is never lost or mislabelled (issue 14, data loss): a run refuses a folder that holds
output unless told (--overwrite clears it), a restart into its own folder appends to one
trajectory, one observables series and one .pvd series (identical to an uninterrupted run), a
failure state goes to failure_<step>.h5 outside the checkpoint rotation, interrupts write a
checkpoint and the summary, and H5MDWriter refuses an existing file."""

import json
import os
import pathlib
import signal
import subprocess
import time

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.scenes import checkpoint, runner

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("CORTEXFLOW_BUILD_DIR", ROOT / "build"))

SCENE = """
[box]
size = [10, 8, 8]
seed = 5

[fluid]
collision = "mrt"
kT = 1e-5
viscosity = 0.1

[[boundaries]]
type = "wall"
normal = [0, 1, 0]
dist = 0.5
velocity = [0.002, 0, 0]

[[cells]]
position = [5, 4, 4]
mesh = { type = "icosphere", radius = 2.0, subdivisions = 1 }
interactions = [{ type = "neo_hookean", shear_modulus = 1e-3 }, { type = "volume_conservation", modulus = 1e-2 }]

[run]
steps = 60

[output.h5md]
every = 10

[output.vtk]
every = 20

[output.checkpoint]
every = 20

[output.plots]
enabled = false
"""


def cli(*args, **kwargs):
    return subprocess.run([str(BUILD / "cortexflow"), *map(str, args)], capture_output=True, text=True,
                          timeout=600, **kwargs)


def write(folder, text, name="scene.toml"):
    path = folder / name
    path.write_text(text)
    return path


def trajectory(folder):
    t = cf.io.read_h5md(folder / "trajectory.h5")
    return t.steps, t.positions, t.observables["cells/volume"]["value"]


def test_a_folder_with_output_is_refused_unless_overwrite_clears_it(tmp_path):
    scene = write(tmp_path, SCENE.replace("steps = 60", "steps = 20"))
    out = tmp_path / "out"
    assert cli("run", scene, "--out", out, "--no-progress").returncode == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    result = cli("run", scene, "--out", out, "--no-progress")
    assert result.returncode == 1
    assert "is not empty" in result.stderr and "--overwrite" in result.stderr and "--restart" in result.stderr
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing touched
    # --overwrite clears the old run first: no VTK file or checkpoint of the old run is left.
    stale = out / "vtk" / "membranes_00009999.vtp"
    stale.write_text("old")
    result = cli("run", scene, "--out", out, "--no-progress", "--overwrite")
    assert result.returncode == 0, result.stderr
    assert not stale.exists()
    summary = json.loads((out / "summary.json").read_text())
    assert all((out / f).exists() for f in summary["files"])
    # --overwrite never clears a folder that holds anything a run does not write.
    (out / "notes.txt").write_text("mine")
    result = cli("run", scene, "--out", out, "--no-progress", "--overwrite")
    assert result.returncode == 1 and "notes.txt" in result.stderr and (out / "notes.txt").exists()


def test_the_default_output_folder_never_replaces_an_earlier_run(tmp_path):
    scene = write(tmp_path, SCENE.replace("steps = 60", "steps = 10"))
    for _ in range(2):
        assert cli("run", scene, "--no-progress", cwd=tmp_path).returncode == 0
    assert (tmp_path / "cortexflow-output" / "summary.json").exists()
    assert (tmp_path / "cortexflow-output-2" / "summary.json").exists()


def test_a_restart_into_its_own_folder_appends_one_series_identical_to_an_uninterrupted_run(tmp_path):
    scene = write(tmp_path, SCENE)
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    assert cli("run", scene, "--out", whole, "--no-progress").returncode == 0
    # The first part runs 50 steps (its last checkpoint is at step 40 plus the final one at 50);
    # the restart from step 40 drops the frames after 40 and finishes the scene (run.steps).
    assert cli("run", scene, "--out", parts, "--steps", "50", "--no-progress").returncode == 0
    checkpoint = parts / "checkpoints" / "checkpoint_0000000040.h5"
    assert checkpoint.exists()
    result = cli("run", scene, "--out", parts, "--restart", checkpoint, "--no-progress")
    assert result.returncode == 0, result.stderr
    summary = json.loads((parts / "summary.json").read_text())
    assert summary["steps"] == 60 and summary["start_step"] == 40 and summary["steps_this_run"] == 20
    assert [p["status"] for p in summary["parts"]] == ["completed", "completed"]
    for a, b in zip(trajectory(whole), trajectory(parts)):
        assert np.array_equal(a, b)  # one trajectory, bit for bit the uninterrupted one
    rows_whole = json.loads((whole / "observables.json").read_text())
    rows_parts = json.loads((parts / "observables.json").read_text())
    assert [r["step"] for r in rows_parts] == [r["step"] for r in rows_whole]
    assert rows_parts == rows_whole
    for series in ("membranes.pvd", "fluid.pvd"):
        assert (whole / "vtk" / series).read_text() == (parts / "vtk" / series).read_text()
    assert sorted(p.name for p in (whole / "vtk").iterdir()) == sorted(p.name for p in (parts / "vtk").iterdir())
    # --restart with the output folder picks its newest checkpoint; the scene is complete.
    result = cli("run", scene, "--out", parts, "--restart", parts, "--no-progress")
    assert result.returncode == 0 and json.loads((parts / "summary.json").read_text())["steps_this_run"] == 0


def test_a_failure_state_is_kept_outside_the_rotation(tmp_path):
    # A growing body force blows the fluid up after the first good checkpoints.
    failing = SCENE.replace("kT = 1e-5\n", "body_force = [0.02, 0, 0]\n").replace(
        'collision = "mrt"', 'collision = "trt"').replace("every = 20\n\n[output.plots]", "every = 10\n\n[output.plots]")
    scene = write(tmp_path, failing.replace("steps = 60", "steps = 1000"))
    out = tmp_path / "out"
    result = cli("run", scene, "--out", out, "--no-progress")
    # The cell fails first: a node would move by half a lattice spacing in one step (IBM).
    assert result.returncode == 1 and "would move by" in result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and "would move by" in summary["failure"]
    failures = sorted((out / "checkpoints").glob("failure_*.h5"))
    regular = sorted((out / "checkpoints").glob("checkpoint_*.h5"))
    assert len(failures) == 1 and len(regular) == 2  # the two newest good ones stay
    failure_step = int(failures[0].stem.split("_")[1])
    assert all(int(p.stem.split("_")[1]) < failure_step for p in regular)
    f = cf._core.Hdf5File(str(failures[0]), cf._core.Hdf5Mode.read)
    try:
        assert "would move by" in f.string_attribute("/", "failure")
        # Both counters: the steps the integrator completed and the fluid's; the cells failed
        # to move after the fluid's update of that step, so the fluid is one step ahead.
        assert int(f.int_attribute("/", "step")[0]) == summary["steps"] == failure_step
        assert int(f.int_attribute("/", "lb_steps")[0]) == summary["lb_steps"] == summary["steps"] + 1
    finally:
        f.close()
    result = cli("run", scene, "--out", tmp_path / "again", "--restart", failures[0], "--no-progress")
    assert result.returncode == 1 and "state of a failed run" in result.stderr


def test_h5md_writer_refuses_an_existing_file_unless_told(tmp_path):
    path = tmp_path / "t.h5"
    path.write_bytes(b"precious")
    with pytest.raises(FileExistsError, match="exists; allowed: a new file, overwrite=True"):
        cf.io.H5MDWriter(path)
    assert path.read_bytes() == b"precious"
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    system.lb = cf.LBFluid()
    system.cells.add(cf.meshes.icosphere(2.0, 1), position=(4, 4, 4))
    writer = system.observers.add(cf.io.H5MDWriter(path, overwrite=True), every=5)
    system.integrator.run(10)
    writer.close()
    assert cf.io.read_h5md(path).steps.tolist() == [0, 5, 10]
    with pytest.raises(FileNotFoundError, match="needs the trajectory"):
        cf.io.H5MDWriter(tmp_path / "none.h5", append_after_step=3)


@pytest.mark.parametrize("signal_number", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_finishes_the_step_and_writes_a_checkpoint_and_the_summary(tmp_path, signal_number):
    # No [output.checkpoint]: an interrupted run is written a checkpoint all the same.
    text = SCENE.replace("steps = 60", "steps = 100000000").replace("[output.checkpoint]\nevery = 20\n", "")
    scene = write(tmp_path, text)
    out = tmp_path / "out"
    process = subprocess.Popen([str(BUILD / "cortexflow"), "run", str(scene), "--out", str(out), "--no-progress"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (out / "trajectory.h5").exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(1.0)
    process.send_signal(signal_number)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 128 + signal_number, stderr
    assert "interrupted by" in stderr and "--restart" in stderr and "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and signal.Signals(signal_number).name in summary["stopped"]
    step = summary["steps"]
    assert (out / "checkpoints" / f"checkpoint_{step:010d}.h5").exists()
    assert json.loads((out / "observables.json").read_text())[-1]["step"] == step  # the last state recorded
    # The interrupted run continues from its folder.
    result = cli("run", write(tmp_path, text.replace("steps = 100000000", f"steps = {step + 10}")), "--out", out,
                 "--restart", out, "--no-progress")
    assert result.returncode == 0, result.stderr
    assert json.loads((out / "summary.json").read_text())["steps"] == step + 10


def test_a_short_run_records_its_last_step(tmp_path):
    # Shorter than every output interval: the final state is written all the same.
    scene = write(tmp_path, SCENE.replace("steps = 60", "steps = 7"))
    out = tmp_path / "out"
    assert cli("run", scene, "--out", out, "--no-progress").returncode == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["final"]["step"] == 7
    assert cf.io.read_h5md(out / "trajectory.h5").steps.tolist() == [0, 7]
    assert (out / "checkpoints" / "checkpoint_0000000007.h5").exists()


def test_a_log_file_gets_progress_lines(tmp_path):
    scene = write(tmp_path, SCENE.replace("steps = 60", "steps = 400"))
    result = cli("run", scene, "--out", tmp_path / "out", "--log-every", "0.01")
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.splitlines() if line.startswith("cortexflow: step")]
    assert len(lines) >= 2 and "steps/s, ETA" in lines[-1] and "(400/400, 100 %)" in lines[-1]


def test_restart_compares_the_physics_not_the_text(tmp_path):
    scene = write(tmp_path, SCENE)
    out = tmp_path / "out"
    assert cli("run", scene, "--out", out, "--steps", "20", "--no-progress").returncode == 0
    # A comment, another output interval and another run length are the same physics.
    edited = write(tmp_path, "# a comment\n" + SCENE.replace("steps = 60", "steps = 30").replace(
        "[output.h5md]\nevery = 10", "[output.h5md]\nevery = 5"), "edited.toml")
    result = cli("run", edited, "--out", out, "--restart", out, "--no-progress")
    assert result.returncode == 0, result.stderr
    other = write(tmp_path, SCENE.replace("shear_modulus = 1e-3", "shear_modulus = 2e-3"), "other.toml")
    result = cli("run", other, "--out", tmp_path / "b", "--restart", out, "--no-progress")
    assert result.returncode == 1
    assert "cells[0].interactions[0].shear_modulus: 0.001 -> 0.002" in result.stderr


def test_checkpoints_with_damaged_or_non_finite_data_are_refused_naming_the_dataset(tmp_path):
    scene = write(tmp_path, SCENE.replace("steps = 60", "steps = 20"))
    out = tmp_path / "out"
    assert cli("run", scene, "--out", out, "--no-progress").returncode == 0
    good = out / "checkpoints" / "checkpoint_0000000020.h5"
    state = None
    f = cf._core.Hdf5File(str(good), cf._core.Hdf5Mode.read)
    try:
        state = f.read_double("/cells/0/state")
        crc = list(f.int_attribute("/cells/0/state", "crc32"))
    finally:
        f.close()
    for name, change in (("nan", lambda s: np.where(np.arange(s.size) == 3, np.nan, s)),
                         ("flipped", lambda s: s + np.where(np.arange(s.size) == 3, 1e-9, 0.0))):
        damaged = tmp_path / f"{name}.h5"
        damaged.write_bytes(good.read_bytes())
        f = cf._core.Hdf5File(str(damaged), cf._core.Hdf5Mode.append)
        f.write("/cells/0/state", change(state))
        if name == "nan":
            f.set_attribute("/cells/0/state", "crc32", [int(checkpoint._checksum(change(state)))])
        else:
            f.set_attribute("/cells/0/state", "crc32", crc)
        f.close()
        result = cli("run", scene, "--out", tmp_path / f"restart_{name}", "--restart", damaged, "--no-progress")
        assert result.returncode == 1 and "/cells/0/state" in result.stderr and str(damaged) in result.stderr
        assert ("non-finite" if name == "nan" else "damaged") in result.stderr, result.stderr
        assert "Traceback" not in result.stderr


def test_plot_names_the_file_it_cannot_read(tmp_path):
    (tmp_path / "observables.json").write_text("[")
    result = cli("plot", tmp_path)
    assert result.returncode == 1 and "observables.json" in result.stderr and "not a readable" in result.stderr
    (tmp_path / "observables.json").write_text("[]")
    result = cli("plot", tmp_path)
    assert result.returncode == 1 and "holds no records" in result.stderr


def test_runner_refuses_in_python_too(tmp_path):
    scene = write(tmp_path, SCENE.replace("steps = 60", "steps = 5"))
    runner.run(scene, tmp_path / "out", quiet=True)
    with pytest.raises(OSError, match="is not empty"):
        runner.run(scene, tmp_path / "out", quiet=True)


def test_a_relaxation_without_fluid_stops_on_a_signal_with_its_record(tmp_path):
    text = """
[box]
size = [10, 10, 10]

[[cells]]
position = [5, 5, 5]
mesh = { type = "icosphere", radius = 2.0, subdivisions = 3 }
interactions = [{ type = "neo_hookean", shear_modulus = 1e-3 }, { type = "helfrich_bending", bending_modulus = 1e-3 }]
forces = [{ end = "x+", force = [1e-3, 0, 0] }, { end = "x-", force = [-1e-3, 0, 0] }]

[run]
steps = 100000000
force_tolerance = 1e-300
"""
    scene = write(tmp_path, text)
    out = tmp_path / "out"
    process = subprocess.Popen([str(BUILD / "cortexflow"), "run", str(scene), "--out", str(out), "--no-progress"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and not summary["derived"]["relaxation"]["converged"]
    assert list((out / "checkpoints").glob("checkpoint_*.h5"))
