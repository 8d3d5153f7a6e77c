"""Accuracy versus cost of the thin-shell fit: the active force of a constant isotropic tension
on a sphere (exact: -2 zeta / R along the normal) and the bending force by fit on a sphere
(exact: zero), for each stencil / fit order and mesh resolution: the largest nodal error and
the time per node of one force evaluation (one core). Writes doc/active_stress_accuracy_table.md.

Run with:  OMP_NUM_THREADS=1 build/pycortexflow maintainer/benchmarks/active_stress_accuracy_cost.py
"""

import pathlib
import time

import numpy as np

import cortexflow as cf

ROOT = pathlib.Path(__file__).resolve().parents[2]
VARIANTS = (("auto (one-ring)", 2), ("two_ring", 2), ("two_ring", 4))


def timed_forces(cell, system, repeats=10):
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(repeats):
            system.compute_forces()
        best = min(best, (time.perf_counter() - start) / repeats)
    return best / cell.node_count * 1e9


def sphere(subdivisions, interaction, radius=5.0):
    system = cf.System(box_l=[20] * 3, time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(radius, subdivisions), position=(10, 10, 10))
    cell.add(interaction)
    system.compute_forces()
    x = cell.positions - 10.0
    n = x / np.linalg.norm(x, axis=1)[:, None]
    f = cell.forces / cell.geometry()["node_area"][:, None]
    return cell, system, n, f


def main():
    rows = ["| force | stencil | fit order | nodes | max error | mean fit iterations | ns/node |",
            "|---|---|---|---|---|---|---|"]
    for stencil, order in VARIANTS:
        for s in (2, 3, 4, 5):
            name = "auto" if stencil.startswith("auto") else stencil
            stress = cf.interactions.ActiveStress(tension=1.0, stencil=name, fit_order=order)
            cell, system, n, f = sphere(s, stress)
            error = np.max(np.abs((f * n).sum(axis=1) / (-2 / 5.0) - 1))
            iterations = cell.geometry(stencil=name, fit_order=order)["fit_iterations"].mean()
            rows.append(f"| active (2 zeta / R) | {stencil} | {order} | {cell.node_count} | "
                        f"{error:.1e} | {iterations:.1f} | {timed_forces(cell, system):.0f} |")
    for method in ("parabolic", "meyer", "juelicher"):
        for s in (2, 3, 4, 5):
            bending = cf.interactions.HelfrichBending(bending_modulus=1.0, method=method)
            cell, system, n, f = sphere(s, bending)
            error = np.max(np.linalg.norm(f, axis=1)) * 5.0**3  # relative to kappa / R^3
            label = "two_ring | 4" if method == "parabolic" else "- | -"
            rows.append(f"| bending {method} (0, per kappa/R^3) | {label} | {cell.node_count} | "
                        f"{error:.1e} | - | {timed_forces(cell, system):.0f} |")
    table = "\n".join(rows) + "\n"
    (ROOT / "doc" / "active_stress_accuracy_table.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
