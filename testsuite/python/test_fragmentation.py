"""Tether, TipForcePair and cf.Fragmentation: energies and forces against their formulas, bad input,
a neck cut during a run (volume through the cut, the fragments' interactions, going on after the
cut), the removal of released fragments at a pressure outlet, tubes that must not be cut."""

import math

import numpy as np
import pytest

import cortexflow as cf


def sphere_system(radius=3.0, subdivisions=2, box=20.0):
    system = cf.System(box_l=[box] * 3, time_step=1.0, periodic=(True, True, True))
    cell = system.cells.add(cf.meshes.icosphere(radius=radius, subdivisions=subdivisions), position=(box / 2,) * 3)
    return system, cell


# --- Tether ---------------------------------------------------------------------------------------


def test_tether_energy_and_forces_follow_the_formula_with_default_anchors():
    system, cell = sphere_system()
    nodes = [0, 5, 17, 40]
    k = 0.3
    x0 = cell.positions
    cell.add(cf.interactions.Tether(nodes, k))
    assert any(d.startswith("Tether(nodes=4") for d in cell.interactions)
    # The anchors are the nodes' positions when added: exactly no stretch, exactly no energy.
    assert cell.energies()["tether"] == 0.0
    rng = np.random.default_rng(3)
    moved = x0 + rng.normal(scale=0.2, size=x0.shape)
    cell.positions = moved
    d = moved[nodes] - x0[nodes]
    expected = 0.5 * k * (d**2).sum()
    assert expected > 0
    # Same sums in a different order: round-off, 1e-12 relative.
    assert cell.energies()["tether"] == pytest.approx(expected, rel=1e-12)
    system.compute_forces()
    forces = cell.forces
    want = np.zeros_like(forces)
    want[nodes] = -k * d
    # -k (x - a) on the tethered nodes, nothing on the others; one product per component, so
    # round-off only (1e-12 of the largest force).
    assert np.abs(forces - want).max() <= 1e-12 * np.abs(want).max()
    assert cell.energy() == pytest.approx(expected, rel=1e-12)


