"""An elastic tube with a ring of locally increased active tension against the linear response
of a thin elastic shell (the validation of Bächer & Gekle 2019, after Berthoumieux et al., New
J. Phys. 16, 065005 (2014); derived in doc/active_cortex.md since that paper's formulas were not
at hand):

    w_k = -(1 - nu) R dzeta_k / [Y - zeta_0 (1 - x^2) + (kappa / R^2)(x^4 - x^2/2 + 3/2)],

x = kR, for the radial displacement w(z) of a periodic tube of radius R (2D Young modulus Y,
Poisson ratio nu, bending modulus kappa, base tension zeta_0) under the tension perturbation
dzeta(z); the interior volume is conserved (k = 0 excluded). Static equilibrium by FIRE with
Skalak (C = 1: nu = 1/2, Y = 3 G_s), Juelicher bending, ActiveStress and VolumeConservation."""

import math

import numpy as np
import pytest

import cortexflow as cf

RADIUS, LENGTH, SHEAR, C = 5.0, 40.0, 1e-2, 1.0
AMPLITUDE, WIDTH = 2e-4, 2.5


def theory(z, zeta0, kappa, samples=4096):
    nu = C / (1 + C)
    young = 2 * SHEAR * (1 + nu)
    grid = np.linspace(-LENGTH / 2, LENGTH / 2, samples, endpoint=False)
    k = 2 * np.pi * np.fft.fftfreq(samples, d=LENGTH / samples)
    x = k * RADIUS
    denominator = young - zeta0 * (1 - x**2) + (kappa / RADIUS**2) * (x**4 - x**2 / 2 + 1.5)
    wk = -(1 - nu) * RADIUS * np.fft.fft(AMPLITUDE * np.exp(-grid**2 / (2 * WIDTH**2))) / denominator
    wk[0] = 0.0
    return np.interp(z, grid, np.real(np.fft.ifft(wk)), period=LENGTH)


def relaxed_tube(resolution, zeta0=0.0, kappa=0.0):
    system = cf.System(box_l=[20, 20, LENGTH], time_step=1.0)
    cell = system.cells.add(cf.meshes.periodic_tube(RADIUS, LENGTH, resolution), position=(10, 10, LENGTH / 2))
    cell.add(cf.interactions.ActiveStress(
        tension=lambda x: zeta0 + AMPLITUDE * np.exp(-x[:, 2] ** 2 / (2 * WIDTH**2))))
    cell.add(cf.interactions.Skalak(shear_modulus=SHEAR, area_dilation=C))
    if kappa > 0:
        cell.add(cf.interactions.HelfrichBending(bending_modulus=kappa))
    cell.add(cf.interactions.VolumeConservation(modulus=10.0))
    assert system.integrator.relax(max_steps=200000, force_tolerance=1e-10)
    x = cell.positions - np.array([10, 10, LENGTH / 2])
    w = np.hypot(x[:, 0], x[:, 1]) - RADIUS
    w -= w.mean()  # the k = 0 part (volume of the chord tube), absent from the theory
    expected = theory(x[:, 2], zeta0, kappa)
    return np.max(np.abs(w - expected)) / np.abs(expected).max()


def test_ring_deformation_converges_to_the_linear_response(full_validation):
    # Measured largest errors (relative to the peak indentation 1.4e-2): 16.2 %, 7.6 %, 4.4 %,
    # 2.2 % at 16, 24, 32, 48 nodes around (order 2, the chord discretisation of the tube).
    resolutions = [16, 24, 32] + ([48] if full_validation else [])
    errors = [relaxed_tube(r) for r in resolutions]
    orders = [math.log(a / b) / math.log(r2 / r1) for a, b, r1, r2 in
              zip(errors, errors[1:], resolutions, resolutions[1:])]
    assert all(o > 1.6 for o in orders), (errors, orders)
    assert errors[2] < 0.06


@pytest.mark.parametrize("zeta0, kappa, bound", [(0.005, 0.0, 0.05), (0.0, 0.05, 0.045)])
def test_ring_deformation_with_base_tension_and_bending(zeta0, kappa, bound):
    # The base tension (zeta_0 (1 - x^2)) and bending ((kappa / R^2)(x^4 - x^2/2 + 3/2)) terms:
    # measured 3.8 % and 3.1 % at 32 nodes around, the resolution error of the test above.
    assert relaxed_tube(32, zeta0, kappa) < bound
