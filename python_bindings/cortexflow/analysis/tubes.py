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
    (the minimum of ``radius_profile``; default about sqrt(N) / 2 slices). For a mesh closed
    through a periodic axis the slices span one period."""
    _unit(axis, "neck_radius")  # errors name the function the user called
    return float(np.min(radius_profile(cell, axis, bins)[1]))


def radius_profile(cell, axis=(0, 0, 1), bins=None):
    """The tube's radius profile r(s): node distances from the axis (through the node centroid)
    averaged in ``bins`` equal slices along it (default about sqrt(N) / 2; one period for a mesh
    closed through a periodic axis). Returns (slice centres s, radii)."""
    a = _unit(axis, "radius_profile")
    x = cell.positions
    period = np.asarray(cell.mesh.period, dtype=float)
    along_axis = int(np.argmax(np.abs(a)))
    length = period[along_axis] if period[along_axis] > 0 and abs(a[along_axis]) == 1.0 else 0.0
    automatic = bins is None
    if automatic:
        bins = max(4, int(np.sqrt(len(x)) / 2))
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 1:
        raise ValueError(f"radius_profile: bins = {bins!r} is not allowed; allowed: an integer >= 1")
    centre = x.mean(axis=0)
    s = (x - centre) @ a
    radial = np.linalg.norm((x - centre) - s[:, None] * a, axis=1)
    if length > 0:
        start, span = 0.0, length
        coordinate = np.mod(x[:, along_axis], length)
    else:
        start, span = s.min(), max(s.max() - s.min(), 1e-300)
        coordinate = s
    while True:
        index = np.minimum(((coordinate - start) / span * bins).astype(int), bins - 1)
        sums = np.bincount(index, weights=radial, minlength=bins)
        counts = np.bincount(index, minlength=bins)
        if not np.any(counts == 0):
            break
        if not automatic or bins <= 2:
            raise ValueError(f"radius_profile: bins = {bins} leaves slices without nodes; allowed: fewer bins")
        bins -= 1  # the default adapts to the node rings
    centres = start + (np.arange(bins) + 0.5) * span / bins
    return centres, sums / counts


def tube_modes(cell, axis=(0, 0, 1), bins=None):
    """Fourier amplitudes of the radius profile: |r_m| for the modes m = 0 .. bins/2 of the
    slice profile (m = 0 the mean radius; mode m has the wavenumber 2 pi m / length), the
    amplitude of r(s) = r_0 + sum_m |r_m| cos(2 pi m s / L + phase). Returns (wavenumbers,
    amplitudes)."""
    centres, radii = radius_profile(cell, axis, bins)
    n = len(radii)
    spectrum = np.fft.rfft(radii) / n
    amplitudes = np.abs(spectrum)
    amplitudes[1:] *= 2.0
    if n % 2 == 0:
        amplitudes[-1] /= 2.0
    span = (centres[1] - centres[0]) * n if n > 1 else 1.0
    return 2 * np.pi * np.arange(len(amplitudes)) / span, amplitudes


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
