"""Analytic Poiseuille solutions for body-force-driven flow (Krueger et al. 2017, sec. 2.2.1).

With force density f, dynamic viscosity mu = rho * nu:
- between plates at y0 < y1:  u(y) = f / (2 mu) (y - y0) (y1 - y);
- in a pipe of radius R:      u(r) = f / (4 mu) (R^2 - r^2),  flow rate Q = pi f R^4 / (8 mu).
"""

import math

import numpy as np


def plane_profile(y, y0, y1, force_density, density, kinematic_viscosity):
    """Velocity between walls at y0 and y1 (zero outside)."""
    y = np.asarray(y, dtype=float)
    mu = density * kinematic_viscosity
    u = force_density / (2.0 * mu) * (y - y0) * (y1 - y)
    return np.where((y > y0) & (y < y1), u, 0.0)


def pipe_flow_rate(radius, force_density, density, kinematic_viscosity):
    """Volume flow rate through a pipe of radius R (Hagen-Poiseuille)."""
    return math.pi * force_density * radius**4 / (8.0 * density * kinematic_viscosity)


def pipe_profile(r, radius, force_density, density, kinematic_viscosity):
    """Axial velocity at distance r from the axis (zero outside)."""
    r = np.asarray(r, dtype=float)
    u = force_density / (4.0 * density * kinematic_viscosity) * (radius**2 - r**2)
    return np.where(r < radius, u, 0.0)


def relative_l2_error(simulated, analytic):
    """||simulated - analytic||_2 / ||analytic||_2."""
    simulated = np.asarray(simulated, dtype=float)
    analytic = np.asarray(analytic, dtype=float)
    return float(np.linalg.norm(simulated - analytic) / np.linalg.norm(analytic))


def pipe_inlet_profile(center, axis, radius, mean_velocity):
    """Inlet profile for a pipe: u = 2 <u> (1 - r^2 / R^2) along ``axis`` inside the pipe, zero
    outside; a callable for ``lb.add_inlet(face, velocity=...)`` (positions (N, 3) in, (N, 3) out)."""
    center = np.asarray(center, dtype=float)
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)

    def profile(points):
        relative = np.asarray(points, dtype=float) - center
        radial = relative - np.outer(relative @ axis, axis)
        r2 = np.einsum("ij,ij->i", radial, radial)
        speed = np.where(r2 < radius**2, 2.0 * mean_velocity * (1.0 - r2 / radius**2), 0.0)
        return np.outer(speed, axis)

    return profile


def channel_inlet_profile(wall_axis, y0, y1, flow_axis, mean_velocity):
    """Inlet profile for a plane channel between walls at y0 < y1 along ``wall_axis``:
    u = 6 <u> (y - y0)(y1 - y) / (y1 - y0)^2 along ``flow_axis``."""

    def profile(points):
        y = np.asarray(points, dtype=float)[:, wall_axis]
        speed = np.where((y > y0) & (y < y1), 6.0 * mean_velocity * (y - y0) * (y1 - y) / (y1 - y0) ** 2, 0.0)
        out = np.zeros((len(y), 3))
        out[:, flow_axis] = speed
        return out

    return profile
