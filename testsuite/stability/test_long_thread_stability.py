"""Hard case of the Rayleigh-Plateau threads (issue 7): a very long periodic tube, L/R = 40,
perturbed by axisymmetric noise in its first 24 modes, under isotropic active tension.

- With a Skalak membrane stiffer than the critical modulus of every mode (G_s above
  tau (1 + C) / (2 (1 + 2C)), physics-reference.md 5.2) every mode decays and the run stays
  finite and smooth: no mesh-scale mode is excited by the long tube.
- As a fluid thread (no elasticity) the noise grows into the modes of the unstable band, the
  fastest near Tomotika's x_max = 0.562, and the run stops cleanly at the neck threshold."""

import math

import numpy as np
import pytest

import cortexflow as cf

RADIUS, TENSION = 4.0, 1e-2
LENGTH = 40 * RADIUS
WIDTH = 36  # 9 R: the fastest modes need about 12 R for their rate, not for their selection


def noisy_tube(shear_modulus=0.0, seed=7, modes=24, amplitude=0.004):
    system = cf.System(box_l=[WIDTH, WIDTH, LENGTH], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0)
    tube = cf.meshes.periodic_tube(RADIUS, LENGTH, 20)
    v = tube.vertices.copy()
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0, 2 * math.pi, modes)
    profile = 1 + amplitude * sum(np.cos(2 * math.pi * (m + 1) * v[:, 2] / LENGTH + phases[m]) for m in range(modes))
    v[:, :2] *= profile[:, None]
    cell = system.cells.add(cf.Mesh(v, tube.triangles, period=tube.period), position=(WIDTH / 2, WIDTH / 2, LENGTH / 2),
                            reference=tube if shear_modulus > 0 else None)
    cell.add(cf.interactions.ActiveStress(tension=TENSION))
    cell.add(cf.interactions.VolumeConservation(modulus=0.1))
    if shear_modulus > 0:
        cell.add(cf.interactions.Skalak(shear_modulus=shear_modulus, area_dilation=1.0))
    return system, cell


def test_an_elastic_long_tube_above_the_critical_modulus_stays_smooth():
    # Critical modulus of the longest waves: tau (1 + C) / (2 (1 + 2C)) = tau / 3 at C = 1.
    system, cell = noisy_tube(shear_modulus=1.5 * TENSION / 3)
    _, start = cf.analysis.tube_modes(cell)
    system.integrator.run(6000)
    k, end = cf.analysis.tube_modes(cell)
    assert np.all(np.isfinite(cell.positions))
    # Every perturbed mode decays (the slowest, the longest wave, by about 40 % here: 1/e over
    # ~1/|sigma| = 5000 steps at x = 0.16).
    assert np.all(end[1:25] < start[1:25]), (start[1:25], end[1:25])
    # Smooth: the modes above the perturbed ones stay at the sampling noise of the profile.
    assert end[25:].max() < 0.2 * start[1:25].max()


def test_a_fluid_long_tube_grows_the_unstable_band_and_stops_at_the_pinch_off(tmp_path):
    system, cell = noisy_tube()
    stop = cf.stops.NeckRadius(cell, minimum=0.5 * RADIUS, write=str(tmp_path / "pinch"))
    event = system.integrator.run(60000, stop=stop, check_every=200)
    assert event is not None and "pinch-off" in event.message
    assert np.all(np.isfinite(cell.positions)) and np.all(np.isfinite(system.lb.velocity))
    k, amplitudes = cf.analysis.tube_modes(cell)
    x = k * RADIUS
    dominant = x[1 + int(np.argmax(amplitudes[1:]))]
    # The noise selects a mode of the unstable band near the fastest one: Tomotika's
    # x_max = 0.562 (physics-reference.md 4.3); the modes of this tube are 0.157 apart and the
    # rate is within 10 % of its maximum over 0.40 < x < 0.72.
    assert 0.38 < dominant < 0.75, dominant
    # The modes beyond the cut-off x = 1 have not grown like the band.
    assert amplitudes[x > 1.1].max() < 0.3 * amplitudes[1:].max()
