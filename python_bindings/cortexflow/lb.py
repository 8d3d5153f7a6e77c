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
