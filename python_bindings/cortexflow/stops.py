"""Stop conditions for ``system.integrator.run(steps, stop=...)``, ``cf.stops``.

A stop condition is a callable ``condition(system)`` that returns None to go on or a message to
stop; ``run`` checks it every ``check_every`` steps and, when it fires, writes the cells' state
(``write=`` of the condition, VTK per cell, see ``write_cells``) and returns a ``StopEvent``.

- ``NeckRadius(cell, minimum, axis=(0, 0, 1), write=None)``: a pinch-off event, when the
  thinnest cross-section of a tube-like cell (``cf.analysis.neck_radius``) falls below
  ``minimum``.
"""

import collections
import math

import numpy as np

from .analysis.tubes import neck_radius

__all__ = ["NeckRadius", "StopEvent", "write_cells"]

StopEvent = collections.namedtuple("StopEvent", ["step", "message", "files"])


def write_cells(system, prefix):
    """Writes every cell's mesh at its current positions, with the node forces and velocities,
    to ``{prefix}_cell{i}.vtk`` (legacy VTK through meshio, readable by ParaView); returns the
    paths."""
    import meshio

    paths = []
    for i, cell in enumerate(system.cells):
        path = f"{prefix}_cell{i}.vtk"
        meshio.write_points_cells(path, np.asarray(cell.positions), [("triangle", np.asarray(cell.mesh.triangles))],
                                  point_data={"force": np.asarray(cell.forces), "velocity": np.asarray(cell.velocities)})
        paths.append(path)
    return paths


class NeckRadius:
    """Stops when ``cf.analysis.neck_radius(cell, axis)`` < ``minimum`` (a pinch-off)."""

    def __init__(self, cell, minimum, axis=(0, 0, 1), write=None):
        if isinstance(minimum, bool) or not isinstance(minimum, (int, float)) or not math.isfinite(minimum) \
                or minimum <= 0:
            raise ValueError(f"NeckRadius: minimum = {minimum!r} is not allowed; allowed: a finite number > 0")
        self.cell, self.minimum, self.axis, self.write = cell, float(minimum), axis, write
        neck_radius(cell, axis)  # validates the axis and the tube now

    def __call__(self, system):
        # During the run the tube may deform past what a mode analysis accepts (a drifting
        # neck); the stop reports the neck instead of failing.
        radius = neck_radius(self.cell, self.axis, check_shape=False)
        if radius < self.minimum:
            return (f"pinch-off: the neck radius {radius:.4g} fell below {self.minimum:.4g} "
                    f"at step {system.step}")
        return None
