"""Cost of the active-stress force and of bending by fit, per node and force evaluation, against
the triangle-based Skalak + dihedral (or Juelicher) membrane: a sphere of 642 / 2562 / 10242
nodes, no fluid, forces evaluated with system.compute_forces() (the work of the
membrane_forces effect in a run). One core; prints a Markdown table.

Run with:  OMP_NUM_THREADS=1 build/pycortexflow maintainer/benchmarks/active_stress_benchmark.py
"""

import time

import numpy as np

import cortexflow as cf

CONFIGURATIONS = {
    "ActiveStress(tension) [quadric fit, one-ring]": lambda: [cf.interactions.ActiveStress(tension=1e-3)],
    "ActiveStress(tension, fit_order=4) [quartic, two-ring]":
        lambda: [cf.interactions.ActiveStress(tension=1e-3, fit_order=4)],
    "ActiveStress(axial, azimuthal, axis)":
        lambda: [cf.interactions.ActiveStress(axial=1e-3, azimuthal=2e-3, axis=(0, 0, 1))],
    "HelfrichBending(parabolic) [quartic, two-ring]":
        lambda: [cf.interactions.HelfrichBending(bending_modulus=1e-3, method="parabolic")],
    "Skalak(method='thinshell')":
        lambda: [cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=1.0, method="thinshell")],
    "Skalak + HelfrichBending(dihedral)":
        lambda: [cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=1.0),
                 cf.interactions.HelfrichBending(bending_modulus=1e-3, method="dihedral")],
    "Skalak + HelfrichBending(juelicher)":
        lambda: [cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=1.0),
                 cf.interactions.HelfrichBending(bending_modulus=1e-3, method="juelicher")],
}


def cost(subdivisions, make, repeats=20):
    system = cf.System(box_l=[40, 40, 40], time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(10.0, subdivisions), position=(20, 20, 20))
    # A slightly irregular shape, so that the fits iterate as they do on a deformed cell.
    x = cell.positions - 20
    cell.positions = 20 + x * (1 + 0.05 * np.sin(x @ np.array([0.3, 0.2, 0.4])))[:, None]
    for interaction in make():
        cell.add(interaction)
    system.compute_forces()
    best = float("inf")
    for _ in range(3):  # best of three: the machine is shared
        start = time.perf_counter()
        for _ in range(repeats):
            system.compute_forces()
        best = min(best, (time.perf_counter() - start) / repeats)
    return cell.node_count, best / cell.node_count * 1e9


def main():
    print(f"threads: {cf.get_num_threads()}")
    sizes = (3, 4, 5)
    header = "| forces | " + " | ".join(f"{10 * 4**s + 2} nodes (ns/node)" for s in sizes) + " |"
    print(header)
    print("|---|" + "---|" * len(sizes))
    for name, make in CONFIGURATIONS.items():
        row = [cost(s, make)[1] for s in sizes]
        print(f"| {name} | " + " | ".join(f"{v:.0f}" for v in row) + " |")


if __name__ == "__main__":
    main()
