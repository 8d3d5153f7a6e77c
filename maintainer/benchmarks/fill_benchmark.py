"""The time cf.suspensions.fill takes to pack red blood cells into a tube (issue 16, item 1;
target: 1000 RBCs at 30 % in < 30 s on 2 cores): a periodic pipe of 20 um diameter at agrid
0.5 um (RBC diameter 7.82 um = 15.64 lattice units) whose length holds the cells at the
hematocrit asked; the meshes of 162 and 642 nodes. The lattice and its boundary are set up
before the clock starts (the fill's own tables, the packing and the cells' creation are timed).
Prints a Markdown table.

Run with:  build/pycortexflow maintainer/benchmarks/fill_benchmark.py [--cells 1000] [--hematocrit 0.3]
"""

import argparse
import math
import time

import cortexflow as cf
from cortexflow import suspensions


def run(cells, hematocrit, subdivisions, seed=1):
    rbc = cf.meshes.red_blood_cell(diameter=15.64, subdivisions=subdivisions)
    radius = 20.0
    volume = suspensions.Species(rbc, fraction=1.0).volume
    length = math.ceil(cells * volume / hematocrit / (math.pi * (radius - 0.5) ** 2))
    system = cf.System(box_l=[length, 44, 44], time_step=1.0, periodic=(True, True, True))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
    system.lb.add_boundary(cf.shapes.Pipe(center=(0, 22, 22), axis=(1, 0, 0), radius=radius))
    start = time.perf_counter()
    placed = suspensions.fill(system, None, [suspensions.Species(rbc, fraction=1.0)], hematocrit=hematocrit,
                              seed=seed)
    seconds = time.perf_counter() - start
    return len(placed), rbc.vertex_count, suspensions.hematocrit(system), suspensions.fill.last["sweeps"], seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=1000)
    parser.add_argument("--hematocrit", type=float, default=0.3)
    args = parser.parse_args()
    print("| cells | nodes per cell | hematocrit reached | sweeps | seconds |")
    print("|---|---|---|---|---|")
    for subdivisions in (2, 3):
        n, nodes, h, sweeps, seconds = run(args.cells, args.hematocrit, subdivisions)
        print(f"| {n} | {nodes} | {h:.4f} | {sweeps} | {seconds:.1f} |", flush=True)


if __name__ == "__main__":
    main()
