"""Lees-Edwards boundary conditions: homogeneous shear without walls.

The periodic images of the box along the shear-plane normal slide along the shear direction
(Lees & Edwards, J. Phys. C 5, 1921 (1972)); the lattice-Boltzmann fluid, the immersed-boundary
coupling and the repulsion between cells see the displaced images. The form is ESPResSo's::

    system.lees_edwards.set_boundary_conditions(
        shear_direction="x", shear_plane_normal="y",
        protocol=cf.lees_edwards.LinearShear(shear_velocity=0.01))

The image above the box (one box length along the normal) is displaced by ``pos_offset`` along
the shear direction and moves with ``shear_velocity``; in a steady state the fluid velocity
along the shear direction grows linearly across the box, with the shear rate
shear_velocity / L_normal. Units: simulation units (length, length / time) as the box.
doc/lees_edwards.md has the method and its validation.
"""

import math
import numbers

import numpy as np

__all__ = ["Off", "LinearShear", "OscillatoryShear", "LeesEdwards", "linear_profile"]

_AXES = ("x", "y", "z")


def _finite(owner, name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{owner}: {name} = {value!r} is not allowed; allowed: a finite number")
    return float(value)


class Off:
    """No shear: plain periodic images."""

    kind = "off"

    def _arguments(self):
        return dict(initial_offset=0.0, shear_velocity=0.0, amplitude=0.0, omega=0.0, time_0=0.0)

    def __repr__(self):
        return "Off()"


class LinearShear:
    """Offset initial_pos_offset + shear_velocity (t - time_0), velocity shear_velocity."""

    kind = "linear"

    def __init__(self, shear_velocity=0.0, initial_pos_offset=0.0, time_0=0.0):
        self.shear_velocity = _finite("LinearShear", "shear_velocity", shear_velocity)
        self.initial_pos_offset = _finite("LinearShear", "initial_pos_offset", initial_pos_offset)
        self.time_0 = _finite("LinearShear", "time_0", time_0)

    def _arguments(self):
        return dict(initial_offset=self.initial_pos_offset, shear_velocity=self.shear_velocity, amplitude=0.0,
                    omega=0.0, time_0=self.time_0)

    def __repr__(self):
        return (f"LinearShear(shear_velocity={self.shear_velocity!r}, "
                f"initial_pos_offset={self.initial_pos_offset!r}, time_0={self.time_0!r})")


class OscillatoryShear:
    """Offset initial_pos_offset + amplitude sin(omega (t - time_0)), velocity its derivative."""

    kind = "oscillatory"

    def __init__(self, amplitude, omega, initial_pos_offset=0.0, time_0=0.0):
        self.amplitude = _finite("OscillatoryShear", "amplitude", amplitude)
        self.omega = _finite("OscillatoryShear", "omega", omega)
        if self.omega < 0:
            raise ValueError(f"OscillatoryShear: omega = {omega!r} is not allowed; allowed: a finite number >= 0")
        self.initial_pos_offset = _finite("OscillatoryShear", "initial_pos_offset", initial_pos_offset)
        self.time_0 = _finite("OscillatoryShear", "time_0", time_0)

    def _arguments(self):
        return dict(initial_offset=self.initial_pos_offset, shear_velocity=0.0, amplitude=self.amplitude,
                    omega=self.omega, time_0=self.time_0)

    def __repr__(self):
        return (f"OscillatoryShear(amplitude={self.amplitude!r}, omega={self.omega!r}, "
                f"initial_pos_offset={self.initial_pos_offset!r}, time_0={self.time_0!r})")


class LeesEdwards:
    """system.lees_edwards: the sheared images of a System (read the current state here)."""

    def __init__(self, system):
        self._system = system
        self._protocol = Off()

    def set_boundary_conditions(self, shear_direction, shear_plane_normal, protocol):
        """Shears the images along `shear_plane_normal` ("x", "y" or "z") along
        `shear_direction` with `protocol` (Off, LinearShear, OscillatoryShear). Both axes must be
        periodic and no obstacle may cut the sheared faces (ValueError otherwise). Under MPI
        the lattice may be split only along the third axis: set this before system.lb, with a
        shear along or across z (doc/lees_edwards.md)."""
        for name, value in (("shear_direction", shear_direction), ("shear_plane_normal", shear_plane_normal)):
            if value not in _AXES:
                raise ValueError(f"lees_edwards: {name} = {value!r} is not allowed; allowed: 'x', 'y' or 'z'")
        if shear_direction == shear_plane_normal:
            raise ValueError(f"lees_edwards: shear_direction = shear_plane_normal = {shear_direction!r} is not "
                             "allowed; allowed: two different axes")
        if not isinstance(protocol, (Off, LinearShear, OscillatoryShear)):
            raise ValueError(f"lees_edwards: protocol = {protocol!r} is not allowed; allowed: "
                             "cf.lees_edwards.Off(), LinearShear(...) or OscillatoryShear(...)")
        self._system._core._set_lees_edwards(protocol.kind, _AXES.index(shear_direction),
                                             _AXES.index(shear_plane_normal), **protocol._arguments())
        self._protocol = protocol

    def set_off(self):
        """Plain periodic images again."""
        self._system._core._set_lees_edwards("off", -1, -1, 0.0, 0.0, 0.0, 0.0, 0.0)
        self._protocol = Off()

    @property
    def protocol(self):
        return self._protocol

    @property
    def shear_direction(self):
        """"x", "y", "z" or None when off."""
        axis = self._system._core._lees_edwards_state[0]
        return _AXES[axis] if axis >= 0 else None

    @property
    def shear_plane_normal(self):
        axis = self._system._core._lees_edwards_state[1]
        return _AXES[axis] if axis >= 0 else None

    @property
    def pos_offset(self):
        """Displacement of the image above at the current time (0 when off)."""
        return float(self._system._core._lees_edwards_state[2])

    @property
    def shear_velocity(self):
        """Velocity of the image above at the current time (0 when off)."""
        return float(self._system._core._lees_edwards_state[3])

    def __repr__(self):
        return (f"LeesEdwards(shear_direction={self.shear_direction!r}, "
                f"shear_plane_normal={self.shear_plane_normal!r}, protocol={self._protocol!r})")


def linear_profile(system):
    """The steady velocity field of the system's linear shear on its lattice, shape (nx, ny, nz,
    3): u_s = v (y + a/2 - L/2) / L along the shear direction s, with y the node's coordinate
    along the normal (nodes at (i + 1/2) a) and zero mean (the shear of an initially resting
    fluid). Assign it to system.lb.velocity to start sheared."""
    le = system.lees_edwards
    if le.shear_direction is None or not isinstance(le.protocol, LinearShear):
        raise ValueError("lees_edwards.linear_profile: needs a LinearShear set by set_boundary_conditions")
    if system.lb is None:
        raise ValueError("lees_edwards.linear_profile: needs a fluid (system.lb = ...)")
    shape = tuple(system.lb.shape)
    s, n = _AXES.index(le.shear_direction), _AXES.index(le.shear_plane_normal)
    length = system.box_l[n]
    y = (np.arange(shape[n]) + 0.5) * (length / shape[n])
    profile = le.protocol.shear_velocity * (y - length / 2) / length
    view = [1, 1, 1]
    view[n] = shape[n]
    velocity = np.zeros(shape + (3,))
    velocity[..., s] = profile.reshape(view)
    return velocity
