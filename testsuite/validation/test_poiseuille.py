"""Poiseuille flow against the analytic solutions (physics-reference: standard LB theory).

Plane channel: with TRT and magic parameter Lambda = 3/16, halfway bounce-back puts the wall
exactly halfway between nodes and the second-order scheme reproduces the parabola exactly for
any relaxation time (Ginzburg & d'Humieres, PRE 68, 066614 (2003); Ginzburg, Verhaeghe &
d'Humieres, Commun. Comput. Phys. 3, 427 (2008)), so the only error left is the steady-state
tolerance and round-off: we require 1e-8. BGK's wall position depends on tau; at tau = 1 the
error is O(H^-2) and below 1 % from H = 8 on (Krueger et al. 2017, sec. 5.3.3).

Pipe: the staircase cylinder has an effective radius that differs from R by a fraction of a
lattice spacing that fluctuates with R, so the flow-rate error is bounded by ~4 dR / R.
"""

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.analysis import poiseuille
from helpers import channel


def plane_error(width, collision, kinematic_viscosity=1.0 / 6.0, force_density=1e-6, agrid=1.0,
                tau=1.0, density=1.0):
    system, lb = channel(width, collision, force_density, kinematic_viscosity, agrid, tau, density)
    system.integrator.run_until_steady(tolerance=1e-11, check_every=200, max_steps=2_000_000)
    ny = width + 2
    y = (np.arange(ny) + 0.5) * agrid
    fluid = ~lb.boundary_mask[0, :, 0]
    simulated = lb.velocity[0, :, 0, 0][fluid]
    analytic = poiseuille.plane_profile(y, agrid, (ny - 1) * agrid, force_density, density,
                                        kinematic_viscosity)[fluid]
    return poiseuille.relative_l2_error(simulated, analytic)


def widths(full):
    return (8, 16, 32, 64) if full else (8, 16, 32)


@pytest.mark.parametrize("collision", ["trt", "mrt"])
def test_magic_3_16_is_exact_for_plane_poiseuille(collision, full_validation):
    # MRT's default odd rate is TRT's (same Lambda), so it inherits the exactness.
    for width in widths(full_validation):
        assert plane_error(width, collision) < 1e-8, width


@pytest.mark.parametrize("collision", ["trt", "mrt"])
@pytest.mark.parametrize("kinematic_viscosity", [0.02, 0.5])
def test_exactness_does_not_depend_on_viscosity(collision, kinematic_viscosity):
    # Force scaled with the viscosity: the peak velocity f H^2 / (8 nu) = 3.6e-4 stays well
    # above the round-off of the populations (~1e-16), so the steady state is resolved to 1e-11.
    assert plane_error(12, collision, kinematic_viscosity=kinematic_viscosity,
                       force_density=2e-5 * kinematic_viscosity) < 1e-8


def test_plane_poiseuille_in_physical_units():
    # agrid = 0.5, tau = 0.1, nu = 5/12 gives nu_lb = 1/6; density 2 and f = 2e-3: checks every
    # unit conversion (velocity a/tau, force tau^2/a, node positions (i + 1/2) a).
    assert plane_error(16, "trt", kinematic_viscosity=5.0 / 12.0, force_density=2e-3, agrid=0.5,
                       tau=0.1, density=2.0) < 1e-8


def test_bgk_tau_one_within_one_percent_and_second_order(full_validation):
    errors = [plane_error(width, "bgk") for width in widths(full_validation)]
    assert max(errors) < 0.01
    # Doubling the width divides the error by 4 (second order); measured ratios are 4.0.
    for coarse, fine in zip(errors, errors[1:]):
        assert 3.5 < coarse / fine < 4.5


def pipe_flow_rate_error(radius, force_density=1e-6, kinematic_viscosity=1.0 / 6.0):
    side = 2 * int(np.ceil(radius)) + 2
    system = cf.System(box_l=[side, side, 1], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=kinematic_viscosity, ext_force_density=(0, 0, force_density))
    system.lb = lb
    lb.add_boundary(cf.shapes.Pipe(center=(side / 2, side / 2, 0), axis=(0, 0, 1), radius=radius))
    system.integrator.run_until_steady(tolerance=1e-9, check_every=500, max_steps=2_000_000)
    flow_rate = lb.velocity[:, :, 0, 2].sum()  # agrid = 1: node area 1
    return flow_rate / poiseuille.pipe_flow_rate(radius, force_density, 1.0, kinematic_viscosity) - 1.0


