"""What cells cost a user (issue 16, item 7): the whole step's time with cells over that of the
same lattice without them, and the difference per membrane node and step, on one thread and on
two. Cases: one 642-node red blood cell in 64^3 and 128^3 lattices (the cost of a cell should
not grow with the lattice) and the 100-RBC suspension of membrane_benchmark.py (128x64x64).
Best of three runs each; prints a Markdown table.

Run with:  build/pycortexflow maintainer/benchmarks/cell_cost_benchmark.py
"""

import time

import cortexflow as cf
from membrane_benchmark import add_hundred_rbcs


def one_rbc(system):
    box = system.box_l
    cell = system.cells.add(cf.meshes.red_blood_cell(8.0, 3), position=tuple(b / 2 for b in box))
    cell.add(cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=10.0))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-3))
    cell.add(cf.interactions.VolumeConservation(modulus=1e-2))


def step_time(box, add_cells, steps):
    """Seconds per step (best of three) and the collide-and-stream part of it."""
    system = cf.System(box_l=box, time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    if add_cells is not None:
        add_cells(system)
    system.integrator.run(5, progress=False)
    best = None
    for _ in range(3):
        system.reset_timings()
        started = time.perf_counter()
        system.integrator.run(steps, progress=False)
        row = ((time.perf_counter() - started) / steps, system.timings()["lb_collide_stream"])
        best = row if best is None or row[0] < best[0] else best
    nodes = sum(c.node_count for c in system.cells)
    return best, nodes


def main():
    cases = [("one RBC (642 nodes), 64^3", [64, 64, 64], one_rbc, 100),
             ("one RBC (642 nodes), 128^3", [128, 128, 128], one_rbc, 20),
             ("100 RBCs (64200 nodes), 128x64x64", [128, 64, 64], add_hundred_rbcs, 30)]
    print("| case | threads | step without cells (ms) | with cells (ms) | ratio | collide-stream ratio | "
          "extra per node and step (us) |")
    print("|---|---|---|---|---|---|---|")
    for threads in (1, 2):
        cf.set_num_threads(threads)
        for name, box, add, steps in cases:
            (bare, bare_lb), _ = step_time(box, None, steps)
            (cells, cells_lb), nodes = step_time(box, add, steps)
            print(f"| {name} | {threads} | {1e3 * bare:.2f} | {1e3 * cells:.2f} | {cells / bare:.3f} | "
                  f"{cells_lb / bare_lb:.3f} | {1e6 * (cells - bare) / nodes:.3f} |", flush=True)


if __name__ == "__main__":
    main()
