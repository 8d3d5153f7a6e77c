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
    z = v[:, 2].copy()
    waves = [(2 * math.pi * (m + 1) / LENGTH, phases[m]) for m in range(modes)]
    v[:, :2] *= (1 + amplitude * sum(np.cos(k * z + phase) for k, phase in waves))[:, None]
    if shear_modulus > 0:
        # Start on the static shape of each mode (no axial elastic stress, xi_z' = -nu xi_r / R,
        # nu = C / (1 + C) = 1/2), not with a fast tangential transient that first pushes the
        # radial amplitude up (cf.analysis.thread_growth, relaxed_start).
        v[:, 2] -= sum(0.5 * amplitude / k * np.sin(k * z + phase) for k, phase in waves)
    cell = system.cells.add(cf.Mesh(v, tube.triangles, period=tube.period), position=(WIDTH / 2, WIDTH / 2, LENGTH / 2),
                            reference=tube if shear_modulus > 0 else None)
    cell.add(cf.interactions.ActiveStress(tension=TENSION))
    cell.add(cf.interactions.VolumeConservation(modulus=100 * TENSION))
    if shear_modulus > 0:
        cell.add(cf.interactions.Skalak(shear_modulus=shear_modulus, area_dilation=1.0))
    return system, cell


def test_an_elastic_long_tube_above_the_critical_modulus_stays_smooth(full_validation):
    # Critical modulus of the longest waves: tau (1 + C) / (2 (1 + 2C)) = tau / 3 at C = 1;
    # three times that: every mode decays, the longest slowest (the theory's rate at x = 0.157
    # is -6.7e-5 per step: 0.82 of its amplitude left after the reduced run of 3000 steps, 0.67
    # after the full one of 6000, in theory).
    system, cell = noisy_tube(shear_modulus=TENSION)
    bins = 64  # 2.3 rings per slice: modes up to 32 resolved
    _, start = cf.analysis.tube_modes(cell, bins=bins)
    system.integrator.run(6000 if full_validation else 3000)
    k, end = cf.analysis.tube_modes(cell, bins=bins)
    assert np.all(np.isfinite(cell.positions))
    assert np.all(end[1:25] < start[1:25]), (start[1:25], end[1:25])
    # Smooth: the modes above the perturbed ones stay far below the perturbation (no mesh-scale
    # mode grows on the long tube).
    assert end[25:].max() < 0.2 * start[1:25].max(), end[25:]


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