def test_tether_with_given_anchors_and_its_properties():
    system, cell = sphere_system()
    nodes = [2, 9]
    anchors = cell.positions[nodes] + np.array([[0.5, 0.0, 0.0], [0.0, -1.0, 0.25]])
    tether = cf.interactions.Tether(nodes, 2.0, anchors=anchors)
    assert list(tether.nodes) == nodes and tether.stiffness == 2.0
    np.testing.assert_array_equal(tether.anchors, anchors)
    cell.add(tether)
    # Given anchors are kept (not replaced by the nodes' positions at cell.add).
    np.testing.assert_array_equal(tether.anchors, anchors)
    d = cell.positions[nodes] - anchors
    # Round-off of a handful of products: 1e-12 relative.
    assert cell.energies()["tether"] == pytest.approx(0.5 * 2.0 * (d**2).sum(), rel=1e-12)
    system.compute_forces()
    np.testing.assert_allclose(cell.forces[nodes], -2.0 * d, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("kwargs, word", [
    (dict(nodes=[], stiffness=1.0), "nodes"),
    (dict(nodes=[1, 4, 1], stiffness=1.0), "node index"),
    (dict(nodes=[-1], stiffness=1.0), "node index"),
    (dict(nodes=[1], stiffness=0.0), "stiffness"),
    (dict(nodes=[1], stiffness=-1.0), "stiffness"),
    (dict(nodes=[1], stiffness=float("nan")), "stiffness"),
    (dict(nodes=[1], stiffness=float("inf")), "stiffness"),
    (dict(nodes=[1, 2], stiffness=1.0, anchors=np.zeros((3, 3))), "anchors"),
    (dict(nodes=[1, 2], stiffness=1.0, anchors=np.zeros((2, 2))), "anchors"),
    (dict(nodes=[1, 2], stiffness=1.0, anchors=np.zeros(6)), "anchors"),
    (dict(nodes=[1, 2], stiffness=1.0, anchors=np.full((2, 3), np.nan)), "anchors"),
])
def test_tether_bad_input_names_the_parameter(kwargs, word):
    with pytest.raises((ValueError, cf.ArgumentError), match=word):
        cf.interactions.Tether(**kwargs)


def test_tether_node_beyond_the_cell_is_refused_at_add():
    _, cell = sphere_system()
    n = cell.node_count
    tether = cf.interactions.Tether([0, n], 1.0)  # valid on its own: the cell is not known yet
    with pytest.raises((ValueError, cf.ArgumentError), match="node index"):
        cell.add(tether)
    assert cell.interactions == []


# --- TipForcePair ---------------------------------------------------------------------------------


def test_tip_force_pair_energy_and_zero_net_force():
    system, cell = sphere_system()
    x = cell.positions
    tip = list(np.nonzero(x[:, 2] > x[:, 2].max() - 1.0)[0])
    base = list(np.nonzero(x[:, 2] < x[:, 2].min() + 1.0)[0])
    force = 0.7
    cell.add(cf.interactions.TipForcePair(tip_nodes=tip, base_nodes=base, force=force))
    rng = np.random.default_rng(5)
    x = x + rng.normal(scale=0.1, size=x.shape)
    cell.positions = x
    d = x[tip].mean(axis=0) - x[base].mean(axis=0)
    length = np.linalg.norm(d)
    # Energy -F |mean(tip) - mean(base)|: round-off of the means, 1e-12 relative.
    assert cell.energies()["tip_force_pair"] == pytest.approx(-force * length, rel=1e-12)
    system.compute_forces()
    f = cell.forces
    # Equal and opposite totals on the two sets, nothing elsewhere: the net force vanishes up to
    # round-off of sums of ~10 terms of size F / n (1e-12 of F).
    assert np.abs(f.sum(axis=0)).max() < 1e-12 * force
    np.testing.assert_allclose(f[tip].sum(axis=0), force * d / length, rtol=1e-10, atol=1e-12 * force)
    others = np.setdiff1d(np.arange(len(x)), tip + base)
    assert np.all(f[others] == 0.0)


@pytest.mark.parametrize("kwargs, word", [
    (dict(tip_nodes=[], base_nodes=[1], force=1.0), "tip_nodes"),
    (dict(tip_nodes=[1], base_nodes=[], force=1.0), "base_nodes"),
    (dict(tip_nodes=[1, 2], base_nodes=[2, 3], force=1.0), "tip_nodes and base_nodes"),
    (dict(tip_nodes=[1], base_nodes=[2], force=float("nan")), "force"),
])
def test_tip_force_pair_bad_input(kwargs, word):
    with pytest.raises((ValueError, cf.ArgumentError), match=word):
        cf.interactions.TipForcePair(**kwargs)


# --- Fragmentation: the Python contract -----------------------------------------------------------


@pytest.mark.parametrize("kwargs, word", [
    (dict(minimum_neck_radius=0.0), "minimum_neck_radius"),
    (dict(minimum_neck_radius=-1.0), "minimum_neck_radius"),
    (dict(minimum_neck_radius=float("nan")), "minimum_neck_radius"),
    (dict(minimum_neck_radius=float("inf")), "minimum_neck_radius"),
    (dict(minimum_neck_radius=True), "minimum_neck_radius"),
    (dict(minimum_neck_radius="1"), "minimum_neck_radius"),
    (dict(minimum_neck_radius=1.0, check_every=0), "check_every"),
    (dict(minimum_neck_radius=1.0, check_every=2.5), "check_every"),
    (dict(minimum_neck_radius=1.0, check_every=True), "check_every"),
    (dict(minimum_neck_radius=1.0, outlet_margin=-0.5), "outlet_margin"),
    (dict(minimum_neck_radius=1.0, outlet_margin=float("nan")), "outlet_margin"),
    (dict(minimum_neck_radius=1.0, satellite_radius=-1.0), "satellite_radius"),
    (dict(minimum_neck_radius=1.0, satellite_radius=float("inf")), "satellite_radius"),
    (dict(minimum_neck_radius=1.0, satellite_radius=True), "satellite_radius"),
])
def test_fragmentation_bad_input(kwargs, word):
    with pytest.raises((ValueError, cf.ArgumentError), match=word):
        cf.Fragmentation(**kwargs)


def test_system_fragmentation_accepts_only_a_fragmentation():
    system = cf.System(box_l=[8] * 3, time_step=1.0)
    assert system.fragmentation is None
    with pytest.raises((ValueError, cf.ArgumentError), match="fragmentation"):
        system.fragmentation = "x"
    assert system.fragmentation is None
    fragmentation = cf.Fragmentation(minimum_neck_radius=0.5, check_every=7, outlet_margin=0.0)
    system.fragmentation = fragmentation
    assert system.fragmentation is fragmentation
    assert (fragmentation.minimum_neck_radius, fragmentation.check_every, fragmentation.outlet_margin) == (0.5, 7, 0.0)
    assert fragmentation.events == [] and fragmentation.removed == []
    system.fragmentation = None
    assert system.fragmentation is None


# --- Fragmentation: cuts during a run -------------------------------------------------------------

BOX = [16, 16, 56]
CENTRE = np.array([8.0, 8.0, 28.0])


def tube_system(squeeze=0.9, periodic=(True, True, False), tether=True):
    """A capped tube (radius 3, length 40) along z, squeezed to a neck of radius 3 (1 - squeeze) in
    the middle, with the membrane model of a proplatelet and its bottom nodes tethered."""
    system = cf.System(box_l=BOX, time_step=1.0, periodic=periodic)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    cell = system.cells.add(cf.meshes.capped_tube(radius=3, length=40, resolution=12), position=CENTRE)
    p = cell.positions
    scale = 1 - squeeze * np.exp(-(((p[:, 2] - CENTRE[2]) / 2) ** 2))
    p[:, :2] = CENTRE[:2] + (p[:, :2] - CENTRE[:2]) * scale[:, None]
    cell.positions = p
    cell.add(cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=1))
    cell.add(cf.interactions.VolumeConservation(modulus=0.05))
    cell.add(cf.interactions.ActiveStress(tension=1e-3))
    bottom = np.nonzero(p[:, 2] < p[:, 2].min() + 2.0)[0]
    if tether:
        cell.add(cf.interactions.Tether(bottom.tolist(), 0.1))
    return system, cell, bottom


