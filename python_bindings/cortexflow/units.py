"""SI units and quantities with units (DESIGN.md section 6).

Simulation units are lattice units by default (lattice spacing 1, LB time step 1, fluid
density 1). ``Units(length=, time=, mass=)`` gives the SI size of one simulation unit of
length (m), time (s) and mass (kg); ``Units.from_lattice(dx=, density=, viscosity=, relaxation_time= or
dt=)`` derives them from the LB parameters (mass unit = density dx^3; with tau, dt = (tau -
1/2) dx^2 / (3 nu), the LB relation nu = c_s^2 (tau - 1/2) dx^2 / dt).

Quantities are numbers or strings with units, "1.2 mPa s", "5 uN/m", "2e-19 J", "0.5 um",
"1e3 kg/m^3", "100 1/s": a number and unit symbols separated by spaces (products), "/"
(everything after it divides) and powers "^2" or "^-1". Symbols: m, s, g, N, Pa, J, Hz, with
the prefixes f p n u (or µ) m c k M G. ``parse_quantity("5 um", "viscosity")`` raises a
ValueError that names both dimensions.
"""

import math
import numbers
import re

# Dimensions as exponents of (length, time, mass).
DIMENSIONS = {
    "dimensionless": (0, 0, 0),
    "length": (1, 0, 0),
    "area": (2, 0, 0),
    "volume": (3, 0, 0),
    "time": (0, 1, 0),
    "mass": (0, 0, 1),
    "velocity": (1, -1, 0),
    "shear_rate": (0, -1, 0),
    "density": (-3, 0, 1),
    "dynamic_viscosity": (-1, -1, 1),
    "kinematic_viscosity": (2, -1, 0),
    "force": (1, -2, 1),
    "force_density": (-2, -2, 1),
    "pressure": (-1, -2, 1),
    "tension": (0, -2, 1),
    "energy": (2, -2, 1),
    "curvature": (-1, 0, 0),
}

SI_UNITS = {"dimensionless": "1", "length": "m", "area": "m^2", "volume": "m^3", "time": "s",
            "mass": "kg", "velocity": "m/s", "shear_rate": "1/s", "density": "kg/m^3",
            "dynamic_viscosity": "Pa s", "kinematic_viscosity": "m^2/s", "force": "N",
            "force_density": "N/m^3", "pressure": "Pa", "tension": "N/m", "energy": "J",
            "curvature": "1/m"}

_SYMBOLS = {  # symbol: (SI factor, dimension)
    "m": (1.0, (1, 0, 0)),
    "s": (1.0, (0, 1, 0)),
    "g": (1e-3, (0, 0, 1)),
    "N": (1.0, (1, -2, 1)),
    "Pa": (1.0, (-1, -2, 1)),
    "J": (1.0, (2, -2, 1)),
    "Hz": (1.0, (0, -1, 0)),
}
_PREFIXES = {"f": 1e-15, "p": 1e-12, "n": 1e-9, "u": 1e-6, "µ": 1e-6, "μ": 1e-6, "m": 1e-3,
             "c": 1e-2, "k": 1e3, "M": 1e6, "G": 1e9}
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*)$")


def _dimension_name(exponents):
    for name, value in DIMENSIONS.items():
        if value == tuple(exponents):
            return name
    parts = [f"{symbol}^{e}" for symbol, e in zip(("m", "s", "kg"), exponents) if e]
    return " ".join(parts) or "dimensionless"


def _symbol(token):
    if token in _SYMBOLS:
        return _SYMBOLS[token]
    if len(token) > 1 and token[0] in _PREFIXES and token[1:] in _SYMBOLS:
        factor, dimension = _SYMBOLS[token[1:]]
        return _PREFIXES[token[0]] * factor, dimension
    raise ValueError(f"unknown unit {token!r}; known: {', '.join(_SYMBOLS)} with the prefixes "
                     f"{' '.join(p for p in _PREFIXES if p not in 'μ')}")


def _parse_units(text):
    factor, dimension = 1.0, [0, 0, 0]
    sign = 1
    for token in text.replace("*", " ").replace("/", " / ").split():
        if token == "/":
            sign = -1
            continue
        power = 1
        match = re.match(r"^(.+?)(?:\^|\*\*)([-+]?\d+)$", token)
        if match:
            token, power = match.group(1), int(match.group(2))
        if token == "1":
            continue
        f, d = _symbol(token)
        factor *= f ** (sign * power)
        for k in range(3):
            dimension[k] += sign * power * d[k]
    return factor, tuple(dimension)


def parse_quantity(value, dimension, name="quantity"):
    """The SI value of ``value`` (a number, taken as SI, or a string with units) of the given
    dimension (a key of DIMENSIONS). ValueError naming ``name`` when the string is malformed or
    its units are of another dimension."""
    if dimension not in DIMENSIONS:
        raise ValueError(f"parse_quantity: dimension = {dimension!r}; allowed: {', '.join(DIMENSIONS)}")
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{name} = {value!r} is not allowed; allowed: a number or a string with units")
    match = _NUMBER.match(value)
    if not match:
        raise ValueError(f"{name} = {value!r} is not allowed; allowed: a number followed by units, "
                         "e.g. '1.2 mPa s'")
    number, units = float(match.group(1)), match.group(2).strip()
    try:
        factor, found = _parse_units(units)
    except ValueError as error:
        raise ValueError(f"{name} = {value!r}: {error}") from None
    if units and found != DIMENSIONS[dimension]:
        raise ValueError(f"{name} = {value!r} is a {_dimension_name(found)}, not a "
                         f"{dimension.replace('_', ' ')} (SI unit {SI_UNITS[dimension]}, e.g. "
                         f"{_EXAMPLES.get(dimension, '1 ' + SI_UNITS[dimension])!r})")
    if not units and dimension != "dimensionless":
        raise ValueError(f"{name} = {value!r} has no units; allowed: a {dimension}, e.g. "
                         f"{_EXAMPLES.get(dimension, '1 m')!r}, or a plain number in simulation units")
    return number * factor


