"""Rayleigh-Plateau instability of an elastic thread: stability diagram and a limited-instability
run.

Run with:  build/pycortexflow samples/rayleigh_plateau_elastic.py [--x 0.6]
               [--moduli 0.5 1.5] [--plot rayleigh_plateau_elastic.png]

The stability diagram: the growth rate sigma(x = kR, G_s) of a thread under isotropic active
tension tau with a Skalak membrane (area dilation C = 1, stress-free reference the unperturbed
cylinder; cf.analysis.rayleigh_plateau), with its neutral curve G_s = tau (1 - x^2) (1 + C) /
(2 (1 + 2C)) (physics-reference.md 5.2: the static balance tau (1 - x^2) = Y_s). Above the curve
the interface is stable: shear elasticity limits the instability to the long waves and removes
it once G_s exceeds tau (1 + C) / (2 (1 + 2C)).

The runs: a periodic tube perturbed at x in a periodic LB box (cf.analysis.thread_growth.measure)
with G_s at the given multiples of the critical modulus of that mode: below it the perturbation
grows, above it it decays instead of pinching (default 0.9 and 1.1 G_c: the critical modulus
located within 10 %). With one run on either side the critical modulus is also estimated by
linear interpolation of the fitted rates (biased: the simulated decay is slower than the
theory's, doc/rayleigh_plateau.md).
"""

import argparse

import numpy as np

import cortexflow as cf

rp = cf.analysis.rayleigh_plateau


def critical_modulus(x, tension, area_dilation):
    """G_s at which the mode x is neutral: Y_s = 2 G_s (1 + 2C) / (1 + C) = tau (1 - x^2)."""
    return tension * (1 - x * x) * (1 + area_dilation) / (2 * (1 + 2 * area_dilation))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--x", type=float, default=0.6, help="the simulated mode kR")
    parser.add_argument("--moduli", type=float, nargs="*", default=[0.9, 1.1],
                        help="G_s of the runs in units of the critical modulus of the mode")
    parser.add_argument("--radius", type=float, default=5.0)
    parser.add_argument("--resolution", type=int, default=32)
    parser.add_argument("--plot", default="rayleigh_plateau_elastic.png")
    args = parser.parse_args()
    tension, area_dilation = 4e-2, 1.0

    x = np.linspace(0.02, 1.2, 120)
    moduli = np.linspace(0.0, 0.5, 101)  # G_s / tau
    grid = rp.stability_diagram(x, "shear_modulus", moduli, tension=1.0, area_dilation=area_dilation)
    print(f"stable for every wavenumber from G_s / tau = {critical_modulus(0.0, 1.0, area_dilation):.4f} "
          "(the long-wave limit of the neutral curve)")
    for g in (0.0, 0.1, 0.2, 0.3):
        band = rp.unstable_band(tension=1.0, shear_modulus=g, area_dilation=area_dilation)
        print(f"G_s / tau = {g:.2f}: unstable band "
              + (", ".join(f"{a:.3f} < x < {b:.3f}" for a, b in band) or "none"))

    critical = critical_modulus(args.x, tension, area_dilation)
    runs = []
    for factor in args.moduli:
        m = cf.analysis.thread_growth.measure(
            args.x, radius=args.radius, resolution=args.resolution, tension_axial=tension,
            tension_azimuthal=tension, shear_modulus=factor * critical, area_dilation=area_dilation,
            e_folds=1.0)
        runs.append((factor, m))
        trend = "grows" if m["rate"] > 0 else "decays"
        print(f"G_s = {factor:g} G_c: {trend}, sigma = {m['rate']:.3e} +- {m['error']:.1e} per step, theory "
              f"{m['theory']:.3e} (ratio {m['ratio']:.3f}); amplitude {m['amplitudes'][0]:.4f} -> "
              f"{m['amplitudes'][-1]:.4f}", flush=True)
    below = [(f, m) for f, m in runs if m["rate"] > 0]
    above = [(f, m) for f, m in runs if m["rate"] <= 0]
    if below and above:
        (f1, m1), (f2, m2) = max(below, key=lambda r: r[0]), min(above, key=lambda r: r[0])
        located = f1 + (f2 - f1) * m1["rate"] / (m1["rate"] - m2["rate"])
        print(f"critical modulus located at {located:.3f} G_c (theory 1; x = {m1['x']:.3f}, "
              f"G_c = {critical:.4e})")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
        limit = np.abs(grid).max()
        image = left.pcolormesh(x, moduli, grid, cmap="RdBu_r", vmin=-limit, vmax=limit, shading="auto")
        left.contour(x, moduli, grid, levels=[0.0], colors="k")
        left.plot(x, critical_modulus(x, 1.0, area_dilation), "y--", label="static balance")
        left.set_xlabel("$kR$")
        left.set_ylabel("$G_s / \\tau$")
        left.set_title("growth rate $\\sigma \\mu R/\\tau$ (red: unstable)", fontsize=9)
        left.legend(loc="upper right", fontsize=8)
        fig.colorbar(image, ax=left)
        for factor, m in runs:
            right.semilogy(m["times"], m["amplitudes"] / args.radius, label=f"$G_s$ = {factor:g} $G_c$")
        right.set_xlabel("time step")
        right.set_ylabel("mode amplitude / R")
        right.set_title(f"simulated tube, kR = {args.x:g}", fontsize=9)
        if runs:
            right.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