def tip_necked_system():
    """The tube of tube_system squeezed next to its tip instead (6 below the top of the cap):
    the piece beyond the neck is the tip's cap and a short bit of shaft."""
    system, cell, bottom = tube_system(squeeze=0.0)
    p = cell.positions
    z = p[:, 2].max() - 6.0
    scale = 1 - 0.9 * np.exp(-(((p[:, 2] - z) / 1.5) ** 2))
    p[:, :2] = CENTRE[:2] + (p[:, :2] - CENTRE[:2]) * scale[:, None]
    cell.positions = p
    return system


def test_a_piece_too_small_to_resolve_is_removed_as_a_satellite():
    # Cut next to the tip, the tip's piece holds about 70 lattice units^3 (a sphere of radius
    # 2.6): kept with the default satellite radius (twice the threshold, 2: 33.5), removed as a
    # satellite with 3 (113), recorded with its volume, and the tethered part goes on.
    kept = tip_necked_system()
    kept.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5)
    assert kept.fragmentation.satellite_radius == 2.0
    kept.integrator.run(5)
    assert len(kept.fragmentation.events) == 1 and len(kept.cells) == 2 and kept.fragmentation.removed == []
    tip_volume = kept.cells[1].volume()
    assert 4 / 3 * math.pi * 2.0 ** 3 < tip_volume < 4 / 3 * math.pi * 3.0 ** 3
    assert kept.fragmentation.events[0]["satellites"] == ()
    assert kept.fragmentation.fragments()[0]["satellite"] is False

    system = tip_necked_system()
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5, satellite_radius=3.0)
    system.integrator.run(5)
    event = system.fragmentation.events[0]
    assert event["satellites"] == (1,) and len(system.cells) == 1
    (record,) = system.fragmentation.removed
    assert record["reason"] == "satellite" and record["cell"] == 1 and record["step"] == 5
    # The same deterministic run up to the check: the same tip (round-off).
    assert record["volume"] == pytest.approx(tip_volume, rel=1e-12)
    assert record["diameter"] == pytest.approx(cf.fragmentation.equivalent_diameter(tip_volume), rel=1e-12)
    assert system.fragmentation.fragments()[0]["satellite"] is True
    assert tethered(system.cells[0]) != []
    system.integrator.run(20)
    assert len(system.cells) == 1 and np.all(np.isfinite(system.cells[0].positions))


def test_a_satellite_of_a_piece_cut_again_in_the_same_check_is_credited_to_that_cut():
    # Necks in the middle and next to the tip: both cut in one check (the piece of the first cut
    # is cut again); the tip's piece (about 70 lattice units^3) is a satellite at 2.8 (92), the
    # other pieces are not. The satellite is credited to the cut that made it, with its volume.
    system = tip_necked_system()
    p = system.cells[0].positions
    scale = 1 - 0.9 * np.exp(-(((p[:, 2] - CENTRE[2]) / 2) ** 2))
    p[:, :2] = CENTRE[:2] + (p[:, :2] - CENTRE[:2]) * scale[:, None]
    system.cells[0].positions = p
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5, satellite_radius=2.8)
    system.integrator.run(5)
    events = system.fragmentation.events
    assert len(events) == 2 and len(system.cells) == 2
    (record,) = system.fragmentation.removed
    assert record["reason"] == "satellite"
    credited = [(e, k) for e in events for k in e["satellites"]]
    assert len(credited) == 1
    event, k = credited[0]
    assert record["volume"] == pytest.approx(event["volumes"][k], rel=1e-12)
    assert record["volume"] < 4 / 3 * math.pi * 2.8 ** 3


def test_a_restart_after_a_satellite_removal_goes_on_bit_for_bit(tmp_path):
    def make():
        system = tip_necked_system()
        system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5, satellite_radius=3.0)
        return system

    whole, restarted = restarted_after_cuts(make, 5, 20, tmp_path)
    assert [r["reason"] for r in restarted.fragmentation.removed] == ["satellite"]
    assert restarted.fragmentation.removed == whole.fragmentation.removed
    assert len(whole.cells) == len(restarted.cells) == 1
    assert np.array_equal(whole.cells[0].positions, restarted.cells[0].positions)  # bit for bit


def tethered(cell):
    return [d for d in cell.interactions if d.startswith("Tether(")]


