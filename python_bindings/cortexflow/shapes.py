"""Shapes that mark solid regions of the lattice (boundaries).

A shape is a signed distance: negative inside the solid, positive in the fluid. Shapes that
bound fluid:

- ``Wall(normal=(nx, ny, nz), dist=d)``: the plane normal . x = d; the fluid is on the side the
  normal points to (as ESPResSo's ``Wall``).
- ``Pipe(center=(x, y, z), axis=(ax, ay, az), radius=R)``: a circular pipe; the fluid is inside.
- ``Bifurcation(center, axis, spread, parent_radius, daughter_radius, angle, parent_length,
  daughter_length)``: a branching vessel, fluid inside (reversed flow: a confluence).

Obstacles (solid inside): ``Box(lower, upper)``, ``Sphere(center, radius)``,
``Cylinder(center, axis, radius, length=inf)``. Combinations: ``Union([a, b, ...])``,
``Difference(a, b)`` (solid in a but not in b), ``Inverse(a)``.
"""

from ._core.shapes import Bifurcation, Box, Cylinder, Difference, Inverse, Pipe, Shape, Sphere, Union, Wall

__all__ = ["Shape", "Wall", "Pipe", "Box", "Sphere", "Cylinder", "Union", "Difference", "Inverse",
           "Bifurcation"]
