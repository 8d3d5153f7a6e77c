"""Nothing accepted silently (issue 14): physics out of range is refused or warned about the same
way in Python and in scenes; geometry that cannot be meant is refused; getters and counters
report the current state; `check` refuses whatever `run` refuses; messages name the parameter,
the cell, the step or the file, and what to change."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import cortexflow as cf

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("CORTEXFLOW_BUILD_DIR", ROOT / "build"))


def cli(*args, **kwargs):
    return subprocess.run([str(BUILD / "cortexflow"), *map(str, args)], capture_output=True, text=True,
                          timeout=600, **kwargs)


def write(folder, text, name="scene.toml"):
    path = folder / name
    path.write_text(text)
    return path


BASE = """
[box]
size = [12, 10, 10]
periodic = [true, false, true]

[fluid]
viscosity = 0.1

[[boundaries]]
type = "wall"
normal = [0, 1, 0]
dist = 1.0

[run]
steps = 20
"""

CELL = """
[[cells]]
position = [6, 5, 5]
mesh = { type = "icosphere", radius = 2.0, subdivisions = 1 }
interactions = [{ type = "neo_hookean", shear_modulus = 1e-3 }]
"""


# --- Physics out of range: one rule for scripts and scenes -------------------------------------

@pytest.mark.parametrize("python_kwargs, scene_fluid, message", [
    # A relaxation time of 3e6: the collision barely relaxes.
    ({"kinematic_viscosity": 1e6}, "viscosity = 1e6", r"relaxation time .* = 3e\+06 > 1000"),
    # Thermal noise alone beyond what LB carries.
    ({"kT": 10.0, "collision": "mrt"}, 'viscosity = 0.1\nkT = 10.0\ncollision = "mrt"', r"kT = 10 .*Mach 5.48 > 0.3"),
    # A body force that single precision rounds away: the flow would never develop.
    ({"precision": "single", "ext_force_density": (1e-9, 0, 0)},
     'viscosity = 0.1\nprecision = "single"\nbody_force = [1e-9, 0, 0]', r"single precision .*rounds away"),
])
def test_lb_parameters_that_cannot_work_are_refused_in_python_and_scenes(tmp_path, python_kwargs, scene_fluid,
                                                                          message):
    with pytest.raises(ValueError, match=message):
        cf.LBFluid(**python_kwargs)
    path = write(tmp_path, BASE.replace("viscosity = 0.1", scene_fluid))
    for command in ("check", "run"):
        result = cli(command, path, *(["--out", tmp_path / "out"] if command == "run" else []))
        assert result.returncode == 1, result.stdout
        assert "Traceback" not in result.stderr
        import re

        assert re.search(message, result.stderr), result.stderr


@pytest.mark.parametrize("python_kwargs, scene_fluid, message", [
    ({"kinematic_viscosity": 1e-5}, "viscosity = 1e-5", "relaxation time 0.50003 .* close to 1/2"),
    ({"kinematic_viscosity": 2.0}, "viscosity = 2.0", "relaxation time 6.5 is large"),
    ({"precision": "single", "ext_force_density": (1e-7, 0, 0)},
     'viscosity = 0.1\nprecision = "single"\nbody_force = [1e-7, 0, 0]', "rounded by more than 0.5 %"),
])
def test_lb_parameters_that_lose_accuracy_are_warned_about_in_python_and_scenes(tmp_path, python_kwargs,
                                                                                scene_fluid, message):
    cf.lb._WARNED.clear()
    with pytest.warns(RuntimeWarning, match=message):
        cf.LBFluid(**python_kwargs)
    result = cli("check", write(tmp_path, BASE.replace("viscosity = 0.1", scene_fluid)))
    assert result.returncode == 0 and "RuntimeWarning" in result.stderr
    import re

    assert re.search(message, result.stderr), result.stderr


def test_a_body_force_too_small_for_single_precision_is_refused_when_set_too():
    lb = cf.LBFluid(precision="single")
    with pytest.raises(ValueError, match="rounds away"):
        lb.ext_force_density = (1e-10, 0, 0)
    assert list(lb.ext_force_density) == [0.0, 0.0, 0.0]  # the refused force is not kept


def test_a_contractile_active_stress_without_volume_conservation_warns_once():
    cf.lb._WARNED.clear()
    system = cf.System(box_l=[12, 12, 12], time_step=1.0)
    system.lb = cf.LBFluid()
    cell = system.cells.add(cf.meshes.icosphere(3.0, 2), position=(6, 6, 6))
    cell.add(cf.interactions.ActiveStress(tension=1e-3))
    with pytest.warns(RuntimeWarning, match="cell 0: a contractile ActiveStress without VolumeConservation"):
        system.integrator.run(1)
    # Held by volume conservation: no warning.
    other = cf.System(box_l=[12, 12, 12], time_step=1.0)
    other.lb = cf.LBFluid()
    held = other.cells.add(cf.meshes.icosphere(3.0, 2), position=(6, 6, 6))
    held.add(cf.interactions.ActiveStress(tension=1e-3))
    held.add(cf.interactions.VolumeConservation(modulus=1e-2))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        other.integrator.run(1)


def test_a_repulsion_cutoff_beyond_half_the_box_is_refused_in_python_and_scenes(tmp_path):
    system = cf.System(box_l=[10, 10, 10], time_step=1.0)
    with pytest.raises(ValueError, match=r"repulsion cutoff = 6 .*at most half the shortest periodic box length, 5"):
        system.repulsion = cf.interactions.SoftRepulsion(strength=1e-3, cutoff=6.0)
    assert system.repulsion is None
    result = cli("check", write(tmp_path, BASE + "[repulsion]\nstrength = 1e-3\ncutoff = 7.0\n"))
    assert result.returncode == 1 and "repulsion cutoff = 7" in result.stderr


# --- Geometry that cannot be meant --------------------------------------------------------------

def test_a_cell_larger_than_the_periodic_box_is_refused():
    system = cf.System(box_l=[10, 10, 10], time_step=1.0)
    with pytest.raises(ValueError, match="spans 12 along x, but the periodic box is 10 long: it would meet its own"):
        system.cells.add(cf.meshes.icosphere(6.0, 1), position=(5, 5, 5))
    assert len(system.cells) == 0


def test_a_periodic_tube_must_match_the_box():
    system = cf.System(box_l=[10, 10, 12], time_step=1.0)
    with pytest.raises(ValueError, match="closed through the z axis with period 10, but the box is 12 long"):
        system.cells.add(cf.meshes.periodic_tube(1.0, 10.0), position=(5, 5, 6))
    closed = cf.System(box_l=[10, 10, 10], time_step=1.0, periodic=(True, True, False))
    with pytest.raises(ValueError, match="not periodic along it"):
        closed.cells.add(cf.meshes.periodic_tube(1.0, 10.0), position=(5, 5, 5))
    fits = cf.System(box_l=[10, 10, 10], time_step=1.0)
    fits.cells.add(cf.meshes.periodic_tube(1.0, 10.0), position=(5, 5, 5))


def test_overlapping_cells_and_cells_in_a_wall_are_refused_at_the_start():
    system = cf.System(box_l=[20, 12, 12], time_step=1.0)
    system.lb = cf.LBFluid()
    system.cells.add(cf.meshes.icosphere(3.0, 2), position=(8, 6, 6))
    system.cells.add(cf.meshes.icosphere(3.0, 2), position=(12, 6, 6))
    with pytest.raises(ValueError, match="cells 0 and 1 overlap at the start"):
        system.integrator.run(1)
    assert system.step == 0
    # Across the periodic face too.
    wrapped = cf.System(box_l=[20, 12, 12], time_step=1.0)
    wrapped.lb = cf.LBFluid()
    wrapped.cells.add(cf.meshes.icosphere(3.0, 2), position=(2, 6, 6))
    wrapped.cells.add(cf.meshes.icosphere(3.0, 2), position=(17, 6, 6))
    with pytest.raises(ValueError, match="overlap at the start"):
        wrapped.integrator.run(1)
    # Touching is not overlapping.
    apart = cf.System(box_l=[20, 12, 12], time_step=1.0)
    apart.lb = cf.LBFluid()
    apart.cells.add(cf.meshes.icosphere(3.0, 2), position=(6.5, 6, 6))
    apart.cells.add(cf.meshes.icosphere(3.0, 2), position=(12.6, 6, 6))
    apart.integrator.run(1)
    walled = cf.System(box_l=[12, 12, 12], time_step=1.0, periodic=(True, False, True))
    walled.lb = cf.LBFluid()
    walled.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=4.0))
    walled.cells.add(cf.meshes.icosphere(3.0, 2), position=(6, 6, 6))
    with pytest.raises(ValueError, match="cell 0 overlaps a boundary at the start"):
        walled.integrator.run(1)


def test_a_boundary_added_after_the_fluid_ran_warns_with_the_mass_it_removed():
    cf.lb._WARNED.clear()
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    system.lb = cf.LBFluid()
    system.lb.add_boundary(cf.shapes.Sphere(center=(2, 2, 2), radius=1.5))  # before any step: silent
    system.integrator.run(2)
    with pytest.warns(RuntimeWarning, match=r"add_boundary after 2 LB steps removed .* mass"):
        system.lb.add_boundary(cf.shapes.Sphere(center=(5, 5, 5), radius=2.0))


# --- State and counters -------------------------------------------------------------------------

def test_after_a_failing_check_the_step_counters_agree():
    system = cf.System(box_l=[4, 6, 4], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=0.01, ext_force_density=(0.5, 0, 0))
    system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    for expected in (100, 200):
        with pytest.raises(RuntimeError, match=f"unstable by step {expected}"):
            system.integrator.run(150)
        # The check runs after the step's last update: the step is complete on both counters,
        # and a rerun advances both.
        assert system.step == system.lb.lb_steps == expected


def test_energies_are_those_of_the_current_positions():
    system = cf.System(box_l=[12, 12, 12], time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(3.0, 2), position=(6, 6, 6))
    cell.add(cf.interactions.NeoHookean(shear_modulus=1e-2))
    cell.add(cf.interactions.VolumeConservation(modulus=1.0))
    assert abs(cell.energy()) < 1e-12 and set(cell.energies()) == {"neo_hookean", "volume_conservation"}
    assert cell.last_energies() == {}  # no force computation yet
    stretched = cell.positions.copy()
    stretched[:, 0] = 6 + 1.2 * (stretched[:, 0] - 6)
    cell.positions = stretched
    # Without any force computation, the energies follow the positions.
    assert cell.energies()["neo_hookean"] > 0 and cell.energies()["volume_conservation"] > 0
    now = cell.energy()
    system.compute_forces()
    assert cell.last_energies() == pytest.approx(cell.energies(), rel=1e-12)
    assert sum(cell.last_energies().values()) == pytest.approx(now, rel=1e-12)


def test_peak_mach_includes_the_current_state():
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    system.lb = cf.LBFluid()
    system.lb.velocity = (0.05, 0, 0)
    # Before any stability check the peak is that of the current velocity.
    assert system.lb.peak_mach == pytest.approx(0.05 * math.sqrt(3), rel=1e-9)


# --- check refuses what run refuses -------------------------------------------------------------

@pytest.mark.parametrize("text, message", [
    (BASE + CELL.replace("position = [6, 5, 5]", "position = [6, 9.5, 5]"), "inside the box"),
    (BASE.replace("size = [12, 10, 10]", "size = [12, 10.5, 10]"), r"box_l\[1\] = 10.5 .*multiple of agrid"),
    (BASE + "[observables]\nfunctions = [\"no_such_module:f\"]\n", "No module named 'no_such_module'"),
    (BASE + "[observables]\nfunctions = [\"helpers:nothing\"]\n", "has no function 'nothing'"),
    (BASE + "[[inlets]]\nface = \"x-\"\nvelocity = [0.01, 0, 0]\n", "periodic"),
    (BASE.replace("periodic = [true, false, true]", "periodic = [false, false, true]")
     + "[[inlets]]\nface = \"x-\"\n", "needs velocity"),
    (BASE + CELL.replace("interactions = [", "interactions = [{ type = \"active_stress\", tension = \"t.npy\" }, "),
     "tension"),
    (BASE + CELL + "rotation = [[1, 0, 0], [0, 2, 0], [0, 0, 1]]\n", "rotation"),
    (BASE + CELL + "[stop.neck_radius]\ncell = 5\nminimum = 0.5\n", r"stop.neck_radius.cell = 5 .*allowed: 0 .. 0"),
])
def test_check_refuses_what_run_refuses(tmp_path, text, message):
    (tmp_path / "helpers.py").write_text("def something(system):\n    return 1.0\n")
    np.save(tmp_path / "t.npy", np.ones(7))  # a tension per node of the wrong length
    path = write(tmp_path, text)
    import re

    run = cli("run", path, "--out", tmp_path / "out", "--no-progress")
    check = cli("check", path)
    assert run.returncode == 1 and check.returncode == 1, (run.stdout, check.stdout)
    for result in (run, check):
        assert re.search(message, result.stderr), result.stderr
        assert "Traceback" not in result.stderr


def test_check_reports_both_capillary_numbers_and_the_speed_a_body_force_drives(tmp_path):
    result = cli("check", ROOT / "samples" / "scenes" / "capsule_in_shear.toml")
    assert result.returncode == 0, result.stderr
    assert "capillary number mu gamma a / G_s 0.15" in result.stdout
    assert "on E_s = 3 G_s: mu gamma a / E_s 0.05" in result.stdout
    # A zero shear modulus is refused with its key (not a capillary number of 1e297).
    zero = write(tmp_path, BASE.replace("[[boundaries]]\ntype = \"wall\"\nnormal = [0, 1, 0]\ndist = 1.0\n", """