def test_a_squeezed_tube_is_cut_during_a_run_and_both_fragments_go_on():
    # The same tube without cutting: the parent's volume and tether energy at the step of the cut.
    twin, twin_cell, _ = tube_system()
    twin.integrator.run(10)
    parent_volume = twin_cell.volume()
    parent_tether = twin_cell.energies()["tether"]
    parent_min_z = twin_cell.positions[:, 2].min()

    system, cell, bottom = tube_system()
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=10)
    system.reset_timings()
    system.integrator.run(10)
    events = system.fragmentation.events
    assert len(system.cells) == 2
    assert len(events) == 1
    event = events[0]
    for key in ("step", "parent", "children", "volumes", "diameters", "volume_error", "area_error"):
        assert key in event, key
    assert event["step"] == 10 and event["parent"] == 0 and tuple(event["children"]) == (0, 1)
    # The acceptance bound: the total volume changes by less than 1 % through the cut.
    assert abs(event["volume_error"]) < 0.01
    # The area: the band of triangles around the neck goes, two caps come; the issue names no
    # bound, the docstring promises below 1 % for a neck this thin (radius 0.6 < 3 / 5).
    assert abs(event["area_error"]) < 0.01
    # The reported parent volume is the cell's before the cut (the twin, same arithmetic: 1e-9),
    # and the fragments' volumes are what the cells now enclose (1e-12, round-off of one sum).
    assert event["parent_volume"] == pytest.approx(parent_volume, rel=1e-9)
    volumes = [c.volume() for c in system.cells]
    np.testing.assert_allclose(event["volumes"], volumes, rtol=1e-12)
    assert abs(sum(volumes) - parent_volume) < 0.01 * parent_volume  # the same 1 % bound, independently
    # A symmetric neck: each part about half of the parent (the cut sits within a ring spacing
    # of the middle of 40 lattice units; 5 % allows for that and the caps).
    for v in volumes:
        assert v == pytest.approx(parent_volume / 2, rel=0.05)
    # Equivalent-sphere diameters: the same formula evaluated in two places, round-off only.
    for v, d in zip(event["volumes"], event["diameters"]):
        assert d == pytest.approx((6 * v / math.pi) ** (1 / 3), rel=1e-12)
        assert cf.fragmentation.equivalent_diameter(v) == pytest.approx(d, rel=1e-12)
    fragments = system.fragmentation.fragments()
    assert len(fragments) == 1 and fragments[0]["volume"] == event["volumes"][1]

    # The tether stays with the fragment that holds the bottom nodes (the lower part, index 0),
    # with all of its nodes and the same anchors: the same energy as the uncut twin (1e-9, the
    # same positions through the same arithmetic).
    lower, upper = system.cells[0], system.cells[1]
    assert lower.positions[:, 2].min() == pytest.approx(parent_min_z, abs=1e-9)
    assert upper.positions[:, 2].min() > CENTRE[2] - 3
    assert tethered(lower) == [f"Tether(nodes={len(bottom)}, stiffness=0.1)"]
    assert tethered(upper) == []
    assert lower.energies()["tether"] == pytest.approx(parent_tether, rel=1e-9, abs=1e-15)
    assert "tether" not in upper.energies()
    for fragment in (lower, upper):
        assert any(d.startswith("Skalak(") for d in fragment.interactions)
        assert any(d.startswith("VolumeConservation(") for d in fragment.interactions)
        assert any(d.startswith("ActiveStress(") for d in fragment.interactions)

    system.integrator.run(50)
    assert len(system.cells) == 2 and len(system.fragmentation.events) == 1  # no second cut
    # The volume targets went to the fragments in proportion: over the 50 steps each fragment
    # swells like the uncut twin (0.75 % here, towards the unsqueezed reference; the fragments
    # measured 0.83 % and 0.74 %). A fragment holding the parent's whole target would be 57 %
    # short of it instead of 14 %, pushed about four times as hard; half a percentage point
    # separates the two.
    twin.integrator.run(50)
    twin_growth = twin_cell.volume() / parent_volume - 1
    for fragment, v in zip(system.cells, volumes):
        assert abs((fragment.volume() / v - 1) - twin_growth) < 0.005
    system.compute_forces()
    for fragment in system.cells:
        assert np.all(np.isfinite(fragment.positions))
        assert np.all(np.isfinite(fragment.forces))
        assert math.isfinite(fragment.energy())
    assert "fragmentation" in system.timings()
    assert system.timings()["fragmentation"] >= 0.0
    assert system.call_counts()["fragmentation"] == 6  # one check every 10 of the 60 steps


