"""Mesh generators and mesh files, ``cf.meshes``.

Every generator returns a checked ``cf.Mesh`` centred at the origin: ``spheroid`` has its
semi-axes along x, y, z; the red blood cell and the platelet their symmetry axis along z; the
tubes their axis along z. ``periodic_tube`` spans exactly ``length`` along z and closes through
a periodic z axis of that length (``mesh.period``).

Files: ``read(path)`` and ``write(path, mesh)`` for OFF, OBJ, PLY, STL and VTK (and VTU) by the
file's suffix, through python3-meshio (OFF files are read by cortexflow). A bad file is a
ValueError (OSError: missing or unreadable) whose message names it.
"""

import math
import warnings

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


# The largest mesh a tube generator makes: 10^6 vertices (a cell meshed 100 times finer than a
# red blood cell of 10242) take about 5 s to build; beyond it a typo in length or resolution
# would look like a hang.
MAX_VERTICES = 1_000_000


def _check_vertex_count(count, owner, why):
    if count > MAX_VERTICES:
        raise ValueError(f"{owner}: the mesh would have about {count:.3g} vertices ({why}); allowed: at most "
                         f"{MAX_VERTICES:.0e} - lower the resolution or the length")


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
    _check_vertex_count(n * (rings_cyl + 2 * cap_rings), "meshes.capped_tube",
                        f"length / radius = {length / radius:.3g} at resolution {n}")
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
    _check_vertex_count(n * rings_count, "meshes.periodic_tube",
                        f"length / radius = {length / radius:.3g} at resolution {n}")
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


# The formats read, by suffix: OFF by cortexflow, the others by meshio, each with one reader
# (meshio's own choice tries several for some suffixes, and some of those loop forever on a
# truncated file: its ANSYS reader on a .msh file, for one).
_FORMATS = {".off": "off", ".obj": "obj", ".ply": "ply", ".stl": "stl", ".vtk": "vtk", ".vtu": "vtu"}
_ALLOWED = ("allowed: a closed triangle surface mesh in a readable OFF, OBJ, PLY, STL, VTK or VTU file "
            "(by the file's suffix)")
# Face cells that a triangle surface must not have (meshio's names); vertex, line and volume cells
# are ignored.
_OTHER_FACES = ("quad", "quad8", "quad9", "triangle6", "triangle7", "polygon")


def _refuse(where, what, allowed=_ALLOWED):
    return ValueError(f"{where}: {what}; {allowed}")


