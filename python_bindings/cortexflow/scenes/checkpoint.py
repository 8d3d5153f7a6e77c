"""Checkpoints: one HDF5 file with the full dynamic state of a scene, written atomically.

Contents (through core/io's HDF5 wrapper, parallel HDF5 under MPI):
  attributes /: format "cortexflow-checkpoint", version, scene (the TOML text), step, time,
                lb_steps (the fluid's step counter), failure (empty, or the message of the
                failure whose state this is)
  /lb/populations   [nx * ny * nz * 19] the whole lattice (solid nodes too), lattice units
  /lb/counters      [lb_steps, random numbers drawn]; the thermal noise is keyed by (seed,
                    LB step, global node), so the counter restores the same noise
  /cells/<k>/state  positions, velocities, forces (x, y, z blocks) and energies of cell k
  /cells/<k>/reference  with a [mesh_redistribution]: the reference shape of cell k (N x 3), which
                    the redistribution moved with the nodes (cf.MeshRedistribution); the attribute mesh_redistribution (JSON) holds its records
  /mesh_redistribution/history/<k>/<cell>  with remesh = true: the positions of each cell whose
                    mesh the k-th change flipped or collapsed, just before (its reference shape then
                    in /mesh_redistribution/history_reference/<k>/<cell>); steps and cells in the
                    attribute mesh_redistribution. Replayed like the cuts (MeshRedistribution.replay).
  /fragmentation/history/<check>/<cell>  after cuts (attribute cuts > 0): the positions of each
                    cell cut at that check just before it was cut (with a redistribution, its
                    reference shape then in /fragmentation/history_reference/<check>/<cell>); the attribute fragmentation
                    (JSON) holds the events, the removed fragments and per check its step, its
                    number of cuts and the cells removed at outlets. The scene's cells are cut
                    again from these (cf.Fragmentation.replay: the cuts are deterministic) before
                    the states are loaded, so a restart after cuts goes on bit for bit.
  /feeding/state    with a [feeding] (cf.suspensions.Feeding): its state (Feeding.state) as JSON
                    text, eight bytes per integer: the cells removed and added per check (with
                    species, position and rotation), the records and the reservoirs' conveyors.
                    The scene's cells get the same changes again, in the order of the steps
                    (at a step, the mesh changes first, then the fragmentation's, then the
                    feeding's, as in a run).
Every dataset carries a CRC-32 of its values (attribute crc32), checked on restart together
with the finiteness of every value: a damaged or blown-up file is refused at load, naming the
file and the dataset. Everything else (boundaries, meshes, reference shapes, interaction
parameters, the seed) is rebuilt from the scene, which must describe the same physics as the
one stored in the file (output, observables, stop conditions and run length may change). The
file is written to a temporary name and renamed, so a crash while writing never leaves a
truncated checkpoint under the final name, and nothing older is overwritten by a partial file.

Regular checkpoints are named checkpoint_<step>.h5 and rotated (the newest ``keep`` stay). The
state of a failed run goes to failure_<step>.h5, outside the rotation: it never replaces a good
checkpoint, and a restart refuses it.
"""

import json
import os
import pathlib
import re
import zlib

import numpy as np

import cortexflow as cf
from cortexflow import _core

FORMAT = "cortexflow-checkpoint"
_REGULAR = re.compile(r"checkpoint_(\d+)\.h5$")


def checkpoint_step(path):
    """The step in a regular checkpoint's file name (checkpoint_<step>.h5), or None."""
    match = _REGULAR.match(pathlib.Path(path).name)
    return int(match.group(1)) if match else None


def regular_checkpoints(folder):
    """The regular checkpoints in ``folder``, oldest first."""
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        return []
    found = [p for p in folder.iterdir() if checkpoint_step(p) is not None]
    return sorted(found, key=checkpoint_step)


class CheckpointWriter:
    """An observer that writes regular checkpoints into ``folder`` and keeps the newest
    ``keep``; the checkpoints already in the folder (an earlier part of the run) count too."""

    name = "checkpoint_writer"

    def __init__(self, folder, scene_text, keep=2):
        self.folder = pathlib.Path(folder)
        self.scene_text = scene_text
        self.keep = keep
        self.written = regular_checkpoints(self.folder)

    def __call__(self, system):
        path = write(system, self.folder / f"checkpoint_{system.step:010d}.h5", self.scene_text)
        if path not in self.written:  # the same step written twice (a restart) is one file
            self.written.append(path)
            self.written.sort(key=checkpoint_step)
        while len(self.written) > self.keep:
            old = self.written.pop(0)
            if cf.mpi_rank() == 0 and old.exists():
                old.unlink()

    def write_failure(self, system, message):
        """Writes the state of a failed run to failure_<step>.h5 (outside the rotation)."""
        return write(system, self.folder / f"failure_{system.step:010d}.h5", self.scene_text, failure=message)


