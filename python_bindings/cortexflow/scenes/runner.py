"""Loads, checks and runs scene files: ``cortexflow check | run | plot`` (cli.py)."""

import json
import math
import pathlib
import time
import tomllib

import numpy as np

import cortexflow as cf

from . import schema
from .build import build, make_mesh, user_function


def load(path):
    """(scene, units, text) of a scene file; SceneError with the reason (TOML line and column)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise schema.SceneError(f"{path}: no such scene file")
    text = path.read_text()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise schema.SceneError(f"{path}: malformed TOML: {error}") from None
    try:
        scene, units = schema.validate(data)
    except schema.SceneError as error:
        raise schema.SceneError(f"{path}: {error}") from None
    return scene, units, text


def _largest_velocity(scene):
    fluid = scene["fluid"]
    if fluid["expected_velocity"] is not None:
        return fluid["expected_velocity"]
    speeds = [np.linalg.norm(b["velocity"]) for b in scene["boundaries"]]
    speeds += [np.linalg.norm(i["velocity"]) for i in scene["inlets"] if i["velocity"] is not None]
    # A Poiseuille profile peaks at twice its mean.
    speeds += [2 * i["mean_velocity"] for i in scene["inlets"] if i["mean_velocity"] is not None]
    return max(speeds, default=0.0)


def _shear_rate(scene):
    """Shear rate between the two moving walls of a scene, if it has two (else None)."""
    walls = [b for b in scene["boundaries"] if b["type"] == "wall"]
    if len(walls) != 2:
        return None
    (a, b) = walls
    n_a = np.asarray(a["normal"], dtype=float) / np.linalg.norm(a["normal"])
    n_b = np.asarray(b["normal"], dtype=float) / np.linalg.norm(b["normal"])
    if abs(np.dot(n_a, n_b) + 1.0) > 1e-9:
        return None  # not two facing parallel walls
    # Plane b (n_b . x = dist_b) lies at n_a . x = -dist_b.
    gap = abs(-b["dist"] - a["dist"])
    if gap == 0:
        return None
    return float(np.linalg.norm(np.asarray(a["velocity"]) - np.asarray(b["velocity"])) / gap)


def report(scene, units, base_dir="."):
    """The derived numbers of a scene (dict) and advice (list of strings), without running."""
    box, fluid = scene["box"], scene["fluid"]
    info = {"box": box["size"], "time_step": box["time_step"], "effects": [], "advice": []}
    advice = info["advice"]
    if fluid is not None:
        a = fluid["agrid"]
        dt = fluid["tau"] or box["time_step"]
        shape = [int(round(s / a)) for s in box["size"]]
        nodes = int(np.prod(shape))
        nu_lattice = fluid["viscosity"] * dt / (a * a)
        tau_relax = 3.0 * nu_lattice + 0.5
        u = _largest_velocity(scene)
        mach = u * dt / a * math.sqrt(3.0)
        bytes_per_value = 8 if fluid["precision"] == "double" else 4
        memory = nodes * (2 * 19 * bytes_per_value + 3 * bytes_per_value + 1)
        size = min(s for s, p in zip(box["size"], box["periodic"]) if not p) if not all(box["periodic"]) \
            else min(box["size"])
        info.update(lattice=shape, lattice_nodes=nodes, relaxation_time=tau_relax,
                    lattice_viscosity=nu_lattice, expected_velocity=u, mach=mach,
                    reynolds=u * size / fluid["viscosity"] if fluid["viscosity"] > 0 else math.inf,
                    memory_bytes=memory)
        info["effects"] += ["lb_collide_stream"]
        if fluid["kT"] > 0:
            info["effects"] += ["thermal noise (MRT)"]
            if fluid["collision"] != "mrt":
                raise schema.SceneError("fluid.kT > 0 needs collision = \"mrt\" (the fluctuating LB)")
        if scene["boundaries"]:
            info["effects"] += ["lb_bounce_back"]
        if scene["inlets"] or scene["outlets"]:
            info["effects"] += ["inlets/outlets"]
        if tau_relax < 0.5 + 1e-3:
            raise schema.SceneError(f"fluid: the relaxation time {tau_relax:.6g} is too close to 1/2 "
                                    "(unstable); raise the viscosity or the time step, or refine agrid")
        if tau_relax < 0.51:
            advice.append(f"relaxation time {tau_relax:.4f} is close to 1/2: use collision = \"mrt\" or "
                          "\"trt\" and check stability")
        if mach > 0.1:
            advice.append(f"Mach number {mach:.3g} > 0.1 at the expected velocity: compressibility errors "
                          "grow as Ma^2; lower the velocity or the time step")
        if mach > 0.4:
            raise schema.SceneError(f"Mach number {mach:.3g} at the expected velocity is beyond what LB "
                                    "can run (> 0.4); lower the velocity or the time step")
    cells = []
    gamma = _shear_rate(scene) if fluid is not None else None
    for k, spec in enumerate(scene["cells"]):
        mesh = make_mesh(spec["mesh"], base_dir)
        v = np.asarray(mesh.vertices)
        period = np.asarray(mesh.period, dtype=float)
        closed_through = period > 0  # a mesh closed through a periodic axis (a periodic tube)
        # The size across the periodic axes only, and the edges by the minimum image.
        radius = float(np.max(np.linalg.norm((v - v.mean(axis=0)) * ~closed_through, axis=1)))
        edges = np.asarray(mesh.edges)
        d = v[edges[:, 0]] - v[edges[:, 1]]
        d -= np.where(closed_through, period * np.round(d / np.where(closed_through, period, 1.0)), 0.0)
        edge = float(np.mean(np.linalg.norm(d, axis=1)))
        entry = {"nodes": int(mesh.vertex_count), "radius": radius, "mean_edge": edge,
                 "interactions": [i["type"] for i in spec["interactions"]]}
        shear = [i["shear_modulus"] for i in spec["interactions"] if "shear_modulus" in i]
        bending = [i["bending_modulus"] for i in spec["interactions"] if "bending_modulus" in i]
        if fluid is not None and shear and gamma:
            mu = fluid["viscosity"] * fluid["density"]
            entry["capillary_number"] = mu * gamma * radius / max(shear[0], 1e-300)
        if fluid is not None and (shear or bending):
            # Explicit IBM: a membrane mode of node stiffness k overshoots when tau m k > 2 with
            # the self-mobility m = tau / (2 rho a^3) at most (ibm_coupling.hpp); k estimated as
            # 4 G_s + 16 kappa / l^2 for the mean edge l.
            a, dt = fluid["agrid"], fluid["tau"] or box["time_step"]
            k_node = 4 * (shear[0] if shear else 0.0) + 16 * (bending[0] if bending else 0.0) / edge ** 2
            ratio = dt * dt * k_node / (2 * fluid["density"] * a ** 3)
            substeps = scene["coupling"]["membrane_substeps"] if scene["coupling"] else 1
            entry["membrane_stability"] = ratio / substeps
            if ratio / substeps > 1.0:
                advice.append(f"cell {k}: the membrane stiffness needs about {math.ceil(ratio)} membrane "
                              f"sub-steps ([coupling] membrane_substeps) or a smaller time step "
                              f"(estimate tau^2 k / (2 rho a^3) = {ratio:.3g})")
            if edge < 0.5 * a:
                advice.append(f"cell {k}: mean edge {edge:.3g} is below half a lattice spacing; the IBM "
                              "then resolves the membrane no better than a coarser mesh")
        cells.append(entry)
    info["cells"] = cells
    if cells:
        types = sorted({t for c in cells for t in c["interactions"]})
        info["effects"] += ["membrane_forces"] + [f"  {t}" for t in types]
        if fluid is not None:
            info["effects"] += ["ibm_spread", "ibm_advect"]
    if scene["repulsion"] is not None:
        info["effects"] += ["repulsion"]
    output = scene["output"] or {}
    for key, name in (("h5md", "h5md_writer"), ("vtk", "vtk_writer"), ("checkpoint", "checkpoint_writer")):
        if output.get(key):
            info["effects"] += [name]
    if isinstance(units, cf.units.Units) and not isinstance(units, cf.units.SimulationUnits):
        info["units"] = units.table()
    return info


def format_report(info):
    lines = [f"box {info['box']} (time step {info['time_step']:g})"]
    if "lattice" in info:
        lines += [f"lattice {info['lattice']} = {info['lattice_nodes']} nodes, memory about "
                  f"{info['memory_bytes'] / 2**20:.1f} MiB",
                  f"relaxation time {info['relaxation_time']:.6g} (lattice viscosity {info['lattice_viscosity']:.6g})",
                  f"expected velocity {info['expected_velocity']:.4g}: Mach {info['mach']:.3g}, "
                  f"Reynolds {info['reynolds']:.3g}"]
    for k, c in enumerate(info["cells"]):
        labels = {"capillary_number": "capillary number mu gamma a / G_s",
                  "membrane_stability": "membrane stability estimate (< 1)"}
        extra = "".join(f", {labels[key]} {c[key]:.3g}" for key in labels if key in c)
        lines.append(f"cell {k}: {c['nodes']} nodes, radius {c['radius']:.4g}, mean edge {c['mean_edge']:.3g}{extra}")
    lines.append("effects: " + ", ".join(e.strip() for e in info["effects"]))
    for a in info["advice"]:
        lines.append(f"advice: {a}")
    if "units" in info:
        lines.append("units: " + ", ".join(f"{k} {v:.4g}" for k, v in info["units"].items()))
    return "\n".join(lines)


# Per-cell and fluid observables a scene can select ([observables]); each returns a number or
# a small vector (recorded as name_x/_y/_z or name_1.. in observables.json).
CELL_OBSERVABLES = {
    "volume": lambda cell: cell.volume(),
    "area": lambda cell: cell.area(),
    "taylor_deformation": lambda cell: cell.taylor_deformation(),
    # In the x-y plane, as shear-flow papers quote it (flow x, gradient y).
    "taylor_deformation_xy": lambda cell: cell.taylor_deformation(plane=(0, 1))[0],
    "centroid": lambda cell: np.asarray(cell.centroid(), dtype=float),
    "velocity": lambda cell: np.asarray(cell.velocities, dtype=float).mean(axis=0),
    # Recorded during the run, when a tube may deform past what the mode analysis accepts.
    "neck_radius": lambda cell: cf.analysis.neck_radius(cell, check_shape=False),
    "tube_modes": lambda cell: cf.analysis.tube_modes(cell, check_shape=False)[1][1:5],
}
FLUID_OBSERVABLES = {
    "max_velocity": lambda lb: float(np.max(np.linalg.norm(lb.velocity, axis=-1))),
    "mean_velocity": lambda lb: np.asarray(lb.velocity, dtype=float).reshape(-1, 3).mean(axis=0),
    "total_mass": lambda lb: float(lb.total_mass()),
}


def observable_functions(selection, system, folder):
    """name -> callable(system) for the scene's [observables] (schema defaults when absent): the
    per-cell ones as arrays over the cells ("cells/<name>"), the fluid's ("fluid/<name>") and
    the user's ("user/<function name>")."""
    if selection is None:
        fields = schema.SCHEMA.tables["observables"].fields
        selection = {key: field.default for key, field in fields.items()}
    functions = {}
    if len(system.cells):
        for name in selection["cells"]:
            functions[f"cells/{name}"] = (lambda s, f=CELL_OBSERVABLES[name]: np.array([f(c) for c in s.cells]))
    if system.lb is not None:
        for name in selection["fluid"]:
            functions[f"fluid/{name}"] = (lambda s, f=FLUID_OBSERVABLES[name]: f(s.lb))
    for reference in selection["functions"]:
        function = user_function(reference, folder, "observables.functions")
        functions[f"user/{reference.partition(':')[2]}"] = function
    return functions


