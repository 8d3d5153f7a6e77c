"""Analysis helpers: analytic reference solutions and observables."""

from . import poiseuille

__all__ = ["poiseuille"]
