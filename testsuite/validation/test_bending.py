"""Discrete Helfrich bending against the continuum (physics-reference.md section 2.1):
sphere energy 8 pi kappa (H0 = 0), cylinder energy pi kappa L / R and its normal force density
kappa / (2 R^3) outwards (a tube wants to widen). Errors and convergence orders per method are
in doc/membranes.md; these tests pin them."""

import math

import numpy as np
import pytest

import cortexflow as cf


def bending_cell(mesh, box, position, method, kappa=1.0):
    system = cf.System(box_l=box, time_step=1.0)
    cell = system.cells.add(mesh, position=position)
    cell.add(cf.interactions.HelfrichBending(bending_modulus=kappa, method=method))
    system.compute_forces()
    return cell


def sphere_energy_errors(method, subdivisions):
    return [bending_cell(cf.meshes.icosphere(3.0, s), [20] * 3, (10, 10, 10), method).energy()
            / (8 * math.pi) - 1 for s in subdivisions]


def test_juelicher_sphere_energy_converges_at_second_order():
    errors = sphere_energy_errors("juelicher", range(2, 6))
    # Measured 7.5e-3, 1.9e-3, 4.8e-4, 1.2e-4: ratio 3.95-3.99 per subdivision (edge halved).
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
    assert all(1.9 < p < 2.1 for p in orders), orders
    assert 0 < errors[-1] < 2e-4


def test_dihedral_sphere_energy_is_within_two_percent():
    # Dihedral springs are calibrated for equilateral triangles (k_d = sqrt(3) kappa); the
    # icosphere's triangles are not, and the error stays at 1.6-1.8 % under refinement.
    errors = sphere_energy_errors("dihedral", range(2, 6))
    assert all(0.01 < e < 0.02 for e in errors), errors


def tube(method, resolution, radius=2.0, length=10.0):
    mesh = cf.meshes.periodic_tube(radius, length, resolution)
    cell = bending_cell(mesh, [20, 20, length], (10, 10, length / 2), method)
    x = cell.positions - np.array([10, 10, 0])
    r = np.hypot(x[:, 0], x[:, 1])
    radial = (cell.forces[:, 0] * x[:, 0] + cell.forces[:, 1] * x[:, 1]) / r
    density = radial / (mesh.area() / mesh.vertex_count)  # uniform node areas on this mesh
    energy_error = cell.energy() / (math.pi * length / radius) - 1
    force_error = density.mean() / (1 / (2 * radius**3)) - 1
    return energy_error, force_error, density.std() / abs(density.mean())


def test_juelicher_cylinder_energy_and_force_converge_at_second_order():
    results = [tube("juelicher", n) for n in (12, 24, 48, 96)]
    energy = [abs(r[0]) for r in results]
    force = [abs(r[1]) for r in results]
    # Measured: energy 1.3e-2 .. 1.9e-4, force 1.9e-2 .. 3.0e-4, ratio 4.0 per doubling.
    for errors in (energy, force):
        orders = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
        assert all(1.9 < p < 2.1 for p in orders), orders
    assert force[-1] < 5e-4
    assert all(r[2] < 1e-8 for r in results)  # every node feels the same force


def test_dihedral_cylinder_force_has_the_documented_error():
    # On the ring triangulation the chords make the facets zig-zag along z, and the dihedral
    # springs see that as curvature of the same order as the true one: energy +49 %, normal
    # force -0.99 x the Helfrich force (inwards), not improving under refinement (documented
    # in doc/membranes.md as the limit of the method on such meshes).
    energy_error, force_error, _ = tube("dihedral", 48)
    assert energy_error == pytest.approx(0.49, abs=0.02)
    assert force_error == pytest.approx(-1.99, abs=0.02)


def test_meyer_cylinder_force_converges_at_second_order_and_sphere_is_nearly_force_free():
    # Force-based scheme: no energy gradient to test, only the analytic force densities.
    # Measured on the tube: 2.0e-2, 4.3e-3, 1.1e-3, 2.7e-4 (order 2.0); on the sphere the largest
    # nodal force density falls from 9 % to 0.8 % of kappa / R^3 between 162 and 10242 vertices.
    force = [abs(tube("meyer", n)[1]) for n in (12, 24, 48, 96)]
    orders = [math.log2(a / b) for a, b in zip(force, force[1:])]
    assert all(1.9 < p < 2.3 for p in orders), orders
    assert force[-1] < 5e-4
    largest = []
    for s in (3, 5):
        cell = bending_cell(cf.meshes.icosphere(3.0, s), [20] * 3, (10, 10, 10), "meyer")
        density = np.linalg.norm(cell.forces, axis=1) / (4 * math.pi * 9 / cell.node_count)
        largest.append(density.max() * 27)  # relative to kappa / R^3
    assert largest[1] < largest[0] and largest[1] < 0.01
