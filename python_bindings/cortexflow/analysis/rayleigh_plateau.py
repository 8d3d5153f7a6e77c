"""Rayleigh-Plateau dispersion relations, ``cf.analysis.rayleigh_plateau`` (NumPy in, NumPy out).

Growth rate sigma(k) of the axisymmetric perturbation r = R + eps exp(ikz + sigma t) of a thread
of radius R in Stokes flow, outer viscosity mu, inner lambda mu (physics-reference.md 4.2, 5.2;
computed in ``core/analysis/rayleigh_plateau``):

- a fluid interface with anisotropic tension ``tension_axial`` tau_z and ``tension_azimuthal``
  tau_phi (``tension=`` is the isotropic shorthand: Tomotika's relation). An anisotropic tension
  exerts a tangential force (tau_z - tau_phi)(dr/ds)/r besides the normal one;
  ``tangential_stress=True`` (default) keeps it, as the engine's ActiveStress does (it computes
  the full surface divergence), ``False`` drops it (the "normal-only" variant: unstable exactly
  for x = kR < sqrt(tau_phi / tau_z));
- an elastic interface: ``shear_modulus`` G_s and ``area_dilation`` C of the small-strain
  Skalak law (Hookean: area modulus G_s (1 + 2C)) and ``bending_modulus`` kappa_B, with the
  tensions above;
- ``viscosity_inner`` and ``viscosity_outer`` the dynamic viscosities inside and outside.

``growth_rate`` returns the real growth rate (1/time); ``frequency`` the imaginary part
(non-zero where an elastic interface under anisotropic tension oscillates as it grows).
``fastest_mode`` and ``unstable_band`` locate the maximum and the unstable wavenumbers;
``stability_diagram`` marks which (k, parameter) pairs grow; ``inviscid_growth_rate`` is
Rayleigh's inviscid limit (normal-only). Bad input (a non-positive radius or viscosity, k <= 0,
tensions of opposite sign without bending rigidity) raises ValueError naming the parameter.
"""

import math

import numpy as np

from .. import _core

__all__ = ["growth_rate", "frequency", "fastest_mode", "unstable_band", "stability_diagram",
           "inviscid_growth_rate"]


def _tensions(tension, tension_axial, tension_azimuthal):
    """(tau_z, tau_phi): ``tension`` for both, or the two given (one given: the other equal)."""
    if tension is not None:
        if tension_axial is not None or tension_azimuthal is not None:
            raise ValueError("rayleigh_plateau: give tension= (isotropic) or tension_axial= and "
                             "tension_azimuthal=, not both")
        return float(tension), float(tension)
    if tension_axial is None and tension_azimuthal is None:
        raise ValueError("rayleigh_plateau: give tension_axial= and tension_azimuthal= (or tension=)")
    if tension_axial is None:
        tension_axial = tension_azimuthal
    if tension_azimuthal is None:
        tension_azimuthal = tension_axial
    return float(tension_axial), float(tension_azimuthal)


def _rates(k, radius, viscosity_inner, viscosity_outer, tension_axial, tension_azimuthal, shear_modulus,
           area_dilation, bending_modulus, tangential_stress, tension):
    k = np.asarray(k, dtype=float)
    tau_z, tau_phi = _tensions(tension, tension_axial, tension_azimuthal)
    values = _core.analysis.rayleigh_plateau_growth_rates(
        np.ravel(k), float(radius), float(viscosity_inner), float(viscosity_outer), tau_z, tau_phi,
        float(shear_modulus), float(area_dilation), float(bending_modulus), bool(tangential_stress))
    return values.reshape(k.shape)


def growth_rate(k, radius=1.0, viscosity_inner=1.0, viscosity_outer=1.0, tension_axial=None,
                tension_azimuthal=None, shear_modulus=0.0, area_dilation=1.0, bending_modulus=0.0,
                tangential_stress=True, tension=None):
    """Growth rate omega (1/time) of the mode of wavenumber k (array, 1/length); positive grows."""
    return _rates(k, radius, viscosity_inner, viscosity_outer, tension_axial, tension_azimuthal,
                  shear_modulus, area_dilation, bending_modulus, tangential_stress, tension).real


def frequency(k, radius=1.0, viscosity_inner=1.0, viscosity_outer=1.0, tension_axial=None,
              tension_azimuthal=None, shear_modulus=0.0, area_dilation=1.0, bending_modulus=0.0,
              tangential_stress=True, tension=None):
    """Angular frequency (imaginary part of the rate) of the fastest-growing eigenmode at k."""
    return _rates(k, radius, viscosity_inner, viscosity_outer, tension_axial, tension_azimuthal,
                  shear_modulus, area_dilation, bending_modulus, tangential_stress, tension).imag


def _grid(radius, samples=4000, largest=6.0):
    return np.linspace(largest / samples, largest, samples) / radius


def fastest_mode(radius=1.0, **parameters):
    """(k_max, sigma_max) of the fastest-growing mode (golden-section refinement of a scan of
    0 < kR <= 6); (nan, sigma_max <= 0) when no mode grows."""
    k = _grid(radius)
    sigma = growth_rate(k, radius=radius, **parameters)
    best = int(np.argmax(sigma))
    if sigma[best] <= 0:
        return math.nan, float(sigma[best])
    lo, hi = k[max(best - 1, 0)], k[min(best + 1, len(k) - 1)]
    ratio = (math.sqrt(5) - 1) / 2
    f = lambda q: float(growth_rate(np.array([q]), radius=radius, **parameters)[0])  # noqa: E731
    a, b = lo, hi
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(80):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = f(d)
    k_max = 0.5 * (a + b)
    return k_max, f(k_max)


def unstable_band(radius=1.0, **parameters):
    """The wavenumber intervals [(k_lo, k_hi), ...] with sigma > 0 over 0 < kR <= 6, their ends
    refined by bisection (an interval that starts at the scan's first point starts at 0)."""
    k = _grid(radius)
    sigma = growth_rate(k, radius=radius, **parameters)
    f = lambda q: float(growth_rate(np.array([q]), radius=radius, **parameters)[0])  # noqa: E731

    def edge(a, b):
        fa = f(a)
        for _ in range(60):
            m = 0.5 * (a + b)
            if (f(m) > 0) == (fa > 0):
                a, fa = m, f(m)
            else:
                b = m
        return 0.5 * (a + b)

    bands, start = [], None
    for i, positive in enumerate(sigma > 0):
        if positive and start is None:
            start = 0.0 if i == 0 else edge(k[i - 1], k[i])
        if not positive and start is not None:
            bands.append((start, edge(k[i - 1], k[i])))
            start = None
    if start is not None:
        bands.append((start, float(k[-1])))
    return bands


def stability_diagram(wavenumbers, parameter, values, **parameters):
    """sigma on the grid (len(values), len(wavenumbers)) with ``parameter`` (a keyword of
    growth_rate, e.g. "shear_modulus") set to each of ``values``: where it is <= 0 the interface
    is stable."""
    return np.array([growth_rate(wavenumbers, **{**parameters, parameter: v}) for v in values])


def inviscid_growth_rate(k, radius=1.0, density=1.0, tension_axial=None, tension_azimuthal=None,
                         tension=None):
    """Rayleigh's inviscid growth rate omega (normal-only; 0 where the mode is stable)."""
    tau_z, tau_phi = _tensions(tension, tension_axial, tension_azimuthal)
    k = np.asarray(k, dtype=float)
    return _core.analysis.rayleigh_plateau_inviscid(np.ravel(k), float(radius), float(density), tau_z,
                                                    tau_phi).reshape(k.shape)
