"""Kymographs and snapshots of tube-like cells (doc/platelet_biogenesis.md).

``Kymograph(axis=(0, 0, 1), spacing=1.0)`` is an observer (``system.observers.add(k, every=N)``)
that records, at each call, the radius profile of all cells along a fixed axis of space: the
nodes of every cell are binned in slices ``spacing`` thick along the axis, a slice's radius is the
mean distance of its nodes from their centroid (per cell; where cells overlap along the axis the
thickest one). After cuts the fragments stay in the picture where they are, as in the
kymographs of Bächer, Bender & Gekle, PNAS 117, 18969 (2020), Fig. 2. ``plot(path)`` draws it
(position along the axis against time, colour the radius); ``arrays()`` returns (times,
positions, radii [times, slices]) with NaN where no membrane is.

``Snapshots(times_or_steps)``: an observer that keeps the membranes at a few steps;
``plot(path, axis=...)`` draws them side by side (matplotlib, a projection along ``view``).
"""

import math

import numpy as np

__all__ = ["Kymograph", "Snapshots"]


class Kymograph:
    name = "kymograph"

    def __init__(self, axis=(0.0, 0.0, 1.0), spacing=1.0, length_unit=None, time_unit=None, length_scale=1.0,
                 time_scale=1.0):
        a = np.asarray(axis, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or not np.linalg.norm(a) > 0:
            raise ValueError(f"Kymograph: axis = {axis!r} is not allowed; allowed: three finite numbers, not all zero")
        if isinstance(spacing, bool) or not isinstance(spacing, (int, float)) or not math.isfinite(spacing) \
                or spacing <= 0:
            raise ValueError(f"Kymograph: spacing = {spacing!r} is not allowed; allowed: a finite length > 0")
        self.axis = a / np.linalg.norm(a)
        self.spacing = float(spacing)
        # The plot shows length_scale * length in length_unit and time_scale * time in time_unit.
        self.length_unit, self.time_unit = length_unit, time_unit
        self.length_scale, self.time_scale = float(length_scale), float(time_scale)
        self.times, self.rows = [], []

    def __call__(self, system):
        profile = {}
        for cell in system.cells:
            x = np.asarray(cell.positions)
            s = x @ self.axis
            index = np.floor(s / self.spacing).astype(int)
            for k in np.unique(index):
                nodes = x[index == k]
                if len(nodes) < 3:
                    continue
                centre = nodes.mean(axis=0)
                offset = nodes - centre
                radial = offset - np.outer(offset @ self.axis, self.axis)
                radius = float(np.linalg.norm(radial, axis=1).mean())
                profile[int(k)] = max(profile.get(int(k), 0.0), radius)
        self.times.append(float(system.time))
        self.rows.append(profile)

    def arrays(self):
        """(times, slice positions, radii [times, slices]), NaN where no membrane was."""
        keys = sorted({k for row in self.rows for k in row})
        if not keys:
            return np.asarray(self.times), np.zeros(0), np.zeros((len(self.times), 0))
        first, last = keys[0], keys[-1]
        radii = np.full((len(self.rows), last - first + 1), np.nan)
        for t, row in enumerate(self.rows):
            for k, r in row.items():
                radii[t, k - first] = r
        positions = (np.arange(first, last + 1) + 0.5) * self.spacing
        return np.asarray(self.times), positions, radii

    def plot(self, path, events=(), fusions=()):
        """Writes the kymograph to ``path`` (PNG); ``events``: cuts (dicts with ``time`` and
        ``neck_position``) marked with red crosses; ``fusions``: two swellings merging (dicts with
        ``time`` and ``position``, ``SwellingTracker.fusions``) marked with white circles."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        times, positions, radii = self.arrays()
        times, positions, radii = times * self.time_scale, positions * self.length_scale, radii * self.length_scale
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        if radii.size:
            mesh = ax.pcolormesh(positions, times, np.ma.masked_invalid(radii), shading="nearest", cmap="viridis")
            fig.colorbar(mesh, ax=ax, label="radius" + (f" ({self.length_unit})" if self.length_unit else ""))
        for event in events:
            ax.plot(float(np.asarray(event["neck_position"]) @ self.axis) * self.length_scale,
                    event["time"] * self.time_scale, "rx", markersize=8)
        for fusion in fusions:
            ax.plot(float(np.asarray(fusion["position"]) @ self.axis) * self.length_scale,
                    fusion["time"] * self.time_scale, "o", markerfacecolor="none", markeredgecolor="white",
                    markersize=8)
        ax.set_xlabel("position along the axis" + (f" ({self.length_unit})" if self.length_unit else ""))
        ax.set_ylabel("time" + (f" ({self.time_unit})" if self.time_unit else ""))
        ax.set_title("kymograph of the membrane radius (x: a cut, o: a fusion)", fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path


class Snapshots:
    """Keeps the membranes (positions and triangles of every cell) at the given steps."""

    name = "snapshots"

    def __init__(self, steps):
        self.steps = sorted({int(s) for s in steps})
        self.frames = []

    def __call__(self, system):
        if self.steps and system.step >= self.steps[0]:
            while self.steps and system.step >= self.steps[0]:
                self.steps.pop(0)
            self.frames.append((float(system.time), [(np.asarray(c.positions).copy(), np.asarray(c.mesh.triangles))
                                                      for c in system.cells]))

    def plot(self, path, view=(1.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), time_unit=None, time_scale=1.0):
        """The membranes at each kept time side by side, projected along ``view``, shaded by
        the triangles' orientation to the viewer (matplotlib PolyCollection)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection

        view = np.asarray(view, dtype=float) / np.linalg.norm(view)
        up = np.asarray(up, dtype=float)
        up = up - (up @ view) * view
        up /= np.linalg.norm(up)
        side = np.cross(up, view)
        count = max(len(self.frames), 1)
        fig, axes = plt.subplots(1, count, figsize=(1.6 * count + 1.0, 5.0), squeeze=False)
        everything = [x for _, cells in self.frames for x, _ in cells]
        if everything:
            allx = np.concatenate(everything)
            low, high = (allx @ side).min(), (allx @ side).max()
            bottom, top = (allx @ up).min(), (allx @ up).max()
        for ax, (time, cells) in zip(axes[0], self.frames):
            for x, triangles in cells:
                corners = x[triangles]
                normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
                facing = normal @ (-view)
                order = np.argsort(corners.mean(axis=1) @ (-view))  # far triangles first
                light = np.clip(facing / np.maximum(np.linalg.norm(normal, axis=1), 1e-300), 0, 1)
                polygons = np.stack([corners @ side, corners @ up], axis=-1)[order]
                colours = plt.cm.magma(0.25 + 0.7 * light[order])
                ax.add_collection(PolyCollection(polygons, facecolors=colours, edgecolors="none"))
            ax.set_xlim(low - 1, high + 1)
            ax.set_ylim(bottom - 1, top + 1)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_title(f"t = {time * time_scale:.4g}" + (f" {time_unit}" if time_unit else ""), fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path
