"""Accuracy versus cost of pipe flow: TRT vs MRT, double vs single precision, R = 4 ... 32.

Run with:  build/pycortexflow maintainer/benchmarks/pipe_accuracy_cost.py [--out FILE]

Flow-rate error against Hagen-Poiseuille after 20 viscous decay times of the slowest mode
(R^2 / (5.78 nu) each: converged to e^-20) in a pipe one node long, and the time per step of a
pipe 32 nodes long (2 threads unless OMP_NUM_THREADS says otherwise). Writes a Markdown table
(default: doc/pipe_accuracy_cost_table.md).
"""

import argparse
import pathlib
import time

import cortexflow as cf
from cortexflow.analysis import poiseuille

FORCE = 1e-6
NU = 1.0 / 6.0


def pipe(radius, length, collision, precision):
    side = 2 * radius + 2
    system = cf.System(box_l=[side, side, length], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=NU, collision=collision, precision=precision,
                    ext_force_density=(0, 0, FORCE))
    system.lb = lb
    lb.add_boundary(cf.shapes.Pipe(center=(side / 2, side / 2, 0), axis=(0, 0, 1), radius=radius))
    return system, lb


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parents[2] / "doc"
                                             / "pipe_accuracy_cost_table.md"))
    args = parser.parse_args()
    lines = ["| R | collision | precision | flow-rate error | ms per step (length 32) | MLUPS |",
             "|---|---|---|---|---|---|"]
    for radius in (4, 8, 16, 32):
        for collision in ("trt", "mrt"):
            for precision in ("double", "single"):
                system, lb = pipe(radius, 1, collision, precision)
                system.integrator.run(int(20 * radius**2 / (5.78 * NU)))
                flow_rate = lb.velocity[:, :, 0, 2].sum()
                error = flow_rate / poiseuille.pipe_flow_rate(radius, FORCE, 1.0, NU) - 1.0
                system, lb = pipe(radius, 32, collision, precision)
                system.integrator.run(10)
                start = time.perf_counter()
                system.integrator.run(200)
                seconds = (time.perf_counter() - start) / 200
                mlups = lb.fluid_node_count / seconds / 1e6
                lines.append(f"| {radius} | {collision.upper()} | {precision} | {error:+.2e} | "
                             f"{seconds * 1e3:.3f} | {mlups:.0f} |")
                print(lines[-1], flush=True)
    pathlib.Path(args.out).write_text("\n".join(lines) + "\n")
    print("wrote", args.out)


if __name__ == "__main__":
    main()
