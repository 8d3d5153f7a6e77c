"""Throughput of a dense suspension (issue 16, item 7): red blood cells (642 nodes, Skalak +
Helfrich + volume conservation, soft repulsion) at a hematocrit of 0.3 in a periodic tube of
20 um diameter (agrid 0.5 um, RBC 7.82 um), driven by a body force; cells placed by
cf.suspensions.fill. Prints RBC-steps per second and the time per step of each effect (best of
three runs of `--steps` steps, after a warm-up) as Markdown.

Run with:  build/pycortexflow maintainer/benchmarks/suspension_throughput_benchmark.py [--length 128] [--steps 50]
"""

import argparse
import time

import cortexflow as cf
from cortexflow import suspensions


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=int, default=128, help="tube length in lattice units (0.5 um)")
    parser.add_argument("--steps", type=int, default=50)
    args = parser.parse_args()
    system = cf.System(box_l=[args.length, 44, 44], time_step=1.0, periodic=(True, True, True))
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0, ext_force_density=(1e-5, 0, 0))
    system.lb.add_boundary(cf.shapes.Pipe(center=(0, 22, 22), axis=(1, 0, 0), radius=20.0))
    rbc = cf.meshes.red_blood_cell(diameter=15.64, subdivisions=3)
    membrane = [cf.interactions.Skalak(shear_modulus=4e-4, area_dilation=50.0),
                cf.interactions.HelfrichBending(bending_modulus=4e-3),
                cf.interactions.VolumeConservation(modulus=0.05)]
    cells = suspensions.fill(system, None, [suspensions.Species(rbc, membrane, fraction=1.0)], hematocrit=0.3, seed=1)
    system.repulsion = cf.interactions.SoftRepulsion(strength=1e-4, cutoff=1.0)
    system.integrator.run(10)
    best = None
    for _ in range(3):
        system.reset_timings()
        start = time.perf_counter()
        system.integrator.run(args.steps)
        seconds = (time.perf_counter() - start) / args.steps
        if best is None or seconds < best[0]:
            best = (seconds, system.timings())
    seconds, timings = best
    nodes = sum(c.node_count for c in cells)
    print(f"{len(cells)} RBCs ({nodes} nodes), hematocrit {suspensions.hematocrit(system):.3f}, lattice "
          f"{args.length} x 44 x 44; {cf.build_info().get('openmp_max_threads', '?')} threads")
    print(f"| quantity | value |\n|---|---|\n| step | {1e3 * seconds:.2f} ms |\n"
          f"| RBC-steps per second | {len(cells) / seconds:.0f} |\n| per membrane node and step | "
          f"{1e6 * seconds / nodes:.3f} us |")
    print("\n| effect | ms per step |\n|---|---|")
    for name, value in sorted(timings.items(), key=lambda item: -item[1]):
        print(f"| {name} | {1e3 * value:.3f} |")


if __name__ == "__main__":
    main()