def _checksum(values):
    return int(zlib.crc32(np.ascontiguousarray(values).view(np.uint8)))


def _write_checked(f, dataset, values):
    f.write(dataset, values)
    f.set_attribute(dataset, "crc32", [_checksum(values)])


def write(system, path, scene_text, failure=None):
    """Writes the checkpoint of ``system`` to ``path`` (temporary file, then rename);
    ``failure``: the message of the failure whose state this is (a failure state)."""
    path = pathlib.Path(path)
    if cf.mpi_rank() == 0:
        path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".partial")
    populations = system.lb._gathered_populations() if system.lb is not None else None
    f = _core.Hdf5File(str(temporary), _core.Hdf5Mode.create)
    try:
        f.set_attribute("/", "format", FORMAT)
        f.set_attribute("/", "version", cf.__version__)
        f.set_attribute("/", "scene", scene_text)
        f.set_attribute("/", "step", [int(system.step)])
        f.set_attribute("/", "lb_steps", [int(system.lb.lb_steps) if system.lb is not None else 0])
        f.set_attribute("/", "failure", failure or "")
        if populations is not None:
            _write_checked(f, "/lb/populations", populations)
            _write_checked(f, "/lb/counters", np.array([system.lb.lb_steps, system.lb.random_numbers_drawn],
                                                       dtype=np.int64))
        redistribution = system.mesh_redistribution
        for k, cell in enumerate(system.cells):
            _write_checked(f, f"/cells/{k}/state", cell._state())
            if redistribution is not None:
                _write_checked(f, f"/cells/{k}/reference", np.ascontiguousarray(cell.reference_positions).ravel())
        if redistribution is not None:
            state = dict(redistribution.state(), history=[
                {"step": e["step"], "changed": e["changed"], "nodes": e["nodes"]} for e in redistribution.history])
            for k, entry in enumerate(redistribution.history):
                for index in entry["changed"]:
                    _write_checked(f, f"/mesh_redistribution/history/{k}/{index}",
                                   np.asarray(entry["positions"][index], dtype=float))
                    _write_checked(f, f"/mesh_redistribution/history_reference/{k}/{index}",
                                   np.asarray(entry["references"][index], dtype=float))
            f.set_attribute("/", "mesh_redistribution", json.dumps(state))
        fragmentation = system.fragmentation
        cuts = len(fragmentation.events) if fragmentation is not None else 0
        f.set_attribute("/", "cuts", [int(cuts)])
        if fragmentation is not None and fragmentation.refused:
            f.set_attribute("/", "fragmentation_refused", json.dumps({"refused": fragmentation.refused,
                                                                       "last_check": fragmentation._last_check}))
        if fragmentation is not None and fragmentation.history:
            checks = []
            for k, entry in enumerate(fragmentation.history):
                for index, positions in entry["positions"].items():
                    _write_checked(f, f"/fragmentation/history/{k}/{index}", np.asarray(positions, dtype=float))
                for index, reference in entry.get("references", {}).items():
                    _write_checked(f, f"/fragmentation/history_reference/{k}/{index}", np.asarray(reference, dtype=float))
                checks.append({"step": entry["step"], "cuts": entry["cuts"], "cells": sorted(entry["positions"]),
                               "removed": entry["removed"]})
            f.set_attribute("/", "fragmentation", json.dumps({"checks": checks, "events": fragmentation.events,
                                                               "removed": fragmentation.removed}))
        if system.feeding is not None:
            _write_checked(f, "/feeding/state", _pack_text(json.dumps(system.feeding.state())))
        f.flush()
    finally:
        f.close()
    if cf.mpi_rank() == 0:
        os.replace(temporary, path)
    return path


def _pack_text(text):
    """UTF-8 ``text`` as int64 values, eight bytes each (padded with spaces)."""
    data = text.encode()
    data += b" " * (-len(data) % 8)
    return np.frombuffer(data, dtype="<i8").copy()


def _unpack_text(values):
    return np.asarray(values, dtype="<i8").tobytes().decode().rstrip(" ")


