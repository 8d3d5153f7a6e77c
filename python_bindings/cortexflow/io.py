"""Output for the tools of the field: H5MD trajectories (h5py, any H5MD reader) and VTK XML
for ParaView. Both are observers: ``system.observers.add(cf.io.H5MDWriter(path), every=100)``.

H5MD layout (core/io/h5md_writer.hpp): ``/particles/membranes/{position,velocity,force}/
{value,step,time}``, ``/particles/membranes/cell`` (the cell of each node), ``/connectivity/
membranes/triangles``, ``/observables/<name>/{value,step,time}``, ``/parameters/cortexflow``
(version, scene, units). VTK: ``membranes_<step>.vtp`` (all cells as one PolyData with per-node
velocity, force, cell id, mean curvature and per-triangle tension), ``fluid_<step>.vti``
(velocity, density, boundary mask) and ``membranes.pvd`` / ``fluid.pvd`` series.
Under mpiexec every rank calls the writers (the H5MD file is written with parallel HDF5; the
VTK files by rank 0).
"""

import hashlib
import json
import pathlib

import numpy as np

from . import _core


def _cell_observables(system):
    cells = list(system.cells)
    if not cells:
        return {}
    return {
        "cells/volume": np.array([c.volume() for c in cells]),
        "cells/area": np.array([c.area() for c in cells]),
        "cells/centroid": np.array([c.centroid() for c in cells]),
        "cells/taylor_deformation": np.array([c.taylor_deformation() for c in cells]),
    }


def _layout(system):
    """What one H5MD file holds fixed: the node count of every cell and the triangles (a digest
    of the global connectivity the writer stores)."""
    counts = tuple(c.node_count for c in system.cells)
    offsets = np.cumsum((0,) + counts)
    triangles = [np.asarray(c.mesh.triangles, dtype=np.int64) + offsets[k] for k, c in enumerate(system.cells)]
    flat = np.concatenate(triangles).ravel() if triangles else np.zeros(0, dtype=np.int64)
    return counts, hashlib.sha1(flat.tobytes()).hexdigest()


class H5MDWriter:
    """Writes the membrane nodes and observables of the system to an H5MD file.

    ``observables``: a dict name -> callable(system) returning a number or array, written
    every frame under ``/observables/<name>``; by default per-cell volume, area, centroid and
    Taylor deformation. ``scene`` (TOML text) and ``units`` (a ``cf.units.Units`` or dict) go to
    ``/parameters/cortexflow``. The file is created at the first frame.

    An existing file is never replaced silently: ``H5MDWriter(path)`` refuses one
    (FileExistsError) unless ``overwrite=True``, or ``append_after_step=N``, which continues
    the trajectory of an earlier part of the same run (a restart from step N): its frames
    after step N are dropped and the new frames appended.

    When the cells change during the run (``cf.Fragmentation`` cuts or removes one), the
    trajectory continues in ``<name>.part1.h5``, ``<name>.part2.h5``, ... (each a complete H5MD
    file of its own node set; ``paths`` lists them). ``part=K`` with ``append_after_step``
    continues part K (a restart after cuts): a first frame whose cells differ from those of
    that file opens part K + 1."""

    name = "h5md_writer"

    def __init__(self, path, observables=None, scene="", units=None, author="cortexflow user",
                 group="membranes", overwrite=False, append_after_step=None, part=0):
        if isinstance(part, bool) or not isinstance(part, int) or part < 0 or (part > 0 and append_after_step is None):
            raise ValueError(f"H5MDWriter: part = {part!r} is not allowed; allowed: an integer >= 0, above 0 only "
                             "with append_after_step (the part a restart continues)")
        self._first_path = pathlib.Path(path)
        self.paths = [self._first_path] + [self._part_path(k) for k in range(1, part + 1)]
        self.path = self.paths[-1]
        if overwrite and append_after_step is not None:
            raise ValueError("H5MDWriter: overwrite=True and append_after_step are exclusive; allowed: one of them")
        if append_after_step is not None and not self.path.is_file():
            raise FileNotFoundError(f"H5MDWriter: append_after_step = {append_after_step!r} needs the trajectory "
                                    f"of the earlier part, but {str(self.path)!r} does not exist")
        if self.path.exists() and not overwrite and append_after_step is None:
            raise FileExistsError(f"H5MDWriter: {str(self.path)!r} exists; allowed: a new file, overwrite=True to "
                                  "replace it, or append_after_step=<step> to continue it after a restart")
        self.observables = observables
        self.scene = scene
        self.units = units
        self.author = author
        self.group = group
        self.append_after_step = append_after_step
        self._writer = None
        self._layout = self._stored_layout() if append_after_step is not None else None
        self._segment = part
        self._overwrite = overwrite

    def _part_path(self, k):
        return self._first_path.with_name(f"{self._first_path.stem}.part{k}{self._first_path.suffix}")

    def _stored_layout(self):
        """The layout (_layout) of the file continued, None when it holds no frame."""
        f = _core.Hdf5File(str(self.path), _core.Hdf5Mode.read)
        try:
            cells = f"/particles/{self.group}/cell"
            if not f.exists(cells) or not f.exists(f"/particles/{self.group}/position/step"):
                return None
            counts = tuple(int(n) for n in np.bincount(np.asarray(f.read_int(cells), dtype=np.int64)))
            triangles = np.asarray(f.read_int(f"/connectivity/{self.group}/triangles"), dtype=np.int64)
            return counts, hashlib.sha1(triangles.tobytes()).hexdigest()
        finally:
            f.close()

    def _open(self, system):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.append_after_step is not None:
            self._writer = _core.H5mdWriter(path=str(self.path), scene=self.scene,
                                            after_step=int(self.append_after_step), group=self.group)
            return
        units = self.units.table() if hasattr(self.units, "table") else (self.units or {})
        self._writer = _core.H5mdWriter(path=str(self.path), author=self.author, scene=self.scene,
                                        units=json.dumps(units), box=list(system.box_l),
                                        periodic=list(system.periodic), group=self.group)

    def __call__(self, system):
        layout = _layout(system)
        if self._layout is not None and layout != self._layout and (self._writer is None or self._writer.frames):
            # The cells changed (a fragmentation cut, a fragment removed at an outlet, a mesh
            # changed by cf.MeshRedistribution(remesh=True)): an H5MD particle group has one node
            # set and connectivity, so the trajectory goes on in a new file next to
            # this one, trajectory.part1.h5, trajectory.part2.h5, ... (self.paths lists them).
            if self._writer is None:
                self._open(system)  # a restart: the continued part's frames after the restart go
            self._writer.close()
            self._segment += 1
            self.path = self._part_path(self._segment)
            self.paths.append(self.path)
            self.append_after_step = None
            if self.path.exists() and not self._overwrite:
                raise FileExistsError(f"H5MDWriter: {str(self.path)!r} exists; allowed: a new file or overwrite=True")
            self._writer = None
        if self._writer is None:
            self._open(system)
        self._layout = layout
        if len(system.cells):
            self._writer.write_cells(system._core)
        observables = _cell_observables(system) if self.observables is None else {
            name: f(system) for name, f in self.observables.items()}
        for name, value in observables.items():
            self._writer.write_observable(name, system.step, system.time, np.asarray(value, dtype=float))
        self._writer.flush()

    @property
    def frames(self):
        return 0 if self._writer is None else self._writer.frames

    def close(self):
        if self._writer is not None:
            self._writer.close()


