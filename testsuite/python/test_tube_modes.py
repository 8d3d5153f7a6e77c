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


def test_fftw_amplitudes_match_the_series_they_were_built_from():
    # r_j = 2 + 0.3 cos(2 pi j / 12 + 0.4) + 0.05 cos(2 pi 6 j / 12): the amplitudes back to
    # round-off (the Nyquist mode of an even count is not doubled); odd counts have no Nyquist.
    j = np.arange(12)
    samples = 2 + 0.3 * np.cos(2 * math.pi * j / 12 + 0.4) + 0.05 * np.cos(math.pi * j)
    amplitudes = cf._core.analysis.fourier_amplitudes(samples)
    expected = np.zeros(7)
    expected[[0, 1, 6]] = 2.0, 0.3, 0.05
    np.testing.assert_allclose(amplitudes, expected, atol=1e-14)
    odd = cf._core.analysis.fourier_amplitudes(2 + 0.7 * np.sin(2 * math.pi * 2 * np.arange(9) / 9))
    assert len(odd) == 5 and odd[2] == pytest.approx(0.7, abs=1e-14)
    with pytest.raises(ValueError, match="samples"):
        cf._core.analysis.fourier_amplitudes(np.zeros(0))


def test_cells_that_are_not_tubes_along_the_axis_are_refused():
    system = cf.System(box_l=[40, 40, 40], time_step=1.0)
    sphere = system.cells.add(cf.meshes.icosphere(5.0, 2), position=(20, 20, 20))
    with pytest.raises(ValueError, match="not tube-like.*mean diameter"):
        cf.analysis.tube_modes(sphere)
    tube = system.cells.add(cf.meshes.capped_tube(3.0, 24.0, 12), position=(20, 20, 20))
    # Along z it is a tube: the radius away from the caps (the slices' median) is the mesh's 3.
    assert np.median(cf.analysis.radius_profile(tube)[1]) == pytest.approx(3.0, rel=0.02)
    with pytest.raises(ValueError, match="not tube-like"):
        cf.analysis.radius_profile(tube, axis=(1, 0, 0))
    # A tube bent into a half ring: the slices along z hold nodes on one side of the axis only.
    bent = cf.meshes.capped_tube(1.0, 30.0, 10)
    v = bent.vertices.copy()
    angle = v[:, 2] / 12.0
    bent_vertices = np.c_[(12.0 + v[:, 0]) * np.cos(angle), v[:, 1], (12.0 + v[:, 0]) * np.sin(angle)]
    cell = system.cells.add(cf.Mesh(bent_vertices, bent.triangles), position=(20, 20, 20))
    with pytest.raises(ValueError, match="one side of the axis"):
        cf.analysis.tube_modes(cell, axis=(0, 0, 1))
    # A stop condition watching a deforming tube skips the checks and still gets a number.
    assert np.isfinite(cf.analysis.neck_radius(cell, check_shape=False))
    assert np.isfinite(cf.analysis.neck_radius(sphere, check_shape=False))


def test_mode_series_from_an_h5md_trajectory(tmp_path):
    # Frames with the mode-1 perturbation scaled by 1, 2, 4: the series read back from the file
    # (the periodic closure detected from the box) equals tube_modes on the live cell.
    length, radius = 40.0, 5.0
    system = cf.System(box_l=[30, 30, length], time_step=1.0)
    mesh = cf.meshes.periodic_tube(radius, length, 32)
    cell = system.cells.add(mesh, position=(15, 15, length / 2))
    base = cell.positions.copy()
    axial = base[:, 2]
    radial = base - [15, 15, 0]
    radial[:, 2] = 0
    writer = cf.io.H5MDWriter(tmp_path / "tube.h5")
    live = []
    for scale in (1.0, 2.0, 4.0):
        target = radius + 0.1 * scale * np.cos(2 * math.pi * axial / length)
        cell.positions = np.c_[15 + radial[:, :2] * (target / radius)[:, None], axial]
        live.append(cf.analysis.tube_modes(cell)[1])
        writer(system)
    writer.close()
    times, k, amplitudes = cf.analysis.tube_mode_series(cf.io.read_h5md(tmp_path / "tube.h5"))
    assert len(times) == 3 and k[1] == pytest.approx(2 * math.pi / length)
    np.testing.assert_allclose(amplitudes, np.array(live), rtol=1e-12, atol=1e-12)
    assert amplitudes[1, 1] == pytest.approx(2 * amplitudes[0, 1], rel=1e-3)
    with pytest.raises(ValueError, match="cell = 3"):
        cf.analysis.tube_mode_series(cf.io.read_h5md(tmp_path / "tube.h5"), cell=3)


def test_thread_growth_refuses_bad_parameters_before_running():
    tg = cf.analysis.thread_growth
    for name, bad in (("x", 0.0), ("radius", -1.0), ("width_ratio", float("nan")), ("amplitude", True)):
        kwargs = {"x": 0.6, name: bad}
        with pytest.raises(ValueError, match=f"thread_growth: {name} = "):
            tg.measure(**kwargs)
    with pytest.raises(ValueError, match="thread_growth: modes = "):
        tg.measure_modes(52, [0])
    with pytest.raises(ValueError, match="neutral in theory"):
        tg.measure_modes(52, [1], tension_axial=0.0, tension_azimuthal=0.0)
