"""Hard cases that must stay stable, or stop with a clear message (never silently)."""

import warnings

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.analysis import poiseuille


@pytest.mark.parametrize("collision", ["mrt", "trt"])
def test_relaxation_time_just_above_one_half_stays_finite_and_converges(collision):
    # tau_lb = 0.5 + 1e-3 (nu_lb = 3.3e-4) in a driven channel of width 4 with noise on the
    # initial state: 20 000 steps are four diffusion times across the channel, the profile is
    # within 3 % of the exact one (exp(-4) = 2 % left of the transient) and still approaching.
    width = 4
    ny = width + 2
    nu = 1e-3 / 3
    system = cf.System(box_l=[8, ny, 8], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=nu, collision=collision, ext_force_density=(1e-7, 0, 0))
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(ny - 1.0)))
    rng = np.random.default_rng(0)
    lb.velocity = rng.uniform(-1e-4, 1e-4, size=(8, ny, 8, 3))
    y = np.arange(ny) + 0.5
    fluid = ~lb.boundary_mask[0, :, 0]
    exact = poiseuille.plane_profile(y, 1.0, ny - 1.0, 1e-7, 1.0, nu)[fluid]
    errors = []
    for _ in range(4):
        system.integrator.run(5000)
        profile = lb.velocity[..., 0].mean(axis=(0, 2))[fluid]
        assert np.all(np.isfinite(lb.velocity))
        errors.append(poiseuille.relative_l2_error(profile, exact))
    assert errors[-1] < 0.03
    assert errors[-1] < errors[0]


def test_mach_above_0_1_warns_once():
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    lb.velocity = (0.1, 0, 0)  # Mach 0.17
    with pytest.warns(RuntimeWarning, match=r"Mach number reached 0.17\d* > 0.1 by step 100"):
        system.integrator.run(200)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        system.integrator.run(200)  # no second warning
    assert lb.peak_mach == pytest.approx(0.1 * np.sqrt(3), rel=1e-6)


def test_past_the_hard_limit_the_run_stops_with_peak_velocity_and_step():
    system = cf.System(box_l=[2, 2, 2], time_step=0.25)
    lb = cf.LBFluid(agrid=0.5, tau=0.25, kinematic_viscosity=0.5)  # physical = 2 x lattice speed
    system.lb = lb
    lb.velocity = (1.3, 0, 0)  # lattice 0.65: Mach 1.13
    with pytest.raises(RuntimeError, match=r"by step 100: peak velocity 1.3\d* \(lattice 0.65\d*, "
                                           r"Mach 1.12\d* >= 1\) at node"):
        system.integrator.run(100)


def test_nan_in_the_fluid_stops_at_the_next_check_with_the_location():
    system = cf.System(box_l=[6, 5, 4], time_step=1.0)
    lb = cf.LBFluid()
    system.lb = lb
    velocity = np.zeros((6, 5, 4, 3))
    lb.velocity = velocity
    system.integrator.run(50)
    # Inject a NaN through the force field (bypassing the input checks is not possible from
    # Python, so a force field entry that overflows to inf does it).
    field = np.zeros((6, 5, 4, 3))
    field[3, 2, 1, 0] = 1e308
    lb.force_density = field
    with pytest.raises(RuntimeError, match=r"by step 100: non-finite or non-positive density at node"):
        system.integrator.run(100)


