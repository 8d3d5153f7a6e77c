"""ActiveStress and cell.geometry(): the Python contract, tension kinds, set_tension and bad input
(issue 5, API and bad-input lists). The physics is in validation/test_active_stress.py."""

import math

import numpy as np
import pytest

import cortexflow as cf


def sphere_system(subdivisions=3, radius=3.0):
    system = cf.System(box_l=[20] * 3, time_step=1.0)
    cell = system.cells.add(cf.meshes.icosphere(radius, subdivisions), position=(10, 10, 10))
    return system, cell


def test_geometry_returns_the_documented_arrays():
    _, cell = sphere_system(2)
    g = cell.geometry()
    n = cell.node_count
    shapes = {"normal": (n, 3), "mean_curvature": (n,), "gaussian_curvature": (n,),
              "principal_curvatures": (n, 2), "principal_directions": (n, 2, 3), "node_area": (n,),
              "condition_number": (n,), "fit_iterations": (n,), "stencil_size": (n,)}
    for key, shape in shapes.items():
        assert g[key].shape == shape, key
    assert np.all(g["mean_curvature"] > 0)  # H > 0 on a sphere (convex positive)
    assert np.all((g["normal"] * (cell.positions - 10)).sum(axis=1) > 0)  # outward
    assert set(np.unique(g["stencil_size"])) == {5, 6}  # one-rings of an icosphere
    assert np.all(cell.geometry(stencil="two_ring")["stencil_size"] > 6)
    assert np.all(cell.geometry(fit_order=4)["stencil_size"] >= 14)


def test_tension_as_number_array_and_profile_agree():
    forces = []
    for tension in (0.5, np.full(162, 0.5), lambda x: np.full(len(x), 0.5)):
        system, cell = sphere_system(2)
        cell.add(cf.interactions.ActiveStress(tension=tension))
        system.compute_forces()
        forces.append(cell.forces)
    assert np.array_equal(forces[0], forces[1]) and np.array_equal(forces[0], forces[2])


def test_a_contractile_tension_pulls_inwards_and_an_extensile_one_outwards():
    for tension, sign in ((0.3, -1), (-0.3, 1)):
        system, cell = sphere_system(2)
        cell.add(cf.interactions.ActiveStress(tension=tension))
        system.compute_forces()
        radial = (cell.forces * (cell.positions - 10)).sum(axis=1)
        assert np.all(np.sign(radial) == sign)


def test_set_tension_reaches_every_cell_and_a_bad_value_changes_nothing():
    system = cf.System(box_l=[40, 20, 20], time_step=1.0)
    stress = cf.interactions.ActiveStress(tension=1.0)
    cells = [system.cells.add(cf.meshes.icosphere(3.0, 2), position=(10 + 20 * k, 10, 10)) for k in range(2)]
    for cell in cells:
        cell.add(stress)
    system.compute_forces()
    before = [cell.forces.copy() for cell in cells]
    stress.set_tension(2.0)  # tension may be given by position
    system.compute_forces()
    for cell, old in zip(cells, before):
        assert np.allclose(cell.forces, 2.0 * old, rtol=1e-12, atol=0)
    with pytest.raises(ValueError, match="tension"):
        stress.set_tension(tension=np.ones(5))  # wrong length for these cells
    system.compute_forces()
    for cell, old in zip(cells, before):
        assert np.allclose(cell.forces, 2.0 * old, rtol=1e-12, atol=0)
    with pytest.raises(ValueError, match="isotropic"):
        stress.set_tension(axial=1.0, azimuthal=2.0)


def test_anisotropic_set_tension_and_description():
    stress = cf.interactions.ActiveStress(axial=0.5, azimuthal=1.0, axis=(0, 0, 2))
    assert stress.anisotropic
    assert "axial=0.5" in repr(stress) and "axis=(0, 0, 1)" in repr(stress)
    mesh = cf.meshes.periodic_tube(3.0, 12.0, 16)
    system = cf.System(box_l=[20, 20, 12], time_step=1.0)
    cell = system.cells.add(mesh, position=(10, 10, 6))
    cell.add(stress)
    system.compute_forces()
    f1 = cell.forces.copy()
    stress.set_tension(axial=0.5, azimuthal=2.0)
    system.compute_forces()
    f2 = cell.forces.copy()
    stress.set_tension(axial=0.0, azimuthal=1.0)
    system.compute_forces()
    # The force is linear in the tensions: F(0.5, 2) - F(0.5, 1) = F(0, 1).
    assert np.allclose(f2 - f1, cell.forces, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="anisotropic"):
        stress.set_tension(tension=1.0)
    assert "active_stress" in cell.energies()


