"""The LBFluid Python API: fields as NumPy arrays, setting velocity, force fields, masks."""

import numpy as np
import pytest

import cortexflow as cf


@pytest.fixture
def periodic_fluid():
    system = cf.System(box_l=[6, 5, 4], time_step=1.0)
    lb = cf.LBFluid(density=1.2, kinematic_viscosity=0.1)
    system.lb = lb
    return system, lb


def test_fields_have_the_documented_shapes(periodic_fluid):
    _, lb = periodic_fluid
    assert tuple(lb.shape) == (6, 5, 4)
    assert lb.velocity.shape == (6, 5, 4, 3)
    assert lb.density.shape == (6, 5, 4)
    assert lb.boundary_mask.shape == (6, 5, 4) and lb.boundary_mask.dtype == bool
    assert np.allclose(lb.density, 1.2)
    assert np.allclose(lb.velocity, 0.0)


def test_get_params_returns_the_construction_parameters():
    lb = cf.LBFluid(agrid=0.5, tau=0.1, density=2.0, kinematic_viscosity=0.3, collision="bgk",
                    ext_force_density=(1, 2, 3))
    params = lb.get_params()
    assert params["agrid"] == 0.5 and params["tau"] == 0.1 and params["collision"] == "bgk"
    assert params["ext_force_density"] == [1, 2, 3] or tuple(params["ext_force_density"]) == (1, 2, 3)
    # tau_lb = 3 nu tau / agrid^2 + 1/2
    assert lb.relaxation_time == pytest.approx(3 * 0.3 * 0.1 / 0.25 + 0.5)


def test_assigned_velocity_is_read_back(periodic_fluid):
    _, lb = periodic_fluid
    rng = np.random.default_rng(1)
    u = rng.uniform(-0.02, 0.02, size=(6, 5, 4, 3))
    lb.velocity = u
    assert np.allclose(lb.velocity, u, atol=1e-15)
    assert np.allclose(lb.density, 1.2, atol=1e-15)


def test_assigned_velocity_accounts_for_the_half_force(periodic_fluid):
    _, lb = periodic_fluid
    lb.ext_force_density = (1e-3, 0, 0)
    lb.velocity = (0.01, 0.0, 0.0)  # broadcast to every node
    assert np.allclose(lb.velocity[..., 0], 0.01, atol=1e-15)


def test_uniform_velocity_is_advected_unchanged_in_a_periodic_box(periodic_fluid):
    system, lb = periodic_fluid
    lb.velocity = (0.01, -0.02, 0.005)
    system.integrator.run(20)
    assert np.allclose(lb.velocity, (0.01, -0.02, 0.005), atol=1e-14)


def test_velocity_and_force_units_follow_agrid_and_tau():
    # u_lattice = u tau / agrid; f_lattice = f tau^2 / agrid. A uniform force in a periodic box
    # accelerates every node by f / rho per unit time, whatever the units.
    system = cf.System(box_l=[2.0, 2.0, 2.0], time_step=0.05)
    lb = cf.LBFluid(agrid=0.5, tau=0.05, density=2.0, kinematic_viscosity=0.5,
                    ext_force_density=(0.4, 0, 0))
    system.lb = lb
    system.integrator.run(10)
    # After t = 0.5 (plus the half step of the half-force correction): u = f/rho (t + tau/2).
    expected = 0.4 / 2.0 * (0.5 + 0.025)
    assert np.allclose(lb.velocity[..., 0], expected, rtol=1e-12)
    mass = lb.total_mass()
    assert mass == pytest.approx(2.0 * 8.0, rel=1e-14)  # rho * box volume


def test_force_density_field_acts_and_switches_off():
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    field = np.zeros((4, 4, 4, 3))
    field[..., 1] = 1e-4
    lb.force_density = field
    assert lb.has_force_density_field
    assert np.allclose(lb.force_density, field)
    p0 = np.array(lb.total_momentum())
    system.integrator.run(10)
    gained = np.array(lb.total_momentum()) - p0
    # Exact up to round-off of the 64-node sums (relative 1e-12).
    assert gained == pytest.approx([0.0, 1e-4 * 64 * 10, 0.0], rel=1e-12, abs=1e-15)
    lb.force_density = None
    assert not lb.has_force_density_field
    assert np.allclose(lb.force_density, 0.0)


