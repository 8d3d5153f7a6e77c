"""Active-stress forces and thin-shell geometry by parabolic fitting against analytic force
densities (physics-reference.md sections 1.2, 1.5 and 2.1). Every case reports its error over
mesh refinement; the errors and orders are tabulated in doc/active_cortex.md. The default suite
runs the coarser levels; CORTEXFLOW_FULL_VALIDATION=1 adds the finest."""

import math

import numpy as np
import pytest

import cortexflow as cf


def cell_with(mesh, box, position, *interactions):
    system = cf.System(box_l=box, time_step=1.0)
    cell = system.cells.add(mesh, position=position)
    for interaction in interactions:
        cell.add(interaction)
    system.compute_forces()
    return cell


def force_density(cell):
    return cell.forces / cell.geometry()["node_area"][:, None]


def orders(errors):
    return [math.log2(a / b) for a, b in zip(errors, errors[1:])]


def levels(full, default, extra):
    return default + (extra if full else [])


def sphere_isotropic(subdivisions, radius=3.0, zeta=0.7):
    cell = cell_with(cf.meshes.icosphere(radius, subdivisions), [20] * 3, (10, 10, 10),
                     cf.interactions.ActiveStress(tension=zeta))
    x = cell.positions - 10.0
    n = x / np.linalg.norm(x, axis=1)[:, None]
    f = force_density(cell)
    normal = (f * n).sum(axis=1)
    tangential = np.linalg.norm(f - normal[:, None] * n, axis=1)
    scale = 2 * zeta / radius
    return np.max(np.abs(normal / -scale - 1)), tangential.max() / scale, cell


def test_sphere_isotropic_tension_gives_the_laplace_force_at_second_order(full_validation):
    # f = -(2 zeta / R) n (a contractile tension pulls inwards), tangential part 0.
    # Measured max relative errors 2.4e-2, 6.6e-3, 1.7e-3, 4.3e-4 at 162 .. 10242 nodes
    # (order 1.9-2.0, the truncation error of a quadric fit of a sphere's one-ring).
    results = [sphere_isotropic(s) for s in levels(full_validation, [2, 3, 4], [5])]
    normal = [r[0] for r in results]
    assert all(1.8 < p < 2.2 for p in orders(normal)), orders(normal)
    assert normal[2] < 2e-3
    # The tangential part is the fitted normal's tilt: 5.6e-4 .. 1.1e-6 of the normal force.
    assert all(r[1] < 1e-3 for r in results)
    for _, _, cell in results:  # a closed surface under uniform tension: no net force, torque
        c = cell.centroid()
        assert np.abs(cell.forces.sum(axis=0)).max() < 1e-10
        assert np.abs(np.cross(cell.positions - c, cell.forces).sum(axis=0)).max() < 1e-9


def test_spheroid_isotropic_tension_follows_the_analytic_mean_curvature(full_validation):
    # Normal force -2 H zeta with H of the ellipsoid at each node (a = b = 3, c = 5):
    # H = (a^2 + b^2 + c^2 - |x|^2) / (2 a^2 b^2 c^2 q^(3/2)), q = sum x_k^2 / a_k^4.
    # Measured max relative errors 4.1e-2, 1.3e-2, 4.5e-3, 1.8e-3 (order 1.3-1.7: the
    # spheroid's stretched triangles are less regular than the icosphere's).
    a, c = 3.0, 5.0
    errors = []
    for s in levels(full_validation, [2, 3, 4], [5]):
        cell = cell_with(cf.meshes.spheroid(a, a, c, s), [30] * 3, (15, 15, 15),
                         cf.interactions.ActiveStress(tension=1.0))
        x = cell.positions - 15.0
        q = (x[:, 0] ** 2 + x[:, 1] ** 2) / a**4 + x[:, 2] ** 2 / c**4
        h = (2 * a * a + c * c - (x**2).sum(axis=1)) / (2 * a**4 * c**2 * q**1.5)
        n = np.c_[x[:, 0] / a**2, x[:, 1] / a**2, x[:, 2] / c**2]
        n /= np.linalg.norm(n, axis=1)[:, None]
        normal = (force_density(cell) * n).sum(axis=1)
        errors.append(np.max(np.abs(normal + 2 * h) / (2 * h)))
        geometry = cell.geometry()
        assert np.max(np.abs(geometry["mean_curvature"] / h - 1)) < 1.01 * errors[-1] + 1e-12
    assert all(p > 1.2 for p in orders(errors)), orders(errors)
    assert errors[2] < 6e-3


