"""Platelet biogenesis against the flow (issue 15; doc/platelet_biogenesis.md): the published trends
of Bächer, Bender & Gekle, PNAS 117, 18969 (2020) — flow accelerates fragmentation and uniform
flow accelerates it most, and without contractility nothing fragments — in the reduced sweep
(one velocity, 7 mm/s, tube along the flow).

Reduced size: runs end at their first cut or at 10500 steps (1.9 ms; without flow 6500); with
CORTEXFLOW_FULL_VALIDATION=1 the three flows run to 16000 steps. Measured (volume modulus 100
tension / R and tether 100 tension per node, the scenes' defaults): uniform 1.10 ms, Poiseuille
1.67 ms, no cut without flow.
These are the trends at the scenes' default mesh (16 nodes around); its times are not
mesh-converged (refined to 24 nodes around with remeshing uniform flow cuts at 3.1 ms, and the
tip sheds blebs: doc/platelet_biogenesis.md), so this checks the order, not the values.
"""

import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("platelet_flow_sweep", ROOT / "maintainer" / "studies" / "platelet_flow_sweep.py")
sweep = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sweep)


def first_cut_ms(record):
    return record["events"][0]["time_ms"] if record["events"] else None


def test_flow_accelerates_fragmentation_and_uniform_flow_most(full_validation):
    steps = 16000 if full_validation else 10500
    # Without flow only a little longer than the uniform run takes to its cut (step 6100).
    none = sweep.run_case("none", 0.0, "parallel", 9000 if full_validation else 6500, 1, {})
    uniform = sweep.run_case("uniform", 7.0, "parallel", steps, 1, {})
    poiseuille = sweep.run_case("poiseuille", 7.0, "parallel", steps, 1, {})
    for record in (none, uniform, poiseuille):
        # A run may stop with a clear message (mesh degradation, doc page); none did at this size.
        assert record["failure"] is None, record["failure"]
    assert first_cut_ms(uniform) is not None and first_cut_ms(poiseuille) is not None
    # Uniform flow fragments first (1.10 against 1.67 ms measured): the strongest acceleration.
    assert first_cut_ms(uniform) < first_cut_ms(poiseuille)
    # Without flow no cut comes before uniform flow's (none within its whole run: 1.17 ms, full
    # 1.6 ms; the sweep's run without flow: none before its mesh failed at step 9616, 1.7 ms).
    rest = first_cut_ms(none)
    # The run without flow must reach past uniform flow's cut for the comparison to mean
    # anything (its 6500 steps against the cut at step 6100 measured).
    assert none["steps"] > uniform["events"][0]["step"]
    assert rest is None or rest > first_cut_ms(uniform)
    for record in (uniform, poiseuille):
        for event in record["events"]:
            # Through the cut: the caps (a dome on a tapered collar where a long thin span went)
            # give the volume back exactly and the area to what the collar's taper allows
            # (measured 1e-15 and -0.56 % in uniform, -0.81 % in Poiseuille flow); 1 %: the
            # issue's bound.
            assert abs(event["volume_error"]) < 1e-9
            assert abs(event["area_error"]) < 0.01


def test_without_contractility_the_tube_does_not_fragment_in_uniform_flow(full_validation):
    # The same tube and flow with the active tension switched off (axial = azimuthal = 0; the
    # units still follow the 50 uN/m of the scene, so the membrane's moduli are those of the
    # contractile runs): the flow stretches and bends it, but nothing pinches. With tension it
    # was cut at step 6100 (1.10 ms); the run goes 700 steps longer (full: 12000 steps).
    steps = 12000 if full_validation else 6800
    passive = sweep.run_case("uniform", 7.0, "parallel", steps, 1, {"axial": "0 N/m", "azimuthal": "0 N/m"})
    assert passive["failure"] is None, passive["failure"]
    assert passive["steps"] == steps and passive["events"] == []


@pytest.mark.full
def test_without_flow_contractility_with_microtubule_sliding_fragments_the_tube():
    # Without flow a tube under the isotropic tension alone retracts onto its tether faster than
    # any Rayleigh-Plateau mode grows (doc page: 30 R -> 10 R in 40000 steps, no neck). With the
    # microtubules' extensile axial stress s = 3 zeta / 4 (axial tension zeta / 4: the axial force
    # pi R (2 zeta_z - zeta_phi) < 0 lengthens the tube) it keeps its length and pinches: measured
    # the first cut at step 40000-40500 (7.2 ms), next to the tether, a tethered stub of 2.0 um
    # and a released shaft of 4.0 um. The mesh changes (remesh) keep the mesh usable that long.
    parameters = {"sliding": "37.5 uN/m", "remesh": True}
    sliding = sweep.run_case("none", 0.0, "parallel", 45000, 1, parameters)
    assert sliding["failure"] is None, sliding["failure"]
    assert sliding["events"], "no cut within 45000 steps"
    first = sliding["events"][0]
    # Up to the run's end (8.1 ms); not before 5 ms: the neck grows from the mesh's own
    # discretisation, about 6.5 e-folds of the slowed anisotropic mode (doc page), not at once.
    assert 5.0 < first["time_ms"] < 8.1
    assert abs(first["volume_error"]) < 1e-9 and abs(first["area_error"]) < 0.01
