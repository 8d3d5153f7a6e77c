"""Skalak and neo-Hookean elasticity by the thin-shell route (method="thinshell": tension from
the fitted deformation gradient, force = div_s tau on the parabolic-fit geometry) against the
continuum and against the triangle elements (issue 5, item 3). Errors are in
doc/active_cortex.md."""

import math

import numpy as np
import pytest

import cortexflow as cf


def deformed_sphere(subdivisions, matrix, interaction, radius=3.0):
    mesh = cf.meshes.icosphere(radius, subdivisions)
    system = cf.System(box_l=[20] * 3, time_step=1.0)
    cell = system.cells.add(cf.Mesh(mesh.vertices @ matrix, mesh.triangles), position=(10, 10, 10),
                            reference=mesh)
    cell.add(interaction)
    system.compute_forces()
    return cell


def orders(errors):
    return [math.log2(a / b) for a, b in zip(errors, errors[1:])]


@pytest.mark.parametrize("law", ["skalak", "neo_hookean"])
def test_inflated_sphere_gives_the_laplace_force_of_the_law(law, full_validation):
    # Isotropic stretch lambda of a sphere: uniform tension tau(lambda, lambda) (physics-
    # reference.md 2.1), force -2 tau / (lambda R0) n. Measured max errors 2.4e-2, 6.6e-3,
    # 1.7e-3, 4.3e-4 (the fit's curvature error; order 2), for both laws.
    g, c, lam = 1.0, 1.0, 1.1
    if law == "skalak":
        interaction = cf.interactions.Skalak(shear_modulus=g, area_dilation=c, method="thinshell")
        tau = g * (lam**2 - 1 + c * lam**2 * (lam**4 - 1))
    else:
        interaction = cf.interactions.NeoHookean(shear_modulus=g, method="thinshell")
        tau = g * (1 - lam**-6)  # (G / lambda^2)(lambda^2 - lambda^-4)
    errors = []
    for s in [2, 3, 4] + ([5] if full_validation else []):
        cell = deformed_sphere(s, lam * np.eye(3), interaction)
        x = cell.positions - 10.0
        n = x / np.linalg.norm(x, axis=1)[:, None]
        f = cell.forces / cell.geometry()["node_area"][:, None]
        errors.append(np.max(np.abs((f * n).sum(axis=1) / (-2 * tau / (lam * 3.0)) - 1)))
    assert all(1.8 < o < 2.2 for o in orders(errors)), orders(errors)
    assert errors[2] < 2e-3


def test_ellipsoidal_strain_agrees_with_the_triangle_elements(full_validation):
    # x -> diag(1.2, 1.0, 0.9) x of a sphere (shear and dilation): both discretisations converge
    # to the continuum force; their relative L2 difference falls as 1.2e-1, 3.5e-2, 1.0e-2,
    # 3.4e-3 (order 1.8), and the thin-shell energy (reference node areas times W) approaches
    # the elements' one.
    d = np.diag([1.2, 1.0, 0.9])
    differences, energies = [], []
    for s in [2, 3, 4] + ([5] if full_validation else []):
        results = []
        for method in ("thinshell", "triangles"):
            cell = deformed_sphere(s, d, cf.interactions.NeoHookean(shear_modulus=1.0, method=method))
            results.append((cell.forces / cell.geometry()["node_area"][:, None], cell.energy()))
        differences.append(np.linalg.norm(results[0][0] - results[1][0]) / np.linalg.norm(results[1][0]))
        energies.append(abs(results[0][1] / results[1][1] - 1))
    assert all(o > 1.5 for o in orders(differences)), orders(differences)
    assert differences[2] < 1.5e-2
    assert energies[-1] < energies[0] and energies[-1] < 5e-3, energies


