"""Rayleigh-Plateau thread: growth-rate accuracy against cost (issue 7, item 7).

Every combination of the given wavenumbers x = kR, tube radii (lattice units), box widths (in
radii), tube resolutions (nodes around), tension ratios tau_z / tau_phi and Skalak shear moduli
runs one perturbed periodic tube (cf.analysis.thread_growth.measure) and prints a Markdown row:
the fitted growth rate against the theory (tangential_stress=True), its fit error, the
unsteadiness sigma / (nu k^2) (the theory is Stokes flow: the LB fluid's inertia slows the growth
by a few per cent once this exceeds about 0.1), the time per step and the lattice size. One run per row; the machine's noise applies to the times.

Run with, e.g.:
  build/pycortexflow maintainer/benchmarks/thread_accuracy_cost.py --x 0.3 0.6 --width 12 24
"""

import argparse

import cortexflow as cf


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--x", type=float, nargs="+", default=[0.6], help="wavenumbers kR")
    parser.add_argument("--radius", type=float, nargs="+", default=[5.0])
    parser.add_argument("--width", type=float, nargs="+", default=[12.0], help="box width / R")
    parser.add_argument("--resolution", type=int, nargs="+", default=[24], help="nodes around")
    parser.add_argument("--ratio", type=float, nargs="+", default=[1.0], help="tau_z / tau_phi")
    parser.add_argument("--shear", type=float, nargs="+", default=[0.0], help="G_s / tau_phi")
    parser.add_argument("--bending", type=float, nargs="+", default=[0.0], help="kappa / (tau_phi R^2)")
    parser.add_argument("--tension", type=float, default=1e-2, help="tau_phi (lattice units)")
    parser.add_argument("--viscosity", type=float, default=1.0 / 6.0, help="LB kinematic viscosity")
    parser.add_argument("--kernel", default="4-point")
    parser.add_argument("--volume-modulus", type=float, default=None,
                        help="VolumeConservation modulus (default 100 tau)")
    args = parser.parse_args()
    print(f"tau_phi = {args.tension:g}, viscosity = {args.viscosity:g}, volume modulus "
          f"{args.volume_modulus if args.volume_modulus is not None else '100 max(tau_z, tau_phi)'}, kernel {args.kernel}")
    print("| x = kR | tau_z/tau_phi | G_s/tau | kappa/(tau R^2) | R | W/R | nodes around | "
          "rate / theory | fit error | theory (1/step) | sigma/(nu k^2) | steps | ms/step | lattice |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for ratio in args.ratio:
        for shear in args.shear:
            for bending in args.bending:
                for radius in args.radius:
                    for width in args.width:
                        for resolution in args.resolution:
                            for x in args.x:
                                tau = args.tension
                                m = cf.analysis.thread_growth.measure(
                                    x, radius=radius, width_ratio=width, resolution=resolution,
                                    tension_axial=ratio * tau, tension_azimuthal=tau,
                                    shear_modulus=shear * tau, bending_modulus=bending * tau * radius**2,
                                    viscosity=args.viscosity, kernel=args.kernel,
                                    volume_modulus=args.volume_modulus)
                                print(f"| {m['x']:.3f} | {ratio:g} | {shear:g} | {bending:g} | {radius:g} | "
                                      f"{width:g} | {resolution} | {m['ratio']:.3f} | "
                                      f"{m['error'] / abs(m['theory']):.3f} | {m['theory']:.3e} | "
                                      f"{abs(m['theory']) / (args.viscosity * (m['x'] / radius) ** 2):.3f} | {m['steps']} | "
                                      f"{1e3 * m['seconds_per_step']:.2f} | {'x'.join(map(str, m['box']))} |",
                                      flush=True)


if __name__ == "__main__":
    main()
