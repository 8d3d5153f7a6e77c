"""Rayleigh-Plateau instability of threads simulated against the dispersion relations
(issue 7; doc/rayleigh_plateau.md has the study behind the sizes chosen here).

A periodic tube (radius R = 5 lattice units, 32 nodes around: mesh edge 0.98 lattice spacings)
in a periodic LB box one or a few wavelengths long, perturbed by 1 % of R in single modes,
driven by active tension (ActiveStress: isotropic, or axial tau_z and azimuthal tau_phi along
the tube), with or without a Skalak membrane; one LB fluid inside and out (viscosity ratio 1);
the 4-point IBM kernel; the interior volume held by VolumeConservation (modulus 100 tau). cf.analysis.thread_growth runs it and fits the
modes' exponential rates; the theory is cf.analysis.rayleigh_plateau with the tangential stress
of the anisotropic tension (the engine's ActiveStress transmits the full surface divergence).

What sets the sizes (doc/rayleigh_plateau.md, measured):
- the box width: the flow of a mode reaches about 1/k outside the thread, so the periodic images
  slow it unless W >= 7/k (and >= 12 R): x = 0.3 gave 0.90 of Tomotika at W = 12 R, 0.963 at
  24 R = 7.2/k;
- the fluid's inertia: the theory is Stokes flow, LB has inertia. The unsteadiness
  sigma / (nu k^2) must be small: at nu = 1/6 and tau = 0.01 (0.17 at x = 0.6) the rate is
  2-4 % low, at 2 times the isotropic rate (tau_z / tau_phi = 2) 12 % low. The validations use
  nu = 1/2 (relaxation time 2), where it is at most 0.07;
- the immersed boundary's leak: fluid crosses the membrane under the Laplace pressure. Where
  the rate is a small difference of large terms (tau_z / tau_phi = 0.5: 15 % of the normal-only
  rate; elastic threads near the critical modulus) it shows: tau_z / tau_phi = 0.5 gave 1.76 of
  the theory with VolumeConservation 0.1 and the 2-point kernel, 1.12 with modulus 1.0, 0.976
  with modulus 1.0 and the 4-point kernel (which leaks less);
- the membrane resolution: the linearised active-stress force of a mode is 3.7, 2.1, 0.9 % too
  large at 24, 32, 48 nodes around (first order in the edge length); 24 nodes around gave +6 %
  in the rate at x = 0.8.

Reduced size (default suite) against full size (CORTEXFLOW_FULL_VALIDATION=1): fewer e-folds
of growth (1.5 against 2.5), the band edges with modes 0.3 instead of 0.15 x_c apart, and
fewer cases: the isotropic thread at x = 0.6 and the stable mode at x = 1.3 (about 1.5 minutes
on 2 cores). The full set adds x = 0.3 (a 120 x 120 x 105 box), 0.45, 0.75 and 0.9, the
anisotropic rates (tau_z / tau_phi = 2 and 0.5) and band edges, the elastic thread's critical
modulus and the thread with bending rigidity: about 20 minutes more (measured per case:
55-235 s).
"""

import math

import numpy as np
import pytest

import cortexflow as cf

RADIUS, RESOLUTION, VISCOSITY, TENSION = 5.0, 32, 0.5, 2e-2
rp = cf.analysis.rayleigh_plateau


def report(label, m):
    """One line per run (shown with pytest -s): the numbers the issue notes quote."""
    print(f"\n{label}: x = {m['x']:.3f}, rate / theory = {m['ratio']:.3f} (fit error "
          f"{m['error'] / abs(m['theory']):.3f}), {m['steps']} steps, {1e3 * m['seconds_per_step']:.1f} ms/step")


def width_ratio(x):
    """Box width over R: at least 12, and 7 / k so that the images do not slow the mode."""
    return max(12.0, 7.0 / x)


def thread(x, full, **parameters):
    return cf.analysis.thread_growth.measure(
        x, radius=RADIUS, resolution=RESOLUTION, viscosity=VISCOSITY, width_ratio=width_ratio(x),
        e_folds=2.5 if full else 1.5, samples=25 if full else 16, **parameters)


@pytest.mark.parametrize("x", [pytest.param(0.45, marks=pytest.mark.full), 0.6, pytest.param(0.75, marks=pytest.mark.full),
                               pytest.param(0.9, marks=pytest.mark.full), pytest.param(0.3, marks=pytest.mark.full)])
