"""Property-based fuzzing of mesh input (python3-hypothesis): valid OFF, OBJ, PLY, STL, VTK, VTU files
of an icosphere, mutated (truncated, bytes flipped, garbage lines inserted, numbers replaced by
huge, NaN, negative ones, random bytes), read by cf.meshes.read, and random vertex and triangle
arrays given to cf.Mesh. Each either succeeds or raises ValueError or OSError with a message (for
a file, one naming it); never another exception, a crash or a hang.

About 20 s in the default suite; CORTEXFLOW_FULL_VALIDATION=1 runs 10 times more examples.
Examples are derandomized (the same every run); CORTEXFLOW_FUZZ_RANDOM=1 draws new ones."""

import re

import numpy as np
import pytest

import cortexflow as cf

hypothesis = pytest.importorskip("hypothesis")
import fuzzing  # noqa: E402  (testsuite/python/fuzzing.py)
from fuzzing import fuzz_settings  # noqa: E402
from hypothesis import given, strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

SECONDS_PER_EXAMPLE = 10.0


def time_limit(seconds=SECONDS_PER_EXAMPLE):
    return fuzzing.time_limit(seconds)


FORMATS = ("off", "obj", "ply", "ply-ascii", "stl", "vtk", "vtu")


@pytest.fixture(scope="module")
def originals(tmp_path_factory):
    """The valid files' bytes by format, and a folder for the mutated ones."""
    import meshio

    folder = tmp_path_factory.mktemp("fuzz_meshes")
    mesh = cf.meshes.icosphere(1.0, 1)
    out = {}
    for kind in FORMATS:
        path = folder / f"original.{kind.split('-')[0]}"
        if kind == "ply-ascii":
            meshio.write_points_cells(str(path), np.asarray(mesh.vertices),
                                      [("triangle", np.asarray(mesh.triangles))], binary=False)
        else:
            cf.meshes.write(str(path), mesh)
        out[kind] = path.read_bytes()
        assert cf.meshes.read(path).vertex_count == mesh.vertex_count, kind
    return folder, out


NUMBER = re.compile(rb"-?\d+(\.\d*)?([eE][-+]?\d+)?")
ODD_NUMBERS = [b"nan", b"NaN", b"inf", b"-inf", b"1e999", b"-1", b"-42", b"0", b"2147483648", b"99999999",
               b"12345678", b"99999999999999999999", b"1e308", b"-1e308", b"4.9e-324", b"1e200", b"3.5", b"", b"x"]


@st.composite
def mutations(draw, size):
    kind = draw(st.sampled_from(["truncate", "flip", "insert_line", "number", "duplicate_line",
                                 "delete_line"]))
    if kind == "truncate":
        return kind, draw(st.integers(0, max(size - 1, 0)))
    if kind == "flip":
        return kind, (draw(st.integers(0, max(size - 1, 0))), draw(st.integers(1, 255)))
    if kind == "insert_line":
        garbage = draw(st.one_of(st.binary(max_size=40),
                                 st.text(alphabet="0123456789 -+.eEnaif#\tvf", max_size=40).map(str.encode),
                                 st.sampled_from([b"3 0 1 2", b"f 1 2 3", b"v 0 0 0", b"4 0 1 2 3",
                                                  b"endsolid", b"end_header", b"OFF", b"ply",
                                                  b"POINTS 99999999 double", b"element vertex -5"])))
        return kind, (draw(st.integers(0, 10 ** 6)), garbage)
    if kind == "number":
        return kind, (draw(st.integers(0, 10 ** 6)), draw(st.sampled_from(ODD_NUMBERS)))
    return kind, draw(st.integers(0, 10 ** 6))


def mutate(data, steps):
    for kind, arg in steps:
        lines = data.split(b"\n")
        if kind == "truncate":
            data = data[:arg]
        elif kind == "flip" and data:
            position, mask = arg
            position %= len(data)
            data = data[:position] + bytes([data[position] ^ mask]) + data[position + 1:]
        elif kind == "insert_line":
            at, garbage = arg
            lines.insert(at % (len(lines) + 1), garbage)
            data = b"\n".join(lines)
        elif kind == "number":
            at, number = arg
            found = list(NUMBER.finditer(data))
            if found:
                match = found[at % len(found)]
                data = data[:match.start()] + number + data[match.end():]
        elif kind == "duplicate_line":
            at = arg % len(lines)
            lines.insert(at, lines[at])
            data = b"\n".join(lines)
        elif kind == "delete_line" and len(lines) > 1:
            del lines[arg % len(lines)]
            data = b"\n".join(lines)
    return data


def read_or_refuse(path):
    """cf.meshes.read: a mesh, or a ValueError / OSError naming the file; anything else fails."""
    try:
        with time_limit():
            mesh = cf.meshes.read(path)
    except (ValueError, OSError) as error:
        message = str(error)
        assert message.strip(), f"{type(error).__name__} without a message"
        assert path.name in message, message
        assert message.startswith(f"meshes.read: {path}"), message
        return None
    assert mesh.vertex_count >= 4 and mesh.triangle_count >= 4
    assert mesh.volume() > 0
    return mesh


