"""Bad input: each case raises ValueError with a message that names the parameter and says
what is allowed (never a crash or a silent NaN)."""

import math

import numpy as np

import pytest

import cortexflow as cf


def test_relaxation_time_at_one_half_zero_viscosity():
    with pytest.raises(ValueError, match=r"kinematic_viscosity = 0 .*relaxation time.*1/2"):
        cf.LBFluid(kinematic_viscosity=0.0)


def test_relaxation_time_below_one_half_negative_viscosity():
    with pytest.raises(ValueError, match=r"kinematic_viscosity = -0.1 .*allowed: a finite number > 0"):
        cf.LBFluid(kinematic_viscosity=-0.1)


def test_negative_density():
    with pytest.raises(ValueError, match=r"density = -1 .*> 0"):
        cf.LBFluid(density=-1.0)


def test_zero_agrid_and_tau():
    with pytest.raises(ValueError, match=r"agrid = 0 "):
        cf.LBFluid(agrid=0.0)
    with pytest.raises(ValueError, match=r"tau = -1 "):
        cf.LBFluid(tau=-1.0)


def test_box_not_a_multiple_of_agrid():
    system = cf.System(box_l=[10.0, 10.5, 10.0], time_step=1.0)
    with pytest.raises(ValueError, match=r"box_l\[1\] = 10.5 .*multiple of agrid = 1"):
        system.lb = cf.LBFluid(agrid=1.0)
    assert system.lb is None


def test_tau_not_a_multiple_of_time_step():
    system = cf.System(box_l=[4, 4, 4], time_step=0.3)
    with pytest.raises(ValueError, match=r"tau = 1 .*multiple of the system time_step"):
        system.lb = cf.LBFluid(tau=1.0)


@pytest.mark.parametrize("name", ["agrid", "tau", "density", "kinematic_viscosity", "magic_parameter"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_lb_parameters(name, value):
    with pytest.raises(ValueError, match=name):
        cf.LBFluid(**{name: value})


@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_non_finite_force(value):
    with pytest.raises(ValueError, match=r"ext_force_density\[1\]"):
        cf.LBFluid(ext_force_density=(0.0, value, 0.0))


@pytest.mark.parametrize("box_l", [[math.nan, 1, 1], [1, math.inf, 1], [1, 1, -2], [1, 1, 0]])
def test_bad_box(box_l):
    with pytest.raises(ValueError, match=r"box_l\[\d\]"):
        cf.System(box_l=box_l, time_step=1.0)


@pytest.mark.parametrize("time_step", [0.0, -1.0, math.nan, math.inf])
def test_bad_time_step(time_step):
    with pytest.raises(ValueError, match="time_step"):
        cf.System(box_l=[4, 4, 4], time_step=time_step)


def test_wall_outside_the_box():
    system = cf.System(box_l=[4, 8, 4], time_step=1.0)
    system.lb = cf.LBFluid()
    with pytest.raises(ValueError, match=r"Wall: dist = 9 .*cuts the box: 0 <= dist < 8"):
        system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=9.0))
    # A refused shape is not kept.
    assert len(system.lb.boundaries) == 0


def test_wall_outside_the_box_given_before_attaching():
    lb = cf.LBFluid()
    lb.add_boundary(cf.shapes.Wall(normal=(1, 0, 0), dist=-3.0))
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    with pytest.raises(ValueError, match=r"Wall: dist = -3"):
        system.lb = lb


def test_boundaries_that_leave_no_fluid():
    system = cf.System(box_l=[4, 8, 4], time_step=1.0)
    system.lb = cf.LBFluid()
    system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=4.0))
    with pytest.raises(ValueError, match="no fluid node"):
        system.lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-4.0))
    assert len(system.lb.boundaries) == 1


def test_zero_wall_normal_and_pipe_radius():
    with pytest.raises(ValueError, match=r"normal = .*non-zero vector"):
        cf.shapes.Wall(normal=(0, 0, 0), dist=1.0)
    with pytest.raises(ValueError, match=r"radius = -2 "):
        cf.shapes.Pipe(center=(1, 1, 1), axis=(0, 0, 1), radius=-2.0)
    with pytest.raises(ValueError, match=r"axis"):
        cf.shapes.Pipe(center=(1, 1, 1), axis=(0, 0, 0), radius=2.0)


def test_unknown_collision_name():
    with pytest.raises(ValueError, match=r"collision = 'mrt2' .*one of 'bgk', 'trt'"):
        cf.LBFluid(collision="mrt2")


def test_bad_steps():
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    for steps in (-1, 1.5, "10", True):
        with pytest.raises(ValueError, match="steps"):
            system.integrator.run(steps)


def test_bad_field_shapes():
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    system.lb = cf.LBFluid()
    with pytest.raises(ValueError, match=r"velocity shape .*broadcasts to \(4, 4, 4, 3\)"):
        system.lb.velocity = [[1.0, 2.0]]
    with pytest.raises(ValueError, match=r"velocity entry = nan"):  # checked in C++
        system.lb.velocity = (math.nan, 0, 0)
    with pytest.raises(ValueError, match=r"force_density"):
        system.lb.force_density = (0, math.inf, 0)


def test_fields_need_an_attached_fluid():
    lb = cf.LBFluid()
    with pytest.raises(ValueError, match="attach"):
        lb.velocity  # noqa: B018
    with pytest.raises(ValueError, match="attach"):
        lb.velocity = (0, 0, 0)


def test_bad_system_arguments():
    with pytest.raises(ValueError, match="periodic"):
        cf.System(box_l=[4, 4, 4], time_step=1.0, periodic=(True, True))
    with pytest.raises(ValueError, match="seed"):
        cf.System(box_l=[4, 4, 4], time_step=1.0, seed=-1)
    with pytest.raises(ValueError, match="box_l"):
        cf.System(box_l=[4, 4], time_step=1.0)