def _flatten(prefix, value, row):
    value = np.asarray(value, dtype=float)
    if value.ndim == 0:
        row[prefix] = float(value)
    elif value.shape == (3,) and not prefix.endswith("tube_modes"):
        for axis, v in zip("xyz", value):
            row[f"{prefix}_{axis}"] = float(v)
    else:
        for k, v in enumerate(value.ravel(), start=1):
            row[f"{prefix}_{k}"] = float(v)


class _Recorder:
    """Observables kept in memory for the plots and summary.json (keys cell<k>_<name>,
    fluid_<name>, <function name>)."""

    name = "observables"

    def __init__(self, functions):
        self.functions = functions
        self.rows = []

    def __call__(self, system):
        row = {"step": system.step, "time": system.time}
        for key, function in self.functions.items():
            group, name = key.split("/", 1)
            value = function(system)
            if group == "cells":
                for k, per_cell in enumerate(value):
                    _flatten(f"cell{k}_{name}", per_cell, row)
            else:
                _flatten(f"fluid_{name}" if group == "fluid" else name, value, row)
        self.rows.append(row)


class _Stops:
    def __init__(self, conditions):
        self.conditions = conditions
        self.write = None

    def __call__(self, system):
        for c in self.conditions:
            message = c(system)
            if message:
                return message
        return None


