"""Analysis helpers: analytic reference solutions and observables.

- ``poiseuille``: analytic channel and pipe profiles.
- ``neck_radius(cell, axis=(0, 0, 1), bins=None)``: the thinnest cross-section of a tube-like cell.
- ``rayleigh_plateau``: dispersion relations of fluid and elastic cylindrical interfaces.
"""

from . import poiseuille, rayleigh_plateau
from .tubes import neck_radius

__all__ = ["neck_radius", "poiseuille", "rayleigh_plateau"]
