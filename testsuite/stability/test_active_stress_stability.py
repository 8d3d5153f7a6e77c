"""Hard cases of the active cortex (issue 5): strongly anisotropic tension on a tube in flow.
Azimuthal tension ten times the axial one makes the tube neck (the Rayleigh-Plateau instability
of an anisotropic interface); the run must stay finite until the user's neck-radius threshold
stops it (a pinch-off event, with the state written) or, without one, until a degenerate fit
stops it with a message. Axial tension ten times the azimuthal one stabilises the same mode."""

import math

import numpy as np
import pytest

import cortexflow as cf

RADIUS = 4.0
WAVENUMBER_RADIUS = 0.6  # x = kR: unstable for tau_phi / tau_z > x^2 (physics-reference.md 1.5)


def perturbed_tube(axial, azimuthal, amplitude=0.1):
    length = round(2 * math.pi * RADIUS / WAVENUMBER_RADIUS)
    width = 16
    system = cf.System(box_l=[width, width, length], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0)
    mesh = cf.meshes.periodic_tube(RADIUS, length, 16)
    v = mesh.vertices.copy()
    r = np.hypot(v[:, 0], v[:, 1])
    k = 2 * math.pi / length
    v[:, :2] *= ((RADIUS + amplitude * RADIUS * np.cos(k * v[:, 2])) / r)[:, None]
    cell = system.cells.add(cf.Mesh(v, mesh.triangles, period=mesh.period), position=(width / 2, width / 2, length / 2))
    cell.add(cf.interactions.ActiveStress(axial=axial, azimuthal=azimuthal, axis=(0, 0, 1)))
    return system, cell


def test_isotropic_tension_necks_until_the_pinch_off_stop(tmp_path):
    # The Rayleigh-Plateau instability of the fluid thread (x = 0.6 is inside the band x < 1):
    # the neck narrows until the user's threshold ends the run with a pinch-off event.
    system, cell = perturbed_tube(axial=1e-2, azimuthal=1e-2)
    start = cf.analysis.neck_radius(cell)
    stop = cf.stops.NeckRadius(cell, minimum=0.5 * RADIUS, write=str(tmp_path / "pinch"))
    event = system.integrator.run(20000, stop=stop, check_every=100)
    assert event is not None, "the tube did not neck within 20000 steps"
    assert "pinch-off" in event.message and event.step == system.step < 20000
    assert cf.analysis.neck_radius(cell) < 0.5 * RADIUS < start
    assert np.all(np.isfinite(cell.positions)) and np.all(np.isfinite(system.lb.velocity))
    import meshio

    written = meshio.read(event.files[0])
    assert np.allclose(written.points, cell.positions)
    assert np.allclose(written.point_data["force"], cell.forces)


@pytest.mark.parametrize("axial, azimuthal", [(2e-3, 2e-2), (2e-2, 2e-3)])
def test_strong_anisotropy_stops_with_a_message_not_nan(axial, azimuthal, tmp_path):
    # zeta_2 / zeta_1 = 10 and 0.1. With the tangential stress that the engine's force contains,
    # dominant axial tension drives material from the necks to the bulges and makes x = 0.6
    # grow (physics-reference.md 4.2, full variant: sigma = +1.7e-3 per step here; measured:
    # the neck falls from 3.6 to 0.7 in 3000 steps). Dominant azimuthal tension makes every
    # axisymmetric mode stable in that theory, but with the 2-point kernel the mesh folds at
    # the beat of ring spacing and lattice spacing within about 1500 steps (see the next test).
    # Either way the run must end at the pinch-off threshold or with the degenerate fit's
    # message, the state written, never with NaN.
    system, cell = perturbed_tube(axial=axial, azimuthal=azimuthal)
    stop = cf.stops.NeckRadius(cell, minimum=0.3 * RADIUS, write=str(tmp_path / "pinch"))
    try:
        event = system.integrator.run(40000, stop=stop, check_every=100,
                                      write_on_failure=str(tmp_path / "failed"))
        assert event is not None and (tmp_path / "pinch_cell0.vtk").exists()
    except RuntimeError as error:
        assert "state written" in str(error)
        assert any(text in str(error) for text in ("thin-shell fit: node", "membrane: cell 0", "moves more than"))
        assert (tmp_path / "failed_cell0.vtk").exists()
    assert system.step < 40000
    assert np.all(np.isfinite(cell.positions))


@pytest.mark.parametrize("kernel, bound", [("3-point", 0.4), ("4-point", 0.4)])
def test_wider_kernels_keep_the_azimuthally_tensed_tube_regular(kernel, bound):
    # The folding under dominant azimuthal tension is the 2-point kernel's: its spreading and
    # interpolation depend on where a node sits in its lattice cell, so rings 1.4 lattice
    # spacings apart feel a spurious forcing at the beat wavelength 1 / (1 - 1/1.4) = 3.5
    # (measured: the ring-radius mode of that wavelength grows linearly, ring radii 2.4-4.2 after
    # 1200 steps), and the weak axial tension (zeta_1 x^2 at x = 7) does not hold it. The 3- and
    # 4-point kernels are nearly translation invariant: the same mode stays 25-50 times smaller
    # and the sharpest fold at 0.24 rad (0.2 initially) over the same 1200 steps.
    system, cell = perturbed_tube(axial=2e-3, azimuthal=2e-2, amplitude=0.0)
    system.ibm_kernel = kernel
    system.integrator.run(1200)
    assert cell.sharpest_fold()[1] < bound
    width = system.box_l[0]
    r = np.hypot(cell.positions[:, 0] - width / 2, cell.positions[:, 1] - width / 2)
    assert np.ptp(r) < 0.1 * RADIUS
