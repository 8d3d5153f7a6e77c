"""Red blood cells filled into a tube at a hematocrit (cf.suspensions.fill), then driven by a
pressure gradient: the flow rate against the cell-free tube's gives the relative apparent
viscosity, and the cells' radial distribution shows the core they form (doc/suspensions.md).

Run with:  build/pycortexflow samples/suspension_tube.py [--hematocrit 0.3] [--length 64] [--steps 6000]

Lattice units: agrid 0.5 um, an RBC of 7.82 um is 15.64 across; the tube is 20 um wide (radius
20). Writes suspension_tube.png (a cut through the tube, the radial distribution of the cells'
centres at the start and the end) in --out.
"""

import argparse
import pathlib

import numpy as np

import cortexflow as cf
from cortexflow import suspensions

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--hematocrit", type=float, default=0.3)
parser.add_argument("--length", type=int, default=64, help="tube length in lattice units")
parser.add_argument("--steps", type=int, default=6000)
parser.add_argument("--out", default=".")
args = parser.parse_args()

radius, side, force = 20.0, 44, 1e-5
system = cf.System(box_l=[args.length, side, side], time_step=1.0, periodic=(True, True, True))
system.lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0, agrid=1.0, tau=1.0, ext_force_density=(force, 0, 0))
system.lb.add_boundary(cf.shapes.Pipe(center=(0, side / 2, side / 2), axis=(1, 0, 0), radius=radius))
rbc = cf.meshes.red_blood_cell(diameter=15.64, subdivisions=2)
# Membrane moduli in lattice units: capillary number mu (2 u_max / R) r_cell / G_s of about 1 (on G_s).
membrane = [cf.interactions.Skalak(shear_modulus=4e-4, area_dilation=50.0),
            cf.interactions.HelfrichBending(bending_modulus=4e-3),
            cf.interactions.VolumeConservation(modulus=0.05)]
cells = suspensions.fill(system, None, [suspensions.Species(rbc, membrane, fraction=1.0)],
                         hematocrit=args.hematocrit, seed=1)
print(f"{len(cells)} cells at hematocrit {suspensions.hematocrit(system):.3f} in {suspensions.fill.last['seconds']:.1f} s "
      f"({suspensions.fill.last['sweeps']} sweeps)")


def radial(cells):
    centres = np.array([np.asarray(c.positions).mean(axis=0) for c in cells])
    return np.hypot(centres[:, 1] - side / 2, centres[:, 2] - side / 2)


start = radial(cells)
system.integrator.run(args.steps, progress=False)
velocity = np.asarray(system.lb.velocity)[..., 0]
flow = velocity.sum(axis=(1, 2)).mean()  # lattice volume per step through a cross-section
# The cell-free tube: Hagen-Poiseuille on the same staircase (analysis.poiseuille).
from cortexflow.analysis import poiseuille, rheology  # noqa: E402

empty = poiseuille.pipe_flow_rate(radius, force, 1.0, 1 / 6)
print(f"after {args.steps} steps: flow rate {flow:.4g}, cell-free {empty:.4g}; relative apparent viscosity "
      f"{empty / flow:.3f} (Pries et al. 1992 for a 20 um tube: {rheology.pries_relative_viscosity(20, args.hematocrit):.3f} at "
      "this discharge hematocrit; not a validation: the tube hematocrit here is below the discharge one (Fahraeus), "
      "and the cells, placed at random, form their core and cell-free layer over many transits)")
end = radial(cells)
print(f"mean radial position of the cells: {start.mean():.2f} at the start, {end.mean():.2f} at the end (radius {radius})")
if cf.mpi_rank() == 0:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (cut, histogram) = plt.subplots(1, 2, figsize=(9, 4))
    for cell in cells:
        x = np.asarray(cell.positions)
        cut.plot(x[:, 1], x[:, 2], ".", markersize=1)
    cut.add_patch(plt.Circle((side / 2, side / 2), radius, fill=False))
    cut.set_aspect("equal")
    cut.set_title("membrane nodes, along the tube")
    bins = np.linspace(0, radius, 11)
    histogram.hist([start, end], bins=bins, label=["start", f"step {args.steps}"])
    histogram.set_xlabel("radial position of the cell centre (lattice units)")
    histogram.set_ylabel("cells")
    histogram.legend()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(out / "suspension_tube.png", dpi=120)
    print(f"wrote {out / 'suspension_tube.png'}")
