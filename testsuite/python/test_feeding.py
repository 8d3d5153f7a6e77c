"""cf.suspensions.Feeding: open vessels fed with cells at their inlets and emptied at their
outlets (issue 16, item 2): the inlet's tube hematocrit held at the target, cells removed and
recorded at the outlets, inserted clear of walls and cells in a pipe, a channel and a
bifurcation, and the requests that cannot work refused with the parameter named."""

import math

import numpy as np
import pytest

import cortexflow as cf
from cortexflow import suspensions
from cortexflow.analysis.poiseuille import pipe_inlet_profile


def capsule_species(radius=3.5, fraction=1.0):
    # Soft capsules at a capillary number of about 0.2 (shear rate at the wall 4 U / R) with
    # bending: stable in the crowding of a 20 % suspension in a pipe of 2.9 cell diameters.
    interactions = [cf.interactions.Skalak(shear_modulus=0.02, area_dilation=2.0),
                    cf.interactions.HelfrichBending(bending_modulus=0.02)]
    return [suspensions.Species(cf.meshes.icosphere(radius, 2), interactions, fraction=fraction)]


def open_pipe(radius=10.0, length=80, side=22, velocity=0.015):
    system = cf.System(box_l=[length, side, side], time_step=1.0, periodic=(False, True, True))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    centre = (0, side / 2, side / 2)
    system.lb.add_boundary(cf.shapes.Pipe(center=centre, axis=(1, 0, 0), radius=radius))
    system.lb.add_inlet("x-", pipe_inlet_profile(centre, (1, 0, 0), radius, velocity))
    system.lb.add_outlet("x+")
    system.repulsion = cf.interactions.SoftRepulsion(strength=0.005, cutoff=1.0)
    return system


def test_the_inlet_hematocrit_holds_at_the_target_in_an_open_pipe():
    system = open_pipe()
    feeding = suspensions.Feeding(capsule_species(), hematocrit=0.2, check_every=20, seed=1)
    system.feeding = feeding
    system.integrator.run(8000, progress=False)
    steps = np.array([s["step"] for s in feeding.samples])
    zone = np.array([s["hematocrit"][0] for s in feeding.samples])
    # After the first cells crossed the pipe (80 lattice units at about 0.025 per step: 3200
    # steps) the zone's hematocrit, averaged over 4800 steps (5 transits of the 20-long zone),
    # is the target within 5 % (issue 16); measured +0.5 % over 3200-12000 steps. The zone holds
    # about 6 cells: one cell more or less is 17 %, which the average brings down.
    assert np.mean(zone[steps > 3200]) == pytest.approx(0.2, rel=0.05)
    # Cells left through the outlet and were recorded, each one a whole cell.
    assert len(feeding.removed) > 10
    volume = capsule_species()[0].volume
    assert all(r["outlet"] == "x+" and r["volume"] == pytest.approx(volume, rel=0.05) for r in feeding.removed)
    assert len(system.cells) == len(feeding.inserted) - len(feeding.removed)
    # At this hematocrit every reservoir cell found room (at 0.25 in this narrow pipe some do
    # not: doc/suspensions.md).
    assert feeding.skipped == 0
    assert feeding.inlet_hematocrit(system)[0] == pytest.approx(zone[-1])


def channel_system():
    # Walls at y = 2 and y = 26, periodic along z; the flow along x, inlet x-, outlet x+.
    system = cf.System(box_l=[64, 28, 16], time_step=1.0, periodic=(False, False, True))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    region = cf.shapes.Union([cf.shapes.Wall(normal=(0, 1, 0), dist=2.0),
                              cf.shapes.Wall(normal=(0, -1, 0), dist=-26.0)])
    system.lb.add_boundary(region)

    def profile(points):
        y = points[:, 1]
        u = np.where((y > 2) & (y < 26), 1.5 * 0.015 * (1 - ((y - 14) / 12) ** 2), 0.0)
        return np.stack([u, 0 * u, 0 * u], axis=1)

    system.lb.add_inlet("x-", profile)
    system.lb.add_outlet("x+")
    return system, region, ["x-"], ["x+"]


def t_junction(system):
    # A parent vessel along x from the x- face that splits into two daughters reaching the y-
    # and y+ faces (at 0.9 pi, their ends' centres on the faces).
    region = cf.shapes.Bifurcation(center=(28, 28, 9), axis=(1, 0, 0), spread=(0, 1, 0), parent_radius=7.0,
                                   daughter_radius=7.0, angle=0.9 * np.pi, parent_length=28.0,
                                   daughter_length=28.0 / np.cos(0.05 * np.pi))
    system.lb.add_boundary(region)
    return region


