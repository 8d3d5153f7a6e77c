"""A Lees-Edwards scene run identically under any number of MPI ranks; rank 0 saves the result.

Usage: pycortexflow lees_edwards_scene.py CASE STEPS OUT.npz
The shear runs along z across y, so the ranks split x (the third axis): the sheared faces'
moment rows then come from the neighbour ranks. "fluid": a disturbed shear flow; "capsule": a
capsule that straddles the sheared face (routed coupling, supports across the face).
"""

import sys

import numpy as np

import cortexflow as cf


def main():
    case, steps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    shape = (12, 10, 8) if case == "fluid" else (16, 16, 16)
    system = cf.System(box_l=list(shape), time_step=1.0)
    system.lees_edwards.set_boundary_conditions(
        shear_direction="z", shear_plane_normal="y",
        protocol=cf.lees_edwards.LinearShear(shear_velocity=0.02, initial_pos_offset=1.3))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    velocity = cf.lees_edwards.linear_profile(system)
    x = (np.arange(shape[0]) + 0.5)[:, None, None]
    z = (np.arange(shape[2]) + 0.5)[None, None, :]
    velocity[..., 1] += 1e-3 * np.sin(2 * np.pi * x / shape[0]) * np.cos(2 * np.pi * z / shape[2])
    system.lb.velocity = velocity
    results = {}
    if case == "capsule":
        cell = system.cells.add(cf.meshes.icosphere(3.0, 2), position=(8.0, 0.5, 8.0))
        cell.add(cf.interactions.NeoHookean(shear_modulus=2e-3))
        cell.add(cf.interactions.VolumeConservation(modulus=1e-3))
    system.integrator.run(steps // 2)
    system.lb.reset_lees_edwards_shear_stress()
    system.integrator.run(steps - steps // 2)
    results["velocity"] = system.lb.velocity
    results["stress"] = np.array(system.lb.lees_edwards_shear_stress())
    if case == "capsule":
        results["positions"] = system.cells[0].positions
    if cf.mpi_rank() == 0:
        np.savez(out, **results)


if __name__ == "__main__":
    main()