_EXAMPLES = {"length": "0.5 um", "time": "1 us", "dynamic_viscosity": "1.2 mPa s",
             "kinematic_viscosity": "1e-6 m^2/s", "density": "1e3 kg/m^3", "tension": "5 uN/m",
             "energy": "2e-19 J", "velocity": "1 mm/s", "shear_rate": "100 1/s",
             "force": "10 pN", "force_density": "1e3 N/m^3", "pressure": "1 Pa", "mass": "1 pg"}


class Units:
    """The SI size of one simulation unit of length (m), time (s) and mass (kg)."""

    def __init__(self, length, time, mass):
        values = {}
        for name, value, dimension in (("length", length, "length"), ("time", time, "time"),
                                       ("mass", mass, "mass")):
            v = parse_quantity(value, dimension, f"Units: {name}")
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"Units: {name} = {value!r} is not allowed; allowed: a finite size > 0")
            values[name] = v
        self.length, self.time, self.mass = values["length"], values["time"], values["mass"]

    @classmethod
    def from_lattice(cls, dx, density, viscosity=None, relaxation_time=None, dt=None, tau=None):
        """Units of an LB run with spacing ``dx``, fluid ``density`` and either ``dt`` or
        (``relaxation_time`` and ``viscosity``, dynamic "mPa s" or kinematic "m^2/s").
        ``tau`` is the old name of ``relaxation_time`` (deprecated: ``LBFluid(tau=...)`` is the
        LB time step, as in ESPResSo)."""
        if tau is not None:
            import warnings

            if relaxation_time is not None:
                raise ValueError("Units.from_lattice: give relaxation_time, not also its old name tau")
            warnings.warn("Units.from_lattice: tau= is now relaxation_time= (tau is the LB time step in "
                          "LBFluid)", DeprecationWarning, stacklevel=2)
            relaxation_time = tau
        tau = relaxation_time
        dx = parse_quantity(dx, "length", "Units.from_lattice: dx")
        rho = parse_quantity(density, "density", "Units.from_lattice: density")
        for name, value in (("dx", dx), ("density", rho)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"Units.from_lattice: {name} = {value!r} is not allowed; allowed: a finite size > 0")
        if (tau is None) == (dt is None):
            raise ValueError("Units.from_lattice: give either dt or relaxation_time (with viscosity), not both or "
                             "neither")
        if dt is not None:
            dt = parse_quantity(dt, "time", "Units.from_lattice: dt")
        else:
            if viscosity is None:
                raise ValueError("Units.from_lattice: relaxation_time needs the viscosity")
            if isinstance(tau, bool) or not isinstance(tau, numbers.Real) or not tau > 0.5 or not math.isfinite(tau):
                raise ValueError(f"Units.from_lattice: relaxation_time = {tau!r} is not allowed; allowed: a finite "
                                 "number > 0.5 (LB is unstable at relaxation time <= 1/2)")
            try:
                nu = parse_quantity(viscosity, "kinematic_viscosity", "viscosity")
            except ValueError:
                nu = parse_quantity(viscosity, "dynamic_viscosity", "Units.from_lattice: viscosity") / rho
            if not (math.isfinite(nu) and nu > 0):
                raise ValueError(f"Units.from_lattice: viscosity = {viscosity!r} is not allowed; allowed: a finite "
                                 "viscosity > 0")
            dt = (tau - 0.5) * dx * dx / (3.0 * nu)
        try:
            mass = rho * dx ** 3
        except OverflowError:
            mass = math.inf  # refused by the constructor as not finite
        return cls(length=dx, time=dt, mass=mass)

    def scale(self, dimension):
        """SI size of one simulation unit of ``dimension``."""
        L, T, M = DIMENSIONS[dimension]
        try:
            value = self.length ** L * self.time ** T * self.mass ** M
        except (OverflowError, ZeroDivisionError):
            value = math.inf
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"Units: one simulation unit of {dimension.replace('_', ' ')} is "
                             f"{value:g} in SI (length {self.length:g} m, time {self.time:g} s, mass {self.mass:g} kg); "
                             "allowed: units whose powers stay finite - choose sizes nearer to the problem's")
        return value

    def to_simulation(self, value, dimension, name="quantity"):
        """A number (already in simulation units) or a string with units, in simulation units."""
        if isinstance(value, str):
            return parse_quantity(value, dimension, name) / self.scale(dimension)
        return parse_quantity(value, dimension, name)

    def to_si(self, value, dimension):
        return value * self.scale(dimension)

    def table(self):
        """One simulation unit of each dimension in SI (dict, for output metadata)."""
        return {name: self.scale(name) for name in DIMENSIONS if name != "dimensionless"}

    def format_table(self):
        si = SI_UNITS
        lines = ["| quantity | 1 simulation unit |", "|---|---|"]
        lines += [f"| {name} | {value:.6g} {si[name]} |" for name, value in self.table().items()]
        return "\n".join(lines)


class SimulationUnits(Units):
    """No conversion: quantities must be plain numbers (strings with units are refused)."""

    def __init__(self):
        self.length = self.time = self.mass = 1.0

    def to_simulation(self, value, dimension, name="quantity"):
        if isinstance(value, str):
            raise ValueError(f"{name} = {value!r}: quantities with units need a [units] section "
                             "(length, time, mass or dx, density, viscosity, tau)")
        return parse_quantity(value, dimension, name)