@fuzz_settings(2500)
@given(kind=st.sampled_from(FORMATS), data=st.data())
def test_mutated_mesh_files_are_read_or_refused_with_the_file_named(originals, kind, data):
    folder, valid = originals
    original = valid[kind]
    steps = data.draw(st.lists(mutations(len(original)), min_size=1, max_size=4), label="mutations")
    path = folder / f"mutated.{kind.split('-')[0]}"
    path.write_bytes(mutate(original, steps))
    read_or_refuse(path)


@fuzz_settings(1200)
@given(suffix=st.sampled_from([".off", ".obj", ".ply", ".stl", ".vtk", ".vtu", ".msh", ".xyz", ""]),
       content=st.one_of(st.binary(max_size=300),
                         st.text(alphabet="OFFply0123456789 .-\nvfe#solidfacetvertexendloop", max_size=300)
                         .map(str.encode)))
def test_random_bytes_are_refused_with_the_file_named(originals, suffix, content):
    folder, _ = originals
    path = folder / f"random{suffix}"
    path.write_bytes(content)
    read_or_refuse(path)


@st.composite
def off_texts(draw):
    """Small OFF files from scratch: random counts, numbers and faces."""
    n_vertices = draw(st.integers(0, 8))
    n_faces = draw(st.integers(0, 12))
    number = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 3))
    lines = ["OFF", f"{draw(st.integers(-2, 10))} {draw(st.integers(-2, 14))} 0"
             if draw(st.booleans()) else f"{n_vertices} {n_faces} 0"]
    lines += [" ".join(repr(draw(number)) for _ in range(draw(st.integers(2, 4)))) for _ in range(n_vertices)]
    for _ in range(n_faces):
        size = draw(st.integers(2, 5))
        lines.append(" ".join(str(i) for i in [size] + draw(st.lists(st.integers(-2, 10), min_size=size - 1,
                                                                         max_size=size + 1))))
    return "\n".join(lines) + "\n"


@fuzz_settings(800)
@given(text=off_texts())
def test_random_off_files_are_read_or_refused(originals, text):
    folder, _ = originals
    path = folder / "generated.off"
    path.write_text(text)
    read_or_refuse(path)


def mesh_or_refuse(vertices, triangles, **kwargs):
    try:
        with time_limit():
            mesh = cf.Mesh(vertices, triangles, **kwargs)
    except ValueError as error:
        assert str(error).strip().startswith("Mesh"), str(error)
        return None
    assert mesh.vertex_count >= 4 and mesh.triangle_count >= 4
    assert 2 * mesh.edge_count == 3 * mesh.triangle_count
    return mesh


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=64)


@fuzz_settings(1500)
@given(vertices=hnp.arrays(np.float64, st.tuples(st.integers(0, 12), st.sampled_from([3, 3, 3, 2])),
                           elements=st.one_of(st.floats(-2, 2), finite_or_not)),
       triangles=hnp.arrays(np.int64, st.tuples(st.integers(0, 20), st.sampled_from([3, 3, 3, 4])),
                            elements=st.one_of(st.integers(-3, 14), st.integers(-2 ** 63, 2 ** 63 - 1))),
       dtype=st.sampled_from([np.int32, np.int64, np.uint8, np.uint64, np.float64]),
       reorient=st.booleans(), period=st.sampled_from([(0.0, 0.0, 0.0), (0.0, 0.0, 3.0)]))
def test_random_arrays_make_a_mesh_or_a_value_error(vertices, triangles, dtype, reorient, period):
    mesh_or_refuse(vertices, triangles.astype(dtype), reorient=reorient, period=period)


@fuzz_settings(1500)
@given(data=st.data(), reorient=st.booleans())
def test_mutated_icosphere_arrays_make_a_mesh_or_a_value_error(data, reorient):
    mesh = cf.meshes.icosphere(1.0, 1)
    vertices = np.array(mesh.vertices)
    triangles = np.array(mesh.triangles, dtype=np.int64)
    for _ in range(data.draw(st.integers(1, 4), label="changes")):
        change = data.draw(st.sampled_from(["index", "coordinate", "drop", "duplicate", "flip", "scale", "merge"]))
        t = data.draw(st.integers(0, len(triangles) - 1)) if len(triangles) else 0
        if change == "index" and len(triangles):
            triangles[t, data.draw(st.integers(0, 2))] = data.draw(st.integers(-5, len(vertices) + 5))
        elif change == "coordinate":
            vertices[data.draw(st.integers(0, len(vertices) - 1)), data.draw(st.integers(0, 2))] = data.draw(
                st.one_of(finite_or_not, st.sampled_from([0.0, 1e-300, 1e300])))
        elif change == "drop" and len(triangles):
            triangles = np.delete(triangles, t, axis=0)
        elif change == "duplicate" and len(triangles):
            triangles = np.vstack([triangles, triangles[t:t + 1]])
        elif change == "flip" and len(triangles):
            triangles[t] = triangles[t, ::-1]
        elif change == "scale":
            with np.errstate(over="ignore"):
                vertices *= data.draw(st.sampled_from([1e-200, 1e-20, -1.0, 1e20, 1e120, 1e200]))
        elif change == "merge":  # two vertices made one: bow-ties, pinches, degenerate triangles
            a, b = data.draw(st.integers(0, len(vertices) - 1)), data.draw(st.integers(0, len(vertices) - 1))
            triangles[triangles == b] = a
    mesh_or_refuse(vertices, triangles, reorient=reorient)
