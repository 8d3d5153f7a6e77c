"""Capsules in shear for 10^5 steps: volume conservation holds the volume (drift < 0.1 %), and a
capsule at Ca = 1 stays finite or stops with a message before a triangle inverts.

A neo-Hookean capsule of radius 3 (162 nodes) between walls 18 lattice spacings apart moving at
+-0.01 (shear rate 1.1e-3, Re = 0.06), Ca = mu g a / E_s (E_s = 3 G_s, as samples/capsule_in_shear.py).
"""

import numpy as np
import pytest

import cortexflow as cf

STEPS = 100_000


def capsule_in_shear(ca, volume_modulus=0.0, radius=3.0, height=20, length=16):
    system = cf.System(box_l=[length, height, length], time_step=1.0)
    nu = 1 / 6
    lb = cf.LBFluid(kinematic_viscosity=nu)
    system.lb = lb
    u = 0.01
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0), velocity=(-u, 0, 0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(height - 1.0)), velocity=(u, 0, 0))
    shear_rate = 2 * u / (height - 2)
    shear_modulus = nu * shear_rate * radius / (3 * ca)
    cell = system.cells.add(cf.meshes.icosphere(radius, 2),
                            position=(length / 2, height / 2, length / 2))
    cell.add(cf.interactions.NeoHookean(shear_modulus=shear_modulus))
    if volume_modulus > 0:
        cell.add(cf.interactions.VolumeConservation(modulus=volume_modulus * shear_modulus / radius))
    return system, cell


def test_volume_conservation_keeps_the_volume_within_a_tenth_of_a_percent_over_1e5_steps():
    # Without the penalty the IBM's leakage loses 9.3 % of the volume in these 10^5 steps
    # (measured). The penalty k_V = 1000 G_s / a holds it: the offset p / k_V from the membrane's
    # pressure is 2e-4 (measured 1.5e-4 to 2.2e-4 at every tenth of the run), the bound
    # 1e-3.
    system, cell = capsule_in_shear(0.05, volume_modulus=1000.0)
    v0 = cell.volume()
    errors = []
    for _ in range(10):
        system.integrator.run(STEPS // 10)
        errors.append(abs(cell.volume() / v0 - 1))
    assert max(errors) < 1e-3
    d, _ = cell.taylor_deformation(plane=(0, 1))
    assert 0.2 < d < 0.4  # it is deformed by the shear as a capsule at Ca = 0.05 (0.28)


def test_a_capsule_at_ca_one_stays_finite_or_stops_before_a_triangle_inverts():
    # At Ca = 1 a neo-Hookean capsule without bending has no steady shape (Lac et al. 2004: it
    # grows tips); here the fold check stops it after about 5000 steps, with the cell, the
    # edge and the step, and the last positions are those of a membrane not yet inverted.
    system, cell = capsule_in_shear(1.0, volume_modulus=10.0)
    try:
        system.integrator.run(STEPS)
    except RuntimeError as error:
        message = str(error)
        assert "cell 0 folds by" in message and "by step" in message
        assert "about to invert" in message
    positions = cell.positions
    assert np.isfinite(positions).all()
    _, fold = cell.sharpest_fold()
    assert fold < np.pi  # every fold below 180 degrees: no triangle has turned over
    assert cell.volume() > 0