def tube_cell(resolution, radius=3.0, length=12.0, epsilon=0.0, mode=1, *interactions):
    mesh = cf.meshes.periodic_tube(radius, length, resolution)
    v = mesh.vertices.copy()
    k = 2 * math.pi * mode / length
    r = np.hypot(v[:, 0], v[:, 1])
    target = radius + epsilon * np.cos(k * v[:, 2])
    v[:, :2] *= (target / r)[:, None]
    cell = cell_with(cf.Mesh(v, mesh.triangles, period=mesh.period), [20, 20, length],
                     (10, 10, length / 2), *interactions)
    return cell, v, k


def surface_of_revolution(v, radius, epsilon, k):
    """Exact normal n, meridian tangent p, curvatures (meridional, azimuthal) and dr/dz of
    r(z) = R + epsilon cos kz at the mesh vertices v (mesh frame)."""
    r = np.hypot(v[:, 0], v[:, 1])
    z = v[:, 2]
    slope = -epsilon * k * np.sin(k * z)
    second = -epsilon * k * k * np.cos(k * z)
    w = np.sqrt(1 + slope**2)
    radial = np.c_[v[:, 0] / r, v[:, 1] / r, np.zeros_like(r)]
    axial = np.array([0.0, 0.0, 1.0])
    n = (radial - slope[:, None] * axial) / w[:, None]
    p = (slope[:, None] * radial + axial) / w[:, None]
    return n, p, -second / w**3, 1 / (r * w), slope / (r * w)


def test_straight_tube_feels_only_the_azimuthal_tension(full_validation):
    # Axial zeta_1 exerts nothing on a straight tube; azimuthal zeta_2 gives -zeta_2 / R n.
    # Measured max relative errors 1.6e-1, 3.6e-2, 8.7e-3 at 8, 16, 32 nodes around (order 2:
    # the ring of chords; the axial force is zero to round-off).
    errors = []
    for resolution in levels(full_validation, [8, 16, 32], [64]):
        cell, v, _ = tube_cell(resolution, 3.0, 12.0, 0.0, 1,
                               cf.interactions.ActiveStress(axial=0.5, azimuthal=1.3, axis=(0, 0, 1)))
        n = np.c_[v[:, 0], v[:, 1], 0 * v[:, 0]] / 3.0
        f = force_density(cell)
        errors.append(np.max(np.abs((f * n).sum(axis=1) / (-1.3 / 3.0) - 1)))
        assert np.abs(f[:, 2]).max() < 1e-12
    assert all(1.9 < p < 2.3 for p in orders(errors)), orders(errors)


@pytest.mark.parametrize("axial, azimuthal", [(0.5, 1.3), (1.3, 0.5), (-0.4, 0.8)])
def test_perturbed_tube_matches_the_exact_anisotropic_force(axial, azimuthal, full_validation):
    # r = R + eps cos kz with eps = 0.1 R: exact force of the surface of revolution,
    #   f_n = -(zeta_1 kappa_s + zeta_2 kappa_phi),  f_s = (zeta_1 - zeta_2) (dr/ds) / r
    # along the meridian (meridians are geodesics; their spreading div p = (dr/ds) / r is the
    # Christoffel term that the Rayleigh-Plateau analysis depends on; to first order
    # f_z = -(zeta_1 - zeta_2)(eps k / R) sin kz, physics-reference.md 1.5). Measured for
    # (0.5, 1.3): max errors 4.1e-2, 1.0e-2, 2.5e-3 (normal) and 4.0e-3, 1.1e-3, 2.9e-4
    # (meridional) of zeta_2 / R at 16, 32, 64 nodes around: order 2.
    radius, epsilon = 3.0, 0.3
    normal_errors, meridional_errors = [], []
    for resolution in levels(full_validation, [16, 32], [64]):
        stress = cf.interactions.ActiveStress(axial=axial, azimuthal=azimuthal, axis=(0, 0, 1))
        cell, v, k = tube_cell(resolution, radius, 12.0, epsilon, 1, stress)
        n, p, kappa_s, kappa_phi, spreading = surface_of_revolution(v, radius, epsilon, k)
        f = force_density(cell)
        scale = max(abs(axial), abs(azimuthal)) / radius
        exact_normal = -(axial * kappa_s + azimuthal * kappa_phi)
        exact_meridional = (axial - azimuthal) * spreading
        normal_errors.append(np.max(np.abs((f * n).sum(axis=1) - exact_normal)) / scale)
        meridional_errors.append(np.max(np.abs((f * p).sum(axis=1) - exact_meridional)) / scale)
        # No force around the tube (q = n x p): axisymmetric.
        q = np.cross(n, p)
        assert np.abs((f * q).sum(axis=1)).max() < 1e-3 * scale
    for errors in (normal_errors, meridional_errors):
        assert all(1.8 < o < 2.3 for o in orders(errors)), orders(errors)
    # At 32 around: normal 1.0e-2, 2.1e-3, 1.2e-2 and meridional 1.1e-3, 2.6e-3, 4.2e-3 for the
    # three cases; the bounds leave 1.5x for other compilers' round-off in the fits.
    assert normal_errors[1] < 1.8e-2 and meridional_errors[1] < 6.5e-3


