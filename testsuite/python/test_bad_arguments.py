"""Wrong arguments to the C++ core (issue 14): a misspelt keyword, a value of the wrong type or
too many arguments raise cf.ArgumentError naming the function, the argument and what is allowed,
instead of pybind11's "incompatible function arguments" and the whole signature; assigning a
read-only property raises AttributeError saying how the value can be changed."""

import types

import numpy as np

import pytest

import cortexflow as cf

BOGUS = "definitely_not_a_keyword"


def _core_modules(module=cf._core):
    yield module
    for value in vars(module).values():
        if isinstance(value, types.ModuleType) and value.__name__.startswith(module.__name__ + "."):
            yield from _core_modules(value)


def _is_core_class(value):
    return isinstance(value, type) and type(value).__name__ == "pybind11_type"


def _core_classes():
    found = []
    pending = [value for module in _core_modules() for value in vars(module).values() if _is_core_class(value)]
    while pending:
        cls = pending.pop(0)
        if cls not in found:
            found.append(cls)
            pending.extend(value for value in vars(cls).values() if _is_core_class(value))
    return found


def _signature_lines(doc, name):
    """pybind11's signature lines ("name(...) -> ..." or "1. name(...)") in a docstring."""
    lines = [line.strip() for line in (doc or "").splitlines()]
    if "Overloaded function." in lines[:3]:
        return [line.partition(". ")[2] for line in lines if line.partition(". ")[0].isdigit()]
    return [line for line in lines[:1] if line.startswith(name + "(")]


def _constructor_lines(cls):
    init = vars(cls).get("__init__")
    function = getattr(init, "__wrapped__", None)
    return _signature_lines(function.__doc__, "__init__") if function is not None else []


# Every class of the core (and the Python subclass cf.LBFluid) with a constructor; classes the
# engine hands out only (Cell, the Shape and Interaction bases) are tested apart.
CONSTRUCTIBLE = [cls for cls in _core_classes() if _constructor_lines(cls)] + [cf.LBFluid]
NOT_CONSTRUCTIBLE = [cls for cls in _core_classes() if not _constructor_lines(cls)]
MODULE_FUNCTIONS = [(module.__name__, name) for module in _core_modules() for name, value in vars(module).items()
                    if callable(value) and hasattr(value, "__wrapped__") and not isinstance(value, type)]


def _name(cls):
    return f"{cls.__module__}.{cls.__qualname__}"


def test_the_walk_finds_the_public_classes():
    names = {cls.__name__ for cls in CONSTRUCTIBLE}
    assert {"LBFluid", "Mesh", "Wall", "Pipe", "Bifurcation", "SoftRepulsion", "ActiveStress"} <= names
    assert {cls.__name__ for cls in NOT_CONSTRUCTIBLE} >= {"Shape", "Interaction", "Cell"}
    assert ("cortexflow._core.interactions", "NeoHookean") in MODULE_FUNCTIONS


@pytest.mark.parametrize("cls", CONSTRUCTIBLE, ids=_name)
def test_every_constructor_names_an_unknown_keyword(cls):
    # No constructor of the core takes **kwargs: every keyword is checked (a new one that did
    # would need its own test).
    assert not any("**" in line for line in _constructor_lines(cls)), cls.__name__
    with pytest.raises(cf.ArgumentError) as caught:
        cls(**{BOGUS: 1})
    message = str(caught.value)
    assert message.startswith(cls.__name__ + ":")
    assert "keyword" in message and repr(BOGUS) in message
    assert "incompatible" not in message
    assert isinstance(caught.value.__cause__, TypeError)


@pytest.mark.parametrize("module_name, name", MODULE_FUNCTIONS, ids=lambda value: value)
def test_every_module_function_names_an_unknown_keyword(module_name, name):
    module = next(module for module in _core_modules() if module.__name__ == module_name)
    with pytest.raises(cf.ArgumentError, match=rf"^{name}: unknown keyword '{BOGUS}'"):
        getattr(module, name)(**{BOGUS: 1})


@pytest.mark.parametrize("cls", NOT_CONSTRUCTIBLE, ids=_name)
def test_classes_without_constructor_say_where_objects_come_from(cls):
    with pytest.raises(cf.ArgumentError, match=rf"^{cls.__name__}: cannot be created directly"):
        cls()