def _read_off(data, where):
    """Points, triangles and the other faces' sizes of an ASCII OFF file's bytes (comments from
    '#' to the end of a line, colours after the coordinates and the indices ignored)."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise _refuse(where, f"not a text OFF file (byte 0x{data[error.start]:02x} at offset {error.start} "
                             "is not UTF-8 text)", "allowed: an ASCII OFF file") from None
    text_lines = text.splitlines()
    # The header: 'OFF', then the counts on its line or the next significant one.
    header, k = [], 0
    while k < len(text_lines) and len(header) < 2:
        tokens = text_lines[k].split("#", 1)[0].split()
        k += 1
        if tokens:
            header.append((k, tokens))
            if len(header) == 1 and tokens[0] != "OFF":
                raise _refuse(where, f"the first line is {' '.join(tokens)[:40]!r}, not 'OFF'",
                              "allowed: an ASCII OFF file starting with OFF")
            if len(header) == 1 and len(tokens) > 1:
                break
    if not header:
        raise _refuse(where, "the first line is nothing (an empty file), not 'OFF'",
                      "allowed: an ASCII OFF file starting with OFF")
    if len(header) == 1 and len(header[0][1]) == 1:
        raise _refuse(where, "the file ends after 'OFF' (truncated?)",
                      "allowed: 'OFF', then the counts of vertices, faces and edges")
    number, counts = (header[0][0], header[0][1][1:]) if len(header[0][1]) > 1 else header[1]
    try:
        numbers = [int(c) for c in counts]
    except ValueError:
        numbers = []
    if len(numbers) not in (2, 3) or min(numbers) < 0:
        raise _refuse(where, f"line {number}: the counts {' '.join(counts)[:60]!r} are not allowed",
                      "allowed: three integers >= 0 after OFF (vertices, faces, edges)")
    n_vertices, n_faces = numbers[:2]
    body = text_lines[k:]
    fast = _off_fast(body, n_vertices, n_faces)
    if fast is not None:
        return fast
    # One line at a time, to say which line is wrong (or to collect polygons).
    rest = [(n, t) for n, t in enumerate((line.split("#", 1)[0].split() for line in body), k + 1) if t]
    if n_vertices + n_faces > len(rest):
        raise _refuse(where, f"line {number} announces {n_vertices} vertices and {n_faces} faces, but only "
                             f"{len(rest)} lines follow (truncated?)",
                      "allowed: one line per vertex, then one per face")
    points = np.empty((n_vertices, 3))
    for k, (line, tokens) in enumerate(rest[:n_vertices]):
        try:
            if len(tokens) < 3:
                raise ValueError
            points[k] = [float(x) for x in tokens[:3]]
        except (ValueError, OverflowError):
            raise _refuse(where, f"line {line}: vertex {k} {' '.join(tokens)[:60]!r} is not three numbers",
                          "allowed: x y z per vertex line") from None
    triangles, other = [], []
    for k, (line, tokens) in enumerate(rest[n_vertices:n_vertices + n_faces]):
        try:
            size = int(tokens[0])
            indices = [int(x) for x in tokens[1:size + 1]]
            if size < 3 or len(indices) != size:
                raise ValueError
        except ValueError:
            raise _refuse(where, f"line {line}: face {k} {' '.join(tokens)[:60]!r} is not a vertex count "
                                 "n >= 3 followed by n vertex indices",
                          "allowed: '3 i j k' per triangle") from None
        outside = [i for i in indices if not 0 <= i < n_vertices]
        if outside:
            raise _refuse(where, f"line {line}: face {k} has the vertex index {outside[0]}, outside 0 .. "
                                 f"{n_vertices - 1} ({n_vertices} vertices, counted from 0)",
                          "allowed: indices of the file's vertices")
        if size == 3:
            triangles.append(indices)
        else:
            other.append(size)
    extra = rest[n_vertices + n_faces:]
    if extra:
        raise _refuse(where, f"line {extra[0][0]}: {len(extra)} more lines follow the {n_vertices} vertices and "
                             f"{n_faces} faces that line {number} announces",
                      "allowed: counts that match the vertex and face lines")
    return points, np.array(triangles, dtype=np.int64).reshape(-1, 3), other


def _off_fast(body, n_vertices, n_faces):
    """The vertices and triangles of an OFF file's lines after the counts at once (NumPy's
    parser), or None where they are not exactly n_vertices 'x y z ...' lines and n_faces
    '3 i j k ...' lines with indices in range (the line-by-line reader then says what is wrong)."""
    lines = [line for line in body if line.strip() and not line.lstrip().startswith("#")]
    if len(lines) != n_vertices + n_faces or n_vertices < 3 or n_faces < 1:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            points = np.loadtxt(lines[:n_vertices], dtype=float, comments="#", ndmin=2)
            faces = np.loadtxt(lines[n_vertices:], dtype=np.int64, comments="#", ndmin=2)
        except (ValueError, TypeError, OverflowError, IndexError):
            return None
    if points.shape != (n_vertices, 3) or faces.shape[0] != n_faces or faces.shape[1] < 4:
        return None
    triangles = faces[:, 1:4]
    if np.any(faces[:, 0] != 3) or np.any((triangles < 0) | (triangles >= n_vertices)):
        return None
    return points, triangles, []


_PLY_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
              "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "int64": 8, "uint64": 8,
              "double": 8, "float64": 8}


def _check_ply(data, where):
    """What meshio's PLY reader does not check: a header that ends (it loops forever at the end of
    a file without 'end_header') and element counts that the body can hold (it walks every
    announced face, taking minutes for a huge count in a small file)."""
    lines = data.split(b"\n")
    end = next((k for k, line in enumerate(lines) if line.strip() == b"end_header"), None)
    if end is None:
        raise _refuse(where, "the PLY header has no 'end_header' line (truncated?)",
                      "allowed: a PLY file with a complete header")
    body = b"\n".join(lines[end + 1:])
    binary = any(line.split()[:2] == [b"format", b"binary_little_endian"] or
                 line.split()[:2] == [b"format", b"binary_big_endian"] for line in lines[:end])
    elements = []  # [name, count, smallest size in bytes]
    for line in lines[:end]:
        words = line.decode("ascii", "replace").split()
        if len(words) == 3 and words[0] == "element" and words[2].isdigit():
            elements.append([words[1], int(words[2]), 0])
        elif len(words) >= 3 and words[0] == "property" and elements:
            # A list may be empty: at least its count.
            elements[-1][2] += _PLY_SIZES.get(words[2] if words[1] == "list" else words[1], 1)
    if binary:
        needed, have, unit = sum(count * max(size, 1) for _, count, size in elements), len(body), "bytes"
    else:
        needed, have, unit = sum(count for _, count, _ in elements), len(body.split()), "numbers"
    if needed > have:
        counts = ", ".join(f"'element {name} {count}'" for name, count, _ in elements)
        raise _refuse(where, f"the PLY header announces {counts}: more than the {have} {unit} after the header hold "
                             "(truncated?)",
                      "allowed: element counts that match the file")


def _meshio_read(path, data, kind, where):
    """Points, triangles and the other faces' sizes read by meshio. Every failure, SystemExit
    (meshio's way of giving up) included, becomes a ValueError naming the file."""
    import contextlib
    import io
    import sys

    import meshio

    if kind == "ply":
        _check_ply(data, where)
    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = meshio.read(str(path), file_format=kind)
            points = np.asarray(mesh.points, dtype=float)
            cells = [(block.type, np.asarray(block.data)) for block in mesh.cells]
    except (Exception, SystemExit) as error:  # KeyboardInterrupt passes
        printed = [line.strip() for line in said.getvalue().splitlines()
                   if line.strip() and not line.strip().startswith("Error: Couldn't read file")]
        if isinstance(error, UnicodeDecodeError):
            what = f"not a text file where meshio expects text ({error.reason} at byte {error.start})"
        elif printed:
            what = "; ".join(printed)
        elif isinstance(error, SystemExit):
            what = "meshio gave up on it: a malformed or truncated file"
        elif str(error):
            what = f"{type(error).__name__}: {error}"
        else:
            what = f"{type(error).__name__} in meshio: a malformed or truncated file"
        what = " ".join(what.split())  # one line
        if len(what) > 300:
            what = what[:300] + " ..."
        raise _refuse(where, f"meshio cannot read it as {kind} ({what})") from None
    if said.getvalue():  # what meshio printed on success (its warnings) is passed on
        sys.stderr.write(said.getvalue())
    if points.size == 0:
        raise _refuse(where, "has no vertices", "allowed: a triangle surface mesh")
    if points.ndim != 2 or points.shape[1] != 3:
        raise _refuse(where, f"the points have the shape {points.shape}", "allowed: three coordinates per point")
    triangles = [data for kind, data in cells if kind == "triangle"]
    other = [data.shape[1] if data.ndim == 2 else 0 for kind, data in cells
             if kind.startswith(_OTHER_FACES) for _ in range(len(data))]
    if not triangles and not other:
        kinds = ", ".join(sorted({kind for kind, _ in cells})) or "none"
        raise _refuse(where, f"has no triangles (cells: {kinds})", "allowed: a triangle surface mesh")
    triangles = np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)
    return points, triangles, other


