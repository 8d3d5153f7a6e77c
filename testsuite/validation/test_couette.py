"""Couette and simple shear flow between moving walls (velocity bounce-back, Ladd 1994).

The steady profile is linear, u(y) = U (y - y0) / (y1 - y0). Halfway bounce-back with the
moving-wall term reproduces a linear profile exactly for BGK, TRT and MRT at any relaxation
time (its error is proportional to the second derivative of u, which vanishes; Krueger et al.
2017, sec. 5.3.3), so the only error is the steady-state tolerance: 1e-8 relative.
"""

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.analysis import poiseuille


def shear_profile(collision, kinematic_viscosity, bottom, top, width=16, normal_axis=1, flow_axis=0):
    n = width + 2
    box = [2, 2, 2]
    box[normal_axis] = n
    system = cf.System(box_l=box, time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=kinematic_viscosity, collision=collision)
    system.lb = lb
    normal = [0, 0, 0]
    normal[normal_axis] = 1
    u_bottom = [0.0, 0.0, 0.0]
    u_bottom[flow_axis] = bottom
    u_top = [0.0, 0.0, 0.0]
    u_top[flow_axis] = top
    lb.add_boundary(cf.shapes.Wall(normal=normal, dist=1.0), velocity=u_bottom)
    lb.add_boundary(cf.shapes.Wall(normal=[-v for v in normal], dist=-(n - 1.0)), velocity=u_top)
    system.integrator.run_until_steady(tolerance=1e-11, check_every=200, max_steps=1_000_000)
    y = np.arange(n) + 0.5
    fluid = np.moveaxis(~lb.boundary_mask, normal_axis, 0)[:, 0, 0]
    simulated = np.moveaxis(lb.velocity[..., flow_axis], normal_axis, 0)[:, 0, 0][fluid]
    exact = bottom + (top - bottom) * (y[fluid] - 1.0) / (n - 2.0)
    return simulated, exact, lb


@pytest.mark.parametrize("collision", ["bgk", "trt", "mrt"])
@pytest.mark.parametrize("kinematic_viscosity", [0.05, 1.0 / 6.0, 0.8])
def test_couette_profile_is_exact(collision, kinematic_viscosity):
    simulated, exact, lb = shear_profile(collision, kinematic_viscosity, 0.0, 0.02)
    assert poiseuille.relative_l2_error(simulated, exact) < 1e-8
    # The wall terms of the two tangential directions cancel at every node, so the mass stays;
    # 1e-9 allows the round-off of ~1e4 steps, a real leak would be O(u_w^2) ~ 4e-4 per step.
    assert lb.total_mass() == pytest.approx(lb.fluid_node_count, rel=1e-9)


@pytest.mark.parametrize("normal_axis,flow_axis", [(1, 0), (2, 1), (0, 2)])
def test_simple_shear_between_walls_moving_apart(normal_axis, flow_axis):
    simulated, exact, _ = shear_profile("trt", 1.0 / 6.0, -0.01, 0.01, normal_axis=normal_axis,
                                        flow_axis=flow_axis)
    assert np.max(np.abs(simulated - exact)) < 1e-8 * 0.01
