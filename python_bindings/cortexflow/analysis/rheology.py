"""Suspension rheology: the particle stress from the membranes' stresslets (Batchelor, J. Fluid
Mech. 41, 545 (1970)), and the in vitro fits of blood's apparent viscosity and Fahraeus effect
in tubes (Pries, Neuhaus & Gaehtgens 1992) to compare against.

The bulk stress of a suspension averaged over the volume V is the fluid's viscous stress plus
the particle stress

    sigma_p = (1 / V) sum over cells of S,   S = -sum_i (x_i - c) F_i^T (symmetrised),

with F_i the force the membrane puts on the fluid at node i (the membrane forces the immersed
boundary spreads) and c the cell's centroid (cf.Cell.stresslet). With the immersed boundary the
fluid fills the cells too, with the same viscosity, so the fluid's part averages to
eta <grad u + grad u^T>; its shear component is eta * gamma exactly wherever the mean shear
rate is fixed by the boundaries (Lees-Edwards images sliding by v over L, or walls moving apart
at v over H: the mean of du_s/dy over the box is v / L). The relative (apparent) viscosity is
then

    eta_r = 1 + sigma_p[s, n] / (eta gamma)        (s shear direction, n its normal).

Only the membranes' own interactions enter S: contact forces between cells (the repulsion)
have a pair term that a per-cell sum cannot hold, and are left out (subdominant in dense RBC
suspensions: Gross, Kruger & Varnik, arXiv 1401.2914).
"""

import numpy as np

from .. import _core

__all__ = ["particle_stress", "relative_viscosity", "pries_relative_viscosity", "fahraeus_tube_hematocrit",
           "discharge_hematocrit"]


def particle_stress(system, volume=None):
    """The (3, 3) particle stress (1 / V) sum S of the cells at their current positions
    (simulation units of stress). `volume`: the averaging volume, default the box's."""
    if volume is None:
        volume = float(np.prod(system.box_l))
    if not volume > 0:
        raise ValueError(f"particle_stress: volume = {volume!r} is not allowed; allowed: a number > 0")
    # One C++ call over all cells (threaded), each cell's forces at its current positions.
    return np.asarray(_core.analysis.membrane_stresslet_sum(system._core.cells)) / volume


def relative_viscosity(system, shear_rate=None, shear_direction=None, shear_plane_normal=None, volume=None):
    """eta_r = 1 + sigma_p[s, n] / (eta gamma) at the current positions (a snapshot: average it
    over time in a steady state). Under Lees-Edwards the axes and the shear rate come from
    system.lees_edwards (gamma = shear_velocity / L_n); between walls give them
    (shear_rate = (u_top - u_bottom) / H). eta = density * kinematic_viscosity of the fluid."""
    le = system.lees_edwards
    shear_direction = shear_direction or le.shear_direction
    shear_plane_normal = shear_plane_normal or le.shear_plane_normal
    if shear_direction is None or shear_plane_normal is None:
        raise ValueError("relative_viscosity: shear_direction and shear_plane_normal are needed without "
                         "Lees-Edwards boundary conditions")
    axes = "xyz"
    s, n = axes.index(shear_direction), axes.index(shear_plane_normal)
    if shear_rate is None:
        if le.shear_direction is None:
            raise ValueError("relative_viscosity: shear_rate is needed without Lees-Edwards boundary conditions")
        shear_rate = le.shear_velocity / system.box_l[n]
    if not shear_rate or not np.isfinite(shear_rate):
        raise ValueError(f"relative_viscosity: shear_rate = {shear_rate!r} is not allowed; allowed: a finite "
                         "number != 0")
    if system.lb is None:
        raise ValueError("relative_viscosity: needs a fluid (system.lb = ...)")
    params = system.lb.get_params()
    eta = params["density"] * params["kinematic_viscosity"]
    sigma = particle_stress(system, volume)
    return 1.0 + sigma[s, n] / (eta * shear_rate)


def pries_relative_viscosity(diameter_um, discharge_hematocrit):
    """Relative apparent viscosity of blood in a glass tube: the in vitro fit of Pries, Neuhaus &
    Gaehtgens, Am. J. Physiol. 263, H1770 (1992), eq. 7-9 (physics-reference.md section 13).
    `diameter_um` in micrometres (the fit's variable), `discharge_hematocrit` in [0, 1). The
    fit scatters by several % around the data."""
    d = np.asarray(diameter_um, dtype=float)
    h = np.asarray(discharge_hematocrit, dtype=float)
    if np.any(~np.isfinite(d)) or np.any(d <= 0):
        raise ValueError(f"pries_relative_viscosity: diameter_um = {diameter_um!r} is not allowed; allowed: "
                         "a diameter > 0 in micrometres")
    if np.any(~np.isfinite(h)) or np.any(h < 0) or np.any(h >= 1):
        raise ValueError(f"pries_relative_viscosity: discharge_hematocrit = {discharge_hematocrit!r} is not "
                         "allowed; allowed: 0 <= H_D < 1")
    at_45 = 220 * np.exp(-1.3 * d) + 3.2 - 2.44 * np.exp(-0.06 * d**0.645)
    shape = 1 / (1 + 1e-11 * d**12)
    c = (0.8 + np.exp(-0.075 * d)) * (-1 + shape) + shape
    result = 1 + (at_45 - 1) * ((1 - h) ** c - 1) / ((1 - 0.45) ** c - 1)
    return float(result) if np.ndim(result) == 0 else result


def fahraeus_tube_hematocrit(diameter_um, discharge_hematocrit):
    """The tube hematocrit H_T of a discharge hematocrit H_D (Fahraeus effect), Pries et al.
    (1992): H_T / H_D = H_D + (1 - H_D)(1 + 1.7 e^(-0.415 D) - 0.6 e^(-0.011 D)), D in um."""
    d = np.asarray(diameter_um, dtype=float)
    h = np.asarray(discharge_hematocrit, dtype=float)
    result = h * (h + (1 - h) * (1 + 1.7 * np.exp(-0.415 * d) - 0.6 * np.exp(-0.011 * d)))
    return float(result) if np.ndim(result) == 0 else result


def discharge_hematocrit(diameter_um, tube_hematocrit):
    """The discharge hematocrit whose Fahraeus tube hematocrit is `tube_hematocrit` (what a
    periodic simulation fixes), by bisection on fahraeus_tube_hematocrit (monotonic in H_D)."""
    target = float(tube_hematocrit)
    if not 0 <= target < 1:
        raise ValueError(f"discharge_hematocrit: tube_hematocrit = {tube_hematocrit!r} is not allowed; allowed: "
                         "0 <= H_T < 1")
    low, high = 0.0, 1.0 - 1e-12
    for _ in range(200):
        middle = 0.5 * (low + high)
        if fahraeus_tube_hematocrit(diameter_um, middle) < target:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)
