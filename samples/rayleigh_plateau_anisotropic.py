"""Rayleigh-Plateau instability of a thread with anisotropic tension: dispersion curves and
simulated growth rates on them.

Run with:  build/pycortexflow samples/rayleigh_plateau_anisotropic.py [--ratios 0.5 1 2]
               [--simulate 0.45 0.6] [--plot rayleigh_plateau_anisotropic.png]

For each ratio tau_z / tau_phi of axial to azimuthal tension the growth rate sigma(x = kR) of
an axisymmetric perturbation of a thread (viscosity ratio 1) from cf.analysis.rayleigh_plateau,
with the tangential stress of the anisotropic tension (solid; the variant the engine's
ActiveStress follows) and without it (dashed, the normal-only variant). Prints the fastest mode
and the unstable band of each. ``--simulate`` runs, for every ratio, a perturbed periodic tube in
a periodic LB box at those x (cf.analysis.thread_growth.measure, R = 5, 32 nodes around, box 12 R
or 7/k, whichever is wider, LB viscosity 1/2: doc/rayleigh_plateau.md) and marks the fitted
rates on the curves. The rates are
plotted in units of tau_phi / (mu R).
"""

import argparse

import numpy as np

import cortexflow as cf

rp = cf.analysis.rayleigh_plateau


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ratios", type=float, nargs="+", default=[0.5, 1.0, 2.0], help="tau_z / tau_phi")
    parser.add_argument("--simulate", type=float, nargs="*", default=[0.6], help="x = kR to simulate")
    parser.add_argument("--radius", type=float, default=5.0, help="tube radius (lattice units)")
    parser.add_argument("--resolution", type=int, default=32, help="nodes around the tube")
    parser.add_argument("--simulate-ratios", type=float, nargs="*", default=None,
                        help="the ratios to simulate (default: all of --ratios)")
    parser.add_argument("--e-folds", type=float, default=2.5, help="growth each simulated run lasts")
    parser.add_argument("--plot", default="rayleigh_plateau_anisotropic.png")
    args = parser.parse_args()

    x = np.linspace(0.01, 1.6, 400)
    # tau_phi and nu of the simulations (lattice units): nu = 1/2 keeps the fluid's inertia out of
    # the growth (sigma / (nu k^2) < 0.05, doc/rayleigh_plateau.md).
    tension, viscosity = 1e-2, 0.5
    unit = tension / (viscosity * args.radius)  # sigma in units of tau_phi / (mu R)
    curves, points = {}, {}
    print("| tau_z/tau_phi | variant | x_max | sigma_max mu R / tau_phi | unstable band (x) |")
    print("|---|---|---|---|---|")
    for ratio in args.ratios:
        for tangential in (True, False):
            parameters = dict(tension_axial=ratio, tension_azimuthal=1.0, tangential_stress=tangential)
            curves[ratio, tangential] = rp.growth_rate(x, **parameters)
            k_max, sigma_max = rp.fastest_mode(**parameters)
            band = ", ".join(f"{a:.3f}-{b:.3f}" for a, b in rp.unstable_band(**parameters)) or "stable"
            variant = "full" if tangential else "normal-only"
            print(f"| {ratio:g} | {variant} | {k_max:.3f} | {sigma_max:.4f} | {band} |")
        simulated = args.ratios if args.simulate_ratios is None else args.simulate_ratios
        for xs in args.simulate if ratio in simulated else []:
            m = cf.analysis.thread_growth.measure(
                xs, radius=args.radius, resolution=args.resolution, width_ratio=max(12.0, 7.0 / xs),
                viscosity=viscosity, tension_axial=ratio * tension, tension_azimuthal=tension,
                e_folds=args.e_folds)
            points.setdefault(ratio, []).append((m["x"], m["rate"] / unit, m["error"] / unit, m["ratio"]))
            print(f"simulated tau_z/tau_phi = {ratio:g}, x = {m['x']:.3f}: sigma mu R / tau_phi = "
                  f"{m['rate'] / unit:.5f} +- {m['error'] / unit:.5f}, theory {m['theory'] / unit:.5f} "
                  f"(ratio {m['ratio']:.3f}; {m['steps']} steps, {1e3 * m['seconds_per_step']:.1f} ms/step)",
                  flush=True)

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for i, ratio in enumerate(args.ratios):
            color = f"C{i}"
            ax.plot(x, curves[ratio, True], color=color, label=f"$\\tau_z/\\tau_\\varphi$ = {ratio:g}")
            ax.plot(x, curves[ratio, False], color=color, linestyle="--", linewidth=0.8)
            if ratio in points:
                px, py, pe, _ = np.array(points[ratio]).T
                ax.errorbar(px, py, yerr=pe, color=color, marker="o", linestyle="none")
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        ax.set_xlabel("$kR$")
        ax.set_ylabel("$\\sigma \\mu R / \\tau_\\varphi$")
        ax.set_ylim(-0.05, None)
        ax.set_title("solid: with tangential stress (engine), dashed: normal-only; dots: LB-IBM", fontsize=8)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
