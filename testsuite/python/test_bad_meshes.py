"""Bad mesh files and bad meshes: cf.meshes.read raises ValueError (OSError for a file that is
missing or cannot be read) whose message names the file and says what is wrong and what is
allowed, never another exception (meshio's SystemExit included); a scene's error starts with
the key that named the file; a bow-tie vertex is reported as the non-manifold vertex it is,
two separate surfaces as more than one connected part."""

import os
import pathlib

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.scenes import build, runner

ICO = cf.meshes.icosphere(1.0, 1)
TETRA_V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
TETRA_T = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)


def off_text(vertices, triangles):
    lines = ["OFF", f"{len(vertices)} {len(triangles)} 0"]
    lines += [" ".join(repr(float(x)) for x in p) for p in np.asarray(vertices)]
    lines += ["3 " + " ".join(str(int(i)) for i in t) for t in np.asarray(triangles)]
    return "\n".join(lines) + "\n"


def bow_tie():
    """Two tetrahedra sharing only vertex 0 (the second one mirrored, still outward)."""
    second = np.where(TETRA_T == 0, 0, TETRA_T + 3)[:, [0, 2, 1]]
    return np.vstack([TETRA_V, -TETRA_V[1:]]), np.vstack([TETRA_T, second]).astype(np.int32)


def double_cone(n=8):
    """Two cones, apex to apex at vertex 0, each closed by a flat base (a fan around its centre)."""
    angles = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(angles), np.sin(angles), np.zeros(n)], axis=1)
    vertices = [np.zeros(3)]
    triangles = []
    for side in (1.0, -1.0):
        start = len(vertices)
        vertices += list(ring + [0.0, 0.0, side])
        centre = len(vertices)
        vertices.append(np.array([0.0, 0.0, side]))
        for k in range(n):
            a, b = start + k, start + (k + 1) % n
            triangles += [(0, b, a), (centre, a, b)] if side > 0 else [(0, a, b), (centre, b, a)]
    return np.array(vertices), np.array(triangles, dtype=np.int32)


def _ico_files(folder):
    for ext in ("off", "obj", "ply", "stl", "vtk", "vtu"):
        cf.meshes.write(str(folder / f"ico.{ext}"), ICO)
    return {ext: (folder / f"ico.{ext}").read_bytes() for ext in ("off", "obj", "ply", "stl", "vtk", "vtu")}


def _cube_quads_off():
    corners = "\n".join(f"{x} {y} {z}" for x in (0, 1) for y in (0, 1) for z in (0, 1))
    faces = "4 0 1 3 2\n4 4 6 7 5\n4 0 4 5 1\n4 2 3 7 6\n4 0 2 6 4\n4 1 5 7 3\n"
    return "OFF\n8 6 0\n" + corners + "\n" + faces


