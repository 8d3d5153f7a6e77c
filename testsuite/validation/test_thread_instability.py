"""Rayleigh-Plateau instability of a fluid thread simulated: a periodic tube under isotropic
active tension (a surface tension) in a periodic LB box, one mode perturbed by 1 %, its growth
rate against Tomotika's (cf.analysis.rayleigh_plateau, viscosity ratio 1: one LB fluid inside
and out). The box must be wide: the periodic images slow the growth (measured 0.70, 0.92, 0.97
of Tomotika at W/R = 4.8, 8, 12; doc/rayleigh_plateau.md), so W = 12 R; the interior volume is
held by VolumeConservation against the IBM's slow leak under the Laplace pressure (without it
the tube shrinks by 5 % in a run and grows too fast). Validated here: x = 0.6 within 5 % and a
stable mode (x = 1.3) that decays. Not yet: x = 0.3, 0.45 and 0.8 give 0.90, 0.947
and 1.062 of Tomotika with these sizes (the long waves feel the images of a box scaled with R
rather than with the wavelength, the short ones the resolution); doc/rayleigh_plateau.md."""

import math

import numpy as np
import pytest

import cortexflow as cf

RADIUS, TENSION, VISCOSITY = 5.0, 1e-2, 1.0 / 6.0


def measured_rate(x, width_ratio=12.0, resolution=24, amplitude=0.01):
    length = round(2 * math.pi * RADIUS / x)
    width = int(width_ratio * RADIUS)
    system = cf.System(box_l=[width, width, length], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=VISCOSITY, density=1.0)
    mesh = cf.meshes.periodic_tube(RADIUS, length, resolution)
    v = mesh.vertices.copy()
    k = 2 * math.pi / length
    r = np.hypot(v[:, 0], v[:, 1])
    v[:, :2] *= ((RADIUS + amplitude * RADIUS * np.cos(k * v[:, 2])) / r)[:, None]
    cell = system.cells.add(cf.Mesh(v, mesh.triangles, period=mesh.period), position=(width / 2, width / 2, length / 2))
    cell.add(cf.interactions.ActiveStress(tension=TENSION))
    cell.add(cf.interactions.VolumeConservation(modulus=0.1))
    theory = cf.analysis.rayleigh_plateau.growth_rate([k], radius=RADIUS, viscosity_inner=VISCOSITY,
                                                        viscosity_outer=VISCOSITY, tension=TENSION)[0]
    steps = int(2.5 / abs(theory))
    chunk = max(1, steps // 25)
    times, amplitudes = [], []
    for _ in range(25):
        system.integrator.run(chunk)
        times.append(system.step)
        amplitudes.append(cf.analysis.tube_modes(cell)[1][1])
    times, amplitudes = np.array(times), np.array(amplitudes)
    if theory > 0:  # the linear regime: from 1.5 times the start to 5 % of R
        window = (amplitudes > 1.5 * amplitudes[0]) & (amplitudes < 0.05 * RADIUS)
    else:
        window = amplitudes > 0.1 * amplitudes[0]
    rates, _ = cf.analysis.growth_rates(times[window], amplitudes[window])
    return rates[0], theory


def test_the_mode_near_the_fastest_grows_at_tomotikas_rate():
    # 5 %: the tolerance; measured 0.986 of Tomotika at x = 0.6 (R = 5, 24 nodes around).
    rate, theory = measured_rate(0.6)
    assert rate == pytest.approx(theory, rel=0.05)


def test_a_stable_mode_decays():
    # x = 1.3 lies beyond the cut-off x = 1: Tomotika's rate is negative (-7.33e-4 per step
    # here); measured -6.88e-4 (0.938). 10 %: the spread of these sizes over the other
    # wavenumbers (0.90-1.06, module docstring), not yet the 5 %.
    rate, theory = measured_rate(1.3)
    assert theory < 0 and rate == pytest.approx(theory, rel=0.10)
