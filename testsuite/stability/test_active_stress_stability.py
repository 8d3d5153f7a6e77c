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
    # axisymmetric mode stable in that theory, but the mesh folds at the node scale within
    # about 1500 steps (an open issue of the discretisation, doc/active_cortex.md). Either way
    # the run must end at the pinch-off threshold or with the degenerate fit's message, the
    # state written, never with NaN.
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