def _read_checked(f, path, dataset, integer=False):
    """A dataset whose checksum and values are verified (OSError naming file and dataset)."""
    if not f.exists(dataset):
        raise OSError(f"checkpoint {path}: dataset {dataset} is missing")
    values = f.read_int(dataset) if integer else f.read_double(dataset)
    if f.has_attribute(dataset, "crc32"):
        stored = int(f.int_attribute(dataset, "crc32")[0])
        if _checksum(values) != stored:
            raise OSError(f"checkpoint {path}: dataset {dataset} is damaged (its CRC-32 checksum does not match "
                          "the one written with it); restart from another checkpoint")
    if not integer and not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise OSError(f"checkpoint {path}: dataset {dataset} holds a non-finite value (NaN or inf, first at "
                      f"index {bad}); a blown-up state cannot be continued: restart from an earlier checkpoint")
    return values


def _read_fragmentation(system, f, path):
    """The fragmentation history of the checkpoint (cf.Fragmentation.history); its records go
    back into the scene's fragmentation."""
    fragmentation = system.fragmentation
    stored = json.loads(f.string_attribute("/", "fragmentation"))
    if fragmentation is None:
        raise OSError(f"checkpoint {path}: holds cells cut by a fragmentation the scene does not have")
    history = []
    for k, check in enumerate(stored["checks"]):
        positions = {}
        references = {}
        for index in check["cells"]:
            values = _read_checked(f, path, f"/fragmentation/history/{k}/{index}")
            positions[int(index)] = np.asarray(values, dtype=float).reshape(-1, 3)
            if f.exists(f"/fragmentation/history_reference/{k}/{index}"):
                values = _read_checked(f, path, f"/fragmentation/history_reference/{k}/{index}")
                references[int(index)] = np.asarray(values, dtype=float).reshape(-1, 3)
        entry = {"step": int(check["step"]), "cuts": int(check["cuts"]), "positions": positions,
                 "removed": [int(i) for i in check["removed"]]}
        if references:
            entry["references"] = references
        history.append(entry)
    fragmentation.events = [_tuples(e) for e in stored["events"]]
    fragmentation.removed = stored["removed"]
    return history


def _read_remeshing(system, f, path):
    """The mesh changes of the checkpoint's cf.MeshRedistribution(remesh=True), in the form of its
    history."""
    if not f.has_attribute("/", "mesh_redistribution"):
        return []
    stored = json.loads(f.string_attribute("/", "mesh_redistribution")).get("history", [])
    if stored and system.mesh_redistribution is None:
        raise OSError(f"checkpoint {path}: holds meshes changed by a mesh_redistribution the scene does not have")
    history = []
    for k, entry in enumerate(stored):
        positions, references = {}, {}
        for index in entry["changed"]:
            values = _read_checked(f, path, f"/mesh_redistribution/history/{k}/{index}")
            positions[int(index)] = np.asarray(values, dtype=float).reshape(-1, 3)
            values = _read_checked(f, path, f"/mesh_redistribution/history_reference/{k}/{index}")
            references[int(index)] = np.asarray(values, dtype=float).reshape(-1, 3)
        history.append({"step": int(entry["step"]), "changed": [int(i) for i in entry["changed"]],
                        "nodes": [int(n) for n in entry["nodes"]], "positions": positions, "references": references})
    return history


def _replay_cell_changes(system, f, path):
    """Cuts and feeds the scene's cells as the run that wrote the checkpoint did, check by check
    in the order of the steps (cf.Fragmentation.replay, cf.suspensions.Feeding.replay), and
    restores the records of both."""
    changes = []
    history = []
    # At one step the redistribution's mesh changes come before the fragmentation's cuts (kind
    # -1), as in a run (the integrator's hooks).
    remeshing = _read_remeshing(system, f, path)
    if remeshing:
        system.mesh_redistribution.history = []
    changes += [(entry["step"], -1, entry) for entry in remeshing]
    if f.has_attribute("/", "fragmentation"):
        history = _read_fragmentation(system, f, path)
        changes += [(entry["step"], 0, entry) for entry in history]
    feeding = system.feeding
    if f.exists("/feeding/state"):
        if feeding is None:
            raise OSError(f"checkpoint {path}: holds cells fed by a feeding the scene does not have")
        state = json.loads(_unpack_text(_read_checked(f, path, "/feeding/state", integer=True)))
        changes += [(entry["step"], 1, entry) for entry in state["history"]]
    elif feeding is not None:
        raise OSError(f"checkpoint {path}: written without the [feeding] the scene has")
    try:
        for _, kind, entry in sorted(changes, key=lambda change: change[:2]):
            if kind == -1:
                system.mesh_redistribution.replay(system, entry)
            elif kind == 0:
                system.fragmentation.replay(system, [entry])
            else:
                feeding.replay(system, entry)
        if history:
            system.fragmentation.history = history
        if feeding is not None:
            feeding.restore(state)
    except (ValueError, RuntimeError) as error:
        raise OSError(f"checkpoint {path}: the cells cannot be remeshed, cut or fed again as they were: "
                      f"{error}") from None
    if system.fragmentation is not None and f.has_attribute("/", "fragmentation_refused"):
        # After the replay (which records no refusals of its own): the run's refusals so far.
        stored = json.loads(f.string_attribute("/", "fragmentation_refused"))
        system.fragmentation.refused = [_tuples(r) for r in stored["refused"]]
        system.fragmentation._last_check = stored["last_check"]
    # The fragments lie where their parent was and the fed cells were placed clear of the
    # others: not an overlap for the start checks.
    system.integrator._checked_cells = len(system.cells)