def _merged(points, triangles):
    """Coincident points merged (STL stores every triangle with its own vertices), in the order of
    their first appearance: a file without duplicates keeps its vertex numbering."""
    if len(points) == 0:
        return points, triangles
    with np.errstate(all="ignore"):
        key = np.where(np.abs(points) < 1e200, np.round(points, 12), points)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return points[first[order]], rank[inverse.reshape(-1)][triangles]


def read(path, reorient=False):
    """Reads a triangle mesh (OFF, OBJ, PLY, STL, VTK, ... by suffix, OFF by cortexflow, the others
    through meshio) into a checked cf.Mesh. A file that is not one raises ValueError, one that is
    missing or cannot be read OSError; both messages start with ``meshes.read: <path>:``."""
    import os
    import pathlib
    import stat

    try:
        path = pathlib.Path(os.fspath(path))
    except TypeError:
        raise ValueError(f"meshes.read: path = {path!r} is not allowed; allowed: a file path") from None
    where = f"meshes.read: {path}"
    try:
        mode = path.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):
        raise FileNotFoundError(f"{where}: no such file; allowed: the path of an existing mesh file") from None
    except OSError as error:
        raise type(error)(f"{where}: cannot be read ({error.strerror or error}); allowed: a readable file") from None
    except ValueError as error:  # a NUL character
        raise ValueError(f"{where}: {error}; allowed: a file path") from None
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(f"{where}: is a directory; allowed: the path of a mesh file")
    if not stat.S_ISREG(mode):
        raise _refuse(where, "is not a regular file (a device, pipe or socket)", "allowed: the path of a mesh file")
    kind = _FORMATS.get(path.suffix.lower())
    if kind is None:
        raise _refuse(where, f"the suffix {path.suffix!r} names no mesh format that cortexflow reads",
                      f"allowed: {', '.join(_FORMATS)} (convert others first: meshio.read(path).write('mesh.vtk'))")
    try:
        data = path.read_bytes()
    except OSError as error:
        raise type(error)(f"{where}: cannot be read ({error.strerror or error}); allowed: a readable file") from None
    if not data:
        raise _refuse(where, "the file is empty")
    if kind == "off":
        points, triangles, other = _read_off(data, where)
    else:
        points, triangles, other = _meshio_read(path, data, kind, where)
    if other:
        sizes = ", ".join(sorted({f"{n}-gons" if n != 4 else "quads" for n in other}))
        raise _refuse(where, f"{len(other)} of its {len(other) + len(triangles)} faces are not triangles ({sizes})",
                      "allowed: triangles only (triangulate the mesh first)")
    if len(triangles) == 0:
        raise _refuse(where, "has no triangles", "allowed: a triangle surface mesh")
    triangles = np.asarray(triangles)
    if triangles.dtype.kind not in "iu":
        if triangles.dtype.kind != "f" or not np.all(np.isfinite(triangles) & (triangles == np.round(triangles))):
            raise _refuse(where, "its vertex indices are not integers", "allowed: integer vertex indices")
        triangles = triangles.astype(np.int64)
    n = len(points)
    outside = np.flatnonzero(np.any((triangles < 0) | (triangles >= n), axis=1))
    if len(outside):
        t = int(outside[0])
        index = int(next(i for i in triangles[t] if not 0 <= i < n))
        in_file = f" ({index + 1} in the file, OBJ counting from 1)" if kind == "obj" else ""
        raise _refuse(where, f"triangle {t} has the vertex index {index}{in_file}, outside 0 .. {n - 1} ({n} vertices; "
                             f"{len(outside)} of the {len(triangles)} triangles have such indices)",
                      "allowed: indices of the file's vertices")
    bad = np.flatnonzero(~np.all(np.isfinite(points), axis=1))
    if len(bad):
        v = int(bad[0])
        raise _refuse(where, f"vertex {v} has the coordinates {tuple(float(x) for x in points[v])} "
                             f"({len(bad)} of the {n} vertices are not finite)", "allowed: finite coordinates")
    points, triangles = _merged(points, triangles)
    if np.max(triangles) > np.iinfo(np.int32).max:
        raise _refuse(where, f"{len(triangles)} triangles are too many", "allowed: fewer than 2**31 vertices")
    try:
        return Mesh(points, triangles.astype(np.int32), reorient=reorient)
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None


def write(path, mesh):
    """Writes ``mesh`` (vertices and triangles) to ``path``; the format follows the suffix."""
    import meshio

    # 32-bit indices: every format takes them (PLY has no 64-bit integers).
    meshio.write_points_cells(str(path), np.asarray(mesh.vertices),
                              [("triangle", np.asarray(mesh.triangles, dtype=np.int32))])