def with_force_pairs(system, cell, bottom):
    """Two force pairs based on the tethered bottom: one to the top cap (across the neck), one to
    a ring below the neck (on the lower part)."""
    p = cell.positions
    top = np.nonzero(p[:, 2] > p[:, 2].max() - 2.0)[0].tolist()
    below = np.nonzero((p[:, 2] > CENTRE[2] - 14) & (p[:, 2] < CENTRE[2] - 12))[0].tolist()
    cell.add(cf.interactions.TipForcePair(tip_nodes=top, base_nodes=bottom.tolist(), force=1e-3))
    cell.add(cf.interactions.TipForcePair(tip_nodes=below, base_nodes=bottom.tolist(), force=2e-3))
    return below


def test_cuts_come_every_check_every_steps_and_force_pairs_follow_their_nodes():
    twin, twin_cell, twin_bottom = tube_system()
    below = with_force_pairs(twin, twin_cell, twin_bottom)
    twin.integrator.run(10)
    x = twin_cell.positions
    expected_pair = -2e-3 * np.linalg.norm(x[below].mean(axis=0) - x[twin_bottom].mean(axis=0))

    system, cell, bottom = tube_system()
    with_force_pairs(system, cell, bottom)
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=10)
    system.integrator.run(9)  # no check before step 10
    assert len(system.cells) == 1 and system.fragmentation.events == []
    system.integrator.run(1)
    assert len(system.cells) == 2 and [e["step"] for e in system.fragmentation.events] == [10]
    lower, upper = system.cells[0], system.cells[1]
    pairs = [d for d in lower.interactions if d.startswith("TipForcePair(")]
    # The pair across the neck has its tip on the upper part, its base on the lower: dropped from
    # both; the pair whose nodes all lie below the neck stays on the lower part, whole.
    assert pairs == [f"TipForcePair(tip_nodes={len(below)}, base_nodes={len(bottom)}, force=0.002)"]
    assert not any(d.startswith("TipForcePair(") for d in upper.interactions)
    # Its energy, -F L at the same node positions as the uncut twin's: same arithmetic, 1e-9.
    assert lower.energies()["tip_force_pair"] == pytest.approx(expected_pair, rel=1e-9)
    system.integrator.run(20)
    assert len(system.cells) == 2 and all(np.all(np.isfinite(c.positions)) for c in system.cells)


def test_a_tube_in_a_periodic_box_is_cut_too():
    system, cell, _ = tube_system(periodic=(True, True, True))
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5)
    system.integrator.run(5)
    assert len(system.cells) == 2 and len(system.fragmentation.events) == 1
    # The acceptance bound for the volume through the cut.
    assert abs(system.fragmentation.events[0]["volume_error"]) < 0.01


def test_an_unsqueezed_tube_is_not_cut():
    system, _, _ = tube_system(squeeze=0.0)
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5)
    system.integrator.run(10)
    assert len(system.cells) == 1
    assert system.fragmentation.events == [] and system.fragmentation.removed == []


def test_a_neck_wider_than_the_minimum_is_not_cut():
    # Neck radius 3 (1 - 0.5) = 1.5 > 1.
    system, _, _ = tube_system(squeeze=0.5)
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5)
    system.integrator.run(5)
    assert len(system.cells) == 1 and system.fragmentation.events == []


def test_refused_cuts_are_recorded_once_per_neck_while_it_persists():
    # A refusal needs a folded piece (a real surface beyond a neck holds more than a sphere of
    # the threshold radius; the C++ test ACutLeavingAPieceBelowTheSmallestVolumeIsRefused covers
    # the refusal itself): here the engine's report is given, to check how it is recorded.
    class Core:
        reports = []

        def _take_refused_cuts(self):
            return self.reports.pop(0) if self.reports else []

    class Stand_in:
        _core = Core()
        step = 0

    def report(step, cell, s, volumes=(-4.8, 900.0)):
        return {"step": step, "time": float(step), "cell": cell, "neck_radius": 0.9, "neck_s": s, "slice": 1.0,
                "neck_position": (1.0, 2.0, 3.0), "volumes": volumes}

    system = Stand_in()
    fragmentation = cf.Fragmentation(minimum_neck_radius=1.0)
    checks = [[report(100, 0, 10.0)], [report(200, 0, 10.6), report(200, 1, 10.6)], [report(300, 0, 12.0)], [],
              [report(500, 0, 12.0)]]
    for step, refused in enumerate(checks, start=1):
        system.step = 100 * step
        Core.reports = [refused]
        fragmentation._record_refused(system, events=[])
    first, other_cell, moved, again = fragmentation.refused
    # The same neck at the next check (within a slice along s) extends its entry.
    assert (first["cell"], first["first_step"], first["last_step"], first["checks"]) == (0, 100, 200, 2)
    assert first["neck_s"] == 10.6 and first["volumes"] == (-4.8, 900.0)
    assert (other_cell["cell"], other_cell["checks"]) == (1, 1)
    # More than a slice away, or after a check without the refusal: a new entry.
    assert (moved["first_step"], moved["last_step"]) == (300, 300)
    assert (again["first_step"], again["checks"]) == (500, 1)
    # A cut of another cell leaves the entry open (the fragments are appended); a cut of the
    # cell itself (new mesh and material axis) starts a new one.
    Core.reports = [[report(600, 0, 12.0)]]
    system.step = 600
    fragmentation._record_refused(system, events=[{"step": 600, "parent": 1}])
    assert len(fragmentation.refused) == 4 and (again["last_step"], again["checks"]) == (600, 2)
    Core.reports = [[report(700, 0, 12.0)]]
    system.step = 700
    fragmentation._record_refused(system, events=[{"step": 700, "parent": 0}])
    assert len(fragmentation.refused) == 5 and fragmentation.refused[-1]["first_step"] == 700