def lattice(box):
    system = cf.System(box_l=box, time_step=1.0, periodic=(False, False, False))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    return system


def t_junction_system():
    # A bifurcation: fed at the parent's face x-, emptied at both daughters' faces.
    system = lattice([40, 56, 18])
    region = t_junction(system)
    system.lb.add_inlet("x-", pipe_inlet_profile((0, 28, 9), (1, 0, 0), 7.0, 0.015))
    system.lb.add_outlet("y-")
    system.lb.add_outlet("y+")
    return system, region, ["x-"], ["y-", "y+"]


def confluence_system():
    # The same vessel with the flow reversed, a confluence: two inlets (y- and y+, each with its
    # own reservoir) merge into the parent, emptied at x-.
    system = lattice([40, 56, 18])
    region = t_junction(system)
    for face, end, sign in (("y-", 0.0, -1.0), ("y+", 56.0, 1.0)):
        # Inflow along the daughter, towards the junction.
        direction = np.array([-np.sin(0.05 * np.pi), -sign * np.cos(0.05 * np.pi), 0.0])
        centre = (28 + 28.0 * np.sin(0.05 * np.pi) / np.cos(0.05 * np.pi), end, 9)
        system.lb.add_inlet(face, pipe_inlet_profile(centre, direction, 7.0, 0.015))
    system.lb.add_outlet("x-")
    return system, region, ["y-", "y+"], ["x-"]


@pytest.mark.parametrize("vessel", [channel_system, t_junction_system, confluence_system])
def test_cells_enter_clear_of_walls_and_cells_in_a_channel_a_bifurcation_and_a_confluence(vessel):
    system, region, inlets, outlets = vessel()
    system.repulsion = cf.interactions.SoftRepulsion(strength=0.005, cutoff=1.0)
    species = capsule_species(radius=2.5)
    feeding = suspensions.Feeding(species, hematocrit=0.15, inlets=inlets, outlets=outlets, check_every=20,
                                  region=region, seed=3)
    system.feeding = feeding
    seen = 0
    for _ in range(60):
        system.integrator.run(20, progress=False)
        new_records = feeding.inserted[seen:]
        new = [r["cell"] for r in new_records]
        seen = len(feeding.inserted)
        for index in new:
            # Just inserted: at least the gap (half a lattice spacing) from the vessel's exact
            # wall and inside the inlet's zone, and no other cell's node closer than the gap.
            x = np.asarray(system.cells[index].positions)
            assert min(region.signed_distance(tuple(p)) for p in x) >= 0.5 - 1e-9
            face = next(r["inlet"] for r in new_records if r["cell"] == index)
            axis, side = system.lb._face(face, "test")
            depth = x[:, axis] if side == 0 else system.box_l[axis] - x[:, axis]
            assert depth.min() >= feeding.insertion_depth - 1e-9
            for j, other in enumerate(system.cells):
                if j != index:
                    d = np.linalg.norm(np.asarray(other.positions)[:, None, :] - x[None, :, :], axis=-1)
                    assert d.min() >= 0.5 - 1e-9
    assert len(feeding.inserted) >= 4  # in 1200 steps (measured: 15, 5 and 10)
    # Every inlet fed (a confluence: both).
    assert {r["inlet"] for r in feeding.inserted} == set(inlets)
    assert feeding.outlets == [system.lb._face(f, "test") for f in outlets]


