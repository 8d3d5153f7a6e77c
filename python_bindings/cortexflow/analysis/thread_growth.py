"""Simulated growth rate of one Rayleigh-Plateau mode of a thread, ``cf.analysis.thread_growth``.

``measure(x, radius=5, ...)`` builds a periodic tube (``cf.meshes.periodic_tube``) of radius R
in a periodic LB box of width ``width_ratio`` R and one wavelength long, perturbs it by
``amplitude`` R in the mode of wavenumber k = 2 pi / L closest to x / R, drives it with active
tension (``ActiveStress``: isotropic, or axial / azimuthal along the tube) and optionally Skalak
elasticity (stress-free reference: the unperturbed cylinder) and bending, runs it and fits the
exponential rate of that mode (``tube_modes``, ``growth_rates``). ``measure_modes(length,
modes, ...)`` perturbs several modes of a longer tube at once (the band edge between two
resolvable modes). The theory it is compared with
is ``rayleigh_plateau.growth_rate`` with ``tangential_stress=True``, the variant the engine's
full surface divergence of the active stress follows (doc/rayleigh_plateau.md).

One LB fluid fills the inside and the outside (viscosity ratio 1). The immersed boundary lets
fluid leak slowly through the membrane under the Laplace pressure tau_phi / R: the interior
volume is held by ``VolumeConservation`` with a modulus of 100 tau (default), which balances
the Laplace pressure at 0.2 % volume loss for R = 5, and the 4-point kernel (default) leaks less
than the 2-point one. Both matter where the growth rate is a small difference of large terms
(anisotropic tension with tau_z < tau_phi, elastic threads near their critical modulus):
doc/rayleigh_plateau.md has the measurements.

The fit window: a growing mode from 1.5 times its start (the start-up transient of the fluid) to
5 % of R (the linear regime); a decaying mode from the start down to a tenth of it.

Used by the validations (testsuite/validation/test_thread_instability.py), the accuracy-cost
benchmark (maintainer/benchmarks/thread_accuracy_cost.py) and samples/rayleigh_plateau_*.py.
"""

import math
import time

import numpy as np

from . import rayleigh_plateau
from .tubes import growth_rates, tube_modes

__all__ = ["measure", "measure_modes"]


def _positive(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"thread_growth: {name} = {value!r} is not allowed; allowed: a finite number > 0")
    return float(value)


def measure(x, radius=5.0, **options):
    """Runs a tube one wavelength long (the mode closest to x = kR; ``options`` as for
    ``measure_modes``) and returns a dict: ``x`` (the simulated kR), ``rate`` and ``error`` (the
    fitted rate per time step and its standard error), ``theory``, ``ratio`` (rate / theory),
    ``times``, ``amplitudes`` (the mode's amplitude series), ``steps``, ``seconds_per_step``,
    ``lattice_nodes``, ``box``."""
    _positive("x", x)
    length = max(4, round(2 * math.pi * _positive("radius", radius) / x))
    result = measure_modes(length, [1], radius=radius, **options)
    return {**{key: value for key, value in result.items() if key != "modes"}, **result["modes"][0]}