def test_boundary_mask_marks_the_wall_layers():
    system = cf.System(box_l=[3, 10, 3], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=2.0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-9.0))
    mask = lb.boundary_mask[0, :, 0]
    assert mask.tolist() == [True, True] + [False] * 7 + [True]
    assert lb.fluid_node_count == 3 * 7 * 3
    assert np.all(lb.velocity[lb.boundary_mask] == 0.0)


def test_pipe_boundary_is_a_disc():
    system = cf.System(box_l=[12, 12, 2], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    lb.add_boundary(cf.shapes.Pipe(center=(6, 6, 0), axis=(0, 0, 1), radius=4.0))
    x = np.arange(12) + 0.5
    r = np.hypot(x[:, None] - 6, x[None, :] - 6)
    assert np.array_equal(lb.boundary_mask[:, :, 0], r > 4.0)


def test_boundaries_given_before_attaching_are_applied():
    lb = cf.LBFluid()
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    system = cf.System(box_l=[3, 6, 3], time_step=1.0)
    system.lb = lb
    assert lb.boundary_mask[0, :, 0].tolist() == [True] + [False] * 5
    assert len(lb.boundaries) == 1


def test_non_periodic_axis_is_a_wall_at_the_box_face():
    # Non-periodic y: the box faces y = 0 and y = L are halfway walls; Poiseuille follows.
    system = cf.System(box_l=[1, 12, 1], time_step=1.0, periodic=(True, False, True))
    lb = cf.LBFluid(ext_force_density=(1e-6, 0, 0))
    system.lb = lb
    system.integrator.run_until_steady(tolerance=1e-11, check_every=200)
    y = np.arange(12) + 0.5
    analytic = 1e-6 / (2 / 6) * y * (12 - y)
    # TRT with Lambda = 3/16 is exact for this flow (see the validation suite): round-off only.
    assert np.allclose(lb.velocity[0, :, 0, 0], analytic, rtol=1e-8)


def test_results_do_not_depend_on_the_thread_count():
    # Every node's update is the same arithmetic whatever thread does it: bit-identical.
    def run(threads):
        cf.set_num_threads(threads)
        system = cf.System(box_l=[10, 12, 9], time_step=1.0)
        lb = cf.LBFluid(kinematic_viscosity=0.05, ext_force_density=(1e-5, 2e-6, 0))
        system.lb = lb
        lb.add_boundary(cf.shapes.Pipe(center=(5, 6, 0), axis=(0, 0, 1), radius=4.5))
        rng = np.random.default_rng(3)
        lb.velocity = rng.uniform(-1e-3, 1e-3, size=(10, 12, 9, 3))
        system.integrator.run(150)
        return lb.velocity, lb.density

    before = cf.get_num_threads()
    try:
        one, two = run(1), run(2)
    finally:
        cf.set_num_threads(before)
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1])


def test_mrt_defaults_and_parameters():
    lb = cf.LBFluid(collision="mrt", kinematic_viscosity=0.1)
    params = lb.get_params()
    tau = 3 * 0.1 + 0.5
    assert params["gamma_shear"] == pytest.approx(1 - 1 / tau)
    # Odd kinetic modes: TRT's odd rate for Lambda = 3/16; bulk as shear; even kinetic: 0.
    assert params["gamma_odd"] == pytest.approx(1 - 1 / ((3 / 16) / (tau - 0.5) + 0.5))
    assert params["gamma_bulk"] == pytest.approx(params["gamma_shear"])
    assert params["gamma_even"] == 0.0
    assert lb.bulk_viscosity == pytest.approx(2 / 3 * 0.1)
    assert cf.LBFluid(collision="mrt", gamma_bulk=0.0).bulk_viscosity == pytest.approx(1 / 9)
    # gamma_shear alone sets the viscosity.
    assert cf.LBFluid(collision="mrt", gamma_shear=0.2).kinematic_viscosity == pytest.approx(0.25)


