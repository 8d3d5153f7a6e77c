"""Platelet biogenesis against the flow (issue 15; doc/platelet_biogenesis.md): the published trends
of Bächer, Bender & Gekle, PNAS 117, 18969 (2020) — flow accelerates fragmentation and uniform
flow accelerates it most, and without contractility nothing fragments — in the reduced sweep
(one velocity, 7 mm/s, tube along the flow).

Reduced size: runs end at their first cut or at 6000 steps (1.1 ms; without flow 3600); with
CORTEXFLOW_FULL_VALIDATION=1 the three flows run to 12000 steps. Measured (2 cores): uniform
0.63 ms, Poiseuille 0.90 ms, no cut without flow by 1.44 ms.
"""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("platelet_flow_sweep", ROOT / "maintainer" / "studies" / "platelet_flow_sweep.py")
sweep = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sweep)


def first_cut_ms(record):
    return record["events"][0]["time_ms"] if record["events"] else None


def test_flow_accelerates_fragmentation_and_uniform_flow_most(full_validation):
    steps = 12000 if full_validation else 6000
    # Without flow only a little longer than the uniform run takes to its cut (step 3500).
    none = sweep.run_case("none", 0.0, "parallel", 12000 if full_validation else 3600, 1, {})
    uniform = sweep.run_case("uniform", 7.0, "parallel", steps, 1, {})
    poiseuille = sweep.run_case("poiseuille", 7.0, "parallel", steps, 1, {})
    for record in (none, uniform, poiseuille):
        # A run may stop with a clear message (mesh degradation, doc page); none did at this size.
        assert record["failure"] is None, record["failure"]
    assert first_cut_ms(uniform) is not None and first_cut_ms(poiseuille) is not None
    # Uniform flow fragments first (0.63 against 0.90 ms measured): the strongest acceleration.
    assert first_cut_ms(uniform) < first_cut_ms(poiseuille)
    # Without flow no cut comes before uniform flow's (none within its whole run: 0.65 ms, full
    # 2.2 ms; the sweep's 8000 steps without flow: none either).
    rest = first_cut_ms(none)
    # The run without flow must reach past uniform flow's cut for the comparison to mean
    # anything (its 3600 steps against the cut at step 3500 measured).
    assert none["steps"] > uniform["events"][0]["step"]
    assert rest is None or rest > first_cut_ms(uniform)
    for record in (uniform, poiseuille):
        for event in record["events"]:
            # Through the cut: the caps (a dome on a tapered collar where a long thin span went)
            # give the volume back exactly and the area to what the collar's taper allows
            # (measured 1e-15 and -0.08 % in uniform flow); 1 %: the bound.
            assert abs(event["volume_error"]) < 1e-9
            assert abs(event["area_error"]) < 0.01


def test_without_contractility_the_tube_does_not_fragment_in_uniform_flow(full_validation):
    # The same tube and flow with the active tension switched off (axial = azimuthal = 0; the
    # units still follow the 50 uN/m of the scene, so the membrane's moduli are those of the
    # contractile runs): the flow stretches and bends it, but nothing pinches. With tension it
    # was cut at step 3500 (0.63 ms); the run goes 1000 steps longer (full: 12000 steps).
    steps = 12000 if full_validation else 4500
    passive = sweep.run_case("uniform", 7.0, "parallel", steps, 1, {"axial": "0 N/m", "azimuthal": "0 N/m"})
    assert passive["failure"] is None, passive["failure"]
    assert passive["steps"] == steps and passive["events"] == []
