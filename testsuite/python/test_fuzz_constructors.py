"""Property-based fuzzing of the Python constructors and set-up calls (python3-hypothesis): every
public constructor of cortexflow (System, LBFluid, shapes, interactions, meshes, units, Mesh)
and the calls that configure a simulation (attaching a fluid, adding boundaries, inlets, cells,
forces, observers, running) with random keywords and values of every kind: numbers (NaN, inf,
huge, negative, zero), strings, booleans, None, lists, arrays, tables. Each either succeeds or
raises ValueError or RuntimeError with a message (cf.ArgumentError is a ValueError); never
another exception type, a crash or a hang.

About 15 s in the default suite; CORTEXFLOW_FULL_VALIDATION=1 runs 10 times more examples.
Examples are derandomized (the same every run); CORTEXFLOW_FUZZ_RANDOM=1 draws new ones."""

import re
import warnings

import numpy as np
import pytest

import cortexflow as cf

hypothesis = pytest.importorskip("hypothesis")
import fuzzing  # noqa: E402  (testsuite/python/fuzzing.py)
from fuzzing import Hang, fuzz_settings  # noqa: E402
from hypothesis import given, strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

SECONDS_PER_EXAMPLE = 20.0
ALLOWED = (ValueError, RuntimeError)


def time_limit(seconds=SECONDS_PER_EXAMPLE):
    return fuzzing.time_limit(seconds)


def attempt(call, what):
    """Calls ``call()``; an allowed exception must carry a message, any other one is the finding."""
    with time_limit(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return call()
        except ALLOWED as error:
            assert str(error).strip(), f"{type(error).__name__} without a message: {what}"
            return None
        except Hang:
            raise
        except BaseException as error:  # noqa: BLE001 - any other type is the finding
            raise AssertionError(f"{type(error).__name__}: {error}\nfrom {what}") from error


CONSTRUCTORS = {
    "System": cf.System, "LBFluid": cf.LBFluid,
    **{f"shapes.{name}": getattr(cf.shapes, name) for name in ("Wall", "Pipe", "Box", "Sphere", "Cylinder",
                                                              "Bifurcation")},
    **{f"interactions.{name}": getattr(cf.interactions, name) for name in (
        "NeoHookean", "Skalak", "HelfrichBending", "VolumeConservation", "AreaConservation", "ActiveStress",
        "SoftRepulsion")},
    **{f"meshes.{name}": getattr(cf.meshes, name) for name in ("icosphere", "spheroid", "red_blood_cell",
                                                              "platelet", "capped_tube", "periodic_tube")},
    "Mesh": cf.Mesh, "units.Units": cf.units.Units, "units.Units.from_lattice": cf.units.Units.from_lattice,
    "units.parse_quantity": cf.units.parse_quantity,
}


def keywords(function):
    """The keyword names a callable takes, from its Python signature or pybind11's docstring."""
    import inspect

    try:
        return [p for p in inspect.signature(function).parameters if p not in ("self", "args", "kwargs")]
    except (TypeError, ValueError):
        doc = getattr(function, "__doc__", "") or getattr(getattr(function, "__init__", None), "__doc__", "") or ""
        return sorted(set(re.findall(r"(\w+): ", doc)) - {"self"})


numbers = st.one_of(st.integers(-5, 50), st.integers(-2**70, 2**70), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 0.5, 1e-300, 1e300, 3.0]))
scalars = st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=8),
                    st.sampled_from(["trt", "mrt", "bgk", "single", "double", "x-", "juelicher", "1 um", "nan"]))
arrays = hnp.arrays(dtype=st.sampled_from([np.float64, np.int32, np.bool_, np.float32]),
                    shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
                    elements=None)
values = st.one_of(scalars, scalars, st.lists(numbers, max_size=4), st.lists(numbers, min_size=3, max_size=3),
                   arrays, st.dictionaries(st.text(max_size=4), numbers, max_size=2))