def test_bad_requests_name_the_parameter():
    species = capsule_species()
    with pytest.raises(ValueError, match="hematocrit = 1.5 is not allowed"):
        suspensions.Feeding(species, hematocrit=1.5)
    with pytest.raises(ValueError, match="check_every = 0 is not allowed"):
        suspensions.Feeding(species, hematocrit=0.2, check_every=0)
    with pytest.raises(ValueError, match="inlets = 'x-' is not allowed"):
        suspensions.Feeding(species, hematocrit=0.2, inlets="x-")
    with pytest.raises(ValueError, match="reservoir_length = -1 is not allowed"):
        suspensions.Feeding(species, hematocrit=0.2, reservoir_length=-1)
    with pytest.raises(ValueError, match="species = "):
        suspensions.Feeding([], hematocrit=0.2)
    system = cf.System(box_l=[40, 22, 22], time_step=1.0, periodic=(False, True, True))
    with pytest.raises(ValueError, match="needs the LB fluid"):
        system.feeding = suspensions.Feeding(species, hematocrit=0.2)
    system = open_pipe(length=40)
    with pytest.raises(ValueError, match="reservoir_length <= "):
        system.feeding = suspensions.Feeding(species, hematocrit=0.2, reservoir_length=30)
    with pytest.raises(ValueError, match="inlets face 'x\\+' is not allowed; allowed: the LB's inlet faces"):
        system.feeding = suspensions.Feeding(species, hematocrit=0.2, inlets=["x+"])
    with pytest.raises(ValueError, match="allowed: None or a cortexflow.suspensions.Feeding"):
        system.feeding = "feed"
    closed = cf.System(box_l=[40, 22, 22], time_step=1.0, periodic=(False, True, True))
    closed.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    closed.lb.add_inlet("x-", (0.01, 0, 0))
    with pytest.raises(ValueError, match="the fluid has no outlet"):
        closed.feeding = suspensions.Feeding(species, hematocrit=0.2)
    backwards = cf.System(box_l=[40, 22, 22], time_step=1.0, periodic=(False, True, True))
    backwards.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    backwards.lb.add_inlet("x-", (-0.01, 0, 0))
    backwards.lb.add_outlet("x+")
    with pytest.raises(ValueError, match="allowed: an inlet with inflow"):
        backwards.feeding = suspensions.Feeding(species, hematocrit=0.2)


FED_SCENE = """
[box]
size = [48, 18, 18]
periodic = [false, true, true]
seed = 1

[fluid]
viscosity = 0.16666666666666666
density = 1.0

[[boundaries]]
type = "pipe"
center = [0, 9, 9]
axis = [1, 0, 0]
radius = 8.0

[[inlets]]
face = "x-"
profile = "pipe"
center = [0, 9, 9]
axis = [1, 0, 0]
radius = 8.0
mean_velocity = 0.02

[[outlets]]
face = "x+"

[repulsion]
strength = 0.005
cutoff = 1.0

[feeding]
hematocrit = 0.15
seed = 2

[[feeding.species]]
fraction = 1.0
mesh = { type = "icosphere", radius = 2.5, subdivisions = 2 }
interactions = [
  { type = "skalak", shear_modulus = 0.02, area_dilation = 2.0 },
  { type = "helfrich_bending", bending_modulus = 0.02 },
]

[run]
steps = 1000

[output.checkpoint]
every = 500
"""


def test_a_fed_scene_restarts_bit_for_bit(tmp_path):
    # The cells fed in before the checkpoint are added again from its record (species, position,
    # rotation), the conveyors go on from their stored state: the continued run feeds the same
    # cells at the same places and ends where the uninterrupted one does, bit for bit.
    from test_scenes import cli, read_checkpoint, run_whole_and_restarted

    scene = tmp_path / "fed.toml"
    scene.write_text(FED_SCENE)
    half, whole, rest = run_whole_and_restarted(scene, tmp_path, 1000)
    fed_before = len(read_checkpoint(half)[1])
    whole_feeding, rest_feeding = (feeding_state(path) for path in (whole, rest))
    whole, rest = read_checkpoint(whole), read_checkpoint(rest)
    assert 0 < fed_before < len(whole[1])  # cells came in before and after the checkpoint
    assert np.array_equal(whole[0], rest[0])  # populations
    assert len(whole[1]) == len(rest[1]) and all(np.array_equal(a, b) for a, b in zip(whole[1], rest[1]))
    assert np.array_equal(whole_feeding, rest_feeding)  # the feeding's records and conveyors
    # A scene without the [feeding] cannot continue a fed run.
    plain = tmp_path / "plain.toml"
    plain.write_text(FED_SCENE.split("[feeding]")[0] + "[run]\nsteps = 1000\n")
    result = cli("run", plain, "--out", tmp_path / "plain", "--restart", half, "--no-progress")
    assert result.returncode != 0 and "feeding" in result.stderr