def test_misspelt_keyword_suggests_the_nearest():
    with pytest.raises(cf.ArgumentError) as caught:
        cf.LBFluid(viscosity=0.5)
    message = str(caught.value)
    assert message.startswith("LBFluid: unknown keyword 'viscosity'; did you mean 'kinematic_viscosity'?")
    assert "allowed: agrid, tau, density, kinematic_viscosity" in message


def test_negative_unsigned_seed():
    with pytest.raises(cf.ArgumentError, match=r"^LBFluid: seed = -5 is not allowed; allowed: an integer >= 0$"):
        cf.LBFluid(seed=-5)


def test_boundary_needs_a_shape():
    lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    with pytest.raises(cf.ArgumentError, match=r"^LBFluid.add_boundary: shape = 'wall' is not allowed; allowed: "
                                               r"a cortexflow.shapes shape such as cf.shapes.Wall\(normal=..., "
                                               r"dist=...\)$"):
        lb.add_boundary("wall")


def test_cell_add_needs_an_interaction():
    system = cf.System(box_l=[6, 6, 6], time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(radius=1.0, subdivisions=1), position=(3, 3, 3))
    with pytest.raises(cf.ArgumentError, match=r"^Cell.add: interaction = 'neo' is not allowed; allowed: .*"
                                               r"cf.interactions.NeoHookean\(shear_modulus=...\)"):
        cell.add("neo")


def test_wrong_type_for_a_number():
    with pytest.raises(cf.ArgumentError, match=r"^Skalak: shear_modulus = 'a' is not allowed; allowed: a number"):
        cf.interactions.Skalak(shear_modulus="a")
    with pytest.raises(cf.ArgumentError, match=r"^Skalak: shear_modulus = 'a' is not allowed; allowed: a number$"):
        cf.interactions.Skalak(shear_modulus="a", area_dilation=1.0)


def test_wrong_type_for_a_vector():
    with pytest.raises(cf.ArgumentError, match=r"^Wall: normal = 1 is not allowed; allowed: 3 numbers"):
        cf.shapes.Wall(normal=1, dist=0)
    lb = cf.LBFluid()
    with pytest.raises(cf.ArgumentError, match=r"^LBFluid.ext_force_density = 'x' is not allowed; allowed: 3 numbers"):
        lb.ext_force_density = "x"


def test_positional_and_missing_arguments():
    with pytest.raises(cf.ArgumentError, match=r"^Wall: takes keyword arguments only \(2 positional given\)"):
        cf.shapes.Wall((0, 0, 1), 0)
    with pytest.raises(cf.ArgumentError, match=r"^Wall: missing required argument 'dist'"):
        cf.shapes.Wall(normal=(0, 0, 1))
    sphere = cf.shapes.Sphere(center=(0, 0, 0), radius=1.0)
    with pytest.raises(cf.ArgumentError, match=r"^Sphere.signed_distance: takes at most 1 positional argument "
                                               r"\(2 given\): point$"):
        sphere.signed_distance((1, 0, 0), 2)  # inherited from Shape, named after the object's class
    with pytest.raises(cf.ArgumentError, match=r"^LBFluid.total_mass: takes no arguments \(1 given\)"):
        cf.LBFluid().total_mass(1)


def test_argument_error_is_a_value_error_and_a_type_error():
    assert issubclass(cf.ArgumentError, ValueError) and issubclass(cf.ArgumentError, TypeError)
    with pytest.raises(ValueError):
        cf.shapes.Sphere(centre=(0, 0, 0), radius=1.0)
    with pytest.raises(TypeError):
        cf.shapes.Sphere(centre=(0, 0, 0), radius=1.0)


def test_valid_calls_are_unchanged():
    lb = cf.LBFluid(kinematic_viscosity=1 / 6, ext_force_density=(1e-6, 0, 0), seed=5)
    assert isinstance(lb, cf.LBFluid) and lb.kinematic_viscosity == pytest.approx(1 / 6)
    system = cf.System(box_l=[4, 6, 4], time_step=1.0)
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    lb.ext_force_density = (2e-6, 0, 0)
    assert lb.ext_force_density == pytest.approx([2e-6, 0, 0])
    system.integrator.run(2, progress=False)
    assert lb.total_mass() > 0
    shape = cf.shapes.Union([cf.shapes.Sphere(center=(1, 1, 1), radius=0.5), cf.shapes.Box(lower=(0, 0, 0),
                                                                                          upper=(1, 1, 1))])
    assert shape.signed_distance((3.0, 3.0, 3.0)) > 0
    assert "shear_modulus" in cf.interactions.NeoHookean.__doc__  # the docstrings stay


