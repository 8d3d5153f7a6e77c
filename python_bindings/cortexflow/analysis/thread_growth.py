"""Simulated growth rate of one Rayleigh-Plateau mode of a thread, ``cf.analysis.thread_growth``.

``measure(x, radius=5, ...)`` builds a periodic tube (``cf.meshes.periodic_tube``) of radius R
in a periodic LB box of width ``width_ratio`` R and one wavelength long, perturbs it by
``amplitude`` R in the mode of wavenumber k = 2 pi / L closest to x / R, drives it with active
tension (``ActiveStress``: isotropic, or axial / azimuthal along the tube) and optionally Skalak
elasticity (stress-free reference: the unperturbed cylinder) and bending, runs it and fits the
exponential rate of that mode (``tube_modes``, ``growth_rates``). The theory it is compared with
is ``rayleigh_plateau.growth_rate`` with ``tangential_stress=True``, the variant the engine's
full surface divergence of the active stress follows (doc/rayleigh_plateau.md).

One LB fluid fills the inside and the outside (viscosity ratio 1). The interior volume is held
by ``VolumeConservation`` (the IBM lets fluid leak slowly through the membrane under the Laplace
pressure; without it the tube shrinks by about 5 % in a run and grows too fast).

The fit window: a growing mode from 1.5 times its start (the start-up transient of the fluid) to
5 % of R (the linear regime); a decaying mode from the start down to a tenth of it.

Used by the validations (testsuite/validation/test_thread_instability.py), the accuracy-cost
benchmark (maintainer/benchmarks/thread_accuracy_cost.py) and samples/rayleigh_plateau_*.py.
"""

import math
import time

import numpy as np

from .. import _core  # noqa: F401  (the extension must be loaded before the classes below)
from . import rayleigh_plateau
from .tubes import growth_rates, tube_modes

__all__ = ["measure"]


def _positive(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"thread_growth: {name} = {value!r} is not allowed; allowed: a finite number > 0")
    return float(value)


def measure(x, radius=5.0, width_ratio=12.0, resolution=24, tension_axial=1e-2, tension_azimuthal=1e-2,
            shear_modulus=0.0, area_dilation=1.0, bending_modulus=0.0, amplitude=0.01, viscosity=1.0 / 6.0,
            e_folds=2.5, max_steps=200000, samples=25, volume_modulus=0.1, kernel=None):
    """Runs the thread and returns a dict: ``x`` (the simulated kR), ``rate`` and ``error`` (the
    fitted rate per time step and its standard error), ``theory``, ``ratio`` (rate / theory),
    ``times``, ``amplitudes`` (the mode's amplitude series), ``steps``, ``seconds_per_step``,
    ``lattice_nodes``, ``box``.

    ``e_folds``: the run lasts e_folds / |theory| steps (at most ``max_steps``); ``samples``: the
    number of amplitude samples over the run."""
    import cortexflow as cf  # the package imports this module; import it at call time

    radius = _positive("radius", radius)
    _positive("x", x)
    _positive("width_ratio", width_ratio)
    _positive("amplitude", amplitude)
    length = max(4, round(2 * math.pi * radius / x))
    width = max(4, int(round(width_ratio * radius)))
    k = 2 * math.pi / length
    theory = float(rayleigh_plateau.growth_rate(
        [k], radius=radius, viscosity_inner=viscosity, viscosity_outer=viscosity, tension_axial=tension_axial,
        tension_azimuthal=tension_azimuthal, shear_modulus=shear_modulus, area_dilation=area_dilation,
        bending_modulus=bending_modulus)[0])
    if theory == 0.0:
        raise ValueError("thread_growth: the mode is neutral in theory (rate 0); allowed: a mode that grows or decays")

    system = cf.System(box_l=[width, width, length], time_step=1.0)
    if kernel is not None:
        system.ibm_kernel = kernel
    system.lb = cf.LBFluid(kinematic_viscosity=viscosity, density=1.0)
    tube = cf.meshes.periodic_tube(radius, length, resolution)
    perturbed = cf.meshes.periodic_tube(radius, length, resolution, perturbation=amplitude)
    centre = (width / 2, width / 2, length / 2)
    cell = system.cells.add(perturbed, position=centre, reference=tube if shear_modulus > 0 else None)
    if tension_axial == tension_azimuthal:
        cell.add(cf.interactions.ActiveStress(tension=tension_axial))
    else:
        cell.add(cf.interactions.ActiveStress(axial=tension_axial, azimuthal=tension_azimuthal, axis=(0, 0, 1)))
    if shear_modulus > 0:
        cell.add(cf.interactions.Skalak(shear_modulus=shear_modulus, area_dilation=area_dilation))
    if bending_modulus > 0:
        cell.add(cf.interactions.HelfrichBending(bending_modulus=bending_modulus, method="juelicher"))
    if volume_modulus > 0:
        cell.add(cf.interactions.VolumeConservation(modulus=volume_modulus))

    steps = min(max_steps, int(e_folds / abs(theory)))
    chunk = max(1, steps // samples)
    times, amplitudes = [0], [tube_modes(cell)[1][1]]
    start = time.perf_counter()
    for _ in range(samples):
        system.integrator.run(chunk)
        times.append(system.step)
        amplitudes.append(tube_modes(cell)[1][1])
    seconds = time.perf_counter() - start
    times, amplitudes = np.array(times, dtype=float), np.array(amplitudes)
    if theory > 0:
        window = (amplitudes > 1.5 * amplitudes[0]) & (amplitudes < 0.05 * radius)
    else:
        window = amplitudes > 0.1 * amplitudes[0]
    if window.sum() < 3:  # too slow to leave the start-up window: fit the whole run
        window = amplitudes < 0.05 * radius
    rates, errors = growth_rates(times[window], amplitudes[window])
    return {"x": k * radius, "rate": float(rates[0]), "error": float(errors[0]), "theory": theory,
            "ratio": float(rates[0]) / theory, "times": times, "amplitudes": amplitudes,
            "steps": int(system.step), "seconds_per_step": seconds / max(system.step, 1),
            "lattice_nodes": width * width * length, "box": (width, width, length)}