[[boundaries]]
type = "wall"
normal = [0, 1, 0]
dist = 1.0
velocity = [-0.01, 0, 0]

[[boundaries]]
type = "wall"
normal = [0, -1, 0]
dist = -9.0
velocity = [0.01, 0, 0]
""") + CELL.replace("shear_modulus = 1e-3", "shear_modulus = 0"))
    result = cli("check", zero)
    assert result.returncode == 1 and "cells[0].interactions[0].shear_modulus = 0.0 is not allowed" in result.stderr
    # A body force between walls: the Poiseuille peak f L^2 / (8 rho nu), here 1e-4 * 8^2 / 0.8
    # (below the free acceleration f t / rho over the 10^5 steps).
    driven = write(tmp_path, BASE.replace("steps = 20", "steps = 100000").replace(
        "viscosity = 0.1", "viscosity = 0.1\nbody_force = [1e-4, 0, 0]").replace(
        "dist = 1.0\n", "dist = 1.0\n\n[[boundaries]]\ntype = \"wall\"\nnormal = [0, -1, 0]\ndist = -9.0\n"),
        "driven.toml")
    result = cli("check", driven)
    assert result.returncode == 0 and "expected velocity 0.008 (body force, Poiseuille peak" in result.stdout


def test_units_tau_is_renamed_relaxation_time(tmp_path):
    text = "[units]\ndx = \"1 um\"\ndensity = \"1000 kg/m^3\"\nviscosity = \"1 mPa s\"\ntau = 1.0\n" + BASE
    result = cli("check", write(tmp_path, text))
    assert result.returncode == 1 and "units.tau is now units.relaxation_time" in result.stderr
    result = cli("check", write(tmp_path, text.replace("tau = 1.0", "relaxation_time = 1.0"), "new.toml"))
    assert result.returncode == 0, result.stderr


# --- Messages -----------------------------------------------------------------------------------

def test_periodic_must_be_three_booleans():
    for value in ("no", (1, 0, 1), (True, True), None):
        with pytest.raises(ValueError, match="periodic = .* allowed: three booleans"):
            cf.System(box_l=[4, 4, 4], time_step=1.0, periodic=value)
    assert cf.System(box_l=[4, 4, 4], time_step=1.0, periodic=(True, False, np.True_)).periodic == (True, False, True)


def test_a_lattice_larger_than_the_memory_is_refused_before_allocating():
    system = cf.System(box_l=[4000, 4000, 4000], time_step=1.0)
    with pytest.raises(ValueError, match=r"lattice 4000 x 4000 x 4000 .*needs about 19.2 TiB, but only .* available; "
                                         r"coarsen agrid"):
        system.lb = cf.LBFluid()
    assert system.lb is None


def test_an_interaction_failure_names_the_cell_and_the_step():
    broken = cf.System(box_l=[12, 12, 12], time_step=1.0)
    broken.cells.add(cf.meshes.icosphere(3.0, 1), position=(3, 6, 6))
    failing = broken.cells.add(cf.meshes.icosphere(3.0, 1), position=(9, 6, 6))
    failing.add(cf.interactions.ActiveStress(tension=-0.01))
    failing.positions = np.full_like(failing.positions, 9.0)  # collapsed: the fit cannot be made
    with pytest.raises(RuntimeError, match="cell 1 at step 0: thin-shell fit: node 0"):
        broken.compute_forces()


def test_a_failing_user_observable_ends_the_run_with_its_record(tmp_path):
    (tmp_path / "observe.py").write_text(
        "def fragile(system):\n"
        "    if system.step >= 10:\n"
        "        raise ZeroDivisionError('no')\n"
        "    return 1.0\n")
    text = BASE.replace("steps = 20", "steps = 40") + "[observables]\nevery = 5\nfunctions = [\"observe:fragile\"]\n"
    result = cli("run", write(tmp_path, text), "--out", tmp_path / "out", "--no-progress")
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "observables.functions 'observe:fragile' raised ZeroDivisionError at step 10: no" in result.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["steps"] == 10
    assert [r["step"] for r in json.loads((tmp_path / "out" / "observables.json").read_text())] == [0, 5]


# --- Found by the hostile-input catalogue (maintainer/reliability/hostile_inputs.py) ----------

TWO_CELLS = """
[[cells]]
position = [4, 5, 5]
mesh = { type = "icosphere", radius = 1.5, subdivisions = 1 }

