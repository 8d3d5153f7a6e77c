"""The lattice-Boltzmann fluid, ``cf.LBFluid``.

Parameters are in simulation units: ``agrid`` (lattice spacing), ``tau`` (LB time step),
``density``, ``kinematic_viscosity``, ``collision`` ("bgk" or "trt"), ``magic_parameter`` (TRT's
Lambda, default 3/16) and ``ext_force_density`` (a uniform body force per volume).
"""

import math
import warnings

import numpy as np

from . import _core

__all__ = ["LBFluid"]

# Where LB stops meaning what the user asked for (doc/reliability.md). Relaxation time
# tau_lb = 3 nu_lb + 1/2 (physics-reference.md, LB section):
RELAXATION_TIME_CLOSE_TO_HALF = 0.51  # below: BGK diverges, TRT/MRT only at small Mach numbers
RELAXATION_TIME_LARGE = 3.5  # above: viscous diffusion per step exceeds a lattice spacing
RELAXATION_TIME_LIMIT = 1000.0  # above: the collision relaxes less than 1e-3 per step
# Thermal fluctuations: each node's velocity fluctuates by sqrt(kT / (rho a^3)); its Mach number
THERMAL_MACH_WARNING = 0.1  # compressibility errors of the noise itself
THERMAL_MACH_LIMIT = 0.3  # the fluid is driven to Mach 1 by the noise alone within a few steps
# Single precision: a population near w_i rho is resolved to float's epsilon (1.19e-7)
# relative; a body force adds about 3 w_i c_i.F tau^2 / agrid per step (Guo forcing).
FLOAT_EPSILON = float(np.finfo(np.float32).eps)
FORCE_ULPS_LIMIT = 2.0  # below: the increment rounds away, the flow never develops
FORCE_ULPS_WARNING = 100.0  # below: each step's increment is rounded by more than 0.5 %


def judge_parameters(params):
    """Warnings (list of strings) for LB parameters that work but lose accuracy, and a
    ValueError for those that cannot mean what the user wants; the same rules for scripts and
    scenes (a scene's [fluid] becomes an LBFluid). ``params``: ``LBFluid.get_params()``."""
    agrid, tau, density = params["agrid"], params["tau"], params["density"]
    lattice_viscosity = params["kinematic_viscosity"] * tau / (agrid * agrid)
    relaxation = 3.0 * lattice_viscosity + 0.5
    found = []
    if relaxation > RELAXATION_TIME_LIMIT:
        raise ValueError(f"LBFluid: kinematic_viscosity = {params['kinematic_viscosity']:.6g} gives the LB relaxation "
                         f"time 3 nu tau / agrid^2 + 1/2 = {relaxation:.6g} > {RELAXATION_TIME_LIMIT:g}: the collision "
                         f"relaxes the stress by less than 1e-3 per step and the fluid answers only after ~{relaxation:.3g} "
                         "steps; allowed: a relaxation time <= 1000 - lower tau (the LB time step) or refine agrid")
    if relaxation < RELAXATION_TIME_CLOSE_TO_HALF:
        found.append(f"LBFluid: the relaxation time {relaxation:.6g} (kinematic_viscosity * tau / agrid^2 = "
                     f"{lattice_viscosity:.3g}) is close to 1/2: BGK is unstable there, TRT and MRT hold only at small "
                     "Mach numbers; raise the viscosity or tau / agrid^2, or check the stability")
    elif relaxation > RELAXATION_TIME_LARGE:
        found.append(f"LBFluid: the relaxation time {relaxation:.6g} is large (> {RELAXATION_TIME_LARGE:g}): momentum "
                     "diffuses more than a lattice spacing per step, so transients are not resolved (steady Stokes "
                     "flows with TRT stay right); lower tau (the LB time step) or refine agrid for time-dependent flows")
    if params["kT"] > 0:
        thermal_mach = math.sqrt(3.0 * params["kT"] / (density * agrid ** 3)) * tau / agrid
        text = (f"LBFluid: kT = {params['kT']:.6g} gives each node a thermal velocity sqrt(kT / (rho agrid^3)) of "
                f"Mach {thermal_mach:.3g}")
        if thermal_mach > THERMAL_MACH_LIMIT:
            raise ValueError(f"{text} > {THERMAL_MACH_LIMIT:g}: the noise alone drives the fluid beyond what LB can "
                             "carry; allowed: kT with a thermal Mach number <= 0.3 - lower kT, or raise the density "
                             "or agrid")
        if thermal_mach > THERMAL_MACH_WARNING:
            found.append(f"{text} > {THERMAL_MACH_WARNING:g}: compressibility errors of the fluctuations; lower kT "
                         "or raise the density or agrid")
    if params["precision"] == "single":
        force = float(np.linalg.norm(params["ext_force_density"])) * tau * tau / agrid
        if force > 0:
            ulps = 3.0 * force / density / FLOAT_EPSILON
            text = (f"LBFluid: in single precision the body force ext_force_density = {params['ext_force_density']} "
                    f"adds {3.0 * force / density:.3g} of a population per step (3 f tau^2 / (agrid rho)), "
                    f"{ulps:.3g} times float's resolution {FLOAT_EPSILON:.3g}")
            if ulps < FORCE_ULPS_LIMIT:
                raise ValueError(f"{text}: it rounds away and the flow never develops; allowed: a force of at least "
                                 f"{FORCE_ULPS_LIMIT:g} resolution steps - use precision = \"double\" or a larger force")
            if ulps < FORCE_ULPS_WARNING:
                found.append(f"{text}: each step's increment is rounded by more than 0.5 %; use precision = \"double\"")
    return found


