"""Thermal fluctuations of the MRT fluid (fluctuating LB, Duenweg, Schiller & Ladd 2007).

Equipartition: the velocity of a node fluctuates with <u_a^2> = kT / (rho agrid^3) per component
and its density with <drho^2> = rho kT / (c_s^2 agrid^3) (c_s^2 = agrid^2 / (3 tau^2)), for any
relaxation rates. We sample 4096 nodes at 200 times 10 steps apart: the statistical error of
the averages is about 0.3 % (measured spread); the tolerance is the issue's 2 %.
"""

import numpy as np
import pytest

import cortexflow as cf


def sample_variances(kT, agrid=1.0, tau=1.0, density=1.0, samples=200, **fluid):
    system = cf.System(box_l=[16 * agrid] * 3, time_step=tau, seed=11)
    lb = cf.LBFluid(agrid=agrid, tau=tau, density=density, collision="mrt", kT=kT, **fluid)
    system.lb = lb
    system.integrator.run(200)  # equilibrate from rest
    momentum = np.array(lb.total_momentum())
    u2, rho2 = [], []
    for _ in range(samples):
        system.integrator.run(10)
        u2.append((lb.velocity**2).mean(axis=(0, 1, 2)))
        rho2.append(((lb.density - density) ** 2).mean())
    drift = np.array(lb.total_momentum()) - momentum
    return np.mean(u2, axis=0), np.mean(rho2), drift


@pytest.mark.parametrize("fluid", [dict(kinematic_viscosity=1 / 6), dict(kinematic_viscosity=0.02),
                                   dict(kinematic_viscosity=1 / 6, gamma_bulk=0.5, gamma_even=0.3,
                                        gamma_odd=-0.2)])
def test_equipartition_in_lattice_units(fluid):
    kT = 1e-4
    u2, rho2, drift = sample_variances(kT, **fluid)
    assert u2 == pytest.approx([kT] * 3, rel=0.02)
    assert rho2 == pytest.approx(3 * kT, rel=0.02)  # rho kT / c_s^2
    # Noise only enters non-conserved modes: total momentum stays to round-off (a leak would be
    # of order sqrt(nodes * rho * kT) = 0.6 after the first step).
    assert np.max(np.abs(drift)) < 1e-10


def test_equipartition_in_physical_units():
    agrid, tau, density, kT = 0.5, 0.1, 2.0, 3e-4
    u2, rho2, _ = sample_variances(kT, agrid=agrid, tau=tau, density=density, samples=100,
                                   kinematic_viscosity=0.4)
    volume = agrid**3
    assert u2 == pytest.approx([kT / (density * volume)] * 3, rel=0.02)
    cs2 = agrid**2 / (3 * tau**2)
    assert rho2 == pytest.approx(density * kT / (cs2 * volume), rel=0.02)