def test_boundary_mask_from_numpy():
    system = cf.System(box_l=[6, 6, 6], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    mask = np.zeros((6, 6, 6), dtype=bool)
    mask[2:4, 2:4, :] = True
    lb.add_boundary_mask(mask)
    assert np.array_equal(lb.boundary_mask, mask)
    lb.add_boundary(cf.shapes.Wall(normal=(1, 0, 0), dist=1.0))
    expected = mask.copy()
    expected[0] = True
    assert np.array_equal(lb.boundary_mask, expected)


def test_obstacles_and_combinations_voxelize_as_their_distances_say():
    system = cf.System(box_l=[12, 12, 12], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    sphere = cf.shapes.Sphere(center=(6, 6, 6), radius=3.0)
    hole = cf.shapes.Cylinder(center=(6, 6, 6), axis=(0, 0, 1), radius=1.5)
    box = cf.shapes.Box(lower=(0, 0, 0), upper=(2, 12, 12))
    lb.add_boundary(cf.shapes.Union([cf.shapes.Difference(sphere, hole), box]))
    x = np.arange(12) + 0.5
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    in_sphere = (X - 6) ** 2 + (Y - 6) ** 2 + (Z - 6) ** 2 < 9
    in_hole = (X - 6) ** 2 + (Y - 6) ** 2 < 1.5**2
    in_box = X < 2
    assert np.array_equal(lb.boundary_mask, (in_sphere & ~in_hole) | in_box)
    inverse = cf.shapes.Inverse(sphere)
    assert inverse.signed_distance((6, 6, 6)) == pytest.approx(3.0)


def test_bifurcation_mask_has_one_inlet_and_two_outlets():
    system = cf.System(box_l=[40, 40, 8], time_step=1.0, periodic=(False, False, True))
    lb = cf.LBFluid()
    system.lb = lb
    vessel = cf.shapes.Bifurcation(center=(16, 20, 4), axis=(1, 0, 0), spread=(0, 1, 0),
                                   parent_radius=5.0, daughter_radius=4.0, angle=np.pi / 2,
                                   parent_length=16.0, daughter_length=30.0 * 2**0.5 / 2)
    lb.add_boundary(vessel)
    fluid = ~lb.boundary_mask
    # Inlet face x = 0: one disc of radius 5 around y = 20; outlet faces y = 0 and y = 40 hold
    # the daughters (at 45 degrees they reach y = 20 +- 15 at x = 31).
    assert fluid[0, 15:25, 4].all() and not fluid[0, :14, 4].any()
    assert fluid[31, 4, 4] or fluid[31, 5, 4]
    assert fluid[31, 35, 4] or fluid[31, 34, 4]
    assert not fluid[39, 20, 4]  # between the daughters
    assert len(vessel.ends) == 3


def test_noise_is_reproducible_and_off_without_kT():
    def field(seed, threads=2, kT=1e-4):
        cf.set_num_threads(threads)
        system = cf.System(box_l=[6, 5, 7], time_step=1.0, seed=seed)
        lb = cf.LBFluid(collision="mrt", kT=kT)
        system.lb = lb
        system.integrator.run(20)
        return lb.velocity, lb.random_numbers_drawn

    before = cf.get_num_threads()
    try:
        a, drawn = field(1)
        b, _ = field(1, threads=1)
        c, _ = field(2)
        quiet, none_drawn = field(1, kT=0.0)
    finally:
        cf.set_num_threads(before)
    assert np.array_equal(a, b)  # keyed by (seed, step, node): no dependence on threads
    assert not np.array_equal(a, c)
    assert drawn == 16 * 6 * 5 * 7 * 20
    assert none_drawn == 0 and not quiet.any()
    lb = cf.LBFluid(collision="mrt", kT=1e-4, seed=99)
    cf.System(box_l=[4, 4, 4], time_step=1.0, seed=5).lb = lb
    assert lb.get_params()["seed"] == 99
