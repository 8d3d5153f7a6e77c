"""Capsule in simple shear (samples/capsule_in_shear.py), reduced size: what holds at any
resolution. The comparison with Ramanujan & Pozrikidis at full size is in doc/membranes.md
(a = 8, walls at 18a, a 12a periodic box, Re = 0.05: D = 0.2771 from the inertia ellipsoid,
+5.8 %, and 0.2737 from the section extent, +4.5 %, at Ca = 0.05; a 20-minute run)."""

import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("capsule_in_shear", ROOT / "samples" / "capsule_in_shear.py")
capsule = importlib.util.module_from_spec(spec)
spec.loader.exec_module(capsule)


def steady(ca, nu=1 / 6):
    _, d, angle = capsule.run(ca, radius=4.0, subdivisions=3, strain=2.0, samples=2, nu=nu,
                              bending=False, volume=False)
    return d[-1], angle[-1]


def test_deformation_depends_on_the_capillary_number_alone():
    # Dimensional analysis: at fixed Ca the steady D must not depend on the fluid viscosity
    # (here the LB relaxation time 1 and 2). Measured difference 0.3 %; 2 % allows for the
    # viscosity dependence of the IBM's effective radius.
    d1, _ = steady(0.05, nu=1 / 6)
    d2, _ = steady(0.05, nu=0.5)
    assert d2 == pytest.approx(d1, rel=0.02)


def test_deformation_grows_and_the_capsule_aligns_with_the_flow_as_ca_grows():
    # Ramanujan & Pozrikidis 1998: D increases with Ca, the inclination falls from 45 degrees.
    d_small, angle_small = steady(0.025)
    d_large, angle_large = steady(0.1)
    assert 0 < d_small < d_large < 0.6
    assert 0 < angle_large < angle_small < 0.785