def test_profile_is_evaluated_on_the_reference_shape():
    # An equatorial band on the reference (mesh frame, centred at the origin).
    seen = {}

    def band(x):
        seen["shape"] = x.shape
        seen["centre"] = x.mean(axis=0)
        return 1.0 + 2.0 * (np.abs(x[:, 2]) < 1.0)

    system, cell = sphere_system(3)
    cell.add(cf.interactions.ActiveStress(tension=band))
    assert seen["shape"] == (642, 3) and np.abs(seen["centre"]).max() < 1e-12
    system.compute_forces()
    radial = (cell.forces * (cell.positions - 10)).sum(axis=1) / cell.geometry()["node_area"]
    z = cell.positions[:, 2] - 10
    assert radial[np.abs(z) < 0.5].mean() < 2.5 * radial[np.abs(z) > 2.0].mean()


def test_a_pole_of_the_axis_uses_the_mean_tension():
    # On a sphere with axis z the poles have no tangent along the axis: the node takes the
    # isotropic mean (zeta_1 + zeta_2) / 2 there, so the result stays finite and symmetric.
    system, cell = sphere_system(3)
    cell.add(cf.interactions.ActiveStress(axial=1.0, azimuthal=3.0, axis=(0, 0, 1)))
    system.compute_forces()
    assert np.all(np.isfinite(cell.forces))
    assert np.abs(cell.forces.sum(axis=0)).max() < 1e-9


@pytest.mark.parametrize("kwargs, match", [
    ({"tension": float("nan")}, "tension"),
    ({"tension": float("inf")}, "tension"),
    ({"tension": True}, "tension"),
    ({"tension": "strong"}, "tension"),
    ({"tension": np.ones((3, 3))}, r"tension shape"),
    ({"tension": np.array([1.0, np.nan])}, r"tension\[1\]"),
    ({}, "tension= .isotropic. or both"),
    ({"tension": 1.0, "axial": 1.0, "azimuthal": 1.0}, "tension= .isotropic. or both"),
    ({"axial": 1.0}, "both axial= and azimuthal="),
    ({"axial": 1.0, "azimuthal": 2.0}, "need axis="),
    ({"axial": 1.0, "azimuthal": 2.0, "axis": (0, 0, 0)}, "axis length"),
    ({"axial": 1.0, "azimuthal": 2.0, "axis": (0, 1)}, "axis"),
    ({"axial": 1.0, "azimuthal": 2.0, "axis": (0, 0, 1), "director": np.ones((4, 3))}, "either axis= or director="),
    ({"axial": 1.0, "azimuthal": 2.0, "director": np.ones((4, 2))}, "director shape"),
    ({"axial": 1.0, "azimuthal": 2.0, "director": np.zeros((4, 3))}, r"director\[0\] length"),
    ({"tension": 1.0, "axis": (0, 0, 1)}, "no direction"),
    ({"tension": 1.0, "stencil": "three_ring"}, "stencil"),
    ({"tension": 1.0, "fit_order": 3}, "fit_order"),
    ({"tension": 1.0, "fit_order": 4, "stencil": "one_ring"}, "two-ring"),
])
def test_bad_parameters_are_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cf.interactions.ActiveStress(**kwargs)


def test_bad_input_found_when_added_to_a_cell():
    system, cell = sphere_system(2)
    with pytest.raises(ValueError, match="tension length"):
        cell.add(cf.interactions.ActiveStress(tension=np.ones(10)))
    with pytest.raises(ValueError, match="profile result shape"):
        cell.add(cf.interactions.ActiveStress(tension=lambda x: np.ones((len(x), 2))))
    with pytest.raises(ValueError, match="profile result length"):
        cell.add(cf.interactions.ActiveStress(tension=lambda x: np.ones(3)))
    with pytest.raises(ValueError, match="director length"):
        cell.add(cf.interactions.ActiveStress(axial=1.0, azimuthal=2.0, director=np.ones((3, 3))))
    assert cell.interactions == []


def octahedron():
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    t = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return cf.Mesh(v * 2.0, t)


