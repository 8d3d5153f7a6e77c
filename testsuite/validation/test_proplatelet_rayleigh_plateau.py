"""The proplatelet without flow against the Rayleigh-Plateau relation (issue 15;
doc/platelet_biogenesis.md, "Against the Rayleigh-Plateau relation";
maintainer/studies/proplatelet_rayleigh_plateau.py).

The tube of the main job (R = 3 lattice units, 16 nodes around, 30 R, G_s = tension / 10,
kappa = 0.02 tension R^2) in fluid at rest, held at both ends, its shaft seeded with two modes
(kR = 0.5, the relation's fastest at 0.508, and kR = 1.0, beyond its band edge at 0.82). What
the relation predicts that the finite, tethered tube must keep: the fastest mode grows and the
short one decays. Their rates are not the relation's: measured (6000 steps, box 6 R wide) 1.40
and 0.38 of it, where the same thread made periodic in the same box gives 0.87 (the images of
the narrow box slow it); doc page. Reduced: 4000 steps; full: 8000.
"""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location(
    "proplatelet_rayleigh_plateau", ROOT / "maintainer" / "studies" / "proplatelet_rayleigh_plateau.py")
study = importlib.util.module_from_spec(spec)
spec.loader.exec_module(study)


def test_the_fastest_mode_grows_and_a_mode_beyond_the_band_decays(full_validation):
    record = study.measure(steps=8000 if full_validation else 4000, width_in_radii=6.0, hold_tip=True,
                           modes=(0.5, 1.0), amplitude=0.02)
    assert record["failure"] is None, record["failure"]
    (grows, decays) = record["rate_per_capillary_time"]
    theory_grows, theory_decays = record["theory_per_capillary_time"]
    assert theory_grows > 0 > theory_decays
    assert abs(record["theory_fastest_kR"] - 0.508) < 0.01
    assert grows > 0 > decays, record["rate_per_capillary_time"]
    # The seeded fastest mode's amplitude at the end against its start: it grew.
    amplitudes = record["amplitudes_R"]
    assert amplitudes[-1][0] > 1.1 * amplitudes[0][0]
    assert amplitudes[-1][1] < amplitudes[0][1]
