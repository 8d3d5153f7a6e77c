"""Mesh generators and mesh files, ``cf.meshes``.

Every generator returns a checked ``cf.Mesh`` centred at the origin: ``spheroid`` has its
semi-axes along x, y, z; the red blood cell and the platelet their symmetry axis along z; the
tubes their axis along z. ``periodic_tube`` spans exactly ``length`` along z and closes through
a periodic z axis of that length (``mesh.period``).

Files: ``read(path)`` and ``write(path, mesh)`` for OFF, OBJ, PLY, STL and VTK (through
python3-meshio, by the file's suffix).
"""

import math

import numpy as np

from . import _core

__all__ = ["icosphere", "spheroid", "red_blood_cell", "platelet", "capped_tube",
           "periodic_tube", "read", "write"]

Mesh = _core.Mesh

# Evans & Fung (1972) discocyte, dimensionless form (physics-reference.md section 9.1):
# z = +-D0 sqrt(1 - 4 r^2/D0^2) (a0 + a1 r^2/D0^2 + a2 r^4/D0^4), D0 = 7.82 um.
EVANS_FUNG = (0.0518, 2.0026, -4.491)


def _positive(name, value, owner):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: {name} = {value!r} is not allowed; allowed: a finite number > 0") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{owner}: {name} = {value!r} is not allowed; allowed: a finite number > 0")
    return value


def _subdivisions(value, owner, low=0, high=7):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ValueError(f"{owner}: subdivisions = {value!r} is not allowed; allowed: an integer "
                         f"{low} <= subdivisions <= {high} (vertices 10 * 4**s + 2)")
    return int(value)