def test_unstrained_membrane_is_force_free_and_the_method_is_checked():
    cell = deformed_sphere(3, np.eye(3), cf.interactions.Skalak(shear_modulus=1.0, area_dilation=2.0,
                                                                 method="thinshell"))
    # Round-off of the least-squares fits (a deformation gradient equal to I to ~1e-12).
    assert np.abs(cell.forces).max() < 1e-10 and abs(cell.energy()) < 1e-12
    assert "thinshell" in cell.interactions[0]
    with pytest.raises(ValueError, match="method = fem is not allowed; allowed: 'triangles' or 'thinshell'"):
        cf.interactions.Skalak(shear_modulus=1.0, area_dilation=1.0, method="fem")
    with pytest.raises(ValueError, match="shear_modulus"):
        cf.interactions.NeoHookean(shear_modulus=-1.0, method="thinshell")


def principal_stretches(reference, current, triangles):
    def frame_coordinates(x):
        a, b = x[triangles[:, 1]] - x[triangles[:, 0]], x[triangles[:, 2]] - x[triangles[:, 0]]
        u = a / np.linalg.norm(a, axis=1)[:, None]
        n = np.cross(a, b)
        v = np.cross(n / np.linalg.norm(n, axis=1)[:, None], u)
        return np.stack([np.stack([(a * u).sum(1), (b * u).sum(1)], 1),
                         np.stack([(a * v).sum(1), (b * v).sum(1)], 1)], 1)  # (T, 2, 2)

    f = frame_coordinates(current) @ np.linalg.inv(frame_coordinates(reference))
    squared = np.linalg.eigvalsh(np.transpose(f, (0, 2, 1)) @ f)
    return np.sqrt(squared[:, 1]), np.sqrt(squared[:, 0])


@pytest.mark.parametrize("law", ["skalak", "neo_hookean"])
def test_triangle_tensions_follow_the_law_at_every_triangle(law):
    # cell.principal_tensions() against the closed-form principal tensions of the law at each
    # triangle's principal stretches (physics-reference.md 2.1): exact up to round-off.
    g, c = 0.7, 2.0
    mesh = cf.meshes.icosphere(3.0, 2)
    rng = np.random.default_rng(5)
    current = mesh.vertices @ np.diag([1.25, 0.95, 1.05]) + 0.05 * rng.standard_normal(mesh.vertices.shape)
    system = cf.System(box_l=[20] * 3, time_step=1.0)
    cell = system.cells.add(cf.Mesh(current, mesh.triangles), position=(10, 10, 10), reference=mesh)
    cell.add(cf.interactions.Skalak(shear_modulus=g, area_dilation=c) if law == "skalak"
             else cf.interactions.NeoHookean(shear_modulus=g))
    l1, l2 = principal_stretches(mesh.vertices, cell.positions, mesh.triangles)
    if law == "skalak":
        t1 = g * l1 / l2 * (l1**2 - 1 + c * l2**2 * (l1**2 * l2**2 - 1))
        t2 = g * l2 / l1 * (l2**2 - 1 + c * l1**2 * (l1**2 * l2**2 - 1))
    else:
        t1 = g / (l1 * l2) * (l1**2 - 1 / (l1 * l2) ** 2)
        t2 = g / (l1 * l2) * (l2**2 - 1 / (l1 * l2) ** 2)
    tensions = cell.principal_tensions()
    assert np.allclose(tensions[:, 0], np.maximum(t1, t2), rtol=1e-10, atol=1e-12)
    assert np.allclose(tensions[:, 1], np.minimum(t1, t2), rtol=1e-10, atol=1e-12)
    # Tangential to each triangle: no component along the normal.
    x = cell.positions
    t = mesh.triangles
    n = np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    assert np.abs(np.einsum("tij,tj->ti", cell.membrane_tension(), n)).max() < 1e-12


def test_membrane_tension_is_zero_without_elasticity():
    system = cf.System(box_l=[20] * 3, time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(3.0, 1), position=(10, 10, 10))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1.0))
    assert cell.membrane_tension().shape == (80, 3, 3)
    assert not cell.membrane_tension().any()
