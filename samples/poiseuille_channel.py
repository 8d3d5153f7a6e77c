"""Plane Poiseuille flow: a fluid driven by a uniform body force between two walls.

Run with:  build/pycortexflow samples/poiseuille_channel.py [--width 32] [--collision trt]

Prints the relative L2 error against the analytic parabola and writes channel_profile.png.
This is the script that the "first simulation" page of the docs walks through line by line.
"""

import argparse

import numpy as np

import cortexflow as cf
from cortexflow.analysis import poiseuille

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--width", type=int, default=32, help="fluid nodes between the walls")
parser.add_argument("--collision", choices=["trt", "bgk"], default="trt")
parser.add_argument("--plot", default="channel_profile.png", help="output plot ('' for none)")
args = parser.parse_args()

# Lattice units: agrid = 1, tau = 1. The channel is periodic along x and z, and one wall layer
# on each side along y makes width + 2 nodes.
ny = args.width + 2
system = cf.System(box_l=[1, ny, 1], time_step=1.0, periodic=(True, True, True))

force_density = 1e-6
lb = cf.LBFluid(agrid=1.0, tau=1.0, density=1.0, kinematic_viscosity=1 / 6,
                collision=args.collision, magic_parameter=3 / 16,
                ext_force_density=(force_density, 0, 0))
system.lb = lb

# Fluid on the side the normal points to: the walls are the planes y = 1 and y = ny - 1, which
# lie halfway between the node layers (nodes sit at y = j + 1/2).
lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(ny - 1.0)))

steps = system.integrator.run_until_steady(tolerance=1e-11, check_every=200)

y = np.arange(ny) + 0.5
u = lb.velocity[0, :, 0, 0]
fluid = ~lb.boundary_mask[0, :, 0]
u_exact = poiseuille.plane_profile(y, 1.0, ny - 1.0, force_density, 1.0, 1 / 6)
error = poiseuille.relative_l2_error(u[fluid], u_exact[fluid])
# Under mpiexec every rank runs this script and holds the gathered fields; rank 0 reports.
if cf.mpi_rank() == 0:
    print(f"{args.collision}, width {args.width}: steady after {steps} steps, "
          f"relative L2 error {error:.2e}")
    print("seconds per step:", {name: f"{t:.2e}" for name, t in system.timings().items()})

if args.plot and cf.mpi_rank() == 0:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.plot(y[fluid], u_exact[fluid], "-", label="analytic")
    plt.plot(y[fluid], u[fluid], "o", label=f"LB {args.collision.upper()}")
    plt.xlabel("y")
    plt.ylabel("u_x")
    plt.legend()
    plt.savefig(args.plot, dpi=120)
    print("wrote", args.plot)
