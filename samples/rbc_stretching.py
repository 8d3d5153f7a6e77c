"""Optical-tweezers stretching of a red blood cell against Mills et al. (2004).

Run with:  build/pycortexflow samples/rbc_stretching.py [--subdivisions 3] [--plot stretch.png]

An Evans-Fung discocyte (diameter 7.82 um) with Skalak elasticity (G_s = 5.3 uN/m, C = 100),
Juelicher bending (kappa_B = 2e-19 J) and volume conservation is pulled by opposite forces
spread over the 5 % of its nodes at each end of the x axis (the contact patches of the beads)
and relaxed to equilibrium without a fluid (integrator.relax). Prints the axial and transverse
diameters for each force next to the measured means and ranges (physics-reference.md 8.2).
Units: um and pN, so that 1 uN/m = 1 pN/um and 1e-19 J = 0.1 pN um.
"""

import argparse

import numpy as np

import cortexflow as cf

# Mills et al. 2004 (physics-reference.md 8.2): force (pN), transverse and axial diameter (um)
# means and ranges.
MILLS = [
    (0.0, 7.740, 7.738, (7.11, 8.36), (7.16, 8.49)),
    (16.0, 6.707, 9.155, (5.94, 7.45), (8.34, 10.00)),
    (19.3, 6.489, 9.648, (5.86, 7.10), (8.70, 10.62)),
    (30.8, 6.107, 10.029, (5.32, 6.84), (8.91, 11.16)),
    (38.4, 5.944, 10.905, (5.09, 6.82), (9.72, 12.08)),
    (47.2, 5.399, 11.341, (4.49, 6.47), (10.06, 12.75)),
    (68.0, 4.963, 12.322, (3.87, 6.07), (10.90, 13.80)),
    (87.8, 4.747, 13.027, (3.60, 5.86), (11.44, 14.68)),
    (108.9, 4.475, 13.626, (3.40, 5.58), (11.78, 15.51)),
    (130.5, 4.529, 14.062, (3.45, 5.51), (12.14, 16.06)),
    (150.8, 4.475, 14.553, (3.46, 5.45), (12.43, 16.73)),
    (172.4, 4.475, 14.825, (3.59, 5.38), (12.70, 17.03)),
    (192.7, 4.257, 15.261, (3.44, 5.09), (12.95, 17.65)),
]


def stretch(force, subdivisions=3, shear_modulus=5.3, area_dilation=100.0, bending_modulus=0.2,
            contact_fraction=0.05, force_tolerance=1e-3):
    """Relaxed (axial, transverse) diameters in um under the pulling force (pN)."""
    system = cf.System(box_l=[40, 40, 40], time_step=1.0)
    cell = system.cells.add(cf.meshes.red_blood_cell(7.82, subdivisions), position=(20, 20, 20))
    cell.add(cf.interactions.Skalak(shear_modulus=shear_modulus, area_dilation=area_dilation))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=bending_modulus))
    cell.add(cf.interactions.VolumeConservation(modulus=100.0))
    order = np.argsort(cell.positions[:, 0])
    n = max(1, int(round(contact_fraction * cell.node_count)))
    if force > 0:
        cell.add_force(order[-n:].tolist(), (force / n, 0.0, 0.0))
        cell.add_force(order[:n].tolist(), (-force / n, 0.0, 0.0))
    if not system.integrator.relax(max_steps=300000, force_tolerance=force_tolerance):
        raise RuntimeError(f"rbc_stretching: no equilibrium at F = {force} pN "
                           f"({system.integrator.last_relaxation})")
    p = cell.positions
    return float(np.ptp(p[:, 0])), float(np.ptp(p[:, 1]))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subdivisions", type=int, default=3)
    parser.add_argument("--forces", type=float, nargs="*", default=None,
                        help="forces in pN (default: those of Mills et al.)")
    parser.add_argument("--plot", default=None)
    args = parser.parse_args()
    rows = [r for r in MILLS if args.forces is None or r[0] in args.forces]
    results = [(r, stretch(r[0], args.subdivisions)) for r in rows]
    if cf.mpi_rank() != 0:
        return
    print("| F (pN) | axial (um) | Mills | transverse (um) | Mills |")
    print("|---|---|---|---|---|")
    for (f, dt, da, rt, ra), (axial, transverse) in results:
        print(f"| {f:.1f} | {axial:.2f} | {da:.2f} ({ra[0]}-{ra[1]}) | {transverse:.2f} | "
              f"{dt:.2f} ({rt[0]}-{rt[1]}) |")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        force = [r[0] for r, _ in results]
        plt.errorbar([r[0] for r in MILLS], [r[2] for r in MILLS],
                     yerr=np.array([[r[2] - r[4][0], r[4][1] - r[2]] for r in MILLS]).T, fmt="o",
                     color="C0", label="Mills et al. 2004, axial")
        plt.errorbar([r[0] for r in MILLS], [r[1] for r in MILLS],
                     yerr=np.array([[r[1] - r[3][0], r[3][1] - r[1]] for r in MILLS]).T, fmt="s",
                     color="C1", label="Mills et al. 2004, transverse")
        plt.plot(force, [a for _, (a, _) in results], "-", color="C0", label="cortexflow, axial")
        plt.plot(force, [t for _, (_, t) in results], "-", color="C1", label="cortexflow, transverse")
        plt.xlabel("force (pN)")
        plt.ylabel("diameter (um)")
        plt.legend()
        plt.savefig(args.plot, dpi=120)
        print("wrote", args.plot)


if __name__ == "__main__":
    main()
