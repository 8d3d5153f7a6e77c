"""Hagen-Poiseuille flow in a pipe of radius R on a staircase lattice.

Run with:  build/pycortexflow samples/pipe_flow.py [--radius 10]

Prints the flow rate against pi f R^4 / (8 mu) and the profile error on the axis.
"""

import argparse
import math

import numpy as np

import cortexflow as cf
from cortexflow.analysis import poiseuille

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--radius", type=float, default=10.0)
args = parser.parse_args()

side = 2 * math.ceil(args.radius) + 2
system = cf.System(box_l=[side, side, 1], time_step=1.0)
lb = cf.LBFluid(kinematic_viscosity=1 / 6, ext_force_density=(0, 0, 1e-6))
system.lb = lb
# The pipe runs along z through the middle of the box; nodes outside the radius are solid.
lb.add_boundary(cf.shapes.Pipe(center=(side / 2, side / 2, 0), axis=(0, 0, 1), radius=args.radius))

steps = system.integrator.run_until_steady(tolerance=1e-9, check_every=500)
flow_rate = lb.velocity[:, :, 0, 2].sum()
expected = poiseuille.pipe_flow_rate(args.radius, 1e-6, 1.0, 1 / 6)
x = np.arange(side) + 0.5
centre = lb.velocity[side // 2, side // 2, 0, 2]
r = math.hypot(x[side // 2] - side / 2, x[side // 2] - side / 2)
# Under mpiexec every rank runs this script and holds the gathered fields; rank 0 reports.
if cf.mpi_rank() == 0:
    print(f"R = {args.radius}: steady after {steps} steps; flow rate {flow_rate:.6e}, "
          f"Hagen-Poiseuille {expected:.6e}, relative error {flow_rate / expected - 1:+.2%}")
    print(f"velocity next to the axis {centre:.6e}, analytic "
          f"{poiseuille.pipe_profile(r, args.radius, 1e-6, 1.0, 1 / 6):.6e}")