def _tuples(event):
    """An event read back from JSON: its pairs as tuples again, as Fragmentation records them."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in event.items()}


def restore(system, path, scene_text, compare=None):
    """Restores the state of a checkpoint into ``system`` (built from a scene of the same
    physics); returns the step. ``compare(stored_text)``: returns the differences between the
    stored scene and this one that forbid the restart (a list of strings; default: any
    difference of the text)."""
    path = pathlib.Path(path)
    try:
        f = _core.Hdf5File(str(path), _core.Hdf5Mode.read)
    except OSError as error:
        raise OSError(f"checkpoint {path}: {error}") from None
    try:
        if not f.has_attribute("/", "format") or f.string_attribute("/", "format") != FORMAT:
            raise OSError(f"checkpoint {path}: not a cortexflow checkpoint")
        version = f.string_attribute("/", "version")
        if version != cf.__version__:
            raise OSError(f"checkpoint {path}: written by cortexflow {version}, this is {cf.__version__}; "
                          "restart with that version")
        if f.has_attribute("/", "failure") and f.string_attribute("/", "failure"):
            raise OSError(f"checkpoint {path}: is the state of a failed run ({f.string_attribute('/', 'failure')}); "
                          "restart from a regular checkpoint_<step>.h5 before the failure")
        stored = f.string_attribute("/", "scene")
        if compare is None:
            differences = [] if stored == scene_text else ["the scene text"]
        else:
            differences = compare(stored)
        if differences:
            raise OSError(f"checkpoint {path}: written for a scene of other physics: {'; '.join(differences)} "
                          "(only run, output, observables and stop may change for a restart)")
        step = int(f.int_attribute("/", "step")[0])
        _replay_cell_changes(system, f, path)
        if system.lb is not None:
            counters = _read_checked(f, path, "/lb/counters", integer=True)
            populations = _read_checked(f, path, "/lb/populations")
            system.lb._restore_populations(populations, int(counters[0]), int(counters[1]))
        for k, cell in enumerate(system.cells):
            if not f.exists(f"/cells/{k}/state"):
                raise OSError(f"checkpoint {path}: holds {k} cells, the scene (after the cuts and feeding replayed) "
                              f"{len(system.cells)}")
            if f.exists(f"/cells/{k}/reference"):
                if system.mesh_redistribution is None:
                    raise OSError(f"checkpoint {path}: holds reference shapes moved by a mesh_redistribution the "
                                  "scene does not have")
                reference = np.asarray(_read_checked(f, path, f"/cells/{k}/reference"), dtype=float).reshape(-1, 3)
                if not np.array_equal(reference, cell.reference_positions):
                    cell._set_reference(reference)
            elif system.mesh_redistribution is not None:
                raise OSError(f"checkpoint {path}: written without the [mesh_redistribution] the scene has")
            cell._set_state(_read_checked(f, path, f"/cells/{k}/state"))
        if system.mesh_redistribution is not None and f.has_attribute("/", "mesh_redistribution"):
            system.mesh_redistribution.restore(json.loads(f.string_attribute("/", "mesh_redistribution")))
        if f.exists(f"/cells/{len(system.cells)}"):
            raise OSError(f"checkpoint {path}: holds more cells than the scene (after the cuts and feeding replayed)")
    except (RuntimeError, ValueError) as error:
        raise OSError(f"checkpoint {path}: {error}") from None
    finally:
        f.close()
    system._core._restore_step(step)
    return step