def test_director_field_equals_the_axis_and_may_flip_sign():
    # The same tube with director = the axis at every node, with random signs: p (x) p does not
    # see the sign, so the forces are those of axis=(0, 0, 1).
    radius, epsilon = 3.0, 0.3
    reference, v, _ = tube_cell(32, radius, 12.0, epsilon, 1,
                                cf.interactions.ActiveStress(axial=0.5, azimuthal=1.3, axis=(0, 0, 1)))
    signs = np.where(np.random.default_rng(3).random(len(v)) < 0.5, -1.0, 1.0)
    director = np.c_[0 * signs, 0 * signs, signs]
    flipped, _, _ = tube_cell(32, radius, 12.0, epsilon, 1,
                              cf.interactions.ActiveStress(axial=0.5, azimuthal=1.3, director=director))
    assert np.allclose(flipped.forces, reference.forces, rtol=0, atol=1e-12)


def test_sphere_with_a_tension_gradient_gets_the_marangoni_force(full_validation):
    # zeta = zeta_0 + zeta_1 cos(theta): tangential f = grad_s zeta = -(zeta_1 / R) sin(theta)
    # e_theta, normal -2 zeta(theta) / R. The profile is a callable of the reference shape (the
    # mesh frame, centred at the origin). Measured max errors of the tangential force 4.4e-3,
    # 5.5e-4, 6.9e-5, 8.6e-6 of zeta_1 / R (order 3: the quadratic field fit is exact for the
    # linear z); normal 3.4e-2 .. 5.9e-4 of 2 zeta_0 / R (order 2).
    z0, z1, radius = 1.0, 0.4, 3.0
    tangential_errors, normal_errors = [], []
    for s in levels(full_validation, [2, 3, 4], [5]):
        stress = cf.interactions.ActiveStress(tension=lambda x: z0 + z1 * x[:, 2] / radius)
        cell = cell_with(cf.meshes.icosphere(radius, s), [30] * 3, (15, 15, 15), stress)
        x = cell.positions - 15.0
        n = x / np.linalg.norm(x, axis=1)[:, None]
        cos_t = n[:, 2]
        sin_t = np.sqrt(np.maximum(1 - cos_t**2, 0))
        e_theta = np.c_[cos_t * n[:, 0], cos_t * n[:, 1], -sin_t**2] / np.maximum(sin_t, 1e-300)[:, None]
        f = force_density(cell)
        normal = (f * n).sum(axis=1)
        tangential = f - normal[:, None] * n
        exact_tangential = -(z1 / radius) * sin_t[:, None] * e_theta
        tangential_errors.append(np.max(np.linalg.norm(tangential - exact_tangential, axis=1)) / (z1 / radius))
        normal_errors.append(np.max(np.abs(normal + 2 * (z0 + z1 * cos_t) / radius)) / (2 * z0 / radius))
    assert all(o > 2.5 for o in orders(tangential_errors)), orders(tangential_errors)
    assert all(1.8 < o < 2.2 for o in orders(normal_errors)), orders(normal_errors)
    assert tangential_errors[2] < 1e-4 and normal_errors[2] < 3e-3


def area_gradient(mesh, x):
    """d(total area)/dx of a triangle mesh: per triangle (1/2) n_hat x (opposite edge)."""
    grad = np.zeros_like(x)
    t = mesh.triangles
    a, b, c = x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]
    normal = np.cross(b - a, c - a)
    unit = normal / np.linalg.norm(normal, axis=1)[:, None]
    for k, (p, q) in enumerate(((b, c), (c, a), (a, b))):
        np.add.at(grad, t[:, k], 0.5 * np.cross(unit, q - p))
    return grad


def test_isotropic_tension_acts_like_a_surface_tension(full_validation):
    # For constant zeta the active force is that of a surface energy zeta A: F = -zeta dA/dx
    # to discretisation order (here on a perturbed triaxial spheroid, so no symmetry helps).
    differences = []
    for s in levels(full_validation, [2, 3, 4], [5]):
        mesh = cf.meshes.spheroid(3.0, 3.5, 4.0, s)
        v = mesh.vertices * (1 + 0.02 * np.sin(mesh.vertices @ np.array([0.7, 0.4, 0.9])))[:, None]
        mesh = cf.Mesh(v, mesh.triangles)
        cell = cell_with(mesh, [30] * 3, (15, 15, 15), cf.interactions.ActiveStress(tension=0.8))
        expected = -0.8 * area_gradient(mesh, cell.positions)
        differences.append(np.linalg.norm(cell.forces - expected) / np.linalg.norm(expected))
        assert cell.energies()["active_stress"] == pytest.approx(0.8 * cell.area(), rel=1e-12)
    # Both sides discretise the same continuum force; their difference falls at order 1.5-1.75
    # (3.0e-2, 9.0e-3, 2.9e-3, 1.0e-3 at 162 .. 10242 nodes).
    assert all(o > 1.3 for o in orders(differences)), (differences, orders(differences))
    assert differences[-1] < 5e-3


