"""An open pipe fed with capsules (cf.suspensions.Feeding), run identically under any number of
MPI ranks; rank 0 saves the result.

Usage: pycortexflow feeding_scene.py CASE STEPS OUT.npz (CASE: "pipe")
The pipe of testsuite/python/test_feeding.py, shortened: the ranks split the lattice along z,
cells enter at x- and leave at x+ while they cross the ranks' boundaries.
"""

import pathlib
import sys

import numpy as np

import cortexflow as cf

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from test_feeding import capsule_species, open_pipe  # noqa: E402

from cortexflow import suspensions  # noqa: E402


def main():
    _, steps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    system = open_pipe(length=48, radius=8.0, side=18)
    feeding = suspensions.Feeding(capsule_species(radius=2.5), hematocrit=0.15, check_every=20, seed=1)
    system.feeding = feeding
    system.integrator.run(steps, progress=False)
    positions = [np.asarray(cell.positions) for cell in system.cells]
    if cf.mpi_rank() == 0:
        np.savez(out, positions=np.concatenate(positions), inserted=len(feeding.inserted),
                 removed=len(feeding.removed), cells=len(positions),
                 zone=np.array([s["hematocrit"][0] for s in feeding.samples]))


if __name__ == "__main__":
    main()
