"""Accuracy versus cost of plane Poiseuille flow for BGK (tau = 1) and TRT (Lambda = 3/16).

Run with:  build/pycortexflow maintainer/benchmarks/poiseuille_accuracy_cost.py [--out FILE]

For channel widths 8, 16, 32, 64 it reports the relative L2 error of the steady profile (thin
1 x (W+2) x 1 channel, run to steady state: the flow is uniform along x and z) and the time per
step of a 32 x (W+2) x 32 channel with the same parameters (2 threads unless OMP_NUM_THREADS
says otherwise), and writes a Markdown table (default: doc/accuracy_cost_table.md).
"""

import argparse
import pathlib
import time

import numpy as np

import cortexflow as cf
from cortexflow.analysis import poiseuille

FORCE = 1e-6
NU = 1.0 / 6.0


def build(width, collision, lateral):
    ny = width + 2
    system = cf.System(box_l=[lateral, ny, lateral], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=NU, collision=collision, ext_force_density=(FORCE, 0, 0))
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(ny - 1.0)))
    return system, lb


def error_and_steps(width, collision):
    system, lb = build(width, collision, 1)
    steps = system.integrator.run_until_steady(tolerance=1e-11, check_every=200, max_steps=2_000_000)
    y = np.arange(width + 2) + 0.5
    fluid = ~lb.boundary_mask[0, :, 0]
    exact = poiseuille.plane_profile(y, 1.0, width + 1.0, FORCE, 1.0, NU)
    return poiseuille.relative_l2_error(lb.velocity[0, :, 0, 0][fluid], exact[fluid]), steps


def seconds_per_step(width, collision, steps=200):
    system, lb = build(width, collision, 32)
    system.integrator.run(10)
    start = time.perf_counter()
    system.integrator.run(steps)
    seconds = (time.perf_counter() - start) / steps
    return seconds, lb.fluid_node_count


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parents[2] / "doc" / "accuracy_cost_table.md"))
    args = parser.parse_args()
    rows = []
    for width in (8, 16, 32, 64):
        for collision in ("bgk", "trt"):
            error, steps = error_and_steps(width, collision)
            seconds, nodes = seconds_per_step(width, collision)
            rows.append((width, collision, error, steps, seconds, nodes / seconds / 1e6))
            print(f"width {width:3d} {collision}: error {error:.2e}, {steps} steps to steady state, "
                  f"{seconds * 1e3:.3f} ms per step ({nodes / seconds / 1e6:.0f} MLUPS)")
    lines = [
        "| width (nodes) | collision | relative L2 error | steps to steady state | ms per step (32 x (W+2) x 32) | MLUPS |",
        "|---|---|---|---|---|---|",
    ]
    for width, collision, error, steps, seconds, mlups in rows:
        lines.append(f"| {width} | {collision.upper()} | {error:.2e} | {steps} | {seconds * 1e3:.3f} | {mlups:.0f} |")
    pathlib.Path(args.out).write_text("\n".join(lines) + "\n")
    print("wrote", args.out)


if __name__ == "__main__":
    main()
