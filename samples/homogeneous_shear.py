"""Homogeneous shear without walls (Lees-Edwards): a capsule that straddles the sheared face.

Run with:  build/pycortexflow samples/homogeneous_shear.py [--radius 5] [--strain 6] [--plot shear.png]

The periodic images of the box along y slide along x (cf.lees_edwards, doc/lees_edwards.md):
the fluid settles into the linear profile u_x = v (y - L/2) / L with no wall anywhere. Two
identical neo-Hookean capsules at the same capillary number as samples/capsule_in_shear.py
(Ca = 0.05 on E_s = 3 G_s) run one after the other: one at the box centre and one centred on the
sheared face, half of it in the image below, where it translates with -v/2 and its membrane
is spread across both faces. Homogeneous shear looks the same from every height, so both must
deform alike; the script prints both Taylor deformations, the profile's deviation from the
linear one, the suspension's relative viscosity measured two ways (the stress through the
sheared faces and the membrane's stresslet, cf.analysis.rheology), and plots D(t), the profile
and the straddling capsule's section.

The scene samples/scenes/homogeneous_shear.toml runs the straddling capsule from the command
line (build/cortexflow run samples/scenes/homogeneous_shear.toml --out shear).
"""

import argparse
import json

import numpy as np

import cortexflow as cf


def run(center_y, radius=5.0, strain=6.0, subdivisions=3, ca=0.05, samples=12):
    """Returns (strains, D values, the cell, the system) for a capsule centred at height
    center_y (in units of the box length L = 6 radius)."""
    length = int(round(6 * radius))
    nu = 1 / 6
    shear_rate = 0.04 / 28  # samples/capsule_in_shear.py's default
    system = cf.System(box_l=[length] * 3, time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=nu, density=1.0)
    system.lees_edwards.set_boundary_conditions(
        shear_direction="x", shear_plane_normal="y",
        protocol=cf.lees_edwards.LinearShear(shear_velocity=shear_rate * length))
    system.lb.velocity = cf.lees_edwards.linear_profile(system)
    modulus = nu * shear_rate * radius / (3 * ca)  # Ca = mu g a / E_s, E_s = 3 G_s
    cell = system.cells.add(cf.meshes.icosphere(radius, subdivisions),
                            position=(length / 2, center_y * length, length / 2))
    cell.add(cf.interactions.NeoHookean(shear_modulus=modulus))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-3 * modulus * radius**2))
    cell.add(cf.interactions.VolumeConservation(modulus=10 * modulus / radius))
    steps = int(round(strain / shear_rate))
    chunk = max(1, steps // samples)
    strains, deformation = [], []
    done = 0
    while done < steps:
        system.integrator.run(min(chunk, steps - done))
        done += min(chunk, steps - done)
        strains.append(done * shear_rate)
        deformation.append(cell.taylor_deformation(plane=(0, 1))[0])
    return np.array(strains), np.array(deformation), cell, system


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radius", type=float, default=5.0)
    parser.add_argument("--subdivisions", type=int, default=3)
    parser.add_argument("--strain", type=float, default=6.0)
    parser.add_argument("--plot", default=None)
    args = parser.parse_args()
    strains, centre, _, centred = run(0.5, args.radius, args.strain, args.subdivisions)
    # The apparent viscosity two ways (doc/lees_edwards.md): the stress through the sheared
    # faces (over the last strain unit) and the membranes' stresslets (Batchelor).
    shear_rate = centred.lees_edwards.shear_velocity / centred.box_l[1]
    centred.lb.reset_lees_edwards_shear_stress()
    centred.integrator.run(int(round(1.0 / shear_rate)))
    params = centred.lb.get_params()
    eta = params["density"] * params["kinematic_viscosity"]
    face_viscosity = centred.lb.lees_edwards_shear_stress() / (eta * shear_rate)
    stresslet_viscosity = cf.analysis.rheology.relative_viscosity(centred)
    _, face, cell, system = run(0.0, args.radius, args.strain, args.subdivisions)
    velocity = system.lb.velocity[..., 0].mean(axis=(0, 2))
    length = system.box_l[1]
    y = np.arange(len(velocity)) + 0.5
    exact = system.lees_edwards.shear_velocity * (y - length / 2) / length
    if cf.mpi_rank() != 0:
        return
    difference = float(np.abs(face - centre).max() / centre.max())
    print(f"capsule at the centre: D = {centre[-1]:.4f}; on the sheared face: D = {face[-1]:.4f} "
          f"({difference:.2%} apart at most)")
    print(f"mean velocity profile against the linear one: largest deviation "
          f"{np.abs(velocity - exact).max() / abs(exact).max():.2e} of the image velocity")
    print(f"relative viscosity with the capsule at the centre: {face_viscosity:.5f} from the stress through "
          f"the sheared faces, {stresslet_viscosity:.5f} from the membrane's stresslet")
    print(f"images slid by {system.lees_edwards.pos_offset:.2f} (box length {length:g})")
    print(json.dumps({"D_centre": float(centre[-1]), "D_face": float(face[-1]), "difference": difference,
                      "relative_viscosity_face": face_viscosity, "relative_viscosity_stresslet": stresslet_viscosity}))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        figure, axes = plt.subplots(1, 3, figsize=(13, 4))
        axes[0].plot(strains, centre, label="at the centre")
        axes[0].plot(strains, face, "--", label="on the sheared face")
        axes[0].set_xlabel("shear strain")
        axes[0].set_ylabel("Taylor deformation D")
        axes[0].legend()
        axes[1].plot(velocity, y, "o", ms=3, label="lattice (mean over x, z)")
        axes[1].plot(exact, y, "k-", lw=0.8, label="v (y - L/2) / L")
        axes[1].set_xlabel("u_x")
        axes[1].set_ylabel("y")
        axes[1].legend()
        p = cell.positions
        section = np.abs(p[:, 2] - p[:, 2].mean()) < 1.0
        folded_y = np.mod(p[section, 1], length)
        folded_x = np.mod(p[section, 0] - np.floor(p[section, 1] / length) * system.lees_edwards.pos_offset, length)
        axes[2].plot(folded_x, folded_y, ".", ms=2)
        axes[2].set_xlim(0, length)
        axes[2].set_ylim(0, length)
        axes[2].set_aspect("equal")
        axes[2].set_title("straddling capsule, folded into the box")
        figure.tight_layout()
        figure.savefig(args.plot, dpi=120)
        print("wrote", args.plot)


if __name__ == "__main__":
    main()