@pytest.mark.parametrize("name", ["gamma_bulk", "gamma_odd", "gamma_even", "gamma_shear"])
@pytest.mark.parametrize("value", [1.0, -1.0, 2.5, math.nan])
def test_mrt_relaxation_rates_outside_0_2(name, value):
    # gamma = 1 - omega: omega must lie in (0, 2).
    with pytest.raises(ValueError, match=name):
        cf.LBFluid(collision="mrt", **{name: value})


def test_mrt_parameters_need_collision_mrt():
    with pytest.raises(ValueError, match=r"gamma_even = 0.1 .*only with collision='mrt'"):
        cf.LBFluid(collision="trt", gamma_even=0.1)


def test_gamma_shear_inconsistent_with_viscosity():
    with pytest.raises(ValueError, match=r"gamma_shear = 0.3 .*pass one of the two"):
        cf.LBFluid(collision="mrt", kinematic_viscosity=0.1, gamma_shear=0.3)


def test_mask_of_the_wrong_shape_or_dtype():
    system = cf.System(box_l=[4, 5, 6], time_step=1.0)
    system.lb = cf.LBFluid()
    with pytest.raises(ValueError, match=r"mask shape = \(4, 5\) .*\(4, 5, 6\)"):
        system.lb.add_boundary_mask(np.zeros((4, 5), dtype=bool))
    with pytest.raises(ValueError, match=r"mask dtype = float64 .*bool"):
        system.lb.add_boundary_mask(np.zeros((4, 5, 6)))
    with pytest.raises(ValueError, match="no fluid node"):
        system.lb.add_boundary_mask(np.ones((4, 5, 6), dtype=bool))
    assert not system.lb.boundary_mask.any()


def test_bifurcation_whose_branches_leave_the_box():
    system = cf.System(box_l=[30, 40, 8], time_step=1.0)
    system.lb = cf.LBFluid()
    vessel = cf.shapes.Bifurcation(center=(16, 20, 4), axis=(1, 0, 0), spread=(0, 1, 0),
                                   parent_radius=5.0, daughter_radius=4.0, angle=np.pi / 2,
                                   parent_length=16.0, daughter_length=30.0)
    with pytest.raises(ValueError, match=r"Bifurcation: first daughter end = .* inside the box"):
        system.lb.add_boundary(vessel)


def test_bad_obstacle_parameters():
    with pytest.raises(ValueError, match=r"Sphere: radius = 0 "):
        cf.shapes.Sphere(center=(1, 1, 1), radius=0.0)
    with pytest.raises(ValueError, match=r"Box: upper\[1\] = 1 .*> lower\[1\] = 2"):
        cf.shapes.Box(lower=(0, 2, 0), upper=(1, 1, 1))
    with pytest.raises(ValueError, match=r"Bifurcation: angle = 3.5 .*0 < angle < pi"):
        cf.shapes.Bifurcation(center=(0, 0, 0), axis=(1, 0, 0), spread=(0, 1, 0),
                              parent_radius=1, daughter_radius=1, angle=3.5, parent_length=1,
                              daughter_length=1)
    with pytest.raises(ValueError, match="Union: shapes"):
        cf.shapes.Union([])


def test_negative_kT_and_noise_without_mrt():
    with pytest.raises(ValueError, match=r"kT = -1 .*kT >= 0"):
        cf.LBFluid(collision="mrt", kT=-1.0)
    with pytest.raises(ValueError, match=r"kT = 0.001 .*need collision='mrt'"):
        cf.LBFluid(collision="trt", kT=1e-3)
    with pytest.raises(ValueError, match="kT"):
        cf.LBFluid(collision="mrt", kT=math.nan)


def test_inlet_on_a_periodic_axis_and_bad_faces():
    system = cf.System(box_l=[8, 4, 4], time_step=1.0)  # all periodic
    system.lb = cf.LBFluid()
    with pytest.raises(ValueError, match=r"add_inlet axis = 0 .*non-periodic axis"):
        system.lb.add_inlet("x-", velocity=(0.01, 0, 0))
    open_x = cf.System(box_l=[8, 4, 4], time_step=1.0, periodic=(False, True, True))
    open_x.lb = cf.LBFluid()
    with pytest.raises(ValueError, match=r"face = 'w-' is not allowed"):
        open_x.lb.add_inlet("w-", velocity=(0.01, 0, 0))
    with pytest.raises(ValueError, match=r"face = .* is not allowed; allowed: a face of the box"):
        open_x.lb.add_outlet(cf.shapes.Wall(normal=(1, 0, 0), dist=3.0))
    with pytest.raises(ValueError, match=r"outlet density = -1 "):
        open_x.lb.add_outlet("x+", density=-1.0)
    with pytest.raises(ValueError, match=r"inlet velocity shape"):
        open_x.lb.add_inlet("x-", velocity=lambda points: points[:3])


def test_unknown_precision():
    with pytest.raises(ValueError, match=r"precision = 'half' .*one of 'double', 'single'"):
        cf.LBFluid(precision="half")


def test_the_repr_of_an_object_whose_constructor_raised_does_not_crash():
    # pytest shows the half-made object of a failing constructor (the frame's self) when it
    # reports the error; its repr read uninitialised storage and crashed the interpreter.
    from cortexflow import _core

    for kind in (_core.shapes.Bifurcation, _core.shapes.Pipe, _core.interactions.Interaction):
        assert repr(kind.__new__(kind)) == f"<{kind.__name__} not constructed>"
    assert repr(cf.shapes.Wall(normal=(0, 1, 0), dist=2.0)) == "Wall(normal=(0, 1, 0), dist=2)"
