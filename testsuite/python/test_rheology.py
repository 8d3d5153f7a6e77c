"""cf.analysis.rheology: the Pries et al. (1992) fits against their defining values and numbers
worked out by hand from physics-reference.md section 13; the particle stress of an inflated
sphere (isotropic, the membrane tension's stresslet over the volume)."""

import math

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.analysis import rheology


def test_pries_fit_at_its_defining_points():
    # H_D = 0: plasma (1); H_D = 0.45: mu*_0.45(D) itself, e.g. 3.2 - 2.44 exp(-0.06 20^0.645)
    # = 1.5876 at D = 20 um (the 220 e^(-1.3 D) term is 5e-10 there).
    assert rheology.pries_relative_viscosity(20.0, 0.0) == pytest.approx(1.0, abs=1e-14)
    at_45 = 3.2 - 2.44 * math.exp(-0.06 * 20**0.645) + 220 * math.exp(-26.0)
    assert rheology.pries_relative_viscosity(20.0, 0.45) == pytest.approx(at_45, rel=1e-12)
    assert at_45 == pytest.approx(1.5876, abs=1e-4)
    # More hematocrit, more viscous; the Fahraeus-Lindqvist minimum near 7 um at H_D = 0.45.
    values = rheology.pries_relative_viscosity(np.array([4.0, 7.0, 20.0, 100.0]), 0.45)
    assert values[1] < values[0] and values[1] < values[2] < values[3]
    assert rheology.pries_relative_viscosity(20.0, 0.3) < at_45


def test_fahraeus_relation_and_its_inverse():
    # D = 20 um, H_D = 0.45: H_T / H_D = 0.45 + 0.55 (1 + 1.7 e^-8.3 - 0.6 e^-0.22) = 0.7354.
    ratio = 0.45 + 0.55 * (1 + 1.7 * math.exp(-8.3) - 0.6 * math.exp(-0.22))
    assert rheology.fahraeus_tube_hematocrit(20.0, 0.45) == pytest.approx(0.45 * ratio, rel=1e-12)
    assert ratio == pytest.approx(0.7354, abs=1e-4)
    for target in (0.1, 0.25, 0.4):
        h_d = rheology.discharge_hematocrit(20.0, target)
        assert rheology.fahraeus_tube_hematocrit(20.0, h_d) == pytest.approx(target, rel=1e-10)
        assert h_d > target  # the tube holds fewer cells than it discharges


def test_bad_input():
    with pytest.raises(ValueError, match="diameter_um"):
        rheology.pries_relative_viscosity(-1.0, 0.3)
    with pytest.raises(ValueError, match="discharge_hematocrit"):
        rheology.pries_relative_viscosity(10.0, 1.0)
    with pytest.raises(ValueError, match="tube_hematocrit"):
        rheology.discharge_hematocrit(10.0, -0.1)


def test_particle_stress_of_an_inflated_sphere_is_isotropic():
    # A sphere blown up by 1 % in radius: the volume conservation pulls the nodes in, and the
    # stresslet -sum x F is isotropic; over the volume V of the box it is the particle stress
    # (no shear part: a sphere at rest adds no viscosity).
    system = cf.System(box_l=[20.0, 20.0, 20.0], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    mesh = cf.meshes.icosphere(4.0, 3)
    cell = system.cells.add(mesh, position=(10.0, 10.0, 10.0))
    cell.add(cf.interactions.VolumeConservation(modulus=1e-2))
    cell.positions = 10.0 + 1.01 * (cell.positions - 10.0)
    sigma = rheology.particle_stress(system)
    assert sigma[0, 0] == pytest.approx(sigma[1, 1], rel=1e-2) == pytest.approx(sigma[2, 2], rel=1e-2)
    assert abs(sigma[0, 1]) < 1e-3 * abs(sigma[0, 0])
    assert np.allclose(sigma * 8000.0, cell.stresslet())
    assert sigma[0, 0] > 0  # a membrane pulled inwards: positive (tensile) stresslet
    eta_r = rheology.relative_viscosity(system, shear_rate=1e-3, shear_direction="x", shear_plane_normal="y")
    assert abs(eta_r - 1.0) < 1e-3 * sigma[0, 0] / (1e-3 / 6)
