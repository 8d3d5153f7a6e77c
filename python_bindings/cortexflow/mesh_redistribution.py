"""Tangential redistribution of the cells' nodes during runs,
``system.mesh_redistribution = cf.MeshRedistribution(every=50, strength=0.5, passes=1)``.

The nodes of a cell are material points carried by the fluid. Where the material flows a long
way over the surface (an actively contracting cortex with little shear elasticity, a
proplatelet retracting towards its tether, a tank-treading drop) the triangles squash and shear
until the local parabolic fits fail, although the surface stays smooth. Every ``every`` steps of
``system.integrator.run`` each free node moves within the surface by ``strength`` times the
tangential part of the way to the centre of its one-ring (``passes`` sweeps), onto the quadric
fitted to its two-ring, so the shape changes at third order in the move; and each moved node
takes the reference position of the material it now sits on (barycentric interpolation in the
triangle it moved into), so the elastic energies and tensions stay those of the same material
state (core/membrane/mesh_redistribution.hpp; doc/membranes.md, "Mesh redistribution").

Nodes of a ``Tether``, of a ``TipForcePair`` and of ``cell.add_force`` stay where they are: those
interactions act on their material. Per-node tension arrays and directors of ``ActiveStress``
stay with the node index (on sliding nodes they follow the mesh, not the material); tension
profiles (callables) are evaluated again on the new reference. Volume and area targets stay.

Records: ``calls``, ``last`` (the summary of the last call: ``largest_move``, the worst triangle
quality before and after, ``kept_nodes``: moves undone because a triangle would have turned
over) and ``worst_quality`` (the lowest quality any call found before it moved). Time per step:
``system.timings()["mesh_redistribution"]``. Under MPI every rank holds every cell between
integrator chunks and moves the same nodes.
"""

import math
import numbers

__all__ = ["MeshRedistribution"]


class MeshRedistribution:
    """Moves the cells' nodes over their surfaces every ``every`` steps (module docstring)."""

    name = "mesh_redistribution"

    def __init__(self, every=50, strength=0.5, passes=1):
        if isinstance(every, bool) or not isinstance(every, numbers.Integral) or every < 1:
            raise ValueError(f"MeshRedistribution: every = {every!r} is not allowed; allowed: an integer >= 1 (steps)")
        if isinstance(strength, bool) or not isinstance(strength, numbers.Real) or not math.isfinite(strength) \
                or not 0 < strength <= 1:
            raise ValueError(f"MeshRedistribution: strength = {strength!r} is not allowed; allowed: 0 < strength <= 1 "
                             "(the fraction of the tangential move to the one-ring's centre)")
        if isinstance(passes, bool) or not isinstance(passes, numbers.Integral) or not 1 <= passes <= 100:
            raise ValueError(f"MeshRedistribution: passes = {passes!r} is not allowed; allowed: an integer from 1 "
                             "to 100")
        self.every = int(every)
        self.strength = float(strength)
        self.passes = int(passes)
        self.calls = 0
        self.last = None
        self.worst_quality = None

    @property
    def check_every(self):
        """The interval of the integrator's hook (``every``)."""
        return self.every

    def steps_to_next(self, step):
        """Steps from ``step`` to the next redistribution."""
        return self.every - step % self.every

    def __call__(self, system):
        """Redistributes the nodes of every cell now; returns the summary (``last``)."""
        summary = dict(system._core._redistribute_meshes(self.strength, self.passes))
        summary["step"] = int(system.step)
        self.calls += 1
        self.last = summary
        if summary["cells"]:
            before = float(summary["worst_quality_before"])
            self.worst_quality = before if self.worst_quality is None else min(self.worst_quality, before)
        return summary

    def state(self):
        """The records (for checkpoints): calls, last, worst_quality."""
        return {"calls": self.calls, "last": self.last, "worst_quality": self.worst_quality}

    def restore(self, state):
        """Takes the records of state()."""
        self.calls = int(state["calls"])
        self.last = state["last"]
        self.worst_quality = state["worst_quality"]

    def __repr__(self):
        return f"MeshRedistribution(every={self.every}, strength={self.strength!r}, passes={self.passes})"
