"""The lattice-Boltzmann fluid, ``cf.LBFluid``.

Parameters are in simulation units: ``agrid`` (lattice spacing), ``tau`` (LB time step),
``density``, ``kinematic_viscosity``, ``collision`` ("bgk" or "trt"), ``magic_parameter`` (TRT's
Lambda, default 3/16) and ``ext_force_density`` (a uniform body force per volume).
"""

import numpy as np

from . import _core

__all__ = ["LBFluid"]


class LBFluid(_core.LBFluid):
    """D3Q19 lattice-Boltzmann fluid; see the class docs of the C++ core for the scheme.

    ``lb.velocity`` and ``lb.density`` are NumPy arrays of shape (nx, ny, nz, 3) and
    (nx, ny, nz). Assigning ``lb.velocity`` accepts anything that broadcasts to (nx, ny, nz, 3),
    e.g. ``lb.velocity = (0.01, 0, 0)``.
    """

    @property
    def velocity(self):
        return _core.LBFluid.velocity.fget(self)

    @velocity.setter
    def velocity(self, value):
        _core.LBFluid.velocity.fset(self, self._broadcast_vector_field(value, "velocity"))

    @property
    def force_density(self):
        return _core.LBFluid.force_density.fget(self)

    @force_density.setter
    def force_density(self, value):
        if value is not None:
            value = self._broadcast_vector_field(value, "force_density")
        _core.LBFluid.force_density.fset(self, value)

    def add_inlet(self, face, velocity):
        """Makes a face of a non-periodic box axis a velocity inlet.

        ``face``: ``"x-"``, ``"x+"``, ``"y-"``, ... or a ``cf.shapes.Wall`` lying on that face
        (normal pointing into the box). ``velocity``: a vector, or a callable that takes the
        (N, 3) positions of the face nodes (on the face plane) and returns (N, 3) velocities,
        e.g. ``cf.analysis.poiseuille.pipe_inlet_profile(...)``. Scheme: bounce-back with the
        inlet velocity as wall velocity (second order, as the walls).
        """
        axis, side = self._face(face, "add_inlet")
        points = self._face_points(axis, side)
        if callable(velocity):
            values = np.asarray(velocity(points), dtype=float)
        else:
            values = np.broadcast_to(np.asarray(velocity, dtype=float), points.shape)
        if values.shape != points.shape:
            raise ValueError(f"LBFluid: inlet velocity shape {values.shape} is not allowed; "
                             f"allowed: {points.shape} (one velocity per face node)")
        self._add_inlet(axis, side, np.ascontiguousarray(values))

    def add_outlet(self, face, density=None):
        """Makes a face of a non-periodic box axis a pressure outlet at ``density`` (default:
        the fluid's density), by anti-bounce-back."""
        axis, side = self._face(face, "add_outlet")
        self._add_outlet(axis, side, self.get_params()["density"] if density is None else float(density))

    def _face(self, face, what):
        if not self.attached:
            raise ValueError(f"LBFluid: {what} needs a lattice; attach the fluid first (system.lb = lb)")
        names = {"x-": (0, 0), "x+": (0, 1), "y-": (1, 0), "y+": (1, 1), "z-": (2, 0), "z+": (2, 1)}
        if isinstance(face, str):
            if face not in names:
                raise ValueError(f"LBFluid: {what} face = {face!r} is not allowed; allowed: one of "
                                 f"{sorted(names)} or a cf.shapes.Wall on a box face")
            return names[face]
        from ._core.shapes import Wall

        if isinstance(face, Wall):
            normal = np.asarray(face.normal)
            box = np.asarray(self._box_l)
            for axis in range(3):
                if abs(abs(normal[axis]) - 1.0) < 1e-12:
                    if normal[axis] > 0 and abs(face.dist) < 1e-9 * box[axis]:
                        return axis, 0
                    if normal[axis] < 0 and abs(face.dist + box[axis]) < 1e-9 * box[axis]:
                        return axis, 1
        raise ValueError(f"LBFluid: {what} face = {face!r} is not allowed; allowed: a face of the box "
                         "('x-', 'x+', ...) or a Wall on it with the normal pointing into the box")

    def _face_points(self, axis, side):
        box = np.asarray(self._box_l)
        shape = tuple(self.shape)
        others = [a for a in range(3) if a != axis]
        b = (np.arange(shape[others[0]]) + 0.5) * self.agrid
        c = (np.arange(shape[others[1]]) + 0.5) * self.agrid
        B, C = np.meshgrid(b, c, indexing="ij")
        points = np.zeros(B.shape + (3,))
        points[..., axis] = 0.0 if side == 0 else box[axis]
        points[..., others[0]] = B
        points[..., others[1]] = C
        return points.reshape(-1, 3)

    def _broadcast_vector_field(self, value, name):
        if not self.attached:
            raise ValueError(f"LBFluid: {name} needs a lattice; attach the fluid first (system.lb = lb)")
        shape = tuple(self.shape) + (3,)
        array = np.asarray(value, dtype=float)
        try:
            return np.ascontiguousarray(np.broadcast_to(array, shape))
        except ValueError:
            raise ValueError(
                f"LBFluid: {name} shape {array.shape} is not allowed; allowed: an array that "
                f"broadcasts to {shape}") from None

    def __repr__(self):
        params = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"LBFluid({params})"
