"""cf.Mesh from Python and the generators of cf.meshes: counts, shapes against their analytic
volume and area (with the convergence order), orientation, files, and bad input."""

import math

import numpy as np
import pytest

import cortexflow as cf


def test_icosphere_counts_and_second_order_convergence():
    errors = []
    for s in range(2, 6):
        mesh = cf.meshes.icosphere(radius=2.0, subdivisions=s)
        assert mesh.vertex_count == 10 * 4**s + 2
        assert mesh.vertex_count - mesh.edge_count + mesh.triangle_count == 2  # sphere
        np.testing.assert_allclose(np.linalg.norm(mesh.vertices, axis=1), 2.0, rtol=1e-14)
        errors.append(abs(mesh.volume() / (4 / 3 * math.pi * 8) - 1))
        assert mesh.area() < 4 * math.pi * 4  # inscribed polyhedron
    # Inscribed polyhedron: error ~ h^2, h halves per subdivision -> ratio 4 (3.9-4.0 measured).
    ratios = [a / b for a, b in zip(errors, errors[1:])]
    assert all(3.8 < r < 4.1 for r in ratios), ratios
    assert errors[-1] < 6e-4  # 10242 vertices: 5.4e-4


def test_spheroid_and_platelet_axes_and_volume():
    mesh = cf.meshes.spheroid(3.0, 2.0, 1.0, subdivisions=5)
    np.testing.assert_allclose(np.abs(mesh.vertices).max(axis=0), [3, 2, 1], rtol=1e-12)
    # Same inscribed error as the sphere it is scaled from (5.4e-4 at 5 subdivisions).
    assert mesh.volume() == pytest.approx(4 / 3 * math.pi * 6, rel=6e-4)
    p = cf.meshes.platelet(diameter=3.0, aspect_ratio=0.25, subdivisions=4)
    np.testing.assert_allclose(np.abs(p.vertices).max(axis=0), [1.5, 1.5, 0.375], rtol=1e-12)


def test_red_blood_cell_matches_evans_fung():
    # physics-reference.md 9.1 (quadrature): volume 94.1 um^3, area 134.1 um^2, centre
    # thickness 0.81 um, maximum thickness 2.57 um; the mesh (10242 vertices) is inscribed,
    # error below 0.2 % at this resolution (sphere: 0.05 %; the rim is curved more strongly).
    rbc = cf.meshes.red_blood_cell(diameter=7.82, subdivisions=5)
    assert rbc.volume() == pytest.approx(94.1, rel=2e-3)
    assert rbc.area() == pytest.approx(134.1, rel=2e-3)
    v = rbc.vertices
    r = np.hypot(v[:, 0], v[:, 1])
    assert 2 * np.abs(v[r < 0.05, 2]).max() == pytest.approx(0.81, abs=0.01)
    assert 2 * np.abs(v[:, 2]).max() == pytest.approx(2.57, abs=0.01)
    assert r.max() == pytest.approx(7.82 / 2, rel=1e-12)
    assert np.allclose(rbc.centroid(), 0, atol=1e-12)


def test_capped_tube_converges_to_the_capsule():
    radius, length = 1.0, 6.0
    exact_volume = math.pi * radius**2 * (length - 2 * radius) + 4 / 3 * math.pi * radius**3
    exact_area = 2 * math.pi * radius * (length - 2 * radius) + 4 * math.pi * radius**2
    errors = []
    for resolution in (12, 24, 48):
        mesh = cf.meshes.capped_tube(radius=radius, length=length, resolution=resolution)
        z = mesh.vertices[:, 2]
        assert z.min() == pytest.approx(-3.0) and z.max() == pytest.approx(3.0)
        errors.append((abs(mesh.volume() / exact_volume - 1), abs(mesh.area() / exact_area - 1)))
    # Inscribed polygons: second order in 1/resolution (ratio ~4 per doubling; >= 3 asserted).
    for (v0, a0), (v1, a1) in zip(errors, errors[1:]):
        assert v0 / v1 > 3 and a0 / a1 > 3, errors
    assert errors[-1][0] < 5e-3