[[cells]]
position = [5, 5, 5]
mesh = { type = "icosphere", radius = 1.5, subdivisions = 1 }
"""


@pytest.mark.parametrize("extra, files, message", [
    (TWO_CELLS, {}, "cells 0 and 1 overlap at the start"),
    (CELL.replace("position = [6, 5, 5]", "position = [6, 2.2, 5]"), {}, "cell 0 overlaps a boundary at the start"),
    ("[observables]\nfunctions = [\"obs:text\"]\n", {"obs.py": "def text(system):\n    return 'not a number'\n"},
     "observables.functions 'obs:text' returned 'not a number' at step 0, not a number"),
    ("[stop.condition]\nfunction = \"stops:halt\"\n", {"stops.py": "def halt(system):\n    raise KeyError('halt')\n"},
     "stop.condition.function 'stops:halt' raised KeyError at step 0"),
])
def test_check_refuses_what_fails_at_the_start_of_a_run(tmp_path, extra, files, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    path = write(tmp_path, BASE + extra)
    for command in ("check", "run"):
        result = cli(command, path, *(["--out", tmp_path / "out", "--no-progress"] if command == "run" else []))
        assert result.returncode == 1 and message in result.stderr, result.stderr
        assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())  # refused before writing


def test_booleans_and_strings_are_not_numbers():
    with pytest.raises(ValueError, match="density = True is not allowed; allowed: a number"):
        cf.LBFluid(density=True)
    # The same for every bound callable that wants a number, not only the fluid.
    with pytest.raises(ValueError, match="shear_modulus = True is not allowed; allowed: a number"):
        cf.interactions.NeoHookean(shear_modulus=True)
    with pytest.raises(ValueError, match="radius = False is not allowed"):
        cf.shapes.Sphere(center=(0, 0, 0), radius=False)
    # A parameter that is a switch still takes a boolean.
    sphere = cf.meshes.icosphere(1.0, 1)
    assert cf.Mesh(sphere.vertices, sphere.triangles, reorient=True).vertex_count == sphere.vertex_count
    with pytest.raises(ValueError, match="box_l = '888' is not allowed; allowed: three numbers"):
        cf.System(box_l="888", time_step=1.0)


def test_cells_added_after_a_run_are_checked_for_overlaps():
    system = cf.System(box_l=[12, 12, 12], time_step=1.0)
    system.lb = cf.LBFluid()
    system.cells.add(cf.meshes.icosphere(1.5, 1), position=(4, 6, 6))
    system.integrator.run(1)
    system.cells.add(cf.meshes.icosphere(1.5, 1), position=(4.5, 6, 6))
    with pytest.raises(ValueError, match="cells 0 and 1 overlap at the start"):
        system.integrator.run(1)


def test_a_vtk_series_is_not_replaced_silently(tmp_path):
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    system.lb = cf.LBFluid()
    writer = system.observers.add(cf.io.VTKWriter(tmp_path / "vtk"), every=2)
    system.integrator.run(2)
    system.observers.remove(writer)
    with pytest.raises(FileExistsError, match="holds the series fluid.pvd of an earlier run"):
        cf.io.VTKWriter(tmp_path / "vtk")
    cf.io.VTKWriter(tmp_path / "vtk", overwrite=True)


def test_the_build_information_is_plain_text():
    assert all("\x00" not in value for value in cf.build_info().values())


def test_a_difference_names_its_missing_shape():
    with pytest.raises(ValueError, match="Difference: a = None is not allowed"):
        cf.shapes.Difference(a=None, b=cf.shapes.Sphere(center=(0, 0, 0), radius=1.0))


def test_a_non_finite_scene_value_names_its_key(tmp_path):
    result = cli("check", write(tmp_path, BASE.replace("viscosity = 0.1", "viscosity = 0.1\nbody_force = [0, nan, 0]")))
    assert result.returncode == 1 and "fluid.body_force[1] = nan is not allowed; allowed: a finite number" in result.stderr
    # An unbounded cylinder stays allowed.
    text = BASE + "[[boundaries]]\ntype = \"cylinder\"\ncenter = [6, 5, 5]\naxis = [0, 0, 1]\nradius = 1.0\nlength = inf\n"
    assert cli("check", write(tmp_path, text, "cylinder.toml")).returncode == 0


def test_a_periodic_tube_cannot_be_rotated_off_its_axis():
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    with pytest.raises(ValueError, match="closed through the z axis .* would turn the tube off"):
        system.cells.add(cf.meshes.periodic_tube(radius=2.0, length=8.0, resolution=12), position=(4, 4, 4),
                         rotation=[[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    # A rotation about the tube's own axis keeps it closed.
    system.cells.add(cf.meshes.periodic_tube(radius=2.0, length=8.0, resolution=12), position=(4, 4, 4),
                     rotation=[[0, -1, 0], [1, 0, 0], [0, 0, 1]])


def test_a_scene_with_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    assert cli("check", path).returncode == 0


@pytest.mark.parametrize("rows, message", [
    ([{"step": 0, "time": 0, "volume": {"a": 1}}], "record 0 has volume = {'a': 1}; allowed: numbers"),
    ([{"step": 0, "time": 0, "volume": "big"}], "record 0 has volume = 'big'"),
])
def test_plot_refuses_observables_that_are_not_numbers(tmp_path, rows, message):
    (tmp_path / "observables.json").write_text(json.dumps(rows))
    result = cli("plot", tmp_path)
    assert result.returncode == 1 and message in result.stderr and "Traceback" not in result.stderr


def test_plot_writes_only_into_its_folder(tmp_path):
    inner = tmp_path / "inner"
    inner.mkdir()
    (inner / "observables.json").write_text(json.dumps([{"step": 0, "time": 0, "../escaped": 1.0},
                                                        {"step": 1, "time": 1, "../escaped": 2.0}]))
    result = cli("plot", inner)
    assert result.returncode == 0 and not (tmp_path / "escaped.png").exists()
    assert [p.parent for p in inner.glob("*.png")] == [inner]


def test_units_that_overflow_are_refused():
    with pytest.raises(ValueError, match="time = inf is not allowed"):
        cf.units.Units.from_lattice(dx=1e300, density="1025 kg/m^3", viscosity="1.2 mPa s", relaxation_time=1.0)
    with pytest.raises(ValueError, match="one simulation unit of .* allowed: units whose powers stay finite"):
        cf.units.Units(length=1e200, time=1.0, mass=1.0).scale("volume")
