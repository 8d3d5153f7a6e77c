"""cf.analysis.radius_profile / tube_modes / growth_rates on tubes of known shape and on
synthetic time series (issue 7, mode analysis)."""

import math

import numpy as np
import pytest

import cortexflow as cf


def perturbed_tube(amplitudes, radius=5.0, length=40.0, resolution=32):
    system = cf.System(box_l=[30, 30, length], time_step=1.0)
    mesh = cf.meshes.periodic_tube(radius, length, resolution)
    v = mesh.vertices.copy()
    r = np.hypot(v[:, 0], v[:, 1])
    profile = radius + sum(a * np.cos(2 * math.pi * m * v[:, 2] / length) for m, a in amplitudes.items())
    v[:, :2] *= (profile / r)[:, None]
    return system.cells.add(cf.Mesh(v, mesh.triangles, period=mesh.period), position=(15, 15, length / 2))


def test_modes_of_a_perturbed_tube():
    # r = R + 0.2 cos(2 pi z / L) + 0.1 cos(3 * 2 pi z / L): the amplitudes of modes 1 and 3,
    # to the slice sampling; the mean is R (the nodes sit on the circles).
    cell = perturbed_tube({1: 0.2, 3: 0.1})
    k, amplitudes = cf.analysis.tube_modes(cell, bins=32)
    assert k[1] == pytest.approx(2 * math.pi / 40.0)
    assert amplitudes[1] == pytest.approx(0.2, rel=0.02) and amplitudes[3] == pytest.approx(0.1, rel=0.03)
    assert amplitudes[2] < 5e-3 and amplitudes[5] < 5e-3
    assert amplitudes[0] == pytest.approx(5.0, rel=1e-3)
    z, r = cf.analysis.radius_profile(cell, bins=16)
    assert len(z) == 16 and np.all(np.diff(z) > 0)
    assert cf.analysis.neck_radius(cell, bins=16) == pytest.approx(r.min())


def test_growth_rates_recover_an_exponential_with_its_error():
    rng = np.random.default_rng(2)
    t = np.linspace(0, 100, 40)
    amplitudes = np.c_[1e-3 * np.exp(0.03 * t) * (1 + 0.01 * rng.standard_normal(40)),
                       2e-3 * np.exp(-0.01 * t)]
    rates, errors = cf.analysis.growth_rates(t, amplitudes)
    assert rates[0] == pytest.approx(0.03, abs=4 * errors[0]) and errors[0] < 5e-4
    assert rates[1] == pytest.approx(-0.01, abs=1e-10)
    rates, _ = cf.analysis.growth_rates(t, amplitudes[:, 0], start=20, stop=80)
    assert rates[0] == pytest.approx(0.03, rel=0.05)
    with pytest.raises(ValueError, match="fewer than 3"):
        cf.analysis.growth_rates(t, amplitudes, start=99)
    with pytest.raises(ValueError, match="bins"):
        cf.analysis.radius_profile(perturbed_tube({1: 0.1}), bins=0)


def test_stop_conditions_and_run_arguments_are_validated():
    cell = perturbed_tube({1: 0.1})
    for bad in (0.0, -1.0, float("nan"), True):
        with pytest.raises(ValueError, match="NeckRadius: minimum"):
            cf.stops.NeckRadius(cell, minimum=bad)
    with pytest.raises(ValueError, match="neck_radius: axis"):
        cf.stops.NeckRadius(cell, minimum=1.0, axis=(0, 0, 0))
    system = cf.System(box_l=[10] * 3, time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    with pytest.raises(ValueError, match="check_every"):
        system.integrator.run(10, stop=lambda s: None, check_every=0)
    with pytest.raises(ValueError, match="stop"):
        system.integrator.run(10, stop="pinch")
    # A condition that never fires: the run completes and returns None.
    assert system.integrator.run(10, stop=lambda s: None, check_every=3) is None
    assert system.step == 10
