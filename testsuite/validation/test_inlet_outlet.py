"""Velocity inlet and pressure outlet in a non-periodic channel.

The inlet is bounce-back with the inlet velocity as the wall velocity, the outlet anti-bounce-
back at a fixed density (Krueger et al. 2017, sec. 5.3.3 and eq. 5.53). Away from the ends the
flow is plane Poiseuille flow. The LB fluid is weakly compressible: the pressure drop along the
channel lowers the density by about 3 dp / rho (0.4 % here at <u> = 0.002) and the velocity
rises in proportion at fixed mass flux, so we compare at the quarter points within 1 % (the
issue's bound; measured 0.1-0.3 %), and check that the mass flux is the inlet's everywhere and
that the outlet holds its density.
"""

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.analysis import poiseuille


@pytest.mark.parametrize("collision", ["trt", "mrt"])
def test_channel_reaches_poiseuille_between_inlet_and_outlet(collision):
    length, width, mean = 64, 16, 0.002
    ny = width + 2
    system = cf.System(box_l=[length, ny, 1], time_step=1.0, periodic=(False, True, True))
    lb = cf.LBFluid(kinematic_viscosity=1 / 6, collision=collision)
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(ny - 1.0)))
    lb.add_inlet("x-", velocity=poiseuille.channel_inlet_profile(1, 1.0, ny - 1.0, 0, mean))
    lb.add_outlet(cf.shapes.Wall(normal=(-1, 0, 0), dist=-float(length)), density=1.0)
    system.integrator.run_until_steady(tolerance=1e-9, check_every=500, max_steps=300_000)
    y = np.arange(ny) + 0.5
    fluid = ~lb.boundary_mask[0, :, 0]
    exact = poiseuille.plane_profile(y, 1.0, ny - 1.0, 1.0, 1.0, 1.0)
    exact *= mean / exact[fluid].mean()
    flux = (lb.velocity[..., 0] * lb.density)[:, fluid, 0].sum(axis=1)
    assert flux == pytest.approx(flux[length // 2], rel=1e-6)  # steady: the same everywhere
    assert flux[length // 2] == pytest.approx(mean * 1.0 * width * lb.density[0, ny // 2, 0], rel=0.01)
    for x in (length // 4, length // 2, 3 * length // 4):
        assert poiseuille.relative_l2_error(lb.velocity[x, fluid, 0, 0], exact[fluid]) < 0.01, x
    assert lb.density[-1, ny // 2, 0] == pytest.approx(1.0, abs=2e-4)


def test_uniform_inflow_through_both_ends_is_plug_flow():
    system = cf.System(box_l=[32, 4, 1], time_step=1.0, periodic=(False, True, True))
    lb = cf.LBFluid()
    system.lb = lb
    lb.add_inlet("x-", velocity=(0.01, 0, 0))
    lb.add_inlet("x+", velocity=(0.01, 0, 0))
    system.integrator.run(5000)
    assert np.allclose(lb.velocity[..., 0], 0.01, rtol=1e-3)


def test_pipe_inlet_profile_has_the_mean_velocity():
    profile = poiseuille.pipe_inlet_profile(center=(0, 0, 0), axis=(0, 0, 1), radius=1.0,
                                            mean_velocity=0.5)
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, size=(200000, 3))
    points = points[np.hypot(points[:, 0], points[:, 1]) < 1.0]
    velocity = profile(points)
    assert np.allclose(velocity[:, :2], 0.0)
    assert velocity[:, 2].mean() == pytest.approx(0.5, rel=0.01)  # Monte Carlo over the disc
