"""Active cortex in flow (issue 5, dynamics): a sphere under isotropic contractile tension keeps
its shape and builds the Laplace pressure jump 2 zeta / R; a contractile ring constricts a cell
into a furrow (samples/cell_division_in_shear.py)."""

import importlib.util
import pathlib

import numpy as np
import pytest

import cortexflow as cf

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_tension_sphere_builds_the_laplace_pressure_and_keeps_its_shape(full_validation):
    # Pressure from the LB density, p = rho c_s^2 = rho / 3, averaged inside (r < R - 2) and
    # outside (r > R + 3), away from the IBM's smeared shell. Measured after 3000 steps: jump
    # 1.0048 (R = 6) and 1.0027 (R = 8) times 2 zeta / R; node radii within 0.2 % of each
    # other. 2 % allows for the IBM shell's width (about a lattice spacing) at R = 6.
    radius, zeta = (8.0, 1e-3) if full_validation else (6.0, 1e-3)
    size = int(4 * radius)
    system = cf.System(box_l=[size] * 3, time_step=1.0)
    lb = cf.LBFluid(kinematic_viscosity=1 / 6, density=1.0)
    system.lb = lb
    cell = system.cells.add(cf.meshes.icosphere(radius, 3), position=(size / 2,) * 3)
    cell.add(cf.interactions.ActiveStress(tension=zeta))
    system.integrator.run(3000)
    x = np.arange(size) + 0.5
    gx, gy, gz = np.meshgrid(x, x, x, indexing="ij")
    r = np.sqrt((gx - size / 2) ** 2 + (gy - size / 2) ** 2 + (gz - size / 2) ** 2)
    rho = lb.density
    jump = (rho[r < radius - 2].mean() - rho[r > radius + 3].mean()) / 3
    assert jump == pytest.approx(2 * zeta / radius, rel=0.02)
    node_radius = np.linalg.norm(cell.positions - size / 2, axis=1)
    assert node_radius.std() / node_radius.mean() < 0.005
    assert np.abs(lb.velocity).max() < 1e-4  # at rest: no spurious circulation beyond 1e-4


def load_sample():
    spec = importlib.util.spec_from_file_location("division", ROOT / "samples" / "cell_division_in_shear.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("shear", [0.0, 0.02])
def test_contractile_ring_constricts_the_cell(shear):
    # The ring's hoop tension zeta_ring / R = 1e-3 against a Skalak membrane G_s = 2e-3: the
    # furrow radius falls from R and levels off (0.83 R after 3000 steps at rest and in shear,
    # 0.74 R at the plateau). At rest the cell stays centred and symmetric about the ring.
    division = load_sample()
    times, radii, _, _, cell = division.run(steps=2000, samples=10, shear=shear)
    assert radii[0] == pytest.approx(1.0, abs=0.01)
    assert radii[-1] < 0.9
    assert np.all(np.diff(radii) < 1e-3)  # monotonic ingression
    assert np.all(np.isfinite(cell.positions))
    if shear == 0.0:
        z = cell.positions[:, 2] - cell.centroid()[2]
        assert abs(z.max() + z.min()) < 0.05  # symmetric about the ring
