"""Shapes that mark solid regions of the lattice (boundaries).

A shape is a signed distance: negative inside the solid, positive in the fluid.

- ``Wall(normal=(nx, ny, nz), dist=d)``: the plane normal . x = d; the fluid is on the side the
  normal points to (as ESPResSo's ``Wall``).
- ``Pipe(center=(x, y, z), axis=(ax, ay, az), radius=R)``: a circular pipe; the fluid is inside.
"""

from ._core.shapes import Pipe, Shape, Wall

__all__ = ["Shape", "Wall", "Pipe"]