def test_isotropic_thread_grows_at_tomotikas_rate(x, full_validation):
    # 5 %: the tolerance (lambda = 1, Tomotika's relation in the unstable band x < 1).
    m = thread(x, full_validation, tension_axial=TENSION, tension_azimuthal=TENSION)
    report("isotropic", m)
    assert m["theory"] > 0
    assert m["rate"] == pytest.approx(m["theory"], rel=0.05), m


def test_stable_isotropic_mode_decays(full_validation):
    # x = 1.3 lies beyond the cut-off x = 1: the perturbation decays. Its rate is slower than
    # the relation's: 0.862 of it with the 4-point kernel, 0.938 with the 2-point kernel (nu =
    # 1/6, 24 around): the mode's flow is confined to about 1/k = 3.8 lattice spacings outside
    # the thread, comparable to the kernel's width (doc/rayleigh_plateau.md). 20 %: that
    # measured deficit with its spread, not the 5 % of the unstable band.
    m = thread(1.3, full_validation, tension_axial=TENSION, tension_azimuthal=TENSION)
    report("isotropic, stable", m)
    assert m["theory"] < 0 and m["rate"] < 0
    assert m["rate"] == pytest.approx(m["theory"], rel=0.20), m


# Anisotropic tension: tau_z / tau_phi = 2 grows faster than the isotropic thread (the
# tangential stress carries interface material from necks to bulges), 0.5 much slower (from
# bulges to necks; the rate is 15 % of the normal-only variant's, so a 1 % error in the
# tangential force is a 7 % error in the rate). Viscosity and tension chosen so that
# sigma / (nu k^2) <= 0.11.
ANISOTROPIC = [
    # tau_z / tau_phi, tau_phi, viscosity, nodes around
    pytest.param(2.0, TENSION / 2, VISCOSITY, RESOLUTION, marks=pytest.mark.full),
    pytest.param(0.5, 2 * TENSION, 1.0 / 6.0, RESOLUTION, marks=pytest.mark.full),
]


@pytest.mark.parametrize("ratio, tension, viscosity, resolution", ANISOTROPIC)
def test_anisotropic_thread_follows_the_relation_with_tangential_stress(ratio, tension, viscosity, resolution,
                                                                         full_validation):
    x = 0.6
    m = cf.analysis.thread_growth.measure(
        x, radius=RADIUS, resolution=resolution, viscosity=viscosity, width_ratio=width_ratio(x),
        tension_axial=ratio * tension, tension_azimuthal=tension, e_folds=2.5 if full_validation else 1.8,
        samples=25 if full_validation else 16)
    report(f"tau_z / tau_phi = {ratio:g}", m)
    normal_only = rp.growth_rate([x / RADIUS], radius=RADIUS, viscosity_inner=viscosity, viscosity_outer=viscosity,
                                 tension_axial=ratio * tension, tension_azimuthal=tension,
                                 tangential_stress=False)[0]
    # 5 %: the tolerance; the variant without the tangential stress is far off (a
    # factor 6-8), so this also tells the two apart.
    assert m["rate"] == pytest.approx(m["theory"], rel=0.05), m
    assert abs(normal_only / m["theory"] - 1) > 0.5


@pytest.mark.parametrize("ratio, tension, viscosity", [pytest.param(2.0, TENSION / 2, 1.0 / 6.0, marks=pytest.mark.full),
                                                       pytest.param(0.5, 2 * TENSION, 1.0 / 6.0, marks=pytest.mark.full)])
