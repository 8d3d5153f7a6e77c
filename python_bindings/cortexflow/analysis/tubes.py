"""Tube-like cells: ``cf.analysis.neck_radius``.

- ``neck_radius(cell, axis=(0, 0, 1), bins=None)``: the thinnest cross-section of a tube-like
  cell: its nodes binned along the axis (through the node centroid), the mean distance from the
  axis per bin, the smallest of them.
"""

import numpy as np

__all__ = ["neck_radius"]


def _unit(axis, owner):
    a = np.asarray(axis, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or not np.linalg.norm(a) > 0:
        raise ValueError(f"{owner}: axis = {axis!r} is not allowed; allowed: three finite numbers, not all zero")
    return a / np.linalg.norm(a)


def neck_radius(cell, axis=(0, 0, 1), bins=None):
    """Smallest mean distance of the nodes from the cell's axis over ``bins`` slices along it
    (default: one slice per two rings of nodes, about sqrt(N) / 2). For a mesh closed through a
    periodic axis the slices span one period."""
    a = _unit(axis, "neck_radius")
    x = cell.positions
    period = np.asarray(cell.mesh.period, dtype=float)
    along_axis = int(np.argmax(np.abs(a)))
    length = period[along_axis] if period[along_axis] > 0 and abs(a[along_axis]) == 1.0 else 0.0
    if bins is None:
        bins = max(4, int(np.sqrt(len(x)) / 2))
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 1:
        raise ValueError(f"neck_radius: bins = {bins!r} is not allowed; allowed: an integer >= 1")
    centre = x.mean(axis=0)
    s = (x - centre) @ a
    radial = np.linalg.norm((x - centre) - s[:, None] * a, axis=1)
    if length > 0:
        coordinate = np.mod(x[:, along_axis], length) / length
    else:
        coordinate = (s - s.min()) / max(s.max() - s.min(), 1e-300)
    index = np.minimum((coordinate * bins).astype(int), bins - 1)
    sums = np.bincount(index, weights=radial, minlength=bins)
    counts = np.bincount(index, minlength=bins)
    filled = counts > 0
    return float(np.min(sums[filled] / counts[filled]))