def test_a_fed_scene_restarts_bit_for_bit_while_cells_grow(tmp_path):
    # Cells that entered shrunk and still grow at the checkpoint: replayed at full size, their
    # reference and targets are scaled back to where they had grown, and the run goes on bit
    # for bit.
    import json

    from cortexflow.scenes import checkpoint
    from test_scenes import read_checkpoint, run_whole_and_restarted

    scene = tmp_path / "fed.toml"
    scene.write_text(FED_SCENE.replace("hematocrit = 0.15", "hematocrit = 0.25\nsmallest_scale = 0.55\n"
                                                           "growth_steps = 5000"))
    half, whole, rest = run_whole_and_restarted(scene, tmp_path, 2000)
    state = json.loads(checkpoint._unpack_text(feeding_state(half)))
    assert state["growing"], "no cell grew at the checkpoint"
    whole_feeding, rest_feeding = (feeding_state(path) for path in (whole, rest))
    whole, rest = read_checkpoint(whole), read_checkpoint(rest)
    assert np.array_equal(whole[0], rest[0])  # populations
    assert len(whole[1]) == len(rest[1]) and all(np.array_equal(a, b) for a, b in zip(whole[1], rest[1]))
    assert np.array_equal(whole_feeding, rest_feeding)


def feeding_state(path):
    f = cf._core.Hdf5File(str(path), cf._core.Hdf5Mode.read)
    try:
        return f.read_int("/feeding/state")
    finally:
        f.close()


def test_consistency_of_the_species_and_the_check_interval_is_checked():
    with pytest.raises(ValueError, match="hematocrit is given but no species has a fraction"):
        suspensions.Feeding([suspensions.Species(cf.meshes.icosphere(3.5, 2), count=2)], hematocrit=0.2)
    halves = capsule_species(fraction=0.5)
    with pytest.raises(ValueError, match="fractions add up to 0.5"):
        suspensions.Feeding(halves, hematocrit=0.2)
    system = open_pipe()
    # A check may move the reservoir on by at most its length: four cell diameters, 28, at up to
    # three times the peak inflow of 0.0299 (the profile's peak on the face nodes): 312 steps.
    with pytest.raises(ValueError, match="check_every = 400 is not allowed for inlet x-.*check_every <= 312"):
        system.feeding = suspensions.Feeding(capsule_species(), hematocrit=0.2, check_every=400)


def test_a_rare_species_comes_in_at_its_rate_and_tethered_cells_stay():
    system = open_pipe()
    mesh = cf.meshes.icosphere(3.5, 2)
    # 0.03 of the hematocrit: 0.31 cells per reservoir length, which rounding per copy would
    # never bring; copy k brings floor((k+1) x) - floor(k x).
    species = [suspensions.Species(mesh, fraction=0.97), suspensions.Species(cf.meshes.icosphere(3.5, 2), fraction=0.03)]
    feeding = suspensions.Feeding(species, hematocrit=0.2, seed=4)
    system.feeding = feeding
    reservoir = feeding.reservoirs[0]
    rare = reservoir.expected[1]
    assert 0 < rare < 0.5
    reservoir.offset = 9.5 * reservoir.length
    reservoir.pack_due_copies(feeding, feeding._seed(0))
    assert reservoir.copies == 10
    assert sum(1 for entry in reservoir.pending if entry[1] == 1) == math.floor(10 * rare)
    # Next to the outlet: a free cell is taken out and recorded, a tethered one stays.
    free = system.cells.add(mesh, position=(75, 11, 6.5))
    held = system.cells.add(mesh, position=(75, 11, 15.5))
    held.add(cf.interactions.Tether(list(range(held.node_count)), stiffness=1e-3))
    del free
    feeding(system)
    assert [r["cell"] for r in feeding.removed] == [0] and feeding.removed[0]["outlet"] == "x+"
    assert "tether" in system.cells[0].interaction_names


def test_more_bad_requests_name_the_parameter():
    species = capsule_species()
    with pytest.raises(ValueError, match="outlet_margin = -1 is not allowed"):
        suspensions.Feeding(species, hematocrit=0.2, outlet_margin=-1)
    with pytest.raises(ValueError, match="insertion_depth = 0 is not allowed"):
        suspensions.Feeding(species, hematocrit=0.2, insertion_depth=0)
    for value in (0.2, 1.5, True):
        with pytest.raises(ValueError, match="smallest_scale = .* is not allowed; allowed: 0.3 <= smallest_scale <= 1"):
            suspensions.Feeding(species, hematocrit=0.2, smallest_scale=value)
    with pytest.raises(ValueError, match="growth_steps = 0 is not allowed; allowed: an integer >= 1"):
        suspensions.Feeding(species, hematocrit=0.2, growth_steps=0)
    system = open_pipe()
    with pytest.raises(ValueError, match="face = 'q-' is not allowed"):
        system.feeding = suspensions.Feeding(species, hematocrit=0.2, inlets=["q-"])
    with pytest.raises(ValueError, match="the species would bring no cells"):
        system.feeding = suspensions.Feeding([suspensions.Species(cf.meshes.icosphere(3.5, 2), count=0)],
                                             hematocrit=None)
    assert system.feeding is None  # a refused feeding is not attached


