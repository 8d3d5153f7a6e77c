"""Immersed-boundary coupling: tracers move with a uniform flow exactly, spreading conserves
total force and torque, interpolation of a linear velocity field is exact, for every kernel
(all three satisfy the zeroth and first moment conditions of Peskin 2002)."""

import numpy as np
import pytest

import cortexflow as cf

KERNELS = ["2-point", "3-point", "4-point"]


def fluid_with_cell(kernel, box=16, position=(8.2, 7.9, 8.3), radius=3.0):
    system = cf.System(box_l=[box] * 3, time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    system.lb = lb
    system.ibm_kernel = kernel
    cell = system.cells.add(cf.meshes.icosphere(radius, 2), position=position)
    return system, lb, cell


@pytest.mark.parametrize("kernel", KERNELS)
def test_tracers_move_with_a_uniform_flow_exactly(kernel):
    system, lb, cell = fluid_with_cell(kernel)
    u = np.array([0.01, 0.002, -0.003])
    lb.velocity = u
    x0 = cell.positions
    system.integrator.run(50)
    assert system.effects()[:2] == ["membrane_forces", "ibm_spread"]
    assert "ibm_advect" in system.effects()
    # Round-off only: 50 steps of x += u tau.
    np.testing.assert_allclose(cell.positions - x0, 50 * np.broadcast_to(u, x0.shape), rtol=0,
                               atol=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
def test_spreading_conserves_force_and_torque(kernel):
    system, lb, cell = fluid_with_cell(kernel)
    rng = np.random.default_rng(2)
    forces = rng.normal(size=(cell.node_count, 3))
    nodes = rng.choice(cell.node_count, size=20, replace=False)
    for n in nodes:
        cell.add_force([int(n)], tuple(forces[n]))
    system.compute_forces()
    system._core._spread_cell_forces()
    field = lb.force_density  # per node, force per volume (agrid = 1)
    total = cell.forces.sum(axis=0)
    np.testing.assert_allclose(field.sum(axis=(0, 1, 2)), total, rtol=1e-12, atol=1e-12)
    grid = (np.stack(np.meshgrid(*[np.arange(16) + 0.5] * 3, indexing="ij"), axis=-1))
    torque_lattice = np.cross(grid, field).sum(axis=(0, 1, 2))
    torque_cell = np.cross(cell.positions, cell.forces).sum(axis=0)
    np.testing.assert_allclose(torque_lattice, torque_cell, rtol=0, atol=1e-11)


@pytest.mark.parametrize("kernel", KERNELS)
def test_interpolation_of_a_linear_field_is_exact(kernel):
    system, lb, cell = fluid_with_cell(kernel)
    a = np.array([[0.0, 1e-3, -2e-3], [3e-4, 0.0, 1e-3], [-1e-3, 5e-4, 2e-4]])
    b = np.array([0.01, -0.02, 0.005])
    grid = np.stack(np.meshgrid(*[np.arange(16) + 0.5] * 3, indexing="ij"), axis=-1)
    lb.velocity = grid @ a.T + b  # linear wherever the cell's kernel support reaches
    u = system._core._fluid_velocity_at(cell)
    np.testing.assert_allclose(u, cell.positions @ a.T + b, rtol=0, atol=1e-15)


def test_bad_kernel_and_walls_are_errors():
    system, lb, cell = fluid_with_cell("2-point")
    with pytest.raises(ValueError, match="ibm_kernel = 5-point is not allowed"):
        system.ibm_kernel = "5-point"
    walled = cf.System(box_l=[16, 16, 16], time_step=1.0, periodic=(False, True, True))
    walled.lb = cf.LBFluid()
    walled.cells.add(cf.meshes.icosphere(3.0, 1), position=(3.2, 8, 8))
    with pytest.raises(RuntimeError, match="kernel support outside the box"):
        walled.integrator.run(1)
    no_fluid = cf.System(box_l=[16, 16, 16], time_step=1.0)
    no_fluid.cells.add(cf.meshes.icosphere(3.0, 1), position=(8, 8, 8))
    with pytest.raises(ValueError, match="cells move with a fluid"):
        no_fluid.integrator.run(1)


def test_a_new_spread_replaces_the_last_one_and_keeps_the_user_field():
    # Each spread first undoes the last: without a user field the touched nodes go back to
    # zero, with one they get the user's values back bit for bit; a field the user sets
    # between two spreads is kept (the last spread's additions went with the old field).
    system, lb, cell = fluid_with_cell("2-point")
    rng = np.random.default_rng(5)
    cell.add_force(list(range(cell.node_count)), tuple(rng.normal(size=3)))
    system.compute_forces()
    system._core._spread_cell_forces()
    once = lb.force_density
    assert np.abs(once).max() > 0
    system._core._spread_cell_forces()  # the same forces again: the same field, not twice
    np.testing.assert_array_equal(lb.force_density, once)

    user = rng.normal(size=once.shape) * 1e-3
    for _ in range(2):  # set between spreads, then spread over twice
        lb.force_density = user
        system._core._spread_cell_forces()
        np.testing.assert_allclose(lb.force_density, user + once, rtol=0, atol=1e-15)
        system._core._spread_cell_forces()
        np.testing.assert_allclose(lb.force_density, user + once, rtol=0, atol=1e-15)

    bare = cf.System(box_l=[16] * 3, time_step=1.0)  # a cell without forces: adds exact zeros
    bare.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    bare.cells.add(cf.meshes.icosphere(3.0, 2), position=(8.2, 7.9, 8.3))
    bare.lb.force_density = user
    for _ in range(2):
        bare.compute_forces()
        bare._core._spread_cell_forces()
        np.testing.assert_array_equal(bare.lb.force_density, user)


def test_a_new_kernel_or_a_new_fluid_leaves_no_stale_spread():
    # Changing the kernel keeps the coupling's memory of its last spread (which the next spread
    # removes); a new fluid starts clean and its own force field is left alone.
    system, lb, cell = fluid_with_cell("2-point")
    cell.add_force(list(range(cell.node_count)), (1e-3, -2e-3, 5e-4))
    system.compute_forces()
    total = cell.forces.sum(axis=0)
    system._core._spread_cell_forces()
    for kernel in ("4-point", "3-point"):
        system.ibm_kernel = kernel
        system._core._spread_cell_forces()
        # Each kernel conserves the force: the field holds one spread, not two.
        np.testing.assert_allclose(lb.force_density.sum(axis=(0, 1, 2)), total, rtol=1e-12)
    fresh = cf.LBFluid(kinematic_viscosity=1 / 6)
    system.lb = fresh
    rng = np.random.default_rng(9)
    user = rng.normal(size=fresh.force_density.shape) * 1e-3
    fresh.force_density = user
    system._core._spread_cell_forces()
    field = fresh.force_density
    np.testing.assert_allclose(field.sum(axis=(0, 1, 2)), user.sum(axis=(0, 1, 2)) + total,
                               rtol=1e-12)
    far = np.ones(field.shape[:3], dtype=bool)
    far[3:14, 3:14, 3:14] = False  # outside the cell's support: the user's values, exactly
    np.testing.assert_array_equal(field[far], user[far])