def measure_modes(length, modes, radius=5.0, width_ratio=12.0, resolution=24, tension_axial=1e-2,
                  tension_azimuthal=1e-2, shear_modulus=0.0, area_dilation=1.0, bending_modulus=0.0,
                  amplitude=0.01, viscosity=1.0 / 6.0, e_folds=2.5, max_steps=200000, samples=25,
                  volume_modulus=None, kernel="4-point", relaxed_start=None):
    """Runs a tube of ``length`` (lattice units, the box length) perturbed by ``amplitude`` R in
    each of the ``modes`` m (wavenumber k = 2 pi m / length) at once (linear: they grow
    independently) and fits each mode's rate. The run lasts e_folds / (the largest |theory|
    rate) steps. Returns a dict with ``modes`` (one dict per mode: ``mode``, ``x``, ``rate``,
    ``error``, ``theory``, ``ratio``, ``amplitudes``), ``times``, ``steps``, ``seconds_per_step``,
    ``lattice_nodes``, ``box``.

    ``e_folds``: the run lasts e_folds / (the largest |theory|) steps, at most ``max_steps``;
    ``samples``: the number of amplitude samples over the run. ``relaxed_start`` (default: with a Skalak membrane) also displaces the nodes along the tube
    by xi_z = -(nu eps / k) sin(kz), nu = C / (1 + C), the displacement at which the axial
    elastic stress of the mode vanishes: the static shape of a neutral mode, so that the run
    starts on the slow eigenmode instead of exciting the fast tangential one."""
    import cortexflow as cf  # the package imports this module; import it at call time

    radius = _positive("radius", radius)
    _positive("length", length)
    _positive("width_ratio", width_ratio)
    _positive("amplitude", amplitude)
    modes = [int(m) for m in modes]
    if not modes or min(modes) < 1:
        raise ValueError(f"thread_growth: modes = {modes!r} is not allowed; allowed: integers >= 1")
    length = int(round(length))
    width = max(4, int(round(width_ratio * radius)))
    wavenumbers = np.array([2 * math.pi * m / length for m in modes])
    theory = rayleigh_plateau.growth_rate(
        wavenumbers, radius=radius, viscosity_inner=viscosity, viscosity_outer=viscosity,
        tension_axial=tension_axial, tension_azimuthal=tension_azimuthal, shear_modulus=shear_modulus,
        area_dilation=area_dilation, bending_modulus=bending_modulus)
    if np.any(theory == 0.0):
        raise ValueError("thread_growth: a mode is neutral in theory (rate 0); allowed: modes that grow or decay")

    system = cf.System(box_l=[width, width, length], time_step=1.0)
    if kernel is not None:
        system.ibm_kernel = kernel
    system.lb = cf.LBFluid(kinematic_viscosity=viscosity, density=1.0)
    tube = cf.meshes.periodic_tube(radius, length, resolution)
    v = tube.vertices.copy()
    z = v[:, 2].copy()
    profile = 1.0 + amplitude * sum(np.cos(2 * math.pi * m * z / length) for m in modes)
    v[:, :2] *= profile[:, None]
    if relaxed_start is None:
        relaxed_start = shear_modulus > 0
    if relaxed_start:
        poisson = area_dilation / (1.0 + area_dilation)
        v[:, 2] -= sum(poisson * amplitude / k * np.sin(k * z) for k in wavenumbers)
    perturbed = cf.Mesh(v, tube.triangles, period=tube.period)
    cell = system.cells.add(perturbed, position=(width / 2, width / 2, length / 2),
                            reference=tube if shear_modulus > 0 else None)
    if tension_axial == tension_azimuthal:
        cell.add(cf.interactions.ActiveStress(tension=tension_axial))
    else:
        cell.add(cf.interactions.ActiveStress(axial=tension_axial, azimuthal=tension_azimuthal, axis=(0, 0, 1)))
    if shear_modulus > 0:
        cell.add(cf.interactions.Skalak(shear_modulus=shear_modulus, area_dilation=area_dilation))
    if bending_modulus > 0:
        cell.add(cf.interactions.HelfrichBending(bending_modulus=bending_modulus, method="juelicher"))
    if volume_modulus is None:
        volume_modulus = 100.0 * max(abs(tension_axial), abs(tension_azimuthal))
    if volume_modulus > 0:
        cell.add(cf.interactions.VolumeConservation(modulus=volume_modulus))

    steps = min(max_steps, int(e_folds / np.max(np.abs(theory))))
    chunk = max(1, steps // samples)
    times, series = [0], [tube_modes(cell)[1]]
    start = time.perf_counter()
    for _ in range(samples):
        system.integrator.run(chunk)
        times.append(system.step)
        series.append(tube_modes(cell)[1])
    seconds = time.perf_counter() - start
    times, series = np.array(times, dtype=float), np.array(series)
    results = []
    for m, k, expected in zip(modes, wavenumbers, theory):
        amplitudes = series[:, m]
        if expected > 0:
            window = (amplitudes > 1.5 * amplitudes[0]) & (amplitudes < 0.05 * radius)
        else:
            window = amplitudes > 0.1 * amplitudes[0]
        if window.sum() < 3:  # too slow to leave the start-up window: fit the whole linear run
            window = amplitudes < 0.05 * radius
        if window.sum() < 3:
            window = np.ones_like(amplitudes, dtype=bool)
        rates, errors = growth_rates(times[window], amplitudes[window])
        results.append({"mode": m, "x": k * radius, "rate": float(rates[0]), "error": float(errors[0]),
                        "theory": float(expected), "ratio": float(rates[0]) / float(expected),
                        "amplitudes": amplitudes})
    return {"modes": results, "times": times, "steps": int(system.step),
            "seconds_per_step": seconds / max(system.step, 1), "lattice_nodes": width * width * length,
            "box": (width, width, length)}