def test_anisotropic_band_edge_lies_between_the_resolvable_modes_around_it(ratio, tension, viscosity, full_validation):
    # A tube whose modes m and m + 1 straddle the theoretical band edge x_c (x_c at m + 1/2):
    # mode m grows, mode m + 1 decays: the simulated edge lies within one resolvable mode of
    # x_c. Reduced: m = 3 (modes 0.3 x_c apart); full: m = 6 (0.15 x_c apart). Only the signs
    # count here, so the cheaper 2-point kernel (the rates measured with the 4-point one:
    # 0.965 and 0.811 of the theory at 0.898 and 1.197 for tau_z / tau_phi = 2; 0.969 and
    # 1.16 at 0.709 and 0.945 for 0.5).
    edge = rp.unstable_band(radius=RADIUS, tension_axial=ratio * tension, tension_azimuthal=tension)[0][1] * RADIUS
    m = 6 if full_validation else 3
    length = round((m + 0.5) * 2 * math.pi * RADIUS / edge)
    result = cf.analysis.thread_growth.measure_modes(
        length, [m, m + 1], radius=RADIUS, resolution=RESOLUTION, viscosity=viscosity,
        width_ratio=width_ratio(2 * math.pi * RADIUS / length * m), tension_axial=ratio * tension,
        tension_azimuthal=tension, e_folds=1.8 if full_validation else 1.2, samples=16, kernel="2-point")
    inside, outside = result["modes"]
    for mode in result["modes"]:
        report(f"tau_z / tau_phi = {ratio:g}, band edge x_c = {edge:.3f}, mode {mode['mode']}",
               {**result, **mode})
    assert inside["x"] < edge < outside["x"]
    assert inside["theory"] > 0 > outside["theory"]
    assert inside["rate"] > 0 > outside["rate"], (inside, outside)


@pytest.mark.full
def test_elastic_thread_critical_modulus(full_validation):
    # Isotropic tension tau with a Skalak membrane (C = 1, stress-free: the unperturbed
    # cylinder): the mode x is neutral at Y_s = tau (1 - x^2), G_c = tau (1 - x^2) / 3
    # (physics-reference.md 5.2). Below G_c the perturbation grows, above it it decays instead of
    # pinching (the limited instability). Located within 10 % (the tolerance): at
    # 0.9 G_c it grows, at 1.1 G_c it decays. The sign of the slow rate follows from the static
    # balance alone (G K with a positive-definite mobility G has as many positive eigenvalues as
    # K), which the engine's forces meet to 2 % (doc/rayleigh_plateau.md); the rates' size near
    # G_c is not asserted (the decay is slower than the theory's, an open point of the docs).
    # The runs start on the static shape of the mode (relaxed_start) and last 0.6 (full: 1.2)
    # e-folds of the theory's rate, about 1e-4 per step at tau = 0.04.
    tension = 0.04
    x = 0.6
    length = round(2 * math.pi * RADIUS / x)
    x = 2 * math.pi * RADIUS / length
    critical = tension * (1 - x * x) / 3
    runs = {}
    for factor in (0.9, 1.1):
        runs[factor] = cf.analysis.thread_growth.measure(
            x, radius=RADIUS, resolution=RESOLUTION, viscosity=1.0 / 6.0, width_ratio=width_ratio(x),
            tension_axial=tension, tension_azimuthal=tension, shear_modulus=factor * critical,
            area_dilation=1.0, e_folds=1.2 if full_validation else 0.6, samples=12)
    for factor, m in runs.items():
        report(f"Skalak G_s = {factor:g} G_c", m)
    below, above = runs[0.9], runs[1.1]
    assert below["theory"] > 0 > above["theory"]
    assert below["rate"] > 0 and below["amplitudes"][-1] > below["amplitudes"][0], below
    assert above["rate"] < 0 and above["amplitudes"][-1] < above["amplitudes"][0], above
    # The zero crossing of the two rates, interpolated: measured at 1.03 G_c (0.965 and 0.519 of
    # the theory's rates).
    located = 0.9 + 0.2 * below["rate"] / (below["rate"] - above["rate"])
    assert located == pytest.approx(1.0, abs=0.10)


@pytest.mark.full
def test_thread_with_bending_rigidity_follows_the_relation(full_validation):
    # Isotropic tension tau = 0.02 with Helfrich bending kappa_B = 0.1 (Juelicher), beta =
    # kappa / R^2 = 0.2 tau: bending takes tau-independent stiffness beta (x^4 - x^2/2 + 3/2)
    # from the driving tau (1 - x^2) and slows x = 0.6 to 0.54 of the fluid thread's rate
    # (physics-reference.md 5.2). Measured 1.003 of the relation; 5 %: the tolerance.
    m = thread(0.6, full_validation, tension_axial=TENSION, tension_azimuthal=TENSION, bending_modulus=0.1)
    report("Helfrich bending, kappa_B = 0.1", m)
    fluid = rp.growth_rate([m["x"] / RADIUS], radius=RADIUS, viscosity_inner=VISCOSITY, viscosity_outer=VISCOSITY,
                           tension=TENSION)[0]
    assert m["theory"] < 0.6 * fluid
    assert m["rate"] == pytest.approx(m["theory"], rel=0.05), m