def _bad_files(valid):
    """name -> (content, message regex)."""
    off = valid["off"].decode()
    obj = valid["obj"].decode()
    triangles = np.asarray(ICO.triangles)
    vertices = np.asarray(ICO.vertices)
    degenerate = vertices.copy()
    a, b, c = triangles[0]
    degenerate[c] = 0.5 * (degenerate[a] + degenerate[b])
    flipped = triangles.copy()
    flipped[3] = flipped[3][::-1]
    first_face = "\n3 " + " ".join(map(str, triangles[0])) + "\n"
    return {
        "empty.off": (b"", "the file is empty"),
        "empty.ply": (b"", "the file is empty"),
        "garbage.off": (bytes(range(128, 256)), "not a text OFF file"),
        "garbage.obj": (bytes(range(128, 256)), "meshio cannot read it as obj .*not a text file"),
        "garbage.vtk": (bytes(range(128, 256)), "meshio cannot read it as vtk"),
        "garbage.ply": (bytes(range(128, 256)), "no 'end_header'"),
        "mesh.xyz": (off, "the suffix '.xyz' names no mesh format .*allowed: .off, .obj, .ply, .stl, .vtk, .vtu"),
        "mesh.msh": (b"(0 truncated ANSYS", "the suffix '.msh' names no mesh format"),  # meshio: a hang
        "no_suffix": (off, "the suffix '' names no mesh format"),
        "comments_only.off": ("OFF\n# nothing else\n", "ends after 'OFF'"),
        "half.off": (off[:len(off) // 2], "but only .* lines follow"),
        "half.ply": (valid["ply"][:150], "no 'end_header'"),
        "short.ply": (valid["ply"][:-7], "meshio cannot read it as ply"),
        "short.obj": (obj[:len(obj) * 2 // 3], "meshio cannot read it as obj"),
        "short.stl": (valid["stl"][:2000], "meshio cannot read it as stl"),
        "short.vtk": (valid["vtk"][:700], "meshio cannot read it as vtk"),
        "short.vtu": (valid["vtu"][:len(valid["vtu"]) // 2], "meshio cannot read it as vtu"),
        "nan.off": (off.replace("0.85065080835204", "nan", 1), r"vertex 0 has the coordinates .*nan"),
        "inf.obj": (obj.replace("v -0.5257311121191336", "v inf", 1), r"vertex 0 has the coordinates \(inf"),
        "letters.off": (off.replace("0.85065080835204", "abc", 1), "is not three numbers"),
        "negative_count.off": (off.replace("42 80 0", "-42 80 0"), "the counts '-42 80 0' are not allowed"),
        "huge_count.off": (off.replace("42 80 0", "4200000000000 80 0"), "announces 4200000000000 vertices"),
        "extra_lines.off": (off + "1 2 3\n", "more lines follow"),
        "index_high.off": (off.replace(first_face, "\n3 0 12 99\n"), "vertex index 99, outside 0 .. 41"),
        "index_negative.off": (off.replace(first_face, "\n3 0 12 -1\n"), "vertex index -1, outside 0 .. 41"),
        "index_high.obj": (obj.replace("\nf 1 13 15", "\nf 1 13 99"), r"vertex index 98 \(99 in the file"),
        "index_negative.obj": (obj.replace("\nf 1 13 15", "\nf 1 13 -100"), "outside 0 .. 41"),
        "quads.off": (_cube_quads_off(), "6 of its 6 faces are not triangles"),
        "degenerate.off": (off_text(degenerate, triangles), "triangle 0 .* has zero area"),
        "repeated_vertex.off": (off.replace(first_face, "\n3 0 0 14\n"), "repeats a vertex"),
        "duplicate.off": (off_text(vertices, np.vstack([triangles, triangles[:1]])), "duplicate"),
        "orientation.off": (off_text(vertices, flipped), "oriented against its neighbour"),
        "inward.off": (off_text(vertices, triangles[:, ::-1]), "point inwards"),
        "open.off": (off_text(vertices, triangles[:-1]), "belongs to 1 triangle only"),
        "isolated.off": (off_text(np.vstack([vertices, [[9.0, 9.0, 9.0]]]), triangles), "vertex 42 .*isolated"),
        "huge.off": (off_text(vertices * 1e200, triangles), "coordinates are too large"),
        "bowtie.off": (off_text(*bow_tie()), "vertex 0 joins two separate fans"),
        "random.stl": (bytes(range(84)), "has no vertices|meshio cannot read it"),
        "hello.ply": ("hello\n", "no 'end_header'"),
    }


def test_every_bad_file_is_a_value_error_naming_the_file(tmp_path):
    cases = _bad_files(_ico_files(tmp_path))
    for name, (content, message) in cases.items():
        path = tmp_path / name
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        with pytest.raises(ValueError) as caught:
            cf.meshes.read(path)
        text = str(caught.value)
        assert text.startswith(f"meshes.read: {path}: "), (name, text)
        assert "allowed: " in text, (name, text)
        assert caught.match(message), (name, text)


def test_valid_files_of_every_format_read_back(tmp_path):
    _ico_files(tmp_path)
    for ext in ("off", "obj", "ply", "stl", "vtk", "vtu"):
        mesh = cf.meshes.read(tmp_path / f"ico.{ext}")
        assert mesh.vertex_count == ICO.vertex_count and mesh.triangle_count == ICO.triangle_count, ext
        assert abs(mesh.volume() - ICO.volume()) < 1e-9 * ICO.volume(), ext


def test_off_files_without_duplicates_keep_their_vertex_numbering(tmp_path):
    path = tmp_path / "ico.off"
    cf.meshes.write(str(path), ICO)
    mesh = cf.meshes.read(path)
    np.testing.assert_array_equal(mesh.vertices, ICO.vertices)
    np.testing.assert_array_equal(mesh.triangles, ICO.triangles)
    # Comments anywhere, several spaces, colours after the indices: still one OFF file.
    lines = ["OFF # header", "# a comment line", "", "42  80\t0 # counts"]
    lines += ["  ".join(repr(float(x)) for x in p) + " # vertex" for p in np.asarray(ICO.vertices)]
    lines += ["3  " + " ".join(map(str, t)) + " 255 0 0" for t in np.asarray(ICO.triangles)]
    (tmp_path / "loose.off").write_text("\n".join(lines) + "\n# the end\n")
    loose = cf.meshes.read(tmp_path / "loose.off")
    np.testing.assert_array_equal(loose.vertices, ICO.vertices)
    np.testing.assert_array_equal(loose.triangles, ICO.triangles)


def test_missing_directory_and_unreadable_files_are_os_errors(tmp_path, monkeypatch):
    with pytest.raises(FileNotFoundError, match=f"meshes.read: {tmp_path / 'missing.off'}: no such file"):
        cf.meshes.read(tmp_path / "missing.off")
    (tmp_path / "folder.off").mkdir()
    with pytest.raises(IsADirectoryError, match="folder.off: is a directory"):
        cf.meshes.read(tmp_path / "folder.off")
    path = tmp_path / "locked.off"
    cf.meshes.write(str(path), ICO)
    os.chmod(path, 0)
    try:
        if not os.access(path, os.R_OK):  # root reads anything
            with pytest.raises(PermissionError, match="locked.off: cannot be read"):
                cf.meshes.read(path)
    finally:
        os.chmod(path, 0o644)

    def refuse(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(pathlib.Path, "read_bytes", refuse)
    with pytest.raises(PermissionError, match=r"locked.off: cannot be read \(Permission denied\)"):
        cf.meshes.read(path)
    with pytest.raises(ValueError, match="path = 3 is not allowed"):
        cf.meshes.read(3)
    with pytest.raises(ValueError, match="embedded null byte"):
        cf.meshes.read(str(tmp_path / "nul\0.off"))
    os.mkfifo(tmp_path / "pipe.off")
    with pytest.raises(ValueError, match="pipe.off: is not a regular file"):
        cf.meshes.read(tmp_path / "pipe.off")


def test_meshio_giving_up_is_a_value_error_not_system_exit(tmp_path, capfd):
    # meshio calls sys.exit(1) on a VTK file it cannot parse and prints to the terminal.
    path = tmp_path / "bad.vtk"
    path.write_text("# vtk DataFile Version 4.2\nnot a vtk file\n")
    with pytest.raises(ValueError, match="bad.vtk: meshio cannot read it as vtk"):
        cf.meshes.read(path)
    out, err = capfd.readouterr()
    assert "Couldn't read" not in out + err


def test_a_scene_names_the_key_of_a_bad_mesh_file(tmp_path):
    (tmp_path / "empty.off").write_text("")
    (tmp_path / "folder.off").mkdir()
    spec = {"type": "file", "path": "empty.off", "scale": 1.0}
    with pytest.raises(ValueError, match=r"^cells\[3\]\.mesh\.path = 'empty.off': meshes.read: .*empty.off: "
                                         "the file is empty"):
        build.make_mesh(spec, tmp_path, where="cells[3].mesh")
    with pytest.raises(ValueError, match=r"^cells\.mesh\.path = 'empty.off': "):
        build.make_mesh(spec, tmp_path)
    with pytest.raises(IsADirectoryError, match=r"^cells\[0\]\.reference\.path = 'folder.off': meshes.read: "):
        build.make_mesh({**spec, "path": "folder.off"}, tmp_path, where="cells[0].reference")
    with pytest.raises(ValueError, match=r"^cells\[0\]\.mesh\.path = 'missing.off': mesh file .* does not exist"):
        build.make_mesh({**spec, "path": "missing.off"}, tmp_path, where="cells[0].mesh")
    cf.meshes.write(str(tmp_path / "ico.off"), ICO)
    with pytest.raises(ValueError, match=r"^cells\[1\]\.mesh\.path = 'ico.off': scale = 1e\+200: .*too large"):
        build.make_mesh({**spec, "path": "ico.off", "scale": 1e200}, tmp_path, where="cells[1].mesh")
    # The whole scene: build() names the cell.
    scene_text = ("[box]\nsize = [12, 10, 10]\n\n[[cells]]\nposition = [6, 5, 5]\n"
                  "mesh = { type = \"file\", path = \"ico.off\" }\n\n"
                  "[[cells]]\nposition = [6, 5, 5]\nmesh = { type = \"file\", path = \"empty.off\" }\n\n"
                  "[run]\nsteps = 1\n")
    (tmp_path / "scene.toml").write_text(scene_text)
    scene, _, _ = runner.load(tmp_path / "scene.toml")
    with pytest.raises(ValueError, match=r"^cells\[1\]\.mesh\.path = 'empty.off': meshes.read: "):
        build.build(scene, tmp_path)


@pytest.mark.parametrize("shape", [bow_tie, double_cone])
def test_a_bow_tie_vertex_is_a_non_manifold_vertex_not_two_parts(shape):
    vertices, triangles = shape()
    with pytest.raises(ValueError, match=r"vertex 0 joins two separate fans of triangles \(a non-manifold vertex"
                                         r".*allowed: the triangles around every vertex forming one fan"):
        cf.Mesh(vertices, triangles)
    with pytest.raises(ValueError, match="vertex 0 joins two separate fans"):
        cf.Mesh(vertices, triangles, reorient=True)
    # Renumbered so that the shared vertex is not the first: its own index is named.
    order = np.roll(np.arange(len(vertices)), 3)
    inverse = np.argsort(order)
    with pytest.raises(ValueError, match=f"vertex {inverse[0]} joins two separate fans"):
        cf.Mesh(vertices[order], inverse[triangles].astype(np.int32))


def test_two_separate_surfaces_are_more_than_one_connected_part():
    v, t = np.asarray(ICO.vertices), np.asarray(ICO.triangles)
    with pytest.raises(ValueError, match=r"more than one connected part .*allowed: one connected closed surface"):
        cf.Mesh(np.vstack([v, v + 5.0]), np.vstack([t, t + len(v)]))
    with pytest.raises(ValueError, match="more than one connected part"):
        cf.Mesh(np.vstack([TETRA_V, TETRA_V + 3.0]), np.vstack([TETRA_T, TETRA_T + 4]))
    # Each part alone is fine: the bow-tie's and the double cone's halves are closed surfaces.
    for vertices, triangles in (bow_tie(), double_cone()):
        half = triangles[:len(triangles) // 2] if len(triangles) > 8 else triangles[:4]
        used = np.unique(half)
        assert cf.Mesh(vertices[used], np.searchsorted(used, half).astype(np.int32)).volume() > 0
