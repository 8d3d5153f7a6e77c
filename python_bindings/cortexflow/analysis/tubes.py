"""Tube-like cells: radius profile, Fourier modes, growth rates (the Rayleigh-Plateau mode
analysis of doc/rayleigh_plateau.md).

- ``neck_radius(cell, axis=(0, 0, 1), bins=None)``: the thinnest cross-section of a tube-like
  cell: its nodes binned along the axis (through the node centroid), the mean distance from the
  axis per bin, the smallest of them.
- ``radius_profile(cell, axis, bins)``: that profile r(s); ``tube_modes(cell, axis, bins)``: its
  Fourier amplitudes (FFTW, core/analysis/fourier_amplitudes); ``tube_mode_series(trajectory,
  cell, axis, bins)``: the amplitudes of every frame of an H5MD trajectory; ``growth_rates``:
  exponential rates per mode with standard errors.

A cell that is not tube-like along the axis is refused (ValueError saying why): a closed cell
shorter along the axis than 1.5 of its mean diameter, or a slice whose nodes do not surround the
axis (a bent tube, or the wrong axis).
"""

import numpy as np

from .. import _core

__all__ = ["growth_rates", "neck_radius", "radius_profile", "tube_mode_series", "tube_modes"]

# A closed cell counts as a tube along the axis if its extent along it is at least this many
# mean diameters: a sphere (extent 2R, mean distance of its nodes from a diameter pi R / 4) has
# 1.27 and is refused, a capped tube of length 3R has about 1.6.
SHORTEST_TUBE_IN_DIAMETERS = 1.5
# The nodes of a slice surround the axis if their mean unit radial vector is shorter than this
# (0 for a full ring, 2/pi = 0.64 for nodes on one half-circle, 1 on one side).
LARGEST_RING_IMBALANCE = 0.5


