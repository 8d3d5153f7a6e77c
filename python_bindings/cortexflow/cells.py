"""The cells of a System, ``system.cells``.

``cell = system.cells.add(mesh, position=(x, y, z), rotation=None, reference=None)`` places a
copy of ``mesh`` (centred at the origin) rotated by the 3 x 3 matrix ``rotation`` and moved to
``position``. Its stress-free shape is the mesh itself, or ``reference``: another ``cf.Mesh``
with the same triangles (e.g. a sphere for a red blood cell). Nodes are inertialess tracers.
"""

import numpy as np

from . import _core

__all__ = ["CellList"]


class CellList:
    """The cells of a system, in the order they were added."""

    def __init__(self, system):
        self._system = system

    def add(self, mesh, position=(0.0, 0.0, 0.0), rotation=None, reference=None):
        if not isinstance(mesh, _core.Mesh):
            raise ValueError(f"cells.add: mesh = {mesh!r} is not allowed; allowed: a cortexflow.Mesh")
        position = np.asarray(position, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ValueError(f"cells.add: position = {position!r} is not allowed; allowed: three finite numbers")
        box = np.asarray(self._system.box_l, dtype=float)
        far = np.abs(position) > 1e6 * box
        if far.any():
            # Periodic images far away: at such coordinates round-off eats the cell's shape.
            axis = int(np.flatnonzero(far)[0])
            raise ValueError(f"cells.add: position[{axis}] = {position[axis]:.6g} is not allowed; allowed: within "
                             f"10^6 box lengths of the box ({box[axis]:.6g} along {'xyz'[axis]}); place the cell in "
                             "the box or near it")
        vertices = mesh.vertices
        if rotation is not None:
            r = np.asarray(rotation, dtype=float)
            if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-10) or np.linalg.det(r) < 0:
                raise ValueError(f"cells.add: rotation = {rotation!r} is not allowed; allowed: None or a "
                                 "3 x 3 rotation matrix (orthonormal, determinant +1)")
            period = np.asarray(mesh.period, dtype=float)
            for axis in np.flatnonzero(period > 0):
                # A mesh closed through a periodic axis closes only along that axis of the box.
                if not np.allclose(np.abs(r[:, axis]), np.eye(3)[axis], atol=1e-10):
                    raise ValueError(f"cells.add: rotation = {rotation!r} is not allowed for a mesh closed through "
                                     f"the {'xyz'[axis]} axis (a periodic tube): it would turn the tube off the "
                                     f"axis it closes along; allowed: rotations that keep the {'xyz'[axis]} axis")
            vertices = vertices @ r.T
        if reference is None:
            reference_vertices = mesh.vertices
        else:
            if not isinstance(reference, _core.Mesh):
                raise ValueError(f"cells.add: reference = {reference!r} is not allowed; allowed: None or "
                                 "a cortexflow.Mesh with the same triangles as mesh")
            if reference.vertex_count != mesh.vertex_count or not np.array_equal(reference.triangles,
                                                                                 mesh.triangles):
                raise ValueError("cells.add: reference has another topology than mesh "
                                 f"({reference.vertex_count} vertices, {reference.triangle_count} triangles "
                                 f"against {mesh.vertex_count}, {mesh.triangle_count}, or other triangles); "
                                 "allowed: a mesh with the same triangles")
            reference_vertices = reference.vertices
        from .preflight import check_new_cell

        check_new_cell(self._system, vertices + position, np.asarray(mesh.period, dtype=float))
        return self._system._core._add_cell(mesh, vertices + position, reference_vertices)

    def __len__(self):
        return len(self._system._core.cells)

    def __getitem__(self, index):
        return self._system._core.cells[index]

    def __iter__(self):
        return iter(self._system._core.cells)


def _second_moments(cell):
    """Volume and second-moment tensor int (x - c)(x - c)^T dV of the enclosed volume, from
    the tetrahedra joining the volume centroid c to each triangle (exact for the polyhedron)."""
    mesh = cell.mesh
    x = cell.positions - np.asarray(cell.centroid())
    t = mesh.triangles
    a, b, d = x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]
    v = np.einsum("ij,ij->i", a, np.cross(b, d)) / 6.0
    # Tetrahedron (0, a, b, d): int x x^T dV = v/20 (sum_k x_k x_k^T + s s^T), s = a + b + d.
    s = a + b + d
    m = (np.einsum("i,ij,ik->jk", v, a, a) + np.einsum("i,ij,ik->jk", v, b, b)
         + np.einsum("i,ij,ik->jk", v, d, d) + np.einsum("i,ij,ik->jk", v, s, s)) / 20.0
    return v.sum(), m