def test_a_membrane_node_that_moves_half_a_lattice_spacing_stops_the_run_with_cell_node_and_step():
    # A very stiff capsule squeezed to 80 % of its size: the restoring force drives the nodes
    # faster than half a lattice spacing per step. The run must stop before moving them, naming
    # the cell, the node and the step, and leave the last positions in place.
    system = cf.System(box_l=[24, 24, 24], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    cell = system.cells.add(cf.meshes.icosphere(6.0, 2), position=(12, 12, 12))
    cell.add(cf.interactions.NeoHookean(shear_modulus=50.0))
    cell.positions = 12 + (cell.positions - 12) * 0.8
    before = cell.positions
    with pytest.raises(RuntimeError, match=r"IBM: node \d+ of cell 0 would move by .* in step 1"):
        system.integrator.run(10)
    np.testing.assert_array_equal(cell.positions, before)


def test_a_soft_capsule_in_the_same_setting_runs():
    # The same squeeze with a modulus 1000 times smaller relaxes smoothly (the error above is
    # the time-step limit of the explicit coupling, not a false alarm).
    system = cf.System(box_l=[24, 24, 24], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    cell = system.cells.add(cf.meshes.icosphere(6.0, 2), position=(12, 12, 12))
    cell.add(cf.interactions.NeoHookean(shear_modulus=0.05))
    cell.positions = 12 + (cell.positions - 12) * 0.8
    squeezed = cell.volume()
    system.integrator.run(200)
    assert np.all(np.isfinite(cell.positions))
    assert cell.volume() > 1.1 * squeezed  # it re-expands (measured: by 13 % in 200 steps)


def test_a_membrane_about_to_invert_stops_the_run_with_cell_edge_and_step():
    # One node moved past its neighbour along the surface: the triangles between them flip
    # over (173 degrees against their neighbours). The check (every 100 steps) stops the run
    # and names the fold; the intact mesh folds by 11 degrees at most.
    system = cf.System(box_l=[24, 24, 24], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    mesh = cf.meshes.icosphere(6.0, 2)
    cell = system.cells.add(mesh, position=(12, 12, 12))
    cell.add(cf.interactions.NeoHookean(shear_modulus=1e-4))
    assert np.degrees(cell.sharpest_fold()[1]) < 15
    p = cell.positions
    neighbour = mesh.one_ring(0)[0]
    p[0] = p[0] + 2.0 * (p[neighbour] - p[0])
    cell.positions = p
    with pytest.raises(RuntimeError, match=r"membrane: cell 0 folds by [0-9.]+ degrees \(> 150\) "
                                           r"across the edge of nodes \d+ and \d+ .* by step 100"):
        system.integrator.run(300)
    assert "membrane_check" in system.effects()


def stiff_capsule(shear_modulus, substeps, steps=2000, radius=5.0):
    size = int(6 * radius)
    system = cf.System(box_l=[size, size, size], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0)
    system.lb = lb
    u = 0.02
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0), velocity=(-u, 0, 0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(size - 1.0)), velocity=(u, 0, 0))
    cell = system.cells.add(cf.meshes.icosphere(radius, 3), position=(size / 2,) * 3)
    cell.add(cf.interactions.NeoHookean(shear_modulus=shear_modulus))
    system.membrane_substeps = substeps
    system.integrator.run(steps)
    return cell.taylor_deformation(plane=(0, 1))[0]


def test_membrane_substeps_make_a_stiff_capsule_stable_that_fails_explicitly():
    # A neo-Hookean capsule (a = 5, 642 nodes) in shear with G_s = 1.1 (lattice units; Ca =
    # 2e-4): the explicit coupling overshoots within 100 steps and the run stops (a node moving
    # half a lattice spacing); with 4 membrane sub-steps it runs, and its small deformation is
    # that of a softer capsule scaled by the modulus (D is proportional to Ca at small Ca:
    # measured 0.0028 against 0.0061 * 0.5 / 1.1 = 0.00277; 5 % allows for the nonlinearity
    # left at D = 0.006). Sub-stepping moves the explicit limit from about G_s = 0.9 to 1.2 here.
    with pytest.raises(RuntimeError, match="sub-step the membrane"):
        stiff_capsule(1.1, 1)
    stiff = stiff_capsule(1.1, 4)
    soft = stiff_capsule(0.5, 1)
    assert stiff == pytest.approx(soft * 0.5 / 1.1, rel=0.05)


def test_membrane_substeps_are_validated():
    system = cf.System(box_l=[10] * 3, time_step=1.0)
    assert system.membrane_substeps == 1
    for bad in (0, 1001, 2.5, True):
        with pytest.raises(ValueError, match="membrane_substeps"):
            system.membrane_substeps = bad
