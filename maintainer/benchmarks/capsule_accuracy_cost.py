"""Capsule in shear: accuracy against cost over the membrane resolution and the IBM kernel.

Neo-Hookean capsule, a = 6, walls 12a apart, a 6a periodic box, Re = 0.1, Ca = mu g a / E_s =
0.05 (the configuration of testsuite/validation/test_capsule_shear.py), shear strain 4: the
steady Taylor deformation (section extent, as the reference data; mean of the last strain)
against Ramanujan & Pozrikidis (0.262) and the membrane + coupling time per step (one run,
machine noise applies). Prints a Markdown table.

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
            radius, nu, reynolds = 6.0, 1 / 6, 0.1
            height = int(12 * radius) + 2
            shear_rate = reynolds * nu / radius**2
            _, d, _ = capsule.run(0.05, radius=radius, box=36, height=height, subdivisions=s,
                                  wall_velocity=shear_rate * (height - 2) / 2, strain=4.0,
                                  samples=16, kernel=kernel, nu=nu, bending=False, volume=False,
                                  definition="extent")
            steady = float(np.mean(d[-4:]))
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
            print(f"| {s} | {10 * 4**s + 2} | {kernel} | {steady:.4f} | {steady / 0.262 - 1:+.1%} | "
                  f"{cost:.2f} |", flush=True)


if __name__ == "__main__":
    main()