class _WallTime:
    def __init__(self, seconds):
        self.seconds, self.start = seconds, time.perf_counter()

    def __call__(self, system):
        if time.perf_counter() - self.start > self.seconds:
            return f"wall time of {self.seconds:g} s reached at step {system.step}"
        return None


def run(path, out, steps=None, restart=None, progress=None, quiet=False):
    """Runs a scene file into the folder ``out``; returns the summary (dict)."""
    path = pathlib.Path(path)
    scene, units, text = load(path)
    info = report(scene, units, path.parent)
    out = pathlib.Path(out)
    rank0 = cf.mpi_rank() == 0
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OSError(f"output folder {str(out)!r} cannot be created: {error.strerror}") from None
    system = build(scene, path.parent)
    run_section = scene["run"]
    steps = run_section["steps"] if steps is None else steps
    if not quiet and rank0:
        print(format_report(info))
        if "units" in info:
            print(units.format_table())
    output = scene["output"] or {}
    observables = observable_functions(scene["observables"], system, path.parent)
    recorder = _Recorder(observables)
    if output.get("h5md"):
        system.observers.add(cf.io.H5MDWriter(out / "trajectory.h5", observables=observables, scene=text,
                                              units=units), every=output["h5md"]["every"])
    if output.get("vtk"):
        v = output["vtk"]
        system.observers.add(cf.io.VTKWriter(out / "vtk", fluid=v["fluid"], membranes=v["membranes"]),
                             every=v["every"])
    if output.get("checkpoint"):
        from .checkpoint import CheckpointWriter

        system.observers.add(CheckpointWriter(out / "checkpoints", scene_text=text),
                             every=output["checkpoint"]["every"])
    if restart is not None:
        from .checkpoint import restore

        restore(system, restart, scene_text=text)
    every = max(1, steps // 200) if steps else 1
    if output.get("h5md"):
        every = output["h5md"]["every"]
    if scene["observables"] is not None and scene["observables"]["every"] is not None:
        every = scene["observables"]["every"]
    system.observers.add(recorder, every=every)
    conditions = []
    stop = scene["stop"] or {}
    if stop.get("neck_radius"):
        n = stop["neck_radius"]
        conditions.append(cf.stops.NeckRadius(system.cells[n["cell"]], n["minimum"], axis=n["axis"]))
    if stop.get("condition"):
        conditions.append(user_function(stop["condition"]["function"], path.parent, "stop.condition.function"))
    if run_section["wall_time"] is not None:
        conditions.append(_WallTime(run_section["wall_time"]))
    start = time.perf_counter()
    event = None
    failure = None
    if system.lb is None:
        recorder(system)
        converged = system.integrator.relax(max_steps=max(steps, 1), force_tolerance=run_section["force_tolerance"])
        system.observers.notify(force=True)
        info["relaxation"] = {"converged": bool(converged), "steps": int(system.integrator.last_relaxation[1]),
                              "max_force": float(system.integrator.last_relaxation[2])}
    else:
        try:
            event = system.integrator.run(steps, progress=run_section["progress"] if progress is None else progress,
                                          stop=_Stops(conditions) if conditions else None,
                                          check_every=run_section["check_every"])
        except RuntimeError as error:
            failure = str(error)
            # The state at the failure is written first: the writers record it, a checkpoint too.
            system.observers.notify(force=True)
    wall = time.perf_counter() - start
    system.observers.close()
    timings = system.timings()
    summary = {"scene": str(path), "steps": system.step, "wall_time_s": wall,
               "steps_per_second": system.step / wall if wall > 0 else None,
               "stopped": event.message if event else None, "failure": failure,
               "timings_s_per_step": timings, "derived": {k: v for k, v in info.items() if k != "cells"},
               "cells": info["cells"], "final": recorder.rows[-1] if recorder.rows else {},
               "build": cf.build_info(), "mpi_ranks": cf.mpi_size()}
    if rank0:
        (out / "observables.json").write_text(json.dumps(recorder.rows, default=float) + "\n")
        if (output.get("plots") or {"enabled": True})["enabled"]:
            plot(out)
        files = {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()} | {"summary.json"}
        summary["files"] = sorted(files)
        (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
        if not quiet:
            print(format_timings(timings))
            print(f"{system.step} steps in {wall:.1f} s; wrote {out}")
    if failure is not None:
        raise RuntimeError(failure)
    return summary


def format_timings(timings):
    lines = ["| effect | ms per step |", "|---|---|"]
    lines += [f"| {name} | {seconds * 1e3:.4g} |" for name, seconds in sorted(timings.items(), key=lambda x: -x[1])]
    return "\n".join(lines)


def plot(folder):
    """PNG plots of the observables of an output folder (observables.json, written by run)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = pathlib.Path(folder)
    source = folder / "observables.json"
    if not source.exists():
        raise OSError(f"{folder}: no observables.json (not a cortexflow output folder?)")
    rows = json.loads(source.read_text())
    if not rows:
        return []
    time_axis = np.array([r["time"] for r in rows])
    groups = {}
    for key in rows[0]:
        if key in ("step", "time"):
            continue
        quantity = key.split("_", 1)[1] if key.startswith("cell") else key
        groups.setdefault(quantity, []).append(key)
    written = []
    for quantity, keys in groups.items():
        fig, ax = plt.subplots(figsize=(5, 3.4), dpi=110)
        for key in keys:
            ax.plot(time_axis, [r.get(key, np.nan) for r in rows], label=key.split("_", 1)[0])
        ax.set_xlabel("time (simulation units)")
        ax.set_ylabel(quantity.replace("_", " "))
        if len(keys) > 1:
            ax.legend(frameon=False, fontsize=7)
        fig.tight_layout()
        target = folder / f"{quantity}.png"
        fig.savefig(target)
        plt.close(fig)
        written.append(target)
    return written