def _unit(axis, owner):
    a = np.asarray(axis, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or not np.linalg.norm(a) > 0:
        raise ValueError(f"{owner}: axis = {axis!r} is not allowed; allowed: three finite numbers, not all zero")
    return a / np.linalg.norm(a)


def neck_radius(cell, axis=(0, 0, 1), bins=None, check_shape=True):
    """Smallest mean distance of the nodes from the cell's axis over ``bins`` slices along it
    (the minimum of ``radius_profile``; default about sqrt(N) / 2 slices). For a mesh closed
    through a periodic axis the slices span one period. ``check_shape=False`` skips the
    tube-likeness checks: a stop condition watching a tube that pinches (whose neck may drift
    off the axis) must report the neck, not fail."""
    _unit(axis, "neck_radius")  # errors name the function the user called
    return float(np.min(_profile(cell.positions, cell.mesh.period, axis, bins, "neck_radius", check_shape)[1]))


def radius_profile(cell, axis=(0, 0, 1), bins=None, check_shape=True):
    """The tube's radius profile r(s): node distances from the axis (through the node centroid)
    averaged in ``bins`` equal slices along it (default about sqrt(N) / 2; one period for a mesh
    closed through a periodic axis). Returns (slice centres s, radii)."""
    return _profile(cell.positions, cell.mesh.period, axis, bins, "radius_profile", check_shape)


def _profile(x, period, axis, bins, owner, check_shape=True):
    a = _unit(axis, owner)
    x = np.asarray(x, dtype=float)
    period = np.asarray(period, dtype=float)
    along_axis = int(np.argmax(np.abs(a)))
    length = period[along_axis] if period[along_axis] > 0 and abs(a[along_axis]) == 1.0 else 0.0
    automatic = bins is None
    if automatic:
        bins = max(4, int(np.sqrt(len(x)) / 2))
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 1:
        raise ValueError(f"{owner}: bins = {bins!r} is not allowed; allowed: an integer >= 1")
    offset = x - x.mean(axis=0)
    s = offset @ a
    if length > 0:  # closed through the periodic axis: the slices span one period
        start, span = 0.0, length
        coordinate = np.mod(x[:, along_axis], length)
    else:
        start, span = s.min(), max(s.max() - s.min(), 1e-300)
        coordinate = s
    radial_vectors = offset - s[:, None] * a
    radial = np.linalg.norm(radial_vectors, axis=1)
    if check_shape and length == 0 and span < SHORTEST_TUBE_IN_DIAMETERS * 2 * radial.mean():
        raise ValueError(
            f"{owner}: the cell is not tube-like along axis {tuple(a.round(6))}: it extends "
            f"{span:.4g} along it but its mean diameter is {2 * radial.mean():.4g}; allowed: an "
            f"extent of at least {SHORTEST_TUBE_IN_DIAMETERS} mean diameters (is the axis the "
            f"tube's long axis?)")
    while True:
        index = np.minimum(((coordinate - start) / span * bins).astype(int), bins - 1)
        sums = np.bincount(index, weights=radial, minlength=bins)
        counts = np.bincount(index, minlength=bins)
        if not np.any(counts == 0):
            break
        if not automatic or bins <= 2:
            raise ValueError(f"{owner}: bins = {bins} leaves slices without nodes; allowed: fewer bins")
        bins -= 1  # the default adapts to the node rings
    directions = radial_vectors / np.maximum(radial, 1e-300)[:, None]
    imbalance = np.linalg.norm(np.stack([np.bincount(index, weights=directions[:, d], minlength=bins)
                                         for d in range(3)], axis=1), axis=1) / counts
    worst = int(np.argmax(imbalance))
    if check_shape and imbalance[worst] > LARGEST_RING_IMBALANCE:
        raise ValueError(
            f"{owner}: the cell is not tube-like along axis {tuple(a.round(6))}: the nodes of slice "
            f"{worst} of {bins} lie on one side of the axis (mean radial direction "
            f"{imbalance[worst]:.2f}, allowed: at most {LARGEST_RING_IMBALANCE}); a bent tube or "
            f"the wrong axis")
    centres = start + (np.arange(bins) + 0.5) * span / bins
    return centres, sums / counts


def _modes(centres, radii):
    amplitudes = _core.analysis.fourier_amplitudes(radii)
    n = len(radii)
    span = (centres[1] - centres[0]) * n if n > 1 else 1.0
    return 2 * np.pi * np.arange(len(amplitudes)) / span, amplitudes


def tube_modes(cell, axis=(0, 0, 1), bins=None, check_shape=True):
    """Fourier amplitudes of the radius profile: |r_m| for the modes m = 0 .. bins/2 of the
    slice profile (m = 0 the mean radius; mode m has the wavenumber 2 pi m / length), the
    amplitude of r(s) = r_0 + sum_m |r_m| cos(2 pi m s / L + phase), by FFTW. Returns
    (wavenumbers, amplitudes)."""
    return _modes(*_profile(cell.positions, cell.mesh.period, axis, bins, "tube_modes", check_shape))


def tube_mode_series(trajectory, cell=0, axis=(0, 0, 1), bins=None, periodic=None):
    """The mode amplitudes of one cell in every frame of an H5MD trajectory
    (``cf.io.read_h5md``). ``periodic``: whether the tube closes through the periodic box along
    the axis; None decides from the first frame (box periodic along the axis and the nodes
    spanning more than 90 % of it). The slice count is fixed by the first frame. Returns (times,
    wavenumbers, amplitudes [frames, modes]), ready for ``growth_rates(times, amplitudes)``."""
    a = _unit(axis, "tube_mode_series")
    nodes = np.flatnonzero(np.asarray(trajectory.cell_of_node) == cell)
    if len(nodes) == 0:
        raise ValueError(f"tube_mode_series: cell = {cell!r} has no nodes in the trajectory; allowed: "
                         f"{sorted(set(np.asarray(trajectory.cell_of_node).tolist()))}")
    positions = np.asarray(trajectory.positions)[:, nodes]
    along_axis = int(np.argmax(np.abs(a)))
    edge = float(np.asarray(trajectory.box).reshape(-1, 3)[0][along_axis]) if np.size(trajectory.box) >= 3 else 0.0
    if periodic is None:
        extent = np.ptp(positions[0][:, along_axis])
        periodic = abs(a[along_axis]) == 1.0 and edge > 0 and extent > 0.9 * edge
    period = np.zeros(3)
    if periodic:
        period[along_axis] = edge
    centres, radii = _profile(positions[0], period, a, bins, "tube_mode_series")
    bins = len(radii)
    amplitudes = []
    for frame in positions:
        centres, radii = _profile(frame, period, a, bins, "tube_mode_series")
        wavenumbers, amplitude = _modes(centres, radii)
        amplitudes.append(amplitude)
    return np.asarray(trajectory.times, dtype=float), wavenumbers, np.array(amplitudes)


def growth_rates(times, amplitudes, start=None, stop=None):
    """Exponential growth rate of each mode from a time series of amplitudes (T, M) by a
    least-squares fit of log(amplitude) against time between ``start`` and ``stop`` (times);
    returns (rates, standard errors), one per mode."""
    t = np.asarray(times, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.shape[0] != t.shape[0] or t.shape[0] < 3:
        raise ValueError("growth_rates: times and amplitudes need the same length, at least 3")
    window = np.ones_like(t, dtype=bool)
    if start is not None:
        window &= t >= start
    if stop is not None:
        window &= t <= stop
    if window.sum() < 3:
        raise ValueError("growth_rates: fewer than 3 samples between start and stop")
    t = t[window]
    y = np.log(np.maximum(a[window], 1e-300))
    design = np.c_[t, np.ones_like(t)]
    coefficients, residual, _, _ = np.linalg.lstsq(design, y, rcond=None)
    rates = coefficients[0]
    dof = max(len(t) - 2, 1)
    scatter = np.sum((y - design @ coefficients) ** 2, axis=0) / dof
    errors = np.sqrt(scatter / np.sum((t - t.mean()) ** 2))
    return rates, errors