def reference_volume(cell):
    # The volume the reference shape encloses (divergence theorem over its triangles).
    x = np.asarray(cell.reference_positions, dtype=float)[np.asarray(cell.mesh.triangles)]
    return float(np.einsum("ij,ij->i", x[:, 0], np.cross(x[:, 1], x[:, 2])).sum()) / 6.0


def test_a_cell_scaled_with_its_reference_stays_stress_free_and_its_targets_scale():
    # A capsule drawn towards its centre by 0.7 with its reference scaled alike is a smaller
    # stress-free capsule: no elastic, volume or area energy (round-off), the bending energy of
    # the sphere unchanged (scale-free: 8 pi kappa on a sphere, discretised). Grown back to full
    # size (1 / 0.7) with the nodes left small: the energies of the full capsule compressed to 0.7.
    system = cf.System(box_l=[20, 20, 20], time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(4.0, 2), position=(10, 10, 10))
    for interaction in (cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=2.0),
                        cf.interactions.HelfrichBending(bending_modulus=1e-3),
                        cf.interactions.VolumeConservation(modulus=0.1),
                        cf.interactions.AreaConservation(global_modulus=0.1, local_modulus=0.1)):
        cell.add(interaction)
    full, relaxed = cell.volume(), cell.energies()
    centre = cell.positions.mean(axis=0)
    cell.positions = centre + 0.7 * (cell.positions - centre)
    compressed = cell.energies()
    assert compressed["volume_conservation"] > 0 and compressed["skalak"] > 0 and compressed["area_conservation"] > 0
    cell._scale_reference(0.7)
    assert reference_volume(cell) == pytest.approx(0.7 ** 3 * full, rel=1e-12)
    small = cell.energies()
    for name in ("skalak", "volume_conservation", "area_conservation"):
        assert abs(small[name]) < 1e-12 * compressed[name]
    assert small["helfrich_bending"] == pytest.approx(relaxed["helfrich_bending"], rel=1e-12)
    cell._scale_reference(1 / 0.7)
    for name, value in cell.energies().items():
        assert value == pytest.approx(compressed[name], rel=1e-9)
    with pytest.raises(ValueError, match="scale factor"):
        cell._scale_reference(0.0)


def test_cells_whose_place_is_taken_enter_shrunk_and_grow_back():
    # At 0.25 in the test pipe (2.9 cell diameters) the reservoir's places are often taken by
    # the slow cells behind the inlet (73 random placements and 24 dropped cells in 12000 steps
    # without shrinking, doc/suspensions.md). With smallest_scale the cells enter there as
    # smaller stress-free cells and grow back to full size: their reference encloses scale^3
    # of the full volume while they grow, the full volume once grown.
    system = open_pipe()
    feeding = suspensions.Feeding(capsule_species(), hematocrit=0.25, check_every=20, seed=1, smallest_scale=0.55,
                                  growth_steps=400)
    system.feeding = feeding
    system.integrator.run(3000, progress=False)
    shrunk = [r for r in feeding.inserted if r["scale"] < 1.0]
    assert shrunk, "no place was taken"
    assert all(0.55 <= r["scale"] <= 0.85 for r in shrunk)
    volume = capsule_species()[0].volume
    for r in shrunk:  # entered as the smaller cell
        assert r["volume"] == pytest.approx(r["scale"] ** 3 * volume, rel=0.02)
    growing = dict(feeding.growing(system))
    assert len(growing) < len(shrunk)  # some grew back already
    for k, cell in enumerate(system.cells):
        assert reference_volume(cell) == pytest.approx(growing.get(k, 1.0) ** 3 * volume, rel=1e-9)
    assert np.all(np.isfinite(np.concatenate([c.positions for c in system.cells])))
    # The zone counts a growing cell at the volume it grows to.
    assert feeding.inlet_hematocrit(system)[0] == pytest.approx(feeding.samples[-1]["hematocrit"][0])
