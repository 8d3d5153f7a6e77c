"""Membrane and immersed-boundary cost per node and step (one core unless OMP_NUM_THREADS says
otherwise): one red blood cell of 642 / 2562 / 10242 nodes with Skalak + Juelicher bending +
volume conservation in a 48^3 fluid, from the per-effect timings of the pipeline; and the set-up
time of 100 RBCs (meshes, reference shapes, interactions). Prints a Markdown table.

Run with:  OMP_NUM_THREADS=1 build/pycortexflow maintainer/benchmarks/membrane_benchmark.py
"""

import time

import cortexflow as cf

EFFECTS = ("membrane_forces", "ibm_spread", "ibm_advect")


def one_cell(subdivisions, steps=100):
    system = cf.System(box_l=[48, 48, 48], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    cell = system.cells.add(cf.meshes.red_blood_cell(16.0, subdivisions), position=(24, 24, 24))
    cell.add(cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=10.0))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-3))
    cell.add(cf.interactions.VolumeConservation(modulus=1e-2))
    system.integrator.run(10)
    best = None
    for _ in range(3):  # best of three: the machine is shared
        system.reset_timings()
        system.integrator.run(steps)
        t = system.timings()
        if best is None or sum(t[e] for e in EFFECTS) < sum(best[e] for e in EFFECTS):
            best = t
    return cell.node_count, {e: best[e] / cell.node_count * 1e9 for e in EFFECTS}


def add_hundred_rbcs(system):
    """100 RBCs of 642 nodes (Skalak + bending + volume conservation) on a grid in 128x64x64."""
    mesh = cf.meshes.red_blood_cell(8.0, 3)
    for i in range(100):
        cell = system.cells.add(mesh, position=(8 + (i % 10) * 11.5, 8 + (i // 10) % 5 * 11,
                                                16 + (i // 50) * 30))
        cell.add(cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=10.0))
        cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-3))
        cell.add(cf.interactions.VolumeConservation(modulus=1e-2))


def setup_100_cells():
    start = time.perf_counter()
    add_hundred_rbcs(cf.System(box_l=[128, 64, 64], time_step=1.0))
    return time.perf_counter() - start


def hundred_cells(steps=50):
    """100 RBCs of 642 nodes in a 128 x 64 x 64 lattice: ns per node and step of the membrane
    forces, spreading and interpolation (the cells' forces run one thread per cell)."""
    system = cf.System(box_l=[128, 64, 64], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    add_hundred_rbcs(system)
    system.integrator.run(5)
    nodes = sum(c.node_count for c in system.cells)
    best = None
    for _ in range(3):
        system.reset_timings()
        system.integrator.run(steps)
        t = system.timings()
        if best is None or sum(t[e] for e in EFFECTS) < sum(best[e] for e in EFFECTS):
            best = t
    return nodes, {e: best[e] / nodes * 1e9 for e in EFFECTS}, best["lb_collide_stream"]


def main():
    print(f"threads: {cf.get_num_threads()}")
    print("| nodes | membrane forces (ns/node) | spreading | interpolation + advection | total (us/node) |")
    print("|---|---|---|---|---|")
    for s in (3, 4, 5):
        n, t = one_cell(s)
        total = sum(t.values()) / 1000
        print(f"| {n} | {t['membrane_forces']:.0f} | {t['ibm_spread']:.0f} | {t['ibm_advect']:.0f} | {total:.3f} |")
    n, t, lb = hundred_cells()
    total = sum(t.values()) / 1000
    print(f"| 100 RBCs, {n} nodes, 128x64x64 | {t['membrane_forces']:.0f} | {t['ibm_spread']:.0f} | "
          f"{t['ibm_advect']:.0f} | {total:.3f} |")
    print(f"\n(LB step of the 128x64x64 lattice: {lb * 1e3:.1f} ms)")
    print(f"\nset-up of 100 RBCs (642 nodes, 3 interactions each): {setup_100_cells():.3f} s")


if __name__ == "__main__":
    main()