def test_geometry_of_a_sphere(full_validation):
    # H = 1/R, K = 1/R^2, radial normals, node areas summing to the area: errors of order 2.
    errors = []
    for s in levels(full_validation, [2, 3, 4], [5]):
        cell = cell_with(cf.meshes.icosphere(3.0, s), [20] * 3, (10, 10, 10))
        g = cell.geometry()
        x = cell.positions - 10.0
        radial = x / np.linalg.norm(x, axis=1)[:, None]
        errors.append(np.max(np.abs(g["mean_curvature"] * 3 - 1)))
        assert np.max(np.abs(g["gaussian_curvature"] * 9 - 1)) < 2.2 * errors[-1]
        assert np.max(np.linalg.norm(g["normal"] - radial, axis=1)) < errors[-1]
        assert g["node_area"].sum() == pytest.approx(cell.area(), rel=1e-12)
        # Principal curvatures: measured 1.12, 1.02, 1.003 times the error of H.
        assert np.max(np.abs(g["principal_curvatures"] * 3 - 1)) < 1.2 * errors[-1]
        d = g["principal_directions"]
        assert np.allclose(np.einsum("nij,nkj->nik", d, d), np.eye(2), atol=1e-12)
        assert np.abs(np.einsum("nij,nj->ni", d, g["normal"])).max() < 1e-8
        assert g["fit_iterations"].max() < 20 and g["condition_number"].max() < 100
    assert all(1.8 < o < 2.2 for o in orders(errors)), orders(errors)


def test_parabolic_bending_on_a_perturbed_tube_follows_the_linearised_helfrich_force(full_validation):
    # r = R + eps cos kz, eps = 0.01 R: f_n = kappa / (2 R^3) - (kappa eps / R^4)
    # (x^4 - x^2/2 + 3/2) cos kz, x = kR (physics-reference.md 2.1): this needs Delta_s H, i.e.
    # second derivatives of the fitted H. The bending fit is quartic on the two-ring; measured
    # amplitude errors at x = 1: 2.8e-2, 1.7e-3, 9.0e-5 (16, 32, 64 around), mean force
    # 5.8e-2, 3.3e-3, 1.3e-4: order 4 on this regular mesh.
    radius = 2.0
    length = 4 * math.pi * radius
    amplitude_errors, mean_errors = [], []
    for resolution in levels(full_validation, [16, 32], [64]):
        epsilon = 0.01 * radius
        cell, v, k = tube_cell(resolution, radius, length, epsilon, 2,
                               cf.interactions.HelfrichBending(bending_modulus=1.0, method="parabolic"))
        n = surface_of_revolution(v, radius, epsilon, k)[0]
        area = cell.geometry()["node_area"]
        normal = (force_density(cell) * n).sum(axis=1)
        amplitude = 2 * np.sum((normal - 1 / (2 * radius**3)) * np.cos(k * v[:, 2]) * area) / area.sum()
        x = k * radius
        predicted = -(epsilon / radius**4) * (x**4 - x**2 / 2 + 1.5)
        amplitude_errors.append(abs(amplitude / predicted - 1))
        mean_errors.append(abs(np.sum(normal * area) / area.sum() * 2 * radius**3 - 1))
    for errors in (amplitude_errors, mean_errors):
        assert all(o > 3.5 for o in orders(errors)), orders(errors)
    assert amplitude_errors[1] < 2.5e-3 and mean_errors[1] < 5e-3


def test_parabolic_bending_leaves_a_sphere_nearly_force_free():
    # Helfrich: a sphere with H0 = 0 feels no bending force; the fit's residual falls with
    # refinement (largest nodal density relative to kappa / R^3): measured 2.0e-1, 2.1e-2,
    # 5.1e-3, 1.5e-3 at 162 .. 10242 nodes. A quadric fit would leave 0.30 at every resolution
    # (its O(h^2) scatter in H, differentiated twice); Meyer's cotangent scheme gives 0.8 %
    # at 10242.
    largest = []
    for s in (3, 4):
        cell = cell_with(cf.meshes.icosphere(3.0, s), [20] * 3, (10, 10, 10),
                         cf.interactions.HelfrichBending(bending_modulus=1.0, method="parabolic"))
        largest.append(np.max(np.linalg.norm(force_density(cell), axis=1)) * 27)
    assert largest[1] < largest[0] / 3 and largest[1] < 0.008, largest