def warn_once(message):
    """A RuntimeWarning shown once per message (on rank 0 only under MPI)."""
    if message in _WARNED or _core.mpi_rank() != 0:
        return
    _WARNED.add(message)
    warnings.warn(message, RuntimeWarning, stacklevel=3)


_WARNED = set()


class LBFluid(_core.LBFluid):
    """D3Q19 lattice-Boltzmann fluid; see the class docs of the C++ core for the scheme.

    ``lb.velocity`` and ``lb.density`` are NumPy arrays of shape (nx, ny, nz, 3) and
    (nx, ny, nz). Assigning ``lb.velocity`` accepts anything that broadcasts to (nx, ny, nz, 3),
    e.g. ``lb.velocity = (0.01, 0, 0)``.

    Parameters that cannot mean what the user wants are refused, those that lose accuracy are
    warned about once (``judge_parameters``; doc/reliability.md).
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        for message in judge_parameters(self.get_params()):
            warn_once(message)

    @property
    def ext_force_density(self):
        return _core.LBFluid.ext_force_density.fget(self)

    @ext_force_density.setter
    def ext_force_density(self, value):
        previous = _core.LBFluid.ext_force_density.fget(self)
        _core.LBFluid.ext_force_density.fset(self, value)
        try:
            messages = judge_parameters(self.get_params())
        except ValueError:
            _core.LBFluid.ext_force_density.fset(self, previous)
            raise
        for message in messages:
            warn_once(message)

    @property
    def peak_mach(self):
        """The largest Mach number of the fluid so far: the stability checks' peak (every 100
        steps) and the current state, read now (a collective call under MPI)."""
        checked = _core.LBFluid.peak_mach.fget(self)
        if not self.attached:
            return checked
        speed = float(np.max(np.linalg.norm(self.velocity, axis=-1), initial=0.0))
        return max(checked, speed * self.tau / self.agrid * math.sqrt(3.0))

    def add_boundary(self, shape, velocity=(0.0, 0.0, 0.0)):
        """Marks the nodes inside ``shape`` solid (a moving wall with ``velocity``). Added after
        the fluid has run, the fluid in the new solid nodes is removed: a warning says how much
        mass and momentum went."""
        ran = self.attached and self.lb_steps > 0
        if ran:
            mass, momentum = float(self.total_mass()), np.asarray(self.total_momentum(), dtype=float)
        _core.LBFluid.add_boundary(self, shape, velocity=velocity)
        if ran:
            lost_mass = mass - float(self.total_mass())
            lost_momentum = momentum - np.asarray(self.total_momentum(), dtype=float)
            if lost_mass != 0.0 or np.any(lost_momentum != 0.0):
                warn_once(f"LBFluid: add_boundary after {self.lb_steps} LB steps removed the fluid of the new solid "
                          f"nodes: mass {lost_mass:.6g} ({100.0 * lost_mass / mass:.3g} % of the fluid) and momentum "
                          f"{np.array2string(lost_momentum, precision=4)}; add boundaries before the first run to "
                          "start from a consistent state")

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
        # Kept for cf.suspensions.Feeding, which feeds cells in at the inlets.
        if not hasattr(self, "_inlets"):
            self._inlets = []
        self._inlets.append((axis, side, values.copy()))

    def add_outlet(self, face, density=None):
        """Makes a face of a non-periodic box axis a pressure outlet at ``density`` (default:
        the fluid's density), by anti-bounce-back."""
        axis, side = self._face(face, "add_outlet")
        # Kept for cf.Fragmentation and cf.suspensions.Feeding, which take cells out before they
        # reach an outlet.
        if not hasattr(self, "_outlets"):
            self._outlets = []
        self._outlets.append((axis, side))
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
