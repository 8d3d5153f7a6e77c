"""Hard cases of the fragmentation (issue 15, item 7): each either goes on with finite state or
stops with a message that names the cell and the step, with the state written; never NaN.

The tubes are squeezed where a case needs a neck (r -> r (1 - 0.9 exp(-((z - z0) / w)^2))), so
that the cut comes within the first check and the case is about what follows.
"""

import math

import numpy as np
import pytest

import cortexflow as cf

R = 3.0


def proplatelet(tmp_path, length=48.0, necks=(), tension=5e-3, axial=None, azimuthal=None, walls=False,
                tether=True, box_xy=18):
    box = [box_xy, box_xy, length + 20]
    system = cf.System(box_l=box, time_step=1.0, periodic=(True, not walls, True))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    if walls:
        system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
        system.lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(box_xy - 1.0)))
    mesh = cf.meshes.capped_tube(radius=R, length=length, resolution=12)
    centre = np.array([box[0] / 2, box[1] / 2, 10 + length / 2])
    cell = system.cells.add(mesh, position=tuple(centre))
    x = cell.positions
    z = x[:, 2]
    factor = np.ones(len(x))
    for z0 in necks:
        factor *= 1 - 0.9 * np.exp(-((z - (10 + z0)) / 2.0) ** 2)
    x[:, :2] = centre[:2] + (x[:, :2] - centre[:2]) * factor[:, None]
    cell.positions = x
    cell.add(cf.interactions.Skalak(shear_modulus=abs(tension) / 10, area_dilation=1.0))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=0.02 * abs(tension) * R * R))
    cell.add(cf.interactions.VolumeConservation(modulus=0.05))
    if axial is None:
        cell.add(cf.interactions.ActiveStress(tension=tension))
    else:
        cell.add(cf.interactions.ActiveStress(axial=axial, azimuthal=azimuthal, axis=(0, 0, 1)))
    if tether:
        zz = mesh.vertices[:, 2]
        cell.add(cf.interactions.Tether(np.flatnonzero(zz < zz.min() + 0.05 * length).tolist(), stiffness=0.05))
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=0.35 * R, check_every=50)
    return system


def goes_on_or_stops_clearly(system, steps, tmp_path):
    """Runs; a failure must name the cell and the step and have written the state."""
    prefix = str(tmp_path / "failure")
    try:
        system.integrator.run(steps, progress=False, write_on_failure=prefix)
    except RuntimeError as error:
        message = str(error)
        assert "cell " in message and "step " in message, message
        assert "state written to" in message, message
        return message
    for cell in system.cells:
        assert np.all(np.isfinite(cell.positions)) and np.all(np.isfinite(cell.forces))
        assert cell.volume() > 0
    return None


def test_two_cuts_in_one_check_give_three_cells_that_go_on(tmp_path):
    system = proplatelet(tmp_path, necks=(16.0, 32.0))
    system.integrator.run(50, progress=False)
    events = system.fragmentation.events
    assert len(events) == 2 and {e["step"] for e in events} == {50}
    assert len(system.cells) == 3
    for event in events:
        assert abs(event["volume_error"]) < 0.01  # the caps make up the removed neck's volume
    assert goes_on_or_stops_clearly(system, 400, tmp_path) is None


def test_a_cut_next_to_the_tether_leaves_a_tethered_stub_that_goes_on(tmp_path):
    system = proplatelet(tmp_path, necks=(5.5,))
    system.integrator.run(50, progress=False)
    assert len(system.fragmentation.events) == 1
    tethered = [c for c in system.cells if "tether" in c.interaction_names]
    assert len(tethered) == 1 and tethered[0] is system.cells[0]
    assert goes_on_or_stops_clearly(system, 400, tmp_path) is None


def test_a_cut_at_the_tip_releases_a_small_fragment_that_goes_on(tmp_path):
    system = proplatelet(tmp_path, necks=(42.0,))
    system.integrator.run(50, progress=False)
    events = system.fragmentation.events
    assert len(events) == 1
    assert events[0]["volumes"][1] < 0.3 * events[0]["volumes"][0]  # the tip piece is the small one
    assert goes_on_or_stops_clearly(system, 400, tmp_path) is None


def test_a_fragment_next_to_a_wall_goes_on(tmp_path):
    # A channel 12 wide along y: the tube (radius 3) is 2.5 lattice spacings from each wall.
    system = proplatelet(tmp_path, necks=(24.0,), walls=True, box_xy=12)
    system.repulsion = cf.interactions.SoftRepulsion(strength=1e-3, cutoff=1.5)
    system.integrator.run(50, progress=False)
    assert len(system.fragmentation.events) == 1
    assert goes_on_or_stops_clearly(system, 400, tmp_path) is None


@pytest.mark.parametrize("tension", [2e-2])
def test_strong_contractility_pinches_fast_and_goes_on_or_stops_clearly(tmp_path, tension):
    # Four times the sample's tension (capillary velocity 0.12 per step): the neck pinches
    # within a few thousand steps.
    system = proplatelet(tmp_path, necks=(24.0,), tension=tension)
    system.fragmentation.minimum_neck_radius = 0.2 * R
    message = goes_on_or_stops_clearly(system, 1500, tmp_path)
    if message is None:
        assert len(system.fragmentation.events) >= 1


@pytest.mark.parametrize("axial, azimuthal", [(1e-2, 5e-3), (5e-3, 1e-2)])
def test_strong_anisotropy_either_way_goes_on_or_stops_clearly(tmp_path, axial, azimuthal):
    system = proplatelet(tmp_path, necks=(24.0,), axial=axial, azimuthal=azimuthal)
    system.integrator.run(50, progress=False)
    assert len(system.fragmentation.events) == 1
    # Either outcome is checked by the helper: finite state, or a clear message with the state written.
    goes_on_or_stops_clearly(system, 1000, tmp_path)