def test_a_node_with_too_few_neighbours_is_named():
    system = cf.System(box_l=[20] * 3, time_step=1.0)
    cell = system.cells.add(octahedron(), position=(10, 10, 10))
    # Valence 4: the one-ring cannot carry the 5-unknown fit.
    with pytest.raises(ValueError, match="node 0 with 4 neighbours in its one-ring"):
        cell.add(cf.interactions.ActiveStress(tension=1.0, stencil="one_ring"))
    with pytest.raises(ValueError, match="node 0 with 5 neighbours in its two-ring.*14"):
        cell.add(cf.interactions.ActiveStress(tension=1.0, fit_order=4))
    with pytest.raises(ValueError, match="node 0 with 4 neighbours"):
        cell.geometry(stencil="one_ring")
    # 'auto' takes the two-ring, whose fifth node (the opposite vertex) sits on the axis of the
    # frame: the fit is singular, reported with the node and the condition number.
    cell.add(cf.interactions.ActiveStress(tension=1.0))
    with pytest.raises(RuntimeError, match="node 0: the parabolic fit is ill-conditioned"):
        system.compute_forces()


def test_a_degenerate_fit_is_a_runtime_error_naming_the_node():
    system, cell = sphere_system(2)
    cell.add(cf.interactions.ActiveStress(tension=1.0))
    x = cell.positions
    x[cell.mesh.one_ring(7)] = x[7]  # the one-ring of node 7 collapses onto it
    cell.positions = x
    with pytest.raises(RuntimeError, match="thin-shell fit: node"):
        system.compute_forces()


def test_parabolic_bending_is_a_bending_method():
    system, cell = sphere_system(3)
    bending = cf.interactions.HelfrichBending(bending_modulus=1.0, method="parabolic")
    assert "parabolic" in repr(bending)
    cell.add(bending)
    system.compute_forces()
    assert cell.energies()["helfrich_bending"] == pytest.approx(8 * math.pi, rel=0.02)
    with pytest.raises(ValueError, match="'parabolic'"):
        cf.interactions.HelfrichBending(bending_modulus=1.0, method="fitted")


def test_a_profile_on_the_current_shape_is_evaluated_at_every_force_computation():
    calls = []

    def current(x):
        calls.append(x.mean(axis=0))
        return 1e-4 * (1.0 + 0.1 * (x[:, 2] - 10.0))  # box coordinates: the cell is at z = 10

    system, cell = sphere_system(2)
    cell.add(cf.interactions.ActiveStress(tension=current, profile_on="current"))
    system.compute_forces()
    on_current = cell.forces.copy()
    reference_system, reference_cell = sphere_system(2)
    reference_cell.add(cf.interactions.ActiveStress(tension=lambda x: 1e-4 * (1.0 + 0.1 * x[:, 2])))
    reference_system.compute_forces()
    assert np.allclose(on_current, reference_cell.forces, rtol=0, atol=1e-18)
    # In a run (the GIL released by the engine), once per step.
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    before = len(calls)
    system.integrator.run(5)
    assert len(calls) == before + 5
    assert np.allclose(calls[-1], cell.positions.mean(axis=0))
    with pytest.raises(ValueError, match="profile_on"):
        cf.interactions.ActiveStress(tension=1.0, profile_on="later")


def test_surface_derivatives_of_a_nodal_field_on_a_sphere():
    # z on a sphere of radius R: grad_s z = e_z - (e_z . n) n, Delta_s z = -2 z / R^2 (an l = 1
    # harmonic). Second-order errors of the fit: measured 3e-3 and 7e-3 at 642 nodes.
    _, cell = sphere_system(3)
    x = cell.positions - 10.0
    n = x / np.linalg.norm(x, axis=1)[:, None]
    z = x[:, 2]
    gradient = cell.surface_gradient(z)
    exact = np.array([0, 0, 1.0]) - n[:, 2:3] * n
    assert np.abs(gradient - exact).max() < 5e-3
    laplacian = cell.surface_laplacian(z)
    assert np.abs(laplacian + 2 * z / 9.0).max() < 0.02 * 2 / 3.0
    g = cell.geometry()
    c = g["curvature_tensor"]
    assert np.allclose(np.einsum("nij,nj->ni", c, g["normal"]), 0, atol=1e-8)  # tangential
    assert np.allclose(np.trace(c, axis1=1, axis2=2) / 2, cell.geometry()["mean_curvature"])
    with pytest.raises(ValueError, match="field shape"):
        cell.surface_gradient(np.ones(3))