def _unit_icosphere(subdivisions):
    """Vertices on the unit sphere and outward-oriented triangles of a subdivided icosahedron."""
    t = (1 + math.sqrt(5)) / 2
    vertices = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    vertices = [np.array(v, dtype=float) / math.sqrt(1 + t * t) for v in vertices]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        midpoint = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                midpoint[key] = len(vertices) - 1
            return midpoint[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            refined += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = refined
    return np.array(vertices), np.array(faces, dtype=np.int32)


def icosphere(radius=1.0, subdivisions=3):
    """Sphere of ``radius`` from an icosahedron subdivided ``subdivisions`` times (12, 42, 162,
    642, 2562, 10242 ... vertices), vertices projected onto the sphere."""
    radius = _positive("radius", radius, "meshes.icosphere")
    v, f = _unit_icosphere(_subdivisions(subdivisions, "meshes.icosphere"))
    return Mesh(v * radius, f)


def spheroid(a, b, c, subdivisions=3):
    """Ellipsoid with semi-axes ``a``, ``b``, ``c`` along x, y, z (an icosphere scaled per axis)."""
    scale = np.array([_positive(n, s, "meshes.spheroid") for n, s in (("a", a), ("b", b), ("c", c))])
    v, f = _unit_icosphere(_subdivisions(subdivisions, "meshes.spheroid"))
    return Mesh(v * scale, f)


def red_blood_cell(diameter=7.82, subdivisions=3):
    """Evans-Fung biconcave discocyte of ``diameter`` (symmetry axis z): the unit icosphere's
    point (x, y, z) maps to (x D/2, y D/2, z D (a0 + a1 r^2/4 + a2 r^4/16)), r^2 = x^2 + y^2,
    which is the Evans-Fung surface with sqrt(1 - r^2) = |z| (physics-reference.md section 9.1;
    volume 94.1 um^3, area 134.1 um^2 at D = 7.82 um)."""
    diameter = _positive("diameter", diameter, "meshes.red_blood_cell")
    v, f = _unit_icosphere(_subdivisions(subdivisions, "meshes.red_blood_cell"))
    r2 = v[:, 0] ** 2 + v[:, 1] ** 2
    a0, a1, a2 = EVANS_FUNG
    out = np.empty_like(v)
    out[:, 0] = v[:, 0] * diameter / 2
    out[:, 1] = v[:, 1] * diameter / 2
    out[:, 2] = v[:, 2] * diameter * (a0 + a1 * r2 / 4 + a2 * r2 ** 2 / 16)
    return Mesh(out, f)


def platelet(diameter=3.0, aspect_ratio=0.25, subdivisions=3):
    """Resting platelet as an oblate spheroid: ``diameter`` across (x, y), thickness
    ``aspect_ratio * diameter`` along z (physics-reference.md section 9.2)."""
    diameter = _positive("diameter", diameter, "meshes.platelet")
    aspect_ratio = _positive("aspect_ratio", aspect_ratio, "meshes.platelet")
    if aspect_ratio > 1:
        raise ValueError(f"meshes.platelet: aspect_ratio = {aspect_ratio!r} is not allowed; "
                         "allowed: 0 < aspect_ratio <= 1 (an oblate shape)")
    v, f = _unit_icosphere(_subdivisions(subdivisions, "meshes.platelet"))
    return Mesh(v * np.array([diameter / 2, diameter / 2, aspect_ratio * diameter / 2]), f)


def _resolution(value, owner):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 6:
        raise ValueError(f"{owner}: resolution = {value!r} is not allowed; allowed: an integer >= 6 "
                         "(vertices around the circumference)")
    return int(value)


def _ring(radius, count, z, phase):
    angles = 2 * math.pi * (np.arange(count) + phase) / count
    return np.stack([radius * np.cos(angles), radius * np.sin(angles), np.full(count, z)], axis=1), angles


def _zip(lower, lower_angles, upper, upper_angles):
    """Triangles joining two rings (vertex indices and angles in [0, 2 pi)), counter-clockwise
    seen from outside when the upper ring lies at larger z."""
    triangles = []
    n, m = len(lower), len(upper)
    i = j = 0
    # Unwrapped angles so that both rings start near angle 0 and walk once around.
    la = np.concatenate([lower_angles, lower_angles[:1] + 2 * math.pi])
    ua = np.concatenate([upper_angles, upper_angles[:1] + 2 * math.pi])
    while i < n or j < m:
        advance_lower = j == m or (i < n and la[i + 1] <= ua[j + 1])
        if advance_lower:
            triangles.append((lower[i % n], lower[(i + 1) % n], upper[j % m]))
            i += 1
        else:
            triangles.append((lower[i % n], upper[(j + 1) % m], upper[j % m]))
            j += 1
    return triangles


def capped_tube(radius=1.0, length=6.0, resolution=24):
    """Proplatelet: a cylinder of ``radius`` closed by two hemispheres, ``length`` from tip to
    tip (>= 2 radius), axis z, ``resolution`` vertices around the circumference. Rings along
    the cylinder are about one edge length apart, shifted by half a step to give nearly
    equilateral triangles; the caps have latitude rings with fewer vertices towards the poles."""
    radius = _positive("radius", radius, "meshes.capped_tube")
    length = _positive("length", length, "meshes.capped_tube")
    if length < 2 * radius:
        raise ValueError(f"meshes.capped_tube: length = {length!r} is not allowed; allowed: "
                         f"length >= 2 radius = {2 * radius!r} (tip to tip)")
    n = _resolution(resolution, "meshes.capped_tube")
    edge = 2 * math.pi * radius / n
    half = (length - 2 * radius) / 2
    rings_cyl = max(1, round(2 * half / (edge * math.sqrt(3) / 2)))
    # Latitudes of the cap rings (equator excluded), spaced by about one edge length of arc.
    cap_rings = max(1, round((math.pi / 2 * radius) / edge))
    vertices = []
    rings = []  # (indices, angles) from bottom to top

    def add_ring(r, count, z, phase):
        points, angles = _ring(r, count, z, phase)
        start = len(vertices)
        vertices.extend(points)
        rings.append((list(range(start, start + count)), angles))

    latitudes = [math.pi / 2 * k / cap_rings for k in range(1, cap_rings)]
    for lat in reversed(latitudes):  # bottom cap, from near the pole towards the equator
        count = max(3, round(n * math.cos(lat)))
        add_ring(radius * math.cos(lat), count, -half - radius * math.sin(lat), 0.0)
    for k in range(rings_cyl + 1):
        add_ring(radius, n, -half + 2 * half * k / rings_cyl, 0.5 * (k % 2))
    for lat in latitudes:  # top cap
        count = max(3, round(n * math.cos(lat)))
        add_ring(radius * math.cos(lat), count, half + radius * math.sin(lat), 0.0)
    triangles = []
    for (lower, la), (upper, ua) in zip(rings[:-1], rings[1:]):
        triangles += _zip(lower, la % (2 * math.pi), upper, ua % (2 * math.pi))
    bottom, top = len(vertices), len(vertices) + 1
    vertices += [np.array([0.0, 0.0, -half - radius]), np.array([0.0, 0.0, half + radius])]
    first, last = rings[0][0], rings[-1][0]
    triangles += [(bottom, first[(k + 1) % len(first)], first[k]) for k in range(len(first))]
    triangles += [(top, last[k], last[(k + 1) % len(last)]) for k in range(len(last))]
    return Mesh(np.array(vertices), np.array(triangles, dtype=np.int32), reorient=True)


def periodic_tube(radius=1.0, length=10.0, resolution=24, perturbation=0.0, mode=1):
    """An open cylinder of ``radius`` along z spanning exactly ``length``, closed through a
    periodic z axis of that length: rings of ``resolution`` vertices, an even number of rings
    about one edge length apart, alternate rings shifted by half a step. ``mesh.period`` is
    (0, 0, length); use it in a box whose z length is ``length``. ``perturbation`` (relative,
    |value| < 1) and ``mode`` (an integer >= 1) make the Rayleigh-Plateau initial condition
    r(z) = R (1 + perturbation cos(2 pi mode z / length)), z from the tube's middle."""
    radius = _positive("radius", radius, "meshes.periodic_tube")
    length = _positive("length", length, "meshes.periodic_tube")
    n = _resolution(resolution, "meshes.periodic_tube")
    if isinstance(perturbation, bool) or not isinstance(perturbation, (int, float)) or not abs(perturbation) < 1:
        raise ValueError(f"meshes.periodic_tube: perturbation = {perturbation!r} is not allowed; allowed: a "
                         "number with |perturbation| < 1 (relative to the radius)")
    if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) or mode < 1:
        raise ValueError(f"meshes.periodic_tube: mode = {mode!r} is not allowed; allowed: an integer >= 1")
    edge = 2 * math.pi * radius / n
    rings_count = max(4, 2 * round(length / (edge * math.sqrt(3) / 2) / 2))
    spacing = length / rings_count
    vertices = []
    rings = []
    for k in range(rings_count):
        points, angles = _ring(radius, n, -length / 2 + k * spacing, 0.5 * (k % 2))
        rings.append((list(range(len(vertices), len(vertices) + n)), angles % (2 * math.pi)))
        vertices.extend(points)
    triangles = []
    for k in range(rings_count):
        (lower, la), (upper, ua) = rings[k], rings[(k + 1) % rings_count]
        triangles += _zip(lower, la, upper, ua)
    vertices = np.array(vertices)
    if perturbation != 0.0:
        vertices[:, :2] *= 1.0 + perturbation * np.cos(2 * math.pi * mode * vertices[:, 2:3] / length)
    return Mesh(vertices, np.array(triangles, dtype=np.int32), reorient=True, period=(0.0, 0.0, length))


def read(path, reorient=False):
    """Reads a triangle mesh (OFF, OBJ, PLY, STL, VTK, ... by suffix, through meshio) into a
    checked cf.Mesh."""
    import meshio

    data = meshio.read(str(path))
    triangles = [block.data for block in data.cells if block.type == "triangle"]
    if not triangles:
        raise ValueError(f"meshes.read: {path} has no triangles; allowed: a triangle surface mesh")
    # STL stores every triangle with its own vertices: merge coincident points.
    points, inverse = np.unique(np.round(np.asarray(data.points, dtype=float), 12), axis=0,
                                return_inverse=True)
    faces = inverse.reshape(-1)[np.concatenate(triangles)]
    return Mesh(points, faces.astype(np.int32), reorient=reorient)


def write(path, mesh):
    """Writes ``mesh`` (vertices and triangles) to ``path``; the format follows the suffix."""
    import meshio

    meshio.write_points_cells(str(path), np.asarray(mesh.vertices), [("triangle", np.asarray(mesh.triangles))])