def test_pipe_poiseuille_flow_rate(full_validation):
    radii = (5, 8, 10, 16, 20, 30, 32, 40) if full_validation else (5, 10, 16, 20)
    errors = {radius: pipe_flow_rate_error(radius) for radius in radii}
    assert abs(errors[10]) < 0.03
    assert abs(errors[16]) < 0.02  # measured 0.64 %
    # Effective radius within 0.1 lattice spacings of R: |dQ/Q| <= 4 * 0.1 / R.
    for radius, error in errors.items():
        assert abs(error) <= 0.4 / radius, (radius, error)
    assert abs(errors[20]) < abs(errors[5])


@pytest.mark.parametrize("wall_axis,flow_axis", [(0, 1), (1, 2), (2, 0), (2, 1)])
@pytest.mark.parametrize("periodic_walls", [True, False])
def test_plane_poiseuille_for_every_orientation(wall_axis, flow_axis, periodic_walls):
    """Walls normal to x, y or z (solid layers inside a periodic box, or the faces of a
    non-periodic axis): the same exact TRT profile. This exercises every path of the periodic
    closure and of bounce-back in the kernel (row ends along z, wrapped rows along x and y)."""
    width = 10
    n = width + (2 if periodic_walls else 0)
    box = [3, 3, 3]
    box[wall_axis] = n
    periodic = [True, True, True]
    periodic[wall_axis] = periodic_walls
    force = [0.0, 0.0, 0.0]
    force[flow_axis] = 1e-6
    system = cf.System(box_l=box, time_step=1.0, periodic=periodic)
    lb = cf.LBFluid(kinematic_viscosity=1.0 / 6.0, ext_force_density=force)
    system.lb = lb
    normal = [0, 0, 0]
    normal[wall_axis] = 1
    if periodic_walls:
        lb.add_boundary(cf.shapes.Wall(normal=normal, dist=1.0))
        lb.add_boundary(cf.shapes.Wall(normal=[-v for v in normal], dist=-(n - 1.0)))
        y0, y1 = 1.0, n - 1.0
    else:
        y0, y1 = 0.0, float(n)
    system.integrator.run_until_steady(tolerance=1e-11, check_every=200)
    coordinate = np.arange(n) + 0.5
    profile = np.moveaxis(lb.velocity[..., flow_axis], wall_axis, 0)[:, 1, 1]
    fluid = np.moveaxis(~lb.boundary_mask, wall_axis, 0)[:, 1, 1]
    exact = poiseuille.plane_profile(coordinate, y0, y1, 1e-6, 1.0, 1.0 / 6.0)
    assert poiseuille.relative_l2_error(profile[fluid], exact[fluid]) < 1e-8
    # Uniform along the other two axes, and no flow across the walls.
    assert np.allclose(lb.velocity[..., flow_axis][~lb.boundary_mask].std(), exact[fluid].std(), rtol=1e-6)
    assert np.max(np.abs(lb.velocity[..., wall_axis])) < 1e-14


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_pipe_along_every_axis_gives_the_same_flow_rate(axis):
    """A pipe along x, y or z: the mask is the same up to a rotation, so the flow rate must agree
    to round-off; along x and y every row has runs that end inside the box."""
    radius, length = 5.0, 2
    side = 12
    box = [side, side, side]
    box[axis] = length
    center = [side / 2] * 3
    center[axis] = 0.0
    direction = [0, 0, 0]
    direction[axis] = 1
    force = [0.0, 0.0, 0.0]
    force[axis] = 1e-6
    system = cf.System(box_l=box, time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1.0 / 6.0, ext_force_density=force)
    system.lb = lb
    lb.add_boundary(cf.shapes.Pipe(center=center, axis=direction, radius=radius))
    system.integrator.run_until_steady(tolerance=1e-10, check_every=500)
    flow_rate = lb.velocity[..., axis].sum() / length
    expected = poiseuille.pipe_flow_rate(radius, 1e-6, 1.0, 1.0 / 6.0)
    assert flow_rate / expected - 1 == pytest.approx(pipe_flow_rate_error(radius), abs=1e-7)
