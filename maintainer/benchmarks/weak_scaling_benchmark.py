"""Weak scaling under MPI (issue 16, item 5): a periodic box of 32^3 lattice nodes and 8
capsules (162 nodes each) per rank, the fluid flowing diagonally so that the capsules cross the
ranks' boundaries; per rank and step, the bytes this rank sends (cf.mpi_traffic: halo,
all-to-all, reductions, broadcasts, all-gathers) and the time, the largest over the ranks; and
the cells' positions, saved for the comparison with one rank's run of the same box.

    mpiexec -n P build/pycortexflow maintainer/benchmarks/weak_scaling_benchmark.py BLOCKS OUT.json

BLOCKS is the number of 32^3 blocks of the box (the rank count of the run being scaled, also
when it runs on one rank for the comparison). maintainer/benchmarks/run_weak_scaling.sh runs
1, 2, 4 and 8 ranks (oversubscribed on this 2-core machine: the times then say nothing, the
bytes do) and prints the table of doc/parallel.md.
"""

import json
import sys
import time

import numpy as np

import cortexflow as cf

SIDE = 32
STEPS, WARM_UP = 400, 100


def main():
    blocks, out = int(sys.argv[1]), sys.argv[2]
    box = [SIDE * blocks, SIDE, SIDE]
    system = cf.System(box_l=box, time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    y = (np.arange(SIDE) + 0.5)[None, :, None]
    velocity = np.zeros(tuple(system.lb.shape) + (3,))
    velocity[..., 0] = 0.05 + 0.01 * np.sin(2 * np.pi * y / SIDE)
    velocity[..., 1] = 0.01
    system.lb.velocity = velocity
    mesh = cf.meshes.icosphere(3.0, 2)
    for b in range(blocks):
        for i in range(2):
            for j in range(2):
                for k in range(2):
                    cell = system.cells.add(mesh, position=(SIDE * b + 8 + 16 * i, 8 + 16 * j, 8 + 16 * k))
                    cell.add(cf.interactions.Skalak(shear_modulus=5e-3, area_dilation=2.0))
                    cell.add(cf.interactions.HelfrichBending(bending_modulus=5e-3))
    system.repulsion = cf.interactions.SoftRepulsion(strength=1e-3, cutoff=1.0)
    system.integrator.run(WARM_UP, progress=False)
    cf.mpi_traffic(reset=True)
    # The steps in one call of the core: integrator.run hands control back to Python about
    # every half second, and each return shares every cell's state with every rank (reported
    # apart, as "at the end of a run").
    started = time.perf_counter()
    system._core.integrate(STEPS - WARM_UP)
    seconds = (time.perf_counter() - started) / (STEPS - WARM_UP)
    sent = cf.mpi_traffic(reset=True)
    # One more step in its own call: its traffic is one step's and the end of a run's. The
    # long call's minus it is that of STEPS - WARM_UP - 1 steps alone.
    system._core.integrate(1)
    one = cf.mpi_traffic(reset=True)
    end_of_run = cf._core._mpi_max(float(sum(v for k, v in one.items() if k.endswith("bytes"))))
    per_step = {key: cf._core._mpi_max(float(value - one[key])) / (STEPS - WARM_UP - 1)
                for key, value in sent.items()}
    positions = np.concatenate([cell.positions for cell in system.cells])
    result = {"ranks": cf.mpi_size(), "blocks": blocks, "seconds_per_step": cf._core._mpi_max(seconds),
              "per_step": per_step, "end_of_run_bytes": end_of_run, "migrations": int(system.cell_migrations)}
    if cf.mpi_rank() == 0:
        np.save(out.replace(".json", ".npy"), positions)
        with open(out, "w") as f:
            json.dump(result, f)


if __name__ == "__main__":
    main()
