"""Capsule in shear: accuracy against cost over the membrane resolution and the IBM kernel.

Neo-Hookean capsule, a = 6, walls at H = 6a, Ca = mu g a / E_s = 0.05, shear strain 3: the
steady Taylor deformation against Ramanujan & Pozrikidis (0.262) and the membrane + coupling
time per step (one run, machine noise applies). Prints a Markdown table.

Run with:  build/pycortexflow maintainer/benchmarks/capsule_accuracy_cost.py
"""

import importlib.util
import pathlib
import numpy as np

import cortexflow as cf

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("capsule_in_shear", ROOT / "samples" / "capsule_in_shear.py")
capsule = importlib.util.module_from_spec(spec)
spec.loader.exec_module(capsule)


def main():
    print("| subdivisions | nodes | kernel | D | error vs RP | membrane + IBM (ms/step) |")
    print("|---|---|---|---|---|---|")
    for s in (2, 3, 4, 5):
        for kernel in ("2-point", "3-point", "4-point"):
            _, d, _ = capsule.run(0.05, radius=6.0, subdivisions=s, strain=3.0, samples=3,
                                  kernel=kernel, bending=False, volume=False)
            # Time per step of the membrane effects from a short separate run.
            system = cf.System(box_l=[36, 36, 36], time_step=1.0)
            system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
            system.ibm_kernel = kernel
            cell = system.cells.add(cf.meshes.icosphere(6.0, s), position=(18, 18, 18))
            cell.add(cf.interactions.NeoHookean(shear_modulus=1e-3))
            system.integrator.run(5)
            system.reset_timings()
            system.integrator.run(50)
            t = system.timings()
            cost = sum(t[e] for e in ("membrane_forces", "ibm_spread", "ibm_advect")) * 1e3
            print(f"| {s} | {10 * 4**s + 2} | {kernel} | {d[-1]:.3f} | {d[-1] / 0.262 - 1:+.1%} | "
                  f"{cost:.2f} |")


if __name__ == "__main__":
    main()
