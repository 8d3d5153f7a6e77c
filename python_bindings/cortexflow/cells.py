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
        vertices = mesh.vertices
        if rotation is not None:
            r = np.asarray(rotation, dtype=float)
            if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-10) or np.linalg.det(r) < 0:
                raise ValueError(f"cells.add: rotation = {rotation!r} is not allowed; allowed: None or a "
                                 "3 x 3 rotation matrix (orthonormal, determinant +1)")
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
        return self._system._core._add_cell(mesh, vertices + position, reference_vertices)

    def __len__(self):
        return len(self._system._core.cells)

    def __getitem__(self, index):
        return self._system._core.cells[index]

    def __iter__(self):
        return iter(self._system._core.cells)