def test_a_periodic_tube_is_skipped_without_error():
    system = cf.System(box_l=[16, 16, 24], time_step=1.0, periodic=(True, True, True))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    # A neck of radius 2.5 (1 - 0.7) = 0.75, thinner than the minimum: skipped all the same.
    mesh = cf.meshes.periodic_tube(radius=2.5, length=24, resolution=12, perturbation=0.7, mode=1)
    cell = system.cells.add(mesh, position=(8, 8, 12))
    cell.add(cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=1))
    assert np.hypot(cell.positions[:, 0] - 8, cell.positions[:, 1] - 8).min() < 1.0
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5)
    system.integrator.run(10)
    assert len(system.cells) == 1 and system.fragmentation.events == []
    assert np.all(np.isfinite(cell.positions))


# --- Fragmentation: removal at an outlet ----------------------------------------------------------


def outlet_system(box=(20, 8, 24)):
    system = cf.System(box_l=list(box), time_step=1.0, periodic=(True, True, False))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    system.lb.add_inlet("z-", (0, 0, 0.01))
    system.lb.add_outlet("z+")
    return system


def test_a_released_fragment_at_the_outlet_is_removed_and_a_tethered_cell_is_not():
    system = outlet_system()
    sphere = cf.meshes.icosphere(radius=2.0, subdivisions=2)
    held = system.cells.add(sphere, position=(4, 4, 20.5))  # top at 22.5, within 2 of z = 24
    held.add(cf.interactions.Tether([0, 1, 2], 0.1))
    free = system.cells.add(sphere, position=(10, 4, 20.5))  # the same, untethered
    system.cells.add(sphere, position=(16, 4, 3.5))  # bottom at 1.5: the inlet face
    for cell in system.cells:
        cell.add(cf.interactions.VolumeConservation(modulus=0.05))
    volume = free.volume()
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=1, outlet_margin=2.0)
    system.integrator.run(1)
    assert system.fragmentation.events == []  # spheres have no neck
    removed = system.fragmentation.removed
    assert len(removed) == 1
    record = removed[0]
    assert set(record) >= {"step", "cell", "volume", "diameter"}
    assert record["step"] == 1 and record["cell"] == 1
    # One step of a fluid at rest moves the nodes by ~1e-6 at most: the volume within 1e-3.
    assert record["volume"] == pytest.approx(volume, rel=1e-3)
    assert record["diameter"] == pytest.approx((6 * record["volume"] / math.pi) ** (1 / 3), rel=1e-12)
    assert len(system.cells) == 2
    centres = sorted(tuple(np.round(c.positions.mean(axis=0), 2)) for c in system.cells)
    # The tethered cell and the one at the inlet stay (centres within 0.01 of where they were put).
    assert centres == [(4.0, 4.0, 20.5), (16.0, 4.0, 3.5)]
    assert tethered(system.cells[0]) != [] and tethered(system.cells[1]) == []
    system.integrator.run(2)
    assert len(system.cells) == 2 and len(system.fragmentation.removed) == 1


def test_several_fragments_at_the_outlet_leave_at_one_check():
    system = outlet_system()
    sphere = cf.meshes.icosphere(radius=2.0, subdivisions=2)
    for x, z in ((3, 20.5), (8, 10.0), (13, 20.5), (18, 20.5)):
        system.cells.add(sphere, position=(x, 4, z))
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=1, outlet_margin=2.0)
    system.integrator.run(1)
    # Indices as they were before the removal.
    assert [r["cell"] for r in system.fragmentation.removed] == [0, 2, 3]
    assert len(system.cells) == 1
    # The one in the middle of the box stays (centre within 0.01 of where it was put).
    np.testing.assert_allclose(system.cells[0].positions.mean(axis=0), (8, 4, 10), atol=0.01)


def test_default_outlet_margin_is_three_lattice_spacings():
    system = outlet_system()
    sphere = cf.meshes.icosphere(radius=2.0, subdivisions=2)
    system.cells.add(sphere, position=(5, 4, 19.3))  # top at 21.3: 2.7 from the outlet
    system.cells.add(sphere, position=(15, 4, 18.5))  # top at 20.5: 3.5 from the outlet
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=1)
    system.integrator.run(1)
    assert [r["cell"] for r in system.fragmentation.removed] == [0]
    assert len(system.cells) == 1
    # The one left is the sphere further away (centre within 0.01 of where it was put).
    assert system.cells[0].positions.mean(axis=0)[0] == pytest.approx(15.0, abs=0.01)