class Trajectory:
    """An H5MD file read back (``cf.io.read_h5md(path)``): ``positions``, ``velocities``,
    ``forces`` [frames, nodes, 3], ``steps``, ``times``, ``cell_of_node``, ``triangles``,
    ``observables`` (name -> dict(value, step, time)), ``scene``, ``units``, ``version``."""

    def __init__(self, path, group="membranes"):
        f = _core.Hdf5File(str(path), _core.Hdf5Mode.read)
        try:
            if not f.exists("/h5md"):
                raise OSError(f"{path}: not an H5MD file (no /h5md group)")
            self.h5md_version = list(f.int_attribute("/h5md", "version"))
            self.version = f.string_attribute("/parameters/cortexflow", "version")
            self.scene = f.string_attribute("/parameters/cortexflow", "scene")
            self.units = json.loads(f.string_attribute("/parameters/cortexflow", "units") or "{}")
            particles = f"/particles/{group}"
            self.box = f.read_double(f"{particles}/box/edges")
            if f.exists(f"{particles}/position"):
                self.positions = f.read_double(f"{particles}/position/value")
                self.velocities = f.read_double(f"{particles}/velocity/value")
                self.forces = f.read_double(f"{particles}/force/value")
                self.steps = f.read_int(f"{particles}/position/step")
                self.times = f.read_double(f"{particles}/position/time")
                self.cell_of_node = f.read_int(f"{particles}/cell")
                self.triangles = f.read_int(f"/connectivity/{group}/triangles")
            else:
                self.positions = self.velocities = self.forces = np.zeros((0, 0, 3))
                self.steps, self.times = np.zeros(0, dtype=np.int64), np.zeros(0)
                self.cell_of_node, self.triangles = np.zeros(0, dtype=np.int64), np.zeros((0, 3), dtype=np.int64)
            self.observables = {}
            self._read_observables(f, "/observables", "")
        finally:
            f.close()

    def _read_observables(self, f, group, prefix):
        for member in f.members(group):
            path = f"{group}/{member}"
            if f.exists(f"{path}/value"):
                self.observables[prefix + member] = {"value": f.read_double(f"{path}/value"),
                                                     "step": f.read_int(f"{path}/step"),
                                                     "time": f.read_double(f"{path}/time")}
            else:
                self._read_observables(f, path, prefix + member + "/")


def read_h5md(path, group="membranes"):
    """Reads an H5MD file written by H5MDWriter (see Trajectory)."""
    return Trajectory(path, group)