def taylor_deformation(cell, plane=None, method="inertia"):
    """Taylor deformation D = (L - B)/(L + B) and, with a plane, the inclination of L.

    ``method="inertia"`` (default): L and B are the longest and shortest semi-axes of the
    inertia-equivalent ellipsoid (an ellipsoid of semi-axes a_k has second moments V a_k^2 / 5),
    or with ``plane=(i, j)`` those of its section in the coordinate plane (i, j), as in
    shear-flow papers (plane=(0, 1) for flow along x, gradient along y).
    ``method="extent"``: L and B are the largest and smallest distances from the centroid of the
    membrane's section by the plane (i, j) through the centroid (needs a plane); the two agree
    for an ellipsoid and differ by about 1 % for a capsule in shear at Ca = 0.05.
    With a plane returns ``(D, angle)``, the angle of L from axis i in radians."""
    if method not in ("inertia", "extent"):
        raise ValueError(f"Cell: taylor_deformation method = {method!r} is not allowed; allowed: 'inertia' or "
                         "'extent'")
    if plane is None:
        if method == "extent":
            raise ValueError("Cell: taylor_deformation method = 'extent' needs a plane, e.g. plane=(0, 1)")
        volume, m = _second_moments(cell)
        axes = np.sqrt(5.0 * np.linalg.eigvalsh(m) / volume)
        return float((axes[-1] - axes[0]) / (axes[-1] + axes[0]))
    i, j = plane
    if {i, j} - {0, 1, 2} or i == j:
        raise ValueError(f"Cell: taylor_deformation plane = {plane!r} is not allowed; allowed: two "
                         "different axes out of 0, 1, 2")
    if method == "extent":
        return _section_extent(cell, i, j)
    volume, m = _second_moments(cell)
    sub = m[np.ix_([i, j], [i, j])]
    values, vectors = np.linalg.eigh(sub)
    axes = np.sqrt(5.0 * values / volume)
    longest = vectors[:, 1]
    angle = float(np.arctan2(longest[1], longest[0]))
    angle = (angle + np.pi / 2) % np.pi - np.pi / 2
    return float((axes[1] - axes[0]) / (axes[1] + axes[0])), angle


def _section_extent(cell, i, j):
    """D and inclination from the section of the membrane by the plane (i, j) through the
    centroid: the points where mesh edges cross it."""
    k = 3 - i - j
    x = cell.positions - np.asarray(cell.centroid())
    edges = cell.mesh.edges
    a, b = x[edges[:, 0]], x[edges[:, 1]]
    period = np.asarray(cell.mesh.period)
    d = b - a
    periodic = period > 0
    if periodic.any():
        d[:, periodic] -= period[periodic] * np.round(d[:, periodic] / period[periodic])
    crossing = (a[:, k] * (a[:, k] + d[:, k]) < 0) | ((a[:, k] == 0) & (d[:, k] != 0))
    if not crossing.any():
        raise ValueError("Cell: taylor_deformation: the plane through the centroid misses the membrane")
    s = -a[crossing, k] / d[crossing, k]
    points = a[crossing] + s[:, None] * d[crossing]
    r = np.hypot(points[:, i], points[:, j])
    far = int(np.argmax(r))
    angle = float(np.arctan2(points[far, j], points[far, i]))
    angle = (angle + np.pi / 2) % np.pi - np.pi / 2
    return float((r.max() - r.min()) / (r.max() + r.min())), angle


def inertia_axes(cell):
    """Semi-axes (ascending) and directions (columns) of the inertia-equivalent ellipsoid."""
    volume, m = _second_moments(cell)
    values, vectors = np.linalg.eigh(m)
    return np.sqrt(5.0 * values / volume), vectors


def principal_tensions(cell):
    """Principal in-plane tensions (T, 2) of every triangle, largest first, from
    ``cell.membrane_tension()`` (the eigenvalue along the triangle normal, zero, is dropped)."""
    tension = cell.membrane_tension()
    x = cell.positions
    t = cell.mesh.triangles
    a, b = x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]
    period = np.asarray(cell.mesh.period)
    periodic = period > 0
    if periodic.any():
        a[:, periodic] -= period[periodic] * np.round(a[:, periodic] / period[periodic])
        b[:, periodic] -= period[periodic] * np.round(b[:, periodic] / period[periodic])
    u = a / np.linalg.norm(a, axis=1)[:, None]
    n = np.cross(a, b)
    n /= np.linalg.norm(n, axis=1)[:, None]
    v = np.cross(n, u)
    basis = np.stack([u, v], axis=2)  # (T, 3, 2): an orthonormal frame of each triangle
    in_plane = np.einsum("tki,tkl,tlj->tij", basis, tension, basis)
    return np.linalg.eigvalsh(in_plane)[:, ::-1]


def velocity(cell):
    """Mean node velocity of the last step (the cell's translational velocity)."""
    return cell.velocities.mean(axis=0)


_core.Cell.velocity = velocity
_core.Cell.principal_tensions = principal_tensions
_core.Cell.taylor_deformation = taylor_deformation
_core.Cell.inertia_axes = inertia_axes


def stresslet(cell):
    """The membrane's force dipole S = -sum_i (x_i - c) F_i^T over the nodes (c the centroid,
    F_i the forces of the last force computation), symmetrised: the membrane stress of the cell
    integrated over its surface (Batchelor's stresslet of a suspended particle; divide by the
    volume for the particle stress). For a sphere of radius R under isotropic tension tau it is
    (8 pi / 3) tau R^2 times the identity."""
    x = cell.positions - np.asarray(cell.centroid())
    s = -x.T @ cell.forces
    return 0.5 * (s + s.T)


_core.Cell.stresslet = stresslet