def test_without_an_outlet_nothing_is_removed():
    system = cf.System(box_l=[12, 12, 24], time_step=1.0, periodic=(True, True, False))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    system.cells.add(cf.meshes.icosphere(radius=2.0, subdivisions=2), position=(6, 6, 21))
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=1, outlet_margin=5.0)
    system.integrator.run(1)
    assert len(system.cells) == 1 and system.fragmentation.removed == []


def tube_at_the_outlet():
    """A squeezed, tethered tube reaching z = 46 in a box of 50 with an outlet at z+."""
    system = cf.System(box_l=[16, 16, 50], time_step=1.0, periodic=(True, True, False))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    system.lb.add_outlet("z+")
    centre = np.array([8.0, 8.0, 26.0])
    cell = system.cells.add(cf.meshes.capped_tube(radius=3, length=40, resolution=12), position=centre)
    p = cell.positions
    scale = 1 - 0.9 * np.exp(-(((p[:, 2] - centre[2]) / 2) ** 2))
    p[:, :2] = centre[:2] + (p[:, :2] - centre[:2]) * scale[:, None]
    cell.positions = p
    cell.add(cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=1))
    cell.add(cf.interactions.VolumeConservation(modulus=0.05))
    cell.add(cf.interactions.Tether(np.nonzero(p[:, 2] < p[:, 2].min() + 2.0)[0].tolist(), 0.1))
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=5, outlet_margin=5.0)
    return system


def test_the_fragment_released_by_a_cut_next_to_the_outlet_is_removed():
    # The tube reaches z = 46 in a box of 50 with an outlet at z+: its upper fragment, cut free,
    # lies within the margin of 5 and leaves at the same check; the tethered lower part stays.
    system = tube_at_the_outlet()
    system.integrator.run(5)
    events, removed = system.fragmentation.events, system.fragmentation.removed
    assert len(events) == 1 and len(removed) == 1
    assert removed[0]["cell"] == events[0]["children"][1]
    # The removed cell is the released fragment: its volume as the cut reported it (nothing
    # moved in between, so equal to round-off).
    assert removed[0]["volume"] == pytest.approx(events[0]["volumes"][1], rel=1e-12)
    assert len(system.cells) == 1 and tethered(system.cells[0]) != []
    system.integrator.run(5)
    assert len(system.cells) == 1 and np.all(np.isfinite(system.cells[0].positions))


def test_kymograph_and_snapshots_refuse_bad_arguments_and_record_the_radius(tmp_path):
    from cortexflow.analysis.kymograph import Kymograph, Snapshots

    with pytest.raises(ValueError, match="axis"):
        Kymograph(axis=(0, 0, 0))
    with pytest.raises(ValueError, match="spacing"):
        Kymograph(spacing=0.0)
    with pytest.raises(ValueError, match="spacing"):
        Kymograph(spacing=float("nan"))
    system = cf.System(box_l=[16, 16, 40], time_step=1.0)
    system.cells.add(cf.meshes.capped_tube(radius=3.0, length=30.0, resolution=16), position=(8, 8, 20))
    kymograph = Kymograph(axis=(0, 0, 1), spacing=2.0)
    kymograph(system)
    times, positions, radii = kymograph.arrays()
    # Slices of the cylindrical part hold rings of radius exactly 3 (the mesh's vertices lie on
    # the cylinder); the slice mean of ring nodes about their centroid is that radius to round-off.
    middle = np.nanargmin(np.abs(positions - 20.0))
    assert abs(radii[0, middle] - 3.0) < 1e-9
    assert kymograph.plot(tmp_path / "k.png").exists()
    snapshots = Snapshots([0])
    snapshots(system)
    assert len(snapshots.frames) == 1 and snapshots.plot(tmp_path / "m.png").exists()


# --- Checkpoints after cuts -----------------------------------------------------------------------


def restarted_after_cuts(make, steps_before, steps_after, tmp_path):
    """Runs ``make()``'s system, writes a checkpoint after its cuts, goes on; a second system from
    ``make()`` restores the checkpoint and goes on as far. Returns both."""
    from cortexflow.scenes import checkpoint

    whole = make()
    whole.integrator.run(steps_before)
    events = [dict(e) for e in whole.fragmentation.events]
    assert events, "the case must cut before the checkpoint"
    path = checkpoint.write(whole, tmp_path / "checkpoint.h5", "scene")
    whole.integrator.run(steps_after)
    restarted = make()
    assert checkpoint.restore(restarted, path, "scene") == steps_before
    # The records come back as they were (floats through JSON are exact: repr round-trips).
    assert restarted.fragmentation.events == events
    restarted.integrator.run(steps_after)
    return whole, restarted