def test_bad_values_still_give_the_engines_value_error():
    with pytest.raises(ValueError, match=r"shear_modulus = -1 .*allowed: a finite number > 0") as caught:
        cf.interactions.NeoHookean(shear_modulus=-1.0)
    assert not isinstance(caught.value, cf.ArgumentError)


def test_a_type_error_from_inside_a_callback_is_not_rewritten():
    def tension(positions):
        raise TypeError("raised by the profile")

    system = cf.System(box_l=[6, 6, 6], time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(radius=1.0, subdivisions=1), position=(3, 3, 3))
    with pytest.raises(TypeError, match="raised by the profile") as caught:
        cell.add(cf.interactions.ActiveStress(tension=tension))
    assert not isinstance(caught.value, cf.ArgumentError)


def _instances():
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    system.lb = lb
    mesh = cf.meshes.icosphere(radius=1.0, subdivisions=1)
    cell = system.cells.add(mesh, position=(4, 4, 4))
    return {
        "LBFluid": lb,
        "LBFluid (detached)": cf.LBFluid(),
        "System": system._core,
        "Cell": cell,
        "Mesh": mesh,
        "Wall": cf.shapes.Wall(normal=(0, 0, 1), dist=0.0),
        "Pipe": cf.shapes.Pipe(center=(2, 2, 2), axis=(0, 0, 1), radius=1.0),
        "SoftRepulsion": cf.interactions.SoftRepulsion(strength=1.0, cutoff=0.5),
        "ActiveStress": cf.interactions.ActiveStress(tension=0.1),
        "Interaction": cf.interactions.NeoHookean(shear_modulus=1.0),
    }


def _properties(cls):
    names = []
    for klass in cls.__mro__:
        names.extend(name for name, value in vars(klass).items() if isinstance(value, property) and name not in names)
    return names


@pytest.mark.parametrize("label", ["LBFluid", "LBFluid (detached)", "System", "Cell", "Mesh", "Wall", "Pipe",
                                   "SoftRepulsion", "ActiveStress", "Interaction"])
def test_every_read_only_property_says_how_to_change_it(label):
    instance = _instances()[label]
    cls_name = type(instance).__name__
    read_only = []
    for name in _properties(type(instance)):
        try:
            value = getattr(instance, name)
        except (ValueError, RuntimeError):
            value = None  # needs an attached fluid: assigning must still say read-only or refuse the value
        try:
            setattr(instance, name, value)
        except AttributeError as error:
            read_only.append(name)
            assert str(error).startswith(f"{cls_name}.{name} is read-only: "), str(error)
        except (ValueError, TypeError):
            pass  # writable, but not with this value
    assert read_only, f"{label}: no read-only property found"


def test_read_only_hints():
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    system.lb = lb
    with pytest.raises(AttributeError, match=r"^LBFluid.kinematic_viscosity is read-only: it is fixed at "
                                             r"construction; create a new LBFluid\(kinematic_viscosity=...\)"):
        lb.kinematic_viscosity = 0.5
    with pytest.raises(AttributeError, match=r"^LBFluid.peak_mach is read-only"):
        lb.peak_mach = 0.0  # a property of the Python subclass cf.LBFluid
    cell = system.cells.add(cf.meshes.icosphere(radius=1.0, subdivisions=1), position=(4, 4, 4))
    with pytest.raises(AttributeError, match=r"^Cell.mesh is read-only: .*system.cells.add\(mesh"):
        cell.mesh = cf.meshes.icosphere(radius=1.0, subdivisions=1)
    with pytest.raises(AttributeError, match=r"^Wall.dist is read-only: .*Wall\(dist=...\)"):
        cf.shapes.Wall(normal=(0, 0, 1), dist=0.0).dist = 1.0
    positions = cell.positions
    cell.positions = positions + np.array([0.1, 0, 0])  # writable properties stay writable
    assert cell.positions[:, 0] == pytest.approx(positions[:, 0] + 0.1)
