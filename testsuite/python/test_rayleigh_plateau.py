"""cf.analysis.rayleigh_plateau against the closed forms and numbers of physics-reference.md
sections 4.2, 4.3 and 5.2 (Tomotika's table, the lambda = 1 closed forms, Rayleigh's inviscid
limit, the slender-thread limit, the static neutral curves of elastic interfaces)."""

import math

import numpy as np
import pytest
from scipy.special import iv, kv

import cortexflow as cf

rp = cf.analysis.rayleigh_plateau

# physics-reference.md 4.3: lambda, x_max, sigma_max mu_o R / gamma (3-4 significant digits).
TOMOTIKA = [(0.001, 0.250, "0.3991"), (0.01, 0.413, "0.2665"), (0.1, 0.569, "0.1087"), (0.25, 0.590, "0.0684"),
            (0.5, 0.584, "0.0488"), (1, 0.562, "0.03551"), (2, 0.526, "0.0256"), (4, 0.480, "0.0177"),
            (10, 0.408, "0.00979"), (100, 0.237, "0.00144"), (1000, 0.129, "0.00016")]


@pytest.mark.parametrize("ratio, x_max, sigma_max", TOMOTIKA)
def test_isotropic_thread_reproduces_tomotika(ratio, x_max, sigma_max):
    # The table's digits: x_max to 1e-3, sigma_max to one unit of its last digit (the reference
    # maximised on a 6000-point grid and rounded; lambda = 0.1 gives 0.108648 against 0.1087).
    k, sigma = rp.fastest_mode(tension=1.0, viscosity_inner=ratio)
    assert k == pytest.approx(x_max, abs=1.5e-3)
    digit = 10.0 ** -len(sigma_max.split(".")[1])
    assert abs(sigma - float(sigma_max)) <= 1.01 * digit
    band = rp.unstable_band(tension=1.0, viscosity_inner=ratio)
    assert len(band) == 1 and band[0][0] == 0.0 and band[0][1] == pytest.approx(1.0, abs=1e-9)


def closed_forms(x, tau_phi, tau_z):
    i0, i1, k1 = iv(0, x), iv(1, x), kv(1, x)
    bracket = 1 + 2 * i1 * k1 - 2 * x * i0 * k1
    normal_only = (tau_phi - tau_z * x * x) / 2 * bracket
    full = (tau_phi * (i0**2 * k1 * x**2 - 2 * i0 * i1 * k1 * x - i0 * x + i1**2 * k1 * x**2 + 2 * i1**2 * k1 + i1)
            + tau_z * (-i0**2 * k1 * x**2 + 2 * i0 * i1 * k1 * x**3 + i0 * x - 3 * i1**2 * k1 * x**2 - i1 * x**2)) / (2 * i1)
    return normal_only, full


@pytest.mark.parametrize("tau_phi, tau_z", [(1.0, 1.0), (2.0, 1.0), (1.0, 2.0), (1.0, 0.3)])
def test_viscosity_ratio_one_matches_the_closed_forms(tau_phi, tau_z):
    # Round-off of a 4 x 4 solve against closed forms: 1e-10 relative (1e-14 absolute near zeros).
    x = np.linspace(0.05, 3.0, 60)
    normal_only, full = closed_forms(x, tau_phi, tau_z)
    for stress, expected in ((False, normal_only), (True, full)):
        sigma = rp.growth_rate(x, tension_axial=tau_z, tension_azimuthal=tau_phi, tangential_stress=stress)
        np.testing.assert_allclose(sigma, expected, rtol=1e-10, atol=1e-14)