def test_a_restart_after_a_cut_rebuilds_the_fragments_and_goes_on_bit_for_bit(tmp_path):
    def make():
        system, _, _ = tube_system()
        system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=10)
        return system

    whole, restarted = restarted_after_cuts(make, 20, 30, tmp_path)
    assert len(whole.cells) == len(restarted.cells) == 2
    for a, b in zip(whole.cells, restarted.cells):
        assert a.node_count == b.node_count and a.interactions == b.interactions
        assert np.array_equal(a.positions, b.positions)  # bit for bit
        assert np.array_equal(a.velocities, b.velocities)
    assert whole.fragmentation.events == restarted.fragmentation.events


def test_a_restart_after_a_fragment_left_at_the_outlet_goes_on_bit_for_bit(tmp_path):
    whole, restarted = restarted_after_cuts(tube_at_the_outlet, 10, 10, tmp_path)
    assert len(whole.fragmentation.removed) == len(restarted.fragmentation.removed) == 1
    assert len(whole.cells) == len(restarted.cells) == 1
    assert np.array_equal(whole.cells[0].positions, restarted.cells[0].positions)


def test_a_restart_keeps_the_refused_cuts_so_far(tmp_path):
    # The refusals recorded before a checkpoint come back on restart, and an open entry goes on
    # being extended (its last check is restored with it). The entry is given: a real refusal
    # needs a folded piece (test_refused_cuts_are_recorded_once_per_neck_while_it_persists).
    from cortexflow.scenes import checkpoint

    def make():
        system, _, _ = tube_system(squeeze=0.0)
        system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=10)
        return system

    whole = make()
    whole.integrator.run(10)
    entry = {"cell": 0, "neck_radius": 0.9, "neck_position": (8.0, 8.0, 20.0), "neck_s": -3.5,
             "volumes": (-4.8, 900.0), "first_step": 10, "last_step": 10, "checks": 1}
    whole.fragmentation.refused = [dict(entry)]
    whole.fragmentation._last_check = 10
    path = checkpoint.write(whole, tmp_path / "checkpoint.h5", "scene")
    restarted = make()
    assert checkpoint.restore(restarted, path, "scene") == 10
    assert restarted.fragmentation.refused == [entry]
    assert restarted.fragmentation._last_check == 10


def test_a_checkpoint_whose_cuts_cannot_be_replayed_is_refused(tmp_path):
    from cortexflow.scenes import checkpoint

    system, _, _ = tube_system()
    system.fragmentation = cf.Fragmentation(minimum_neck_radius=1.0, check_every=10)
    system.integrator.run(10)
    path = checkpoint.write(system, tmp_path / "checkpoint.h5", "scene")
    # A neck threshold below the neck: the replay does not cut, the restart says so.
    other, _, _ = tube_system()
    other.fragmentation = cf.Fragmentation(minimum_neck_radius=0.01, check_every=10)
    with pytest.raises(OSError,
                       match=r"cannot be remeshed, cut or fed again as they were: .*step 10 made 1 cut\(s\), its replay 0"):
        checkpoint.restore(other, path, "scene")
    without, _, _ = tube_system()
    with pytest.raises(OSError, match="fragmentation the scene does not have"):
        checkpoint.restore(without, path, "scene")


def test_a_restart_continues_the_trajectory_part_of_its_step_and_drops_later_parts(tmp_path):
    from cortexflow.scenes.runner import _continued_part

    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    system.lb = cf.LBFluid()
    system.cells.add(cf.meshes.icosphere(2.0, 1), position=(4, 4, 4))
    first = tmp_path / "trajectory.h5"
    # Parts as a run with two cuts writes them: frames 0-10, 15-20, 25-30.
    for path, steps in ((first, 10), (tmp_path / "trajectory.part1.h5", 10), (tmp_path / "trajectory.part2.h5", 5)):
        writer = system.observers.add(cf.io.H5MDWriter(path), every=5)
        system.integrator.run(steps)
        writer.close()
        system.observers.remove(writer)
        system.integrator.run(5)
    assert cf.io.read_h5md(tmp_path / "trajectory.part1.h5").steps.tolist() == [15, 20, 25]
    # A checkpoint at step 21: part 1 holds it; part 2 came after it and goes.
    assert _continued_part(first, 21) == 1
    assert not (tmp_path / "trajectory.part2.h5").exists() and (tmp_path / "trajectory.part1.h5").exists()
    writer = cf.io.H5MDWriter(first, append_after_step=21, part=1)
    assert writer.path == tmp_path / "trajectory.part1.h5" and writer.paths[0] == first
    assert _continued_part(first, 12) == 0 and not (tmp_path / "trajectory.part1.h5").exists()
    with pytest.raises(ValueError, match="part = 1 is not allowed"):
        cf.io.H5MDWriter(tmp_path / "other.h5", part=1)