def test_periodic_tube_is_a_torus_spanning_the_period():
    mesh = cf.meshes.periodic_tube(radius=1.0, length=10.0, resolution=32)
    assert tuple(mesh.period) == (0.0, 0.0, 10.0)
    assert mesh.vertex_count - mesh.edge_count + mesh.triangle_count == 0  # torus
    z = np.sort(np.unique(np.round(mesh.vertices[:, 2], 12)))
    spacing = np.diff(z)
    np.testing.assert_allclose(spacing, spacing[0])
    assert z[-1] - z[0] + spacing[0] == pytest.approx(10.0)  # exactly one period
    # Volume per period approaches pi R^2 L (inscribed rings, second order).
    errors = [abs(cf.meshes.periodic_tube(1.0, 10.0, n).volume() / (math.pi * 10) - 1)
              for n in (16, 32, 64)]
    assert errors[0] / errors[1] > 3 and errors[1] / errors[2] > 3, errors


@pytest.mark.parametrize("suffix", [".off", ".obj", ".ply", ".stl", ".vtk"])
def test_mesh_files_round_trip(tmp_path, suffix):
    mesh = cf.meshes.red_blood_cell(subdivisions=2)
    path = tmp_path / f"cell{suffix}"
    cf.meshes.write(path, mesh)
    back = cf.meshes.read(path)
    assert back.vertex_count == mesh.vertex_count
    assert back.triangle_count == mesh.triangle_count
    assert back.volume() == pytest.approx(mesh.volume(), rel=1e-6)  # STL stores float32
    assert back.area() == pytest.approx(mesh.area(), rel=1e-6)


def test_one_ring_is_ordered_counter_clockwise_from_outside():
    mesh = cf.meshes.icosphere(1.0, 2)
    for v in (0, 17, 100):
        ring = mesh.one_ring(v)
        assert len(ring) in (5, 6)
        p = mesh.vertices
        normal = p[v]
        for a, b in zip(ring, np.roll(ring, -1)):
            assert np.dot(np.cross(p[a] - p[v], p[b] - p[v]), normal) > 0


def test_bad_meshes_are_value_errors_that_say_what_is_wrong():
    mesh = cf.meshes.icosphere(1.0, 1)
    v, t = mesh.vertices, mesh.triangles
    with pytest.raises(ValueError, match="belongs to 1 triangle only"):
        cf.Mesh(v, t[:-1])
    flipped = t.copy()
    flipped[3] = flipped[3][::-1]
    with pytest.raises(ValueError, match="oriented against its neighbour"):
        cf.Mesh(v, flipped)
    assert cf.Mesh(v, flipped, reorient=True).was_reoriented
    with pytest.raises(ValueError, match="point inwards"):
        cf.Mesh(v, t[:, ::-1].copy())
    with pytest.raises(ValueError, match="triangles dtype"):
        cf.Mesh(v, t.astype(float))
    with pytest.raises(ValueError, match=r"vertices shape"):
        cf.Mesh(v[:, :2], t)
    with pytest.raises(ValueError, match="radius"):
        cf.meshes.icosphere(radius=-1.0)
    with pytest.raises(ValueError, match="subdivisions"):
        cf.meshes.icosphere(subdivisions=9)
    with pytest.raises(ValueError, match="aspect_ratio"):
        cf.meshes.platelet(aspect_ratio=2.0)
    with pytest.raises(ValueError, match="length >= 2 radius"):
        cf.meshes.capped_tube(radius=2.0, length=3.0)
    with pytest.raises(ValueError, match="resolution"):
        cf.meshes.periodic_tube(resolution=3)


def test_bad_periods_and_files_are_value_errors(tmp_path):
    mesh = cf.meshes.icosphere(1.0, 1)
    with pytest.raises(ValueError, match=r"period\[2\] = -1"):
        cf.Mesh(mesh.vertices, mesh.triangles, period=(0.0, 0.0, -1.0))
    with pytest.raises(ValueError, match="at most two periodic axes"):
        cf.Mesh(mesh.vertices, mesh.triangles, period=(1.0, 1.0, 1.0))
    import meshio

    points = tmp_path / "points.vtk"
    meshio.write_points_cells(str(points), mesh.vertices, [("vertex", np.arange(12).reshape(-1, 1))])
    with pytest.raises(ValueError, match="has no triangles"):
        cf.meshes.read(points)
