"""Red blood cells fed into an open tube (cf.suspensions.Feeding): the tube is filled to a
hematocrit, Poiseuille flow enters at x- and leaves at x+, cells that reach the outlet are
removed and new ones enter at the inlet so that the inlet zone holds the hematocrit
(doc/suspensions.md, "Feeding open vessels"). With --smallest-scale below 1, a cell whose place
is taken enters shrunk and grows back: at 30 % in a 20 um tube that is what holds the target.

Run with:  build/pycortexflow samples/open_vessel_feeding.py [--hematocrit 0.3] [--steps 20000]
           [--smallest-scale 0.55] [--length 176]

Lattice units: agrid 0.5 um, an RBC of 7.82 um is 15.64 across (162 nodes), the tube 20 um wide
(radius 20). Prints the zone's hematocrit over the second half of the run and the cells that
entered, left and were dropped; writes feeding.png (the zone's hematocrit against the step) in
--out. 20000 steps take about 8 minutes on 2 cores.
"""

import argparse
import pathlib

import numpy as np

import cortexflow as cf
from cortexflow import suspensions
from cortexflow.analysis.poiseuille import pipe_inlet_profile

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--hematocrit", type=float, default=0.3)
parser.add_argument("--steps", type=int, default=20000)
parser.add_argument("--smallest-scale", type=float, default=0.55,
                    help="cells whose place is taken enter shrunk down to this linear scale (1: never)")
parser.add_argument("--length", type=int, default=176, help="tube length in lattice units")
parser.add_argument("--out", default=".")
args = parser.parse_args()

radius, side = 20.0, 44
system = cf.System(box_l=[args.length, side, side], time_step=1.0, periodic=(False, True, True))
system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0)
centre = (0, side / 2, side / 2)
system.lb.add_boundary(cf.shapes.Pipe(center=centre, axis=(1, 0, 0), radius=radius))
system.lb.add_inlet("x-", pipe_inlet_profile(centre, (1, 0, 0), radius, 0.004))  # mean velocity
system.lb.add_outlet("x+")
system.repulsion = cf.interactions.SoftRepulsion(strength=2e-4, cutoff=1.0)
# The membrane of samples/suspension_tube.py (lattice units).
membrane = [cf.interactions.Skalak(shear_modulus=4e-4, area_dilation=50.0),
            cf.interactions.HelfrichBending(bending_modulus=4e-3),
            cf.interactions.VolumeConservation(modulus=0.05)]
species = [suspensions.Species(cf.meshes.red_blood_cell(diameter=15.64, subdivisions=2), membrane, fraction=1.0)]
suspensions.fill(system, None, species, hematocrit=args.hematocrit, seed=1)
system.feeding = suspensions.Feeding(species, hematocrit=args.hematocrit, seed=2, check_every=50,
                                     smallest_scale=args.smallest_scale)
print(f"filled: {len(system.cells)} cells, hematocrit {suspensions.hematocrit(system):.3f}")
system.integrator.run(args.steps)

feeding = system.feeding
steps = np.array([s["step"] for s in feeding.samples])
zone = np.array([s["hematocrit"][0] for s in feeding.samples])
late = zone[steps > args.steps // 2]
shrunk = sum(1 for r in feeding.inserted if r["scale"] < 1.0)
print(f"zone hematocrit {late.mean():.4f} over the second half (target {args.hematocrit}), "
      f"{zone[-1]:.4f} at the end; inserted {len(feeding.inserted)} ({shrunk} shrunk), "
      f"removed {len(feeding.removed)}, skipped {feeding.skipped}")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(steps, zone, lw=1, label="inlet zone")
ax.axhline(args.hematocrit, color="k", ls="--", lw=0.8, label="target")
ax.set_xlabel("step")
ax.set_ylabel("tube hematocrit")
ax.legend()
fig.tight_layout()
fig.savefig(out / "feeding.png", dpi=120)
print(f"wrote {out / 'feeding.png'}")
