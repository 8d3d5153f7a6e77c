"""Suspension rheology from the membranes' stresslets (Batchelor, J. Fluid Mech. 41, 545 (1970)).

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

__all__ = ["particle_stress", "relative_viscosity"]


def particle_stress(system, volume=None):
    """The (3, 3) particle stress (1 / V) sum S of the cells at their current positions
    (simulation units of stress). `volume`: the averaging volume, default the box's."""
    if volume is None:
        volume = float(np.prod(system.box_l))
    if not volume > 0:
        raise ValueError(f"particle_stress: volume = {volume!r} is not allowed; allowed: a number > 0")
    total = np.zeros((3, 3))
    for cell in system.cells:
        forces = cell.compute_membrane_forces()
        x = cell.positions - np.asarray(cell.centroid())
        s = -x.T @ forces
        total += 0.5 * (s + s.T)
    return total / volume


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
