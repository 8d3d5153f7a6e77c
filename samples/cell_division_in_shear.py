"""A cell constricts at a contractile ring (cytokinesis), at rest or in shear flow.

Run with:  build/pycortexflow samples/cell_division_in_shear.py [--shear 0.02] [--steps 6000]
           [--out division]

The application of Bächer & Gekle (Phys. Rev. E 99, 062418 (2019)): a spherical cell of radius R
(lattice units) whose cortex carries a weak isotropic contractile tension zeta_0 everywhere and,
in an equatorial band (width w, Gaussian in the reference height z), an additional contractile
tension along the band, the actin-myosin ring:

    ActiveStress(axial=zeta_0, azimuthal=zeta_0 + zeta_ring exp(-z^2 / (2 w^2)), axis=(0, 0, 1))

with a Skalak membrane (shear modulus G_s, C = 1), a little bending and volume conservation.
The ring's hoop tension pulls the equator in until the membrane's elastic stresses balance it:
the furrow radius falls from R to a plateau that deepens with zeta_ring / G_s. With
--shear u the cell sits between two walls moving at -u and +u along x (gradient along y,
vorticity along z, the ring's axis): it rotates and tank-treads while it constricts.

Why a ring and not an isotropic band: an isotropic tension raised in a band also pulls the
cortex towards the band (the Marangoni force grad_s zeta), and an elastic cortex strains until
its own stress makes the total tension uniform again; at tangential balance the band then
exerts no net constriction (a purely elastic cortex shows only a slight shape change). Along
the ring the hoop tension has no tangential gradient to be balanced that way.

Writes (into --out): furrow_radius.png (furrow radius / R against time), flow_inside.png (the
velocity in the plane z = centre, inside and around the cell, relative to the cell's mean
velocity), shapes.png (the cell's outline in the x-z plane at several times) and prints the
furrow radius at the end.
"""

import argparse
import math
import pathlib

import numpy as np

import cortexflow as cf


def build(radius=8.0, subdivisions=3, shear=0.0, zeta_ring=8e-3, zeta_0=1e-3, shear_modulus=2e-3,
          width=0.15, box=6.0):
    """The system and the cell; lattice units, kinematic viscosity 1/6 (relaxation time 1)."""
    size = int(round(box * radius))
    height = size + 2  # walls at y = 1 and y = size + 1 when sheared
    system = cf.System(box_l=[size, height, size], time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0)
    system.lb = lb
    if shear:
        lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0), velocity=(-shear, 0, 0))
        lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(height - 1.0)), velocity=(shear, 0, 0))
        rate = 2 * shear / (height - 2.0)
        y = np.arange(height) + 0.5
        velocity = np.zeros((size, height, size, 3))
        velocity[..., 0] = np.clip(-shear + rate * (y - 1.0), -shear, shear)[None, :, None]
        lb.velocity = velocity
    cell = system.cells.add(cf.meshes.icosphere(radius, subdivisions),
                            position=(size / 2, height / 2, size / 2))
    w = width * radius
    cell.add(cf.interactions.Skalak(shear_modulus=shear_modulus, area_dilation=1.0))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-2 * shear_modulus * radius**2))
    cell.add(cf.interactions.VolumeConservation(modulus=10 * shear_modulus / radius))
    # Tensions are functions of the reference shape (mesh frame, centred at the origin), so the
    # ring stays with the material as the cell rotates.
    ring = cf.interactions.ActiveStress(
        axial=lambda x: np.full(len(x), zeta_0),
        azimuthal=lambda x: zeta_0 + zeta_ring * np.exp(-x[:, 2] ** 2 / (2 * w * w)),
        axis=(0, 0, 1))
    cell.add(ring)
    in_ring = np.abs(cell.reference_positions[:, 2]) < 0.5 * w
    return system, cell, in_ring


def furrow_radius(cell, in_ring):
    """Mean distance of the ring's nodes from their centroid."""
    x = cell.positions[in_ring]
    return float(np.linalg.norm(x - x.mean(axis=0), axis=1).mean())


def run(steps=6000, samples=30, **kwargs):
    """Returns times, furrow radii / R, outlines (x-z positions at a few times) and the system."""
    system, cell, in_ring = build(**kwargs)
    radius = kwargs.get("radius", 8.0)
    times, radii, outlines = [0], [furrow_radius(cell, in_ring) / radius], [cell.positions.copy()]
    chunk = max(1, steps // samples)
    done = 0
    while done < steps:
        n = min(chunk, steps - done)
        system.integrator.run(n)
        done += n
        times.append(done)
        radii.append(furrow_radius(cell, in_ring) / radius)
        if len(times) % max(1, samples // 3) == 0 or done == steps:
            outlines.append(cell.positions.copy())
    return np.array(times), np.array(radii), outlines, system, cell


def plot(out, times, radii, outlines, system, cell):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(times, radii)
    ax.set_xlabel("time (lattice steps)")
    ax.set_ylabel("furrow radius / R")
    fig.tight_layout()
    fig.savefig(out / "furrow_radius.png", dpi=120)
    plt.close(fig)

    # Flow in the plane through the cell's centroid normal to z, relative to the cell's motion.
    centre = np.asarray(cell.centroid())
    k = int(centre[2])
    u = system.lb.velocity[:, :, k, :2] - cell.velocities.mean(axis=0)[:2]
    nx, ny = u.shape[:2]
    x, y = np.meshgrid(np.arange(nx) + 0.5, np.arange(ny) + 0.5, indexing="ij")
    fig, ax = plt.subplots(figsize=(5, 5))
    step = 2
    ax.quiver(x[::step, ::step], y[::step, ::step], u[::step, ::step, 0], u[::step, ::step, 1])
    near = np.abs(cell.positions[:, 2] - centre[2]) < 1.0
    ax.plot(cell.positions[near, 0], cell.positions[near, 1], ".", ms=3, color="C3")
    ax.set_aspect("equal")
    ax.set_xlabel("x (flow)")
    ax.set_ylabel("y (gradient)")
    ax.set_title("velocity in the plane z = centre (cell frame)")
    fig.tight_layout()
    fig.savefig(out / "flow_inside.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 5))
    for i, p in enumerate(outlines):
        c = p.mean(axis=0)
        slab = np.abs(p[:, 1] - c[1]) < 1.0
        ax.plot(p[slab, 0] - c[0], p[slab, 2] - c[2], ".", ms=3, label=f"snapshot {i}")
    ax.set_aspect("equal")
    ax.set_xlabel("x - centre")
    ax.set_ylabel("z - centre")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "shapes.png", dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radius", type=float, default=8.0)
    parser.add_argument("--subdivisions", type=int, default=3)
    parser.add_argument("--shear", type=float, default=0.0, help="wall velocity (0: no flow)")
    parser.add_argument("--ring-tension", type=float, default=8e-3)
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--out", default="division")
    args = parser.parse_args()
    times, radii, outlines, system, cell = run(args.steps, radius=args.radius,
                                               subdivisions=args.subdivisions, shear=args.shear,
                                               zeta_ring=args.ring_tension)
    if cf.mpi_rank() != 0:
        return
    print(f"furrow radius / R: {radii[0]:.3f} -> {radii[-1]:.3f} after {times[-1]} steps"
          f" (shear wall velocity {args.shear})")
    if not all(math.isfinite(r) for r in radii):
        raise SystemExit("non-finite furrow radius")
    plot(pathlib.Path(args.out), times, radii, outlines, system, cell)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