def test_units_and_the_normal_only_band_edge():
    # sigma scales as tension / (mu R); the normal-only band ends at x = sqrt(tau_phi / tau_z).
    base = rp.growth_rate([0.3, 0.6], tension=1.0)
    scaled = rp.growth_rate(np.array([0.3, 0.6]) / 2.0, radius=2.0, viscosity_inner=3.0,
                            viscosity_outer=3.0, tension=5.0)
    np.testing.assert_allclose(scaled, base * 5.0 / (3.0 * 2.0), rtol=1e-12)
    band = rp.unstable_band(tension_axial=1.0, tension_azimuthal=3.0, tangential_stress=False)
    assert band[0][1] == pytest.approx(math.sqrt(3.0), rel=1e-9)


def test_slender_viscous_thread_limit():
    # lambda -> infinity: sigma mu_i R / gamma -> (1 - x^2) / 6 (physics-reference.md 11).
    ratio, x = 1e7, 0.02
    sigma = rp.growth_rate([x], tension=1.0, viscosity_inner=ratio)[0]
    assert sigma * ratio == pytest.approx((1 - x * x) / 6, rel=2e-4)


def test_inviscid_rayleigh_limit():
    # x_max = 0.697, sigma_max = 0.3433 sqrt(gamma / (rho R^3)) (physics-reference.md 4.3).
    k = np.linspace(0.001, 1.2, 12000)
    sigma = rp.inviscid_growth_rate(k, tension=1.0)
    assert k[np.argmax(sigma)] == pytest.approx(0.697, abs=1e-3)
    assert sigma.max() == pytest.approx(0.3433, abs=1e-4)
    assert np.all(rp.inviscid_growth_rate([1.01, 2.0], tension=1.0) == 0.0)


def test_elastic_interface_neutral_curve_is_the_static_balance():
    # Isotropic tension tau, Skalak G_s and C, bending: the mode is marginal where
    # g(x) = tau (1 - x^2) - beta (x^4 - x^2/2 + 3/2) - Y_s = 0 (physics-reference.md 5.2, both
    # models coincide for isotropic tension), Y_s = 4 K_s G_s / (K_s + G_s), K_s = G_s (1 + 2C).
    tau, g_s, c, kappa = 1.0, 0.1, 1.0, 0.05
    k_s = g_s * (1 + 2 * c)
    young = 4 * k_s * g_s / (k_s + g_s)
    x = np.linspace(0.01, 1.0, 20000)
    g = tau * (1 - x * x) - kappa * (x**4 - x * x / 2 + 1.5) - young
    edge = x[np.argmax(g < 0)]
    band = rp.unstable_band(tension=tau, shear_modulus=g_s, area_dilation=c, bending_modulus=kappa)
    assert len(band) == 1 and band[0][1] == pytest.approx(edge, abs=1e-4)
    # Stiff enough, the interface is stable at every wavenumber (tension below Y_s + 3 beta / 2).
    assert rp.unstable_band(tension=tau, shear_modulus=0.5, area_dilation=c) == []
    grid = rp.stability_diagram(np.array([0.3, 0.6]), "shear_modulus", [0.0, 0.1, 0.5], tension=tau)
    assert grid.shape == (3, 2) and np.all(grid[0] > 0) and np.all(grid[2] <= 0)


@pytest.mark.parametrize("tau_z, beta, band", [(-0.5, 0.8, (0.553, 0.905)), (0.0, 0.8, None), (1.0, 0.8, None),
                                                (1.0, 0.5, (0.0, 0.529))])
def test_bending_regimes_of_the_normal_only_model(tau_z, beta, band):
    # physics-reference.md 5.2 (tau_phi = 1): restricted, suppressed, suppressed, classical.
    found = rp.unstable_band(tension_axial=tau_z, tension_azimuthal=1.0, bending_modulus=beta,
                             tangential_stress=False)
    if band is None:
        assert found == []
    else:
        assert len(found) == 1
        assert found[0][0] == pytest.approx(band[0], abs=1e-3) and found[0][1] == pytest.approx(band[1], abs=1e-3)


