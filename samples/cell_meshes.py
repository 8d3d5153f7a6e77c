"""The cell meshes cortexflow generates, written for ParaView.

Run with:  build/pycortexflow samples/cell_meshes.py [--subdivisions 4] [--out meshes]

Writes one VTK file per mesh (sphere, red blood cell, platelet, proplatelet, periodic tube)
and prints each mesh's size, volume and area next to the exact values of the smooth shape.
"""

import argparse
import math
import pathlib

import cortexflow as cf

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--subdivisions", type=int, default=4)
parser.add_argument("--out", default="meshes")
args = parser.parse_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

s = args.subdivisions
resolution = 6 * 2 ** (s - 1)  # vertices around a tube, comparable edge lengths
meshes = {
    # name: (mesh, exact volume, exact area) of the smooth shape
    "sphere": (cf.meshes.icosphere(radius=4.0, subdivisions=s), 4 / 3 * math.pi * 64, 4 * math.pi * 16),
    "red_blood_cell": (cf.meshes.red_blood_cell(diameter=7.82, subdivisions=s), 94.1, 134.1),
    "platelet": (cf.meshes.platelet(diameter=3.0, aspect_ratio=0.25, subdivisions=s), 4 / 3 * math.pi * 1.5**2 * 0.375, None),
    "proplatelet": (cf.meshes.capped_tube(radius=1.0, length=8.0, resolution=resolution),
                    math.pi * 6 + 4 / 3 * math.pi, 2 * math.pi * 6 + 4 * math.pi),
    "periodic_tube": (cf.meshes.periodic_tube(radius=1.0, length=10.0, resolution=resolution),
                      math.pi * 10, 2 * math.pi * 10),
}
if cf.mpi_rank() == 0:
    print(f"{'mesh':15s} {'vertices':>8s} {'volume':>10s} {'exact':>10s} {'area':>10s} {'exact':>10s}")
    for name, (mesh, volume, area) in meshes.items():
        cf.meshes.write(out / f"{name}.vtk", mesh)
        exact_area = f"{area:10.3f}" if area else f"{'':10s}"
        print(f"{name:15s} {mesh.vertex_count:8d} {mesh.volume():10.3f} {volume:10.3f} "
              f"{mesh.area():10.3f} {exact_area}")
    print(f"wrote {', '.join(str(out / f'{n}.vtk') for n in meshes)}")