class VTKWriter:
    """Writes VTK XML files for ParaView into ``folder``: the membranes as PolyData and the
    fluid as ImageData, each with a ``.pvd`` series. ``fluid=False`` or ``membranes=False``
    leave one out; ``curvature=True`` adds the mean curvature of the thin-shell fit.
    ``append_after_step=N`` continues the series of an earlier part of the same run (a restart
    from step N): the entries and files after step N are dropped, new ones appended. A folder
    that holds a series is refused (FileExistsError) unless one of these or ``overwrite=True``."""

    name = "vtk_writer"

    def __init__(self, folder, fluid=True, membranes=True, curvature=True, append_after_step=None, overwrite=False):
        self.folder = pathlib.Path(folder)
        self.fluid = fluid
        self.membranes = membranes
        self.curvature = curvature
        self._series = {"membranes": [], "fluid": []}
        existing = [s for s in self._series if (self.folder / f"{s}.pvd").exists()]
        if existing and append_after_step is None and not overwrite:
            raise FileExistsError(f"VTKWriter: {str(self.folder)!r} holds the series {', '.join(existing)}.pvd of an "
                                  "earlier run; allowed: a new folder, overwrite=True to replace the series, or "
                                  "append_after_step=<step> to continue it after a restart")
        if append_after_step is not None:
            for series in self._series:
                self._series[series] = self._resume(series, int(append_after_step))

    def _resume(self, series, after_step):
        """The entries (time, file) of an existing .pvd series up to ``after_step``; the files of
        later steps are removed (the restart writes them again)."""
        import xml.etree.ElementTree as ElementTree

        from . import mpi_rank

        pvd = self.folder / f"{series}.pvd"
        if not pvd.exists():
            return []
        try:
            root = ElementTree.parse(pvd).getroot()
        except ElementTree.ParseError as error:
            raise OSError(f"VTKWriter: {pvd} is not a readable .pvd series ({error}); cannot continue it") from None
        entries = []
        for item in root.iter("DataSet"):
            name = item.get("file", "")
            try:
                step = int(pathlib.Path(name).stem.rsplit("_", 1)[1])
                time = float(item.get("timestep"))
            except (IndexError, TypeError, ValueError):
                raise OSError(f"VTKWriter: {pvd} has an entry {name!r} that this writer did not write; "
                              "cannot continue it") from None
            if step <= after_step:
                entries.append((time, name))
            elif mpi_rank() == 0:
                (self.folder / name).unlink(missing_ok=True)
        return entries

    def __call__(self, system):
        from . import mpi_rank

        cells = list(system.cells)
        lb = system.lb
        # Gathering fields and fits are collective: every rank computes them, rank 0 writes.
        membrane_data = self._membrane_data(cells) if self.membranes and cells else None
        fluid_data = self._fluid_data(lb) if self.fluid and lb is not None else None
        if mpi_rank() != 0:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        step = system.step
        if membrane_data is not None:
            name = f"membranes_{step:08d}.vtp"
            points, triangles, point_data, cell_data = membrane_data
            _core.write_vtk_polydata(str(self.folder / name), points, triangles, point_data, cell_data)
            self._add("membranes", system.time, name)
        if fluid_data is not None:
            name = f"fluid_{step:08d}.vti"
            _core.write_vtk_image(str(self.folder / name), *fluid_data)
            self._add("fluid", system.time, name)

    def _add(self, series, time, name):
        entries = self._series[series]
        entries.append((time, name))
        _core.write_pvd(str(self.folder / f"{series}.pvd"), [t for t, _ in entries], [n for _, n in entries])

    def _membrane_data(self, cells):
        points, triangles, velocity, force, cell_id, curvature, tension = [], [], [], [], [], [], []
        first = 0
        for k, cell in enumerate(cells):
            p = cell.positions
            points.append(p)
            triangles.append(cell.mesh.triangles + first)
            velocity.append(cell.velocities)
            force.append(cell.forces)
            cell_id.append(np.full(len(p), float(k)))
            if self.curvature:
                try:
                    curvature.append(cell.geometry()["mean_curvature"])
                except (ValueError, RuntimeError):
                    curvature.append(np.full(len(p), np.nan))  # a degenerate fit: no curvature
            tension.append(cell.membrane_tension().reshape(-1, 9))
            first += len(p)
        point_data = {"velocity": np.concatenate(velocity), "force": np.concatenate(force),
                      "cell": np.concatenate(cell_id)}
        if self.curvature:
            point_data["mean_curvature"] = np.concatenate(curvature)
        cell_data = {}
        all_tension = np.concatenate(tension)
        if np.any(all_tension):
            cell_data["tension"] = all_tension
        return np.concatenate(points), np.concatenate(triangles), point_data, cell_data

    @staticmethod
    def _fluid_data(lb):
        velocity = lb.velocity
        shape = velocity.shape[:3]
        a = lb.agrid

        def to_vtk(field):
            # cortexflow arrays are [x, y, z, ...] (z fastest); VTK wants x fastest.
            field = np.asarray(field, dtype=float)
            return np.ascontiguousarray(np.moveaxis(field, (0, 1, 2), (2, 1, 0))).reshape(
                (int(np.prod(shape)),) + field.shape[3:])

        data = {"velocity": to_vtk(velocity), "density": to_vtk(lb.density),
                "boundary": to_vtk(lb.boundary_mask.astype(float))}
        return list(shape), [0.5 * a] * 3, [a] * 3, data