def test_dominant_azimuthal_tension_in_the_two_variants():
    # The thesis: dominating azimuthal tension makes fragments smaller and growth faster. The
    # normal-only variant does that (x_max 0.562 -> 0.733 -> 0.923, sigma_max 0.036 -> 0.095 ->
    # 0.236 for tau_phi / tau_z = 1, 2, 4); with the tangential stress the interface material
    # flows from bulges to necks, growth slows (sigma_max 0.0117 at 2) and at 4 every mode is
    # stable. doc/rayleigh_plateau.md.
    normal = [rp.fastest_mode(tension_axial=1.0, tension_azimuthal=t, tangential_stress=False) for t in (1, 2, 4)]
    assert normal[0][0] < normal[1][0] < normal[2][0] and normal[0][1] < normal[1][1] < normal[2][1]
    full = [rp.fastest_mode(tension_axial=1.0, tension_azimuthal=t) for t in (1, 2, 4)]
    assert full[1][1] < full[0][1] and math.isnan(full[2][0])


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="radius"):
        rp.growth_rate([0.5], radius=0.0, tension=1.0)
    with pytest.raises(ValueError, match="viscosity_inner"):
        rp.growth_rate([0.5], viscosity_inner=-1.0, tension=1.0)
    with pytest.raises(ValueError, match="viscosity_outer"):
        rp.growth_rate([0.5], viscosity_outer=0.0, tension=1.0)
    with pytest.raises(ValueError, match="wavenumber"):
        rp.growth_rate([0.5, -0.1], tension=1.0)
    # Tensions of opposite sign: ill-posed without bending (every short wave grows without
    # bound), allowed with it (physics-reference.md 5.2's restricted regime, tested above).
    with pytest.raises(ValueError, match="tension_axial / tension_azimuthal.*bending_modulus"):
        rp.growth_rate([0.5], tension_axial=-0.5, tension_azimuthal=1.0)
    with pytest.raises(ValueError, match="tension_axial / tension_azimuthal"):
        rp.inviscid_growth_rate([0.5], tension_axial=1.0, tension_azimuthal=-1.0)
    assert np.isfinite(rp.growth_rate([0.7], tension_axial=-0.5, tension_azimuthal=1.0, bending_modulus=0.8)).all()
    with pytest.raises(ValueError, match="shear_modulus"):
        rp.growth_rate([0.5], shear_modulus=-1.0, tension=1.0)
    with pytest.raises(ValueError, match="wavenumber"):
        rp.growth_rate([0.0], tension=1.0)
    with pytest.raises(ValueError, match="not both"):
        rp.growth_rate([0.5], tension=1.0, tension_axial=1.0, tension_azimuthal=1.0)
    with pytest.raises(ValueError, match="tension_axial"):
        rp.growth_rate([0.5], tension=float("nan"))


def test_contract_keywords_and_defaults():
    # The API: growth_rate(k, radius=, viscosity_inner=, viscosity_outer=, tension_axial=,
    # tension_azimuthal=, shear_modulus=0, area_dilation=1, bending_modulus=0,
    # tangential_stress=True); lambda = viscosity_inner / viscosity_outer enters Tomotika.
    k = np.array([0.1, 0.3])
    a = rp.growth_rate(k=k, radius=2.0, viscosity_inner=4.0, viscosity_outer=2.0, tension_axial=3.0,
                       tension_azimuthal=3.0)
    b = rp.growth_rate(k, radius=2.0, viscosity_inner=2.0, viscosity_outer=1.0, tension=3.0) / 2.0
    np.testing.assert_allclose(a, b, rtol=1e-12)
    # area_dilation defaults to Skalak's C = 1 (K_s = 3 G_s).
    np.testing.assert_allclose(rp.growth_rate(k, tension=1.0, shear_modulus=0.1),
                               rp.growth_rate(k, tension=1.0, shear_modulus=0.1, area_dilation=1.0), rtol=0)
    assert rp.growth_rate(np.zeros((2, 3)) + 0.5, tension=1.0).shape == (2, 3)