@st.composite
def calls(draw):
    name = draw(st.sampled_from(sorted(CONSTRUCTORS)))
    function = CONSTRUCTORS[name]
    names = keywords(function) or ["x"]
    chosen = draw(st.lists(st.sampled_from(names + ["definitely_not_a_keyword"]), max_size=5, unique=True))
    kwargs = {k: draw(values) for k in chosen}
    args = draw(st.lists(values, max_size=2)) if draw(st.booleans()) and not kwargs else []
    return name, function, args, kwargs


@fuzz_settings(400)
@given(calls())
def test_constructors_fail_only_with_clear_errors(call):
    name, function, args, kwargs = call
    attempt(lambda: function(*args, **kwargs), f"cf.{name}(*{args!r}, **{kwargs!r})")


@fuzz_settings(150)
@given(st.data())
def test_configuring_a_system_fails_only_with_clear_errors(data):
    draw = data.draw
    box = draw(st.lists(st.integers(2, 10), min_size=3, max_size=3))
    periodic = tuple(draw(st.lists(st.booleans(), min_size=3, max_size=3)))
    system = cf.System(box_l=box, time_step=1.0, periodic=periodic)
    steps = [
        ("attach a fluid", lambda: setattr(system, "lb", cf.LBFluid(
            **{k: draw(values) for k in draw(st.lists(st.sampled_from(["kinematic_viscosity", "density", "collision",
                                                                        "kT", "precision", "ext_force_density"]),
                                                       max_size=2, unique=True))}))),
        ("add a boundary", lambda: system.lb.add_boundary(draw(st.sampled_from([
            cf.shapes.Wall(normal=(0, 1, 0), dist=1.0), cf.shapes.Sphere(center=(2, 2, 2), radius=1.0)])),
            velocity=draw(values))),
        ("add an inlet", lambda: system.lb.add_inlet(draw(values), velocity=draw(values))),
        ("add an outlet", lambda: system.lb.add_outlet(draw(values), density=draw(values))),
        ("add a cell", lambda: system.cells.add(cf.meshes.icosphere(1.0, 1), position=draw(values),
                                                rotation=draw(st.one_of(st.none(), values)))),
        ("add an interaction", lambda: system.cells[0].add(draw(st.sampled_from([
            cf.interactions.NeoHookean(shear_modulus=1e-3), cf.interactions.VolumeConservation(modulus=1e-2)])))),
        ("add a force", lambda: system.cells[0].add_force(draw(values), draw(values))),
        ("set positions", lambda: setattr(system.cells[0], "positions", draw(values))),
        ("add a repulsion", lambda: setattr(system, "repulsion", cf.interactions.SoftRepulsion(
            strength=draw(values), cutoff=draw(values)))),
        ("add an observer", lambda: system.observers.add(draw(st.sampled_from([lambda s: None, None, 3])),
                                                         every=draw(values))),
        ("set the velocity", lambda: setattr(system.lb, "velocity", draw(values))),
        ("choose a kernel", lambda: setattr(system, "ibm_kernel", draw(values))),
        ("sub-step", lambda: setattr(system, "membrane_substeps", draw(values))),
        # Steps of any kind, but no legitimately long run (a large integer is a valid request).
        ("run", lambda: system.integrator.run(draw(st.one_of(st.integers(-2, 3), values.filter(
            lambda v: not (isinstance(v, int) and not isinstance(v, bool) and 3 < v < 2**64)))),
                                              check_every=draw(st.one_of(st.integers(-1, 3), values)))),
        ("compute forces", lambda: system.compute_forces()),
    ]
    needs_fluid = {"add a boundary", "add an inlet", "add an outlet", "set the velocity"}
    needs_cell = {"add an interaction", "add a force", "set positions"}
    for _ in range(draw(st.integers(1, 6))):
        what, step = draw(st.sampled_from(steps))
        if (what in needs_fluid and system.lb is None) or (what in needs_cell and not len(system.cells)):
            continue  # system.lb is None and system.cells[0] an IndexError, as Python has it
        attempt(step, f"{what} on System(box_l={box}, periodic={periodic})")
