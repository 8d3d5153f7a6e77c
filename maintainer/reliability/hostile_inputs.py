"""A catalogue of hostile inputs to cortexflow, each run in its own subprocess and classified.

What it is: about 120 bad or hard inputs a hostile tester would try (NaN, inf, zero, negative,
wrong types and huge values for the LB fluid, the System, shapes, interactions and meshes;
damaged mesh files; impossible cell placements; misspelt, mistyped and incomplete scenes;
scenes ``run`` refuses that ``check`` must refuse too; output folders, checkpoints, reports,
read-only properties and signals). Each case runs in a fresh process with a 60 s timeout and is
classified automatically (doc/reliability.md says what the engine promises):

- ``refused``: a clear error - exit status 1 with ``cortexflow <cmd>: <message>`` on stderr, or
  a ValueError / RuntimeError / OSError / AttributeError caught in the snippet - whose message
  matches the case's regular expression (the parameter, key or file name), without a traceback;
- ``warned``: it ran, and a RuntimeWarning (or ``advice:`` line of ``cortexflow check``)
  matching the regular expression was printed;
- ``handled``: a hard but valid input worked as it should;
- ``silent``: accepted without a message although a refusal or warning is expected (or a hard
  input gave a wrong result without a message);
- ``unclear``: refused or warned, but the message does not match, or a traceback or pybind11
  signature dump was printed, or the exit status is not the documented one;
- ``crash``: killed by a signal, a timeout, or an exception of another type.

How to run it (from the repository root; about two minutes on two cores)::

    build/pycortexflow maintainer/reliability/hostile_inputs.py
    build/pycortexflow maintainer/reliability/hostile_inputs.py --json /tmp/hostile.json --only lb,scene
    build/pycortexflow maintainer/reliability/hostile_inputs.py --case lb_nan_viscosity

It prints a Markdown table (case, class, expected, outcome, message excerpt) and the tallies per
outcome and per class, writes the results as JSON to ``--json`` (default
/tmp/hostile_inputs.json) and always exits 0: it reports, it does not judge.

Python cases are snippets run by ``build/pycortexflow`` in a temporary folder; the wrapper
catches any exception and prints ``OUTCOME:<type>:<message>`` (and the type's MRO), or
``OUTCOME:ok``; warnings are recorded with ``warnings.catch_warnings(record=True)`` and printed
as ``WARNING:<category>:<message>``. A snippet calls ``wrong("...")`` when a hard input gave a
wrong result. CLI cases write a scene (and other files) into a temporary folder and call
``build/cortexflow check|run|plot``.
"""

import argparse
import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
PY = str(ROOT / "build" / "pycortexflow")
CF = str(ROOT / "build" / "cortexflow")
TIMEOUT = 60.0

OUTCOMES = ["refused", "warned", "handled", "silent", "unclear", "crash"]
ACCEPTED_ERRORS = ("ValueError", "RuntimeError", "OSError", "AttributeError")
SIGNATURE_DUMP = re.compile(r"incompatible function arguments|Invoked with:|The following argument types are "
                            r"supported|incompatible constructor arguments")

# ---------------------------------------------------------------------------------------------
# Scene building blocks (tiny: an 8^3 box, a 42-node cell, a few steps).

BOX = "[box]\nsize = [8, 8, 8]\n"
FLUID = "[fluid]\nviscosity = 0.1666\n"
CELL = ('[[cells]]\nposition = [4, 4, 4]\nmesh = { type = "icosphere", radius = 2.0, subdivisions = 1 }\n'
        'interactions = [ { type = "neo_hookean", shear_modulus = 1e-3 } ]\n')
RUN = "[run]\nsteps = 5\n"
CHECKPOINT = "[output.checkpoint]\nevery = 5\n"


def scene(*parts):
    return "".join(p if p.endswith("\n") else p + "\n" for p in parts)


GOOD = scene(BOX, FLUID, CELL, RUN)
GOOD_CKPT = scene(BOX, FLUID, CELL, RUN, CHECKPOINT)
# A scene that runs for a long time (for the signals): about 10^7 steps of an 8^3 lattice.
LONG = scene(BOX, FLUID, CELL, "[run]\nsteps = 10000000\ncheck_every = 100\n")
LONG_NO_FLUID = scene(BOX, CELL.replace('shear_modulus = 1e-3 }', 'shear_modulus = 1e-3 }, '
                                        '{ type = "volume_conservation", modulus = 0.1 }'),
                      'reference = { type = "icosphere", radius = 1.9, subdivisions = 1 }\n',
                      "[run]\nsteps = 100000000\nforce_tolerance = 1e-300\n")


def cell_scene(*cells, box="[box]\nsize = [8, 8, 8]\n", extra=""):
    """A scene with the given [[cells]] tables (strings of their body)."""
    text = box + FLUID
    for body in cells:
        text += "[[cells]]\n" + body.strip() + "\n"
    return text + extra + RUN


# ---------------------------------------------------------------------------------------------
# Mesh files (closed, open and broken surfaces) written by the cases.

def _off(vertices, faces):
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(repr(float(c)) for c in v) for v in vertices]
    lines += ["3 " + " ".join(str(i) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


OCTA_V = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
OCTA_F = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]


def _shifted(vertices, dx):
    return [(x + dx, y, z) for x, y, z in vertices]


OCTAHEDRON = _off(OCTA_V, OCTA_F)
TWO_OCTAHEDRA = _off(OCTA_V + _shifted(OCTA_V, 3.0), OCTA_F + [tuple(i + 6 for i in f) for f in OCTA_F])
# Two octahedra sharing vertex 0 of the first (the second's vertex 1 is merged into it): a bow-tie.
_second = [v for k, v in enumerate(_shifted(OCTA_V, 2.0)) if k != 1]


def _bowtie_faces():
    mapping = {0: 6, 1: 0, 2: 7, 3: 8, 4: 9, 5: 10}
    return OCTA_F + [tuple(mapping[i] for i in f) for f in OCTA_F]


BOWTIE = _off(OCTA_V + _second, _bowtie_faces())
OPEN_OCTAHEDRON = _off(OCTA_V, OCTA_F[:-1])
FLIPPED_FACE = _off(OCTA_V, OCTA_F[:-1] + [tuple(reversed(OCTA_F[-1]))])
NAN_VERTEX = OCTAHEDRON.replace("0.0 0.0 1.0", "nan 0.0 1.0", 1)
BAD_INDEX = _off(OCTA_V, OCTA_F[:-1] + [(0, 3, 17)])
UNUSED_VERTEX = _off(OCTA_V + [(0.3, 0.2, 0.1)], OCTA_F)  # a vertex no triangle uses
DUPLICATE_VERTEX = _off(OCTA_V + [(1, 0, 0)], OCTA_F[:3] + [(3, 6, 4)] + OCTA_F[4:])  # vertex 0 twice


# ---------------------------------------------------------------------------------------------
# The cases.

CASES = []


def _add(case):
    if any(c["name"] == case["name"] for c in CASES):
        raise SystemExit(f"hostile_inputs.py: duplicate case name {case['name']!r}")
    CASES.append(case)


def py(name, cls, expect, pattern, body, files=None, note=""):
    """A Python snippet (``cf``, ``np``, ``wrong``, ``box8``, ``ico`` are defined for it)."""
    _add(dict(name=name, cls=cls, expect=expect, pattern=pattern, kind="py", body=body.strip("\n"),
              files=files or {}, note=note))


def cli(name, cls, expect, pattern, argv, files=None, setup=(), post=None, note=""):
    """``cortexflow <argv>`` in a folder holding ``files``, after the ``setup`` commands
    (argument lists for cortexflow, or ("py", code) for pycortexflow -c). ``post(folder)`` returns
    None when a handled case left the right result, else what is wrong."""
    _add(dict(name=name, cls=cls, expect=expect, pattern=pattern, kind="cli", argv=list(argv), files=files or {},
              setup=list(setup), post=post, note=note))


def both(name, pattern, text, files=None, note=""):
    """A scene that ``run`` refuses (or fails on at step 0): ``check`` must refuse it too."""
    files = dict(files or {})
    files["scene.toml"] = text
    _add(dict(name=name, cls="check_vs_run", expect="refused", pattern=pattern, kind="both", files=files, note=note))


def custom(name, cls, expect, pattern, function, files=None, note=""):
    _add(dict(name=name, cls=cls, expect=expect, pattern=pattern, kind="custom", function=function,
              files=files or {}, note=note))


def check_scene(name, cls, expect, pattern, text, files=None, note=""):
    files = dict(files or {})
    files["scene.toml"] = text
    cli(name, cls, expect, pattern, ["check", "scene.toml"], files=files, note=note)


# --- LB parameters ---------------------------------------------------------------------------

for keyword, value, tag in [("kinematic_viscosity", "float('nan')", "nan"), ("kinematic_viscosity", "-0.1", "negative"),
                            ("kinematic_viscosity", "0.0", "zero"), ("kinematic_viscosity", "'0.1'", "string"),
                            ("agrid", "0.0", "zero"), ("agrid", "float('inf')", "inf"), ("agrid", "-1.0", "negative"),
                            ("tau", "-1.0", "negative"), ("tau", "float('nan')", "nan"),
                            ("density", "float('nan')", "nan"), ("density", "0.0", "zero"), ("density", "True", "bool"),
                            ("kT", "-1.0", "negative"), ("kT", "float('nan')", "nan"), ("kT", "float('inf')", "inf"),
                            ("magic_parameter", "0.0", "zero"), ("magic_parameter", "-0.1", "negative"),
                            ("magic_parameter", "float('inf')", "inf"),
                            ("ext_force_density", "(float('nan'), 0, 0)", "nan"),
                            ("ext_force_density", "(0, float('inf'), 0)", "inf"), ("ext_force_density", "'x'", "string"),
                            ("ext_force_density", "(1e-3, 0)", "two"),
                            ("collision", "'lbgk'", "unknown"), ("collision", "3", "int"),
                            ("precision", "'half'", "unknown"), ("seed", "-5", "negative"), ("seed", "1.5", "float"),
                            ("gamma_shear", "1.5", "outside"), ("gamma_bulk", "float('nan')", "nan"),
                            ("gamma_even", "-2.0", "outside")]:
    mrt = ", collision='mrt'" if keyword.startswith("gamma") else ""
    py(f"lb_{keyword}_{tag}", "lb", "refused", keyword,
       f"cf.LBFluid({keyword}={value}{mrt})")

py("lb_gamma_odd_with_trt", "lb", "refused", "gamma_odd",
   "cf.LBFluid(gamma_odd=0.5)  # an MRT parameter with the default TRT collision: ignored silently?")
py("lb_viscosity_misspelt", "lb", "refused", r"viscosity.*kinematic_viscosity", "cf.LBFluid(viscosity=0.1)")
py("lb_single_tiny_body_force", "lb", "refused", r"single|precision|ext_force_density",
   "cf.LBFluid(precision='single', ext_force_density=(1e-9, 0, 0))")
py("lb_single_tiny_body_force_setter", "lb", "refused", r"single|precision|ext_force_density",
   "lb = cf.LBFluid(precision='single')\nlb.ext_force_density = (1e-9, 0, 0)")
py("lb_single_small_body_force", "lb", "warned", r"single|precision",
   "cf.LBFluid(precision='single', ext_force_density=(1e-6, 0, 0))")
py("lb_single_tiny_body_force_large_tau", "lb", "refused", r"single|precision|ext_force_density",
   "lb = cf.LBFluid(precision='single', tau=0.01, kinematic_viscosity=0.1666/0.01*0.01, "
   "ext_force_density=(1e-5, 0, 0))  # f tau^2 = 1e-9")
py("lb_huge_kT", "lb", "refused", r"kT.*Mach", "cf.LBFluid(kT=10.0, collision='mrt')")
py("lb_warm_kT", "lb", "warned", r"kT|Mach", "cf.LBFluid(kT=0.005, collision='mrt')")
py("lb_kT_low_density", "lb", "refused", r"kT.*Mach", "cf.LBFluid(kT=1e-4, density=1e-4, collision='mrt')")
py("lb_kT_with_trt", "lb", "refused", r"kT.*(trt|mrt)", "cf.LBFluid(kT=1e-5)")
py("lb_relaxation_near_half", "lb", "warned", r"relaxation time", "cf.LBFluid(kinematic_viscosity=0.001)")
py("lb_relaxation_near_half_bgk_run", "lb", "warned", r"relaxation time|BGK",
   "s = box8()\ns.lb = cf.LBFluid(kinematic_viscosity=1e-4, collision='bgk')\ns.integrator.run(2)")
py("lb_relaxation_large", "lb", "warned", r"relaxation time", "cf.LBFluid(kinematic_viscosity=2.0)")
py("lb_relaxation_huge", "lb", "refused", r"relaxation|kinematic_viscosity", "cf.LBFluid(kinematic_viscosity=1000.0)")
py("lb_viscosity_1e300", "lb", "refused", r"relaxation|kinematic_viscosity", "cf.LBFluid(kinematic_viscosity=1e300)")
py("lb_lattice_too_large", "lb", "refused", r"memory|lattice|agrid",
   "s = cf.System(box_l=[4096, 4096, 4096], time_step=1.0)\ns.lb = cf.LBFluid(kinematic_viscosity=0.1666)")
py("lb_agrid_not_dividing_box", "lb", "refused", r"agrid|divid",
   "s = box8()\ns.lb = cf.LBFluid(agrid=3.0, kinematic_viscosity=0.1666)")
py("lb_tau_not_time_step", "lb", "refused", r"tau|time_step",
   "s = box8()\ns.lb = cf.LBFluid(tau=0.5, kinematic_viscosity=0.1666)")
py("lb_ext_force_setter_nan", "lb", "refused", r"ext_force_density",
   "lb = cf.LBFluid()\nlb.ext_force_density = (float('nan'), 0, 0)")
py("lb_velocity_nan_assigned", "lb", "refused", r"velocity",
   "s = box8()\ns.lb = cf.LBFluid()\ns.lb.velocity = (float('nan'), 0, 0)")
py("lb_huge_density_runs", "lb", "handled", None, """
u = []
for rho in (1.0, 1e200):  # the same flow in units where the density is 1e200
    s = box8()
    s.lb = cf.LBFluid(density=rho, kinematic_viscosity=0.1666, ext_force_density=(1e-6 * rho, 0, 0))
    s.integrator.run(3)
    u.append(s.lb.velocity[..., 0].mean())
if not np.all(np.isfinite(u)) or abs(u[1] / u[0] - 1) > 1e-6:
    wrong(f"mean velocity {u[1]!r} at density 1e200, {u[0]!r} at density 1")
""")

# --- System ----------------------------------------------------------------------------------

for tag, kwargs, pattern in [("box_zero", "box_l=[8, 8, 0], time_step=1.0", "box_l"),
                             ("box_negative", "box_l=[8, -8, 8], time_step=1.0", "box_l"),
                             ("box_nan", "box_l=[8, 8, float('nan')], time_step=1.0", "box_l"),
                             ("box_inf", "box_l=[8, 8, float('inf')], time_step=1.0", "box_l"),
                             ("box_two_numbers", "box_l=[8, 8], time_step=1.0", "box_l"),
                             ("box_string", "box_l='888', time_step=1.0", "box_l"),
                             ("time_step_zero", "box_l=[8, 8, 8], time_step=0.0", "time_step"),
                             ("time_step_nan", "box_l=[8, 8, 8], time_step=float('nan')", "time_step"),
                             ("time_step_negative", "box_l=[8, 8, 8], time_step=-1.0", "time_step"),
                             ("time_step_string", "box_l=[8, 8, 8], time_step='1'", "time_step"),
                             ("periodic_no", "box_l=[8, 8, 8], time_step=1.0, periodic='no'", "periodic"),
                             ("periodic_ints", "box_l=[8, 8, 8], time_step=1.0, periodic=(1, 0, 1)", "periodic"),
                             ("periodic_two", "box_l=[8, 8, 8], time_step=1.0, periodic=(True, True)", "periodic"),
                             ("seed_negative", "box_l=[8, 8, 8], time_step=1.0, seed=-1", "seed"),
                             ("seed_2_64", "box_l=[8, 8, 8], time_step=1.0, seed=2**64", "seed"),
                             ("seed_float", "box_l=[8, 8, 8], time_step=1.0, seed=1.0", "seed"),
                             ("seed_bool", "box_l=[8, 8, 8], time_step=1.0, seed=True", "seed"),
                             ("unknown_keyword", "box_l=[8, 8, 8], time_step=1.0, perodic=(True,) * 3",
                              "perodic")]:
    py(f"system_{tag}", "system", "refused", pattern, f"cf.System({kwargs})")

py("system_periodic_numpy_bools", "system", "handled", None, """
s = cf.System(box_l=[8, 8, 8], time_step=1.0, periodic=np.array([True, False, True]))
if tuple(s.periodic) != (True, False, True):
    wrong(f"periodic {tuple(s.periodic)}")
""")
py("system_box_l_numpy_ints", "system", "handled", None, """
s = cf.System(box_l=np.array([8, 8, 8], dtype=np.int64), time_step=np.float32(1.0), seed=np.uint64(7))
if list(s.box_l) != [8.0, 8.0, 8.0] or s.seed != 7:
    wrong(f"box_l {list(s.box_l)}, seed {s.seed}")
""")
py("system_lb_assigned_string", "system", "refused", r"lb", "s = box8()\ns.lb = 'fluid'")

# --- Shapes and interactions -----------------------------------------------------------------

for tag, call, pattern in [
        ("wall_zero_normal", "cf.shapes.Wall(normal=(0, 0, 0), dist=1.0)", "normal"),
        ("wall_nan_normal", "cf.shapes.Wall(normal=(float('nan'), 0, 1), dist=0.0)", "normal"),
        ("wall_inf_dist", "cf.shapes.Wall(normal=(0, 1, 0), dist=float('inf'))", "dist"),
        ("wall_unknown_keyword", "cf.shapes.Wall(normal=(0, 1, 0), dist=1.0, velocity=(1, 0, 0))", "velocity"),
        ("wall_positional", "cf.shapes.Wall((0, 1, 0), 1.0)", r"keyword|positional"),
        ("pipe_negative_radius", "cf.shapes.Pipe(center=(4, 4, 4), axis=(0, 0, 1), radius=-1.0)", "radius"),
        ("pipe_zero_axis", "cf.shapes.Pipe(center=(4, 4, 4), axis=(0, 0, 0), radius=3.0)", "axis"),
        ("sphere_zero_radius", "cf.shapes.Sphere(center=(4, 4, 4), radius=0.0)", "radius"),
        ("box_inverted", "cf.shapes.Box(lower=(5, 5, 5), upper=(1, 1, 1))", r"lower|upper"),
        ("cylinder_negative_length", "cf.shapes.Cylinder(center=(4, 4, 4), axis=(0, 0, 1), radius=1.0, length=-2.0)",
         "length"),
        ("bifurcation_angle_400", "cf.shapes.Bifurcation(center=(4, 4, 4), axis=(1, 0, 0), spread=(0, 1, 0), "
         "parent_radius=2, daughter_radius=1, angle=400, parent_length=4, daughter_length=4)", "angle"),
        ("bifurcation_spread_parallel", "cf.shapes.Bifurcation(center=(4, 4, 4), axis=(1, 0, 0), spread=(2, 0, 0), "
         "parent_radius=2, daughter_radius=1, angle=60, parent_length=4, daughter_length=4)", "spread"),
        ("union_empty", "cf.shapes.Union(shapes=[])", "shapes"),
        ("union_of_numbers", "cf.shapes.Union(shapes=[1, 2])", "shapes"),
        ("difference_none", "cf.shapes.Difference(a=None, b=cf.shapes.Sphere(center=(0, 0, 0), radius=1))", r"\ba\b"),
        ("neo_hookean_zero", "cf.interactions.NeoHookean(shear_modulus=0.0)", "shear_modulus"),
        ("neo_hookean_nan", "cf.interactions.NeoHookean(shear_modulus=float('nan'))", "shear_modulus"),
        ("neo_hookean_method", "cf.interactions.NeoHookean(shear_modulus=1e-3, method='fem')", "method"),
        ("skalak_negative_c", "cf.interactions.Skalak(shear_modulus=1e-3, area_dilation=-1.0)", "area_dilation"),
        ("helfrich_inf", "cf.interactions.HelfrichBending(bending_modulus=float('inf'))", "bending_modulus"),
        ("helfrich_method", "cf.interactions.HelfrichBending(bending_modulus=1e-3, method='Juelicher')", "method"),
        ("volume_zero", "cf.interactions.VolumeConservation(modulus=0.0)", "modulus"),
        ("area_negative", "cf.interactions.AreaConservation(global_modulus=-1.0)", "global_modulus"),
        ("active_nan", "cf.interactions.ActiveStress(tension=float('nan'))", "tension"),
        ("active_axial_no_axis", "cf.interactions.ActiveStress(axial=1e-3)", r"azimuthal|axis"),
        ("active_anisotropic_no_axis", "cf.interactions.ActiveStress(axial=1e-3, azimuthal=1e-3)", r"axis|director"),
        ("active_fit_order_3", "cf.interactions.ActiveStress(tension=1e-3, fit_order=3)", "fit_order"),
        ("active_nothing", "cf.interactions.ActiveStress()", r"tension|axial"),
        ("repulsion_negative", "cf.interactions.SoftRepulsion(strength=-1.0, cutoff=1.0)", "strength"),
]:
    py(f"shape_{tag}" if not tag.split("_")[0] in ("neo", "skalak", "helfrich", "volume", "area", "active",
                                                    "repulsion") else f"interaction_{tag}",
       "shapes_interactions", "refused", pattern, call)

py("interaction_repulsion_cutoff_beyond_half_box", "shapes_interactions", "refused", r"cutoff",
   "s = box8()\ns.repulsion = cf.interactions.SoftRepulsion(strength=1e-3, cutoff=5.0)")
py("interaction_cell_add_string", "shapes_interactions", "refused", r"interaction",
   "s = box8()\nc = s.cells.add(ico(), position=(4, 4, 4))\nc.add('neo_hookean')")
py("shape_boundary_velocity_nan", "shapes_interactions", "refused", r"velocity",
   "s = box8()\ns.lb = cf.LBFluid()\n"
   "s.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0), velocity=(float('nan'), 0, 0))")
py("shape_boundary_after_run", "shapes_interactions", "warned", r"add_boundary",
   "s = box8()\ns.lb = cf.LBFluid(ext_force_density=(1e-4, 0, 0))\ns.integrator.run(3)\n"
   "s.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))")

# --- Meshes ----------------------------------------------------------------------------------

for tag, call, pattern in [
        ("icosphere_zero_radius", "cf.meshes.icosphere(radius=0.0)", "radius"),
        ("icosphere_nan_radius", "cf.meshes.icosphere(radius=float('nan'))", "radius"),
        ("icosphere_negative_subdivisions", "cf.meshes.icosphere(radius=1.0, subdivisions=-1)", "subdivisions"),
        ("icosphere_huge_subdivisions", "cf.meshes.icosphere(radius=1.0, subdivisions=20)", "subdivisions"),
        ("icosphere_fractional_subdivisions", "cf.meshes.icosphere(radius=1.0, subdivisions=2.5)", "subdivisions"),
        ("spheroid_negative_axis", "cf.meshes.spheroid(a=1.0, b=1.0, c=-1.0)", r"\bc\b"),
        ("rbc_inf_diameter", "cf.meshes.red_blood_cell(diameter=float('inf'))", "diameter"),
        ("platelet_zero_aspect", "cf.meshes.platelet(diameter=3.0, aspect_ratio=0.0)", "aspect_ratio"),
        ("capped_tube_resolution_2", "cf.meshes.capped_tube(radius=1.0, length=4.0, resolution=2)", "resolution"),
        ("capped_tube_negative_length", "cf.meshes.capped_tube(radius=1.0, length=-4.0)", "length"),
        ("periodic_tube_perturbation_1_5", "cf.meshes.periodic_tube(radius=1.0, length=8.0, perturbation=1.5)",
         "perturbation"),
        ("periodic_tube_mode_0", "cf.meshes.periodic_tube(radius=1.0, length=8.0, perturbation=0.1, mode=0)", "mode"),
        ("unknown_keyword", "cf.meshes.icosphere(r=1.0)", r"\br\b.*radius"),
]:
    py(f"mesh_{tag}", "meshes", "refused", pattern, call)

MESH_FILES = [
    ("empty_off", "empty.off", "", "refused", r"empty\.off"),
    ("garbage_off", "garbage.off", "this is not a mesh\n1 2 3\n", "refused", r"garbage\.off"),
    ("binary_stl", "binary.stl", bytes(range(256)) * 4, "refused", r"binary\.stl"),
    ("unknown_suffix", "mesh.xyz", OCTAHEDRON, "refused", r"mesh\.xyz|suffix|format"),
    ("directory", "folder.off", None, "refused", r"folder\.off"),
    ("missing", "missing.off", "MISSING", "refused", r"missing\.off"),
    ("two_spheres", "two.off", TWO_OCTAHEDRA, "refused", r"two\.off.*(component|connected|separate|pieces)"),
    ("bowtie_vertex", "bowtie.off", BOWTIE, "refused", r"bowtie\.off.*(manifold|vertex|bow)"),
    ("open_surface", "open.off", OPEN_OCTAHEDRON, "refused", r"open\.off.*(open|closed|boundary|edge)"),
    ("flipped_face", "flipped.off", FLIPPED_FACE, "refused", r"flipped\.off.*(orient|reorient)"),
    ("nan_vertex", "nan.off", NAN_VERTEX, "refused", r"nan\.off.*(nan|finite)"),
    ("index_out_of_range", "index.off", BAD_INDEX, "refused", r"index\.off.*(index|17|range)"),
    ("unused_vertex", "unused.off", UNUSED_VERTEX, "refused", r"unused\.off.*(unused|vertex|vertices)"),
]
for tag, filename, content, expect, pattern in MESH_FILES:
    files = {} if content in (None, "MISSING") else {filename: content}
    prep = f"os.mkdir({filename!r})\n" if content is None else ""
    py(f"meshfile_{tag}", "meshes", expect, pattern, prep + f"cf.meshes.read({filename!r})", files=files)
py("meshfile_duplicate_vertex", "meshes", "handled", None, """
m = cf.meshes.read('duplicate.off')
if m.vertex_count != 6:
    wrong(f"{m.vertex_count} vertices: the duplicate of vertex 0 was not merged")
""", files={"duplicate.off": DUPLICATE_VERTEX})
py("meshfile_flipped_face_reorient", "meshes", "handled", None, """
m = cf.meshes.read('flipped.off', reorient=True)
s = cf.System(box_l=[8, 8, 8], time_step=1.0)
c = s.cells.add(m, position=(4, 4, 4))
if not abs(c.volume() - 4.0 / 3.0) < 1e-9:
    wrong(f"volume {c.volume()!r}, expected 4/3")
""", files={"flipped.off": FLIPPED_FACE})
cli("meshfile_open_surface_in_scene", "meshes", "refused", r"open\.off",
    ["check", "scene.toml"], files={"open.off": OPEN_OCTAHEDRON, "scene.toml": cell_scene(
        'position = [4, 4, 4]\nmesh = { type = "file", path = "open.off", scale = 2.0 }\n'
        'interactions = [ { type = "neo_hookean", shear_modulus = 1e-3 } ]')})
cli("meshfile_two_spheres_in_scene", "meshes", "refused", r"two\.off",
    ["check", "scene.toml"], files={"two.off": TWO_OCTAHEDRA, "scene.toml": cell_scene(
        'position = [2, 4, 4]\nmesh = { type = "file", path = "two.off" }\n'
        'interactions = [ { type = "neo_hookean", shear_modulus = 1e-3 } ]')})
cli("meshfile_scale_zero_in_scene", "meshes", "refused", r"scale",
    ["check", "scene.toml"], files={"octa.off": OCTAHEDRON, "scene.toml": cell_scene(
        'position = [4, 4, 4]\nmesh = { type = "file", path = "octa.off", scale = 0.0 }\n'
        'interactions = [ { type = "neo_hookean", shear_modulus = 1e-3 } ]')})

# --- Cell placement --------------------------------------------------------------------------

NH = 'interactions = [ { type = "neo_hookean", shear_modulus = 1e-3 } ]'
py("cell_outside_closed_axis", "cell_placement", "refused", r"outside|position|box",
   "s = cf.System(box_l=[8, 8, 8], time_step=1.0, periodic=(True, False, True))\n"
   "s.cells.add(ico(), position=(4, -5, 4))")
py("cell_position_nan", "cell_placement", "refused", r"position",
   "s = box8()\ns.cells.add(ico(), position=(4, float('nan'), 4))")
py("cell_bigger_than_periodic_box", "cell_placement", "refused", r"periodic|image|box|longer",
   "s = box8()\ns.cells.add(ico(r=5.0), position=(4, 4, 4))")
py("cell_near_its_image", "cell_placement", "warned", r"image|box",
   "s = cf.System(box_l=[10, 10, 10], time_step=1.0)\ns.cells.add(ico(r=3.2), position=(5, 5, 5))")
py("cell_overlapping_at_first_run", "cell_placement", "refused", r"overlap|cell",
   "s = box8()\ns.lb = cf.LBFluid()\nfor x in (3.5, 4.5):\n"
   "    c = s.cells.add(ico(r=1.5), position=(x, 4, 4))\n"
   "    c.add(cf.interactions.NeoHookean(shear_modulus=1e-3))\ns.integrator.run(1)")
py("cell_overlapping_across_periodic_face", "cell_placement", "refused", r"overlap|periodic|image",
   "s = cf.System(box_l=[12, 8, 8], time_step=1.0)\ns.lb = cf.LBFluid()\nfor x in (1.0, 11.0):\n"
   "    c = s.cells.add(ico(r=1.5), position=(x, 4, 4))\n"
   "    c.add(cf.interactions.NeoHookean(shear_modulus=1e-3))\ns.integrator.run(1)")
py("cell_in_a_wall", "cell_placement", "refused", r"boundary|wall|solid",
   "s = cf.System(box_l=[8, 8, 8], time_step=1.0, periodic=(True, False, True))\ns.lb = cf.LBFluid()\n"
   "s.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=3.0))\n"
   "c = s.cells.add(ico(), position=(4, 4, 4))\nc.add(cf.interactions.NeoHookean(shear_modulus=1e-3))\n"
   "s.integrator.run(1)")
py("cell_periodic_tube_wrong_length", "cell_placement", "refused", r"length|period",
   "s = box8()\ns.cells.add(cf.meshes.periodic_tube(radius=2.0, length=6.0, resolution=12), position=(4, 4, 4))")
py("cell_periodic_tube_closed_axis", "cell_placement", "refused", r"periodic|axis",
   "s = cf.System(box_l=[8, 8, 8], time_step=1.0, periodic=(True, True, False))\n"
   "s.cells.add(cf.meshes.periodic_tube(radius=2.0, length=8.0, resolution=12), position=(4, 4, 4))")
py("cell_rotation_not_orthonormal", "cell_placement", "refused", r"rotation",
   "s = box8()\ns.cells.add(ico(), position=(4, 4, 4), rotation=[[2, 0, 0], [0, 1, 0], [0, 0, 1]])")
py("cell_rotation_reflection", "cell_placement", "refused", r"rotation",
   "s = box8()\ns.cells.add(ico(), position=(4, 4, 4), rotation=[[-1, 0, 0], [0, 1, 0], [0, 0, 1]])")
py("cell_reference_other_topology", "cell_placement", "refused", r"reference",
   "s = box8()\ns.cells.add(ico(), position=(4, 4, 4), reference=ico(n=2))")
py("cell_tube_rotated_off_axis", "cell_placement", "refused", r"periodic|tube|axis|rotation",
   "s = box8()\nr = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]\n"
   "s.cells.add(cf.meshes.periodic_tube(radius=2.0, length=8.0, resolution=12), position=(4, 4, 4), rotation=r)")
py("cell_added_after_run_overlapping", "cell_placement", "refused", r"overlap|cell",
   "s = box8()\ns.lb = cf.LBFluid()\nc = s.cells.add(ico(r=1.5), position=(4, 4, 4))\n"
   "c.add(cf.interactions.NeoHookean(shear_modulus=1e-3))\ns.integrator.run(1)\n"
   "d = s.cells.add(ico(r=1.5), position=(4.5, 4, 4))\nd.add(cf.interactions.NeoHookean(shear_modulus=1e-3))\n"
   "s.integrator.run(1)")

# --- Scenes ----------------------------------------------------------------------------------

check_scene("scene_misspelt_key", "scenes", "refused", r"viscosty.*viscosity",
            GOOD.replace("viscosity = 0.1666", "viscosty = 0.1666"))
check_scene("scene_misspelt_table", "scenes", "refused", r"fluidd|fluid",
            GOOD.replace("[fluid]", "[fluidd]"))
check_scene("scene_misspelt_nested_key", "scenes", "refused", r"shear_modulas|shear_modulus",
            GOOD.replace("shear_modulus = 1e-3", "shear_modulas = 1e-3"))
check_scene("scene_size_string", "scenes", "refused", r"size", GOOD.replace("size = [8, 8, 8]", 'size = "8"'))
check_scene("scene_periodic_string", "scenes", "refused", r"periodic",
            GOOD.replace("size = [8, 8, 8]", 'size = [8, 8, 8]\nperiodic = "yes"'))
check_scene("scene_steps_float", "scenes", "refused", r"steps", GOOD.replace("steps = 5", "steps = 5.5"))
check_scene("scene_steps_negative", "scenes", "refused", r"steps", GOOD.replace("steps = 5", "steps = -5"))
check_scene("scene_missing_box", "scenes", "refused", r"box", GOOD.replace(BOX, ""))
check_scene("scene_missing_run", "scenes", "refused", r"\brun\b", GOOD.replace(RUN, ""))
check_scene("scene_missing_mesh", "scenes", "refused", r"mesh",
            GOOD.replace('mesh = { type = "icosphere", radius = 2.0, subdivisions = 1 }\n', ""))
check_scene("scene_nan_viscosity", "scenes", "refused", r"viscosity",
            GOOD.replace("viscosity = 0.1666", "viscosity = nan"))
check_scene("scene_inf_position", "scenes", "refused", r"position",
            GOOD.replace("position = [4, 4, 4]", "position = [4, inf, 4]"))
check_scene("scene_nan_body_force", "scenes", "refused", r"body_force",
            GOOD.replace("viscosity = 0.1666", "viscosity = 0.1666\nbody_force = [0, nan, 0]"))
check_scene("scene_units_tau", "scenes", "refused", r"tau.*relaxation_time",
            '[units]\ndx = "1 um"\ndensity = "1025 kg/m^3"\nviscosity = "1.2 mPa s"\ntau = 1.0\n'
            + GOOD)
check_scene("scene_unknown_unit", "scenes", "refused", r"furlong|unit",
            '[units]\nlength = "1 um"\ntime = "1 us"\nmass = "1e-15 kg"\n'
            + GOOD.replace("size = [8, 8, 8]", 'size = ["8 furlong", "8 um", "8 um"]'))
check_scene("scene_wrong_dimension", "scenes", "refused", r"size|length|dimension|unit",
            '[units]\nlength = "1 um"\ntime = "1 us"\nmass = "1e-15 kg"\n'
            + GOOD.replace("size = [8, 8, 8]", 'size = ["8 s", "8 um", "8 um"]'))
check_scene("scene_type_not_string", "scenes", "refused", r"type",
            GOOD.replace('type = "icosphere"', "type = 3"))
check_scene("scene_mesh_type_unknown", "scenes", "refused", r"icosahedron.*icosphere",
            GOOD.replace('type = "icosphere"', 'type = "icosahedron"'))
check_scene("scene_stop_missing_cell", "scenes", "refused", r"cell",
            GOOD + "[stop.neck_radius]\ncell = 3\nminimum = 0.5\n")
check_scene("scene_missing_observable_module", "scenes", "refused", r"nosuchmodule",
            GOOD + '[observables]\nfunctions = ["nosuchmodule:volume"]\n')
check_scene("scene_missing_observable_function", "scenes", "refused", r"nosuchfunction",
            GOOD + '[observables]\nfunctions = ["myobs:nosuchfunction"]\n',
            files={"myobs.py": "def volume(system):\n    return 1.0\n"})
check_scene("scene_missing_stop_module", "scenes", "refused", r"nostopmodule",
            GOOD + '[stop.condition]\nfunction = "nostopmodule:stop"\n')
check_scene("scene_malformed_toml", "scenes", "refused", r"TOML|line",
            GOOD.replace("[run]", "[run"))
check_scene("scene_empty_file", "scenes", "refused", r"box|run", "")
check_scene("scene_binary_file", "scenes", "refused", r"scene\.toml", bytes(range(256)))
check_scene("scene_utf8_bom", "scenes", "handled", None, "\ufeff" + GOOD,
            note="a scene saved by an editor that writes a byte-order mark")
check_scene("scene_agrid_not_dividing_box", "scenes", "refused", r"agrid",
            GOOD.replace("viscosity = 0.1666", "viscosity = 0.1666\nagrid = 3.0"))
check_scene("scene_inlet_on_periodic_face", "scenes", "refused", r"face|periodic|inlet",
            GOOD + '[[inlets]]\nface = "x-"\nvelocity = [0.01, 0, 0]\n')
check_scene("scene_tension_file_wrong_length", "scenes", "refused", r"t\.npy|length|node",
            GOOD.replace('{ type = "neo_hookean", shear_modulus = 1e-3 }',
                         '{ type = "neo_hookean", shear_modulus = 1e-3 }, { type = "active_stress", tension = "t.npy" }'),
            files={"t.npy": "NPY:7"})
check_scene("scene_rotation_not_orthonormal", "scenes", "refused", r"rotation",
            GOOD.replace("position = [4, 4, 4]", "position = [4, 4, 4]\nrotation = [[1, 1, 0], [0, 1, 0], [0, 0, 1]]"))
check_scene("scene_mask_wrong_shape", "scenes", "refused", r"mask\.npy|shape",
            GOOD + '[[boundaries]]\ntype = "mask"\npath = "mask.npy"\n', files={"mask.npy": "NPYBOOL:4,4,4"})
check_scene("scene_mach_at_expected_velocity", "scenes", "warned", r"Mach",
            GOOD.replace("viscosity = 0.1666", "viscosity = 0.1666\nbody_force = [1e-3, 0, 0]")
            .replace("steps = 5", "steps = 1000"))
check_scene("scene_huge_kT", "scenes", "refused", r"kT",
            GOOD.replace("viscosity = 0.1666", 'viscosity = 0.1666\ncollision = "mrt"\nkT = 10.0'))
cli("scene_is_a_directory", "scenes", "refused", r"scene\.toml|folder", ["check", "scene.toml"],
    setup=[("py", "import os; os.mkdir('scene.toml')")])
cli("scene_missing_file", "scenes", "refused", r"nothere\.toml", ["check", "nothere.toml"])

# --- check vs run: what run refuses (or fails on at step 0), check must refuse ---------------

both("both_overlapping_cells", r"overlap|cell", cell_scene(
    f"position = [3.5, 4, 4]\nmesh = {{ type = \"icosphere\", radius = 1.5, subdivisions = 1 }}\n{NH}",
    f"position = [4.5, 4, 4]\nmesh = {{ type = \"icosphere\", radius = 1.5, subdivisions = 1 }}\n{NH}"))
both("both_cell_in_wall", r"wall|boundary|solid", cell_scene(
    f"position = [4, 4, 4]\nmesh = {{ type = \"icosphere\", radius = 2.0, subdivisions = 1 }}\n{NH}",
    box="[box]\nsize = [8, 8, 8]\nperiodic = [true, false, true]\n"
        '[[boundaries]]\ntype = "wall"\nnormal = [0, 1, 0]\ndist = 3.0\n'))
both("both_observable_raises", r"boom|observables", GOOD + '[observables]\nfunctions = ["obs:boom"]\n',
     files={"obs.py": "def boom(system):\n    raise ZeroDivisionError('boom')\n"})
both("both_observable_returns_string", r"text|observables", GOOD + '[observables]\nfunctions = ["obs:text"]\n',
     files={"obs.py": "def text(system):\n    return 'not a number'\n"})
both("both_stop_condition_raises", r"halt|stop", GOOD + '[stop.condition]\nfunction = "stops:halt"\n',
     files={"stops.py": "def halt(system):\n    raise KeyError('halt')\n"})
both("both_stop_condition_not_callable", r"notcallable|stop", GOOD + '[stop.condition]\nfunction = "stops:notcallable"\n',
     files={"stops.py": "notcallable = 3\n"})
both("both_h5md_every_zero", r"every|h5md", GOOD + "[output.h5md]\nevery = 0\n")
both("both_checkpoint_every_negative", r"every|checkpoint", GOOD + "[output.checkpoint]\nevery = -1\n")
both("both_observables_every_zero", r"every|observables", GOOD + "[observables]\nevery = 0\n")
both("both_check_every_zero", r"check_every", GOOD.replace("steps = 5", "steps = 5\ncheck_every = 0"))
both("both_wall_time_negative", r"wall_time", GOOD.replace("steps = 5", "steps = 5\nwall_time = -1.0"))
both("both_repulsion_cutoff_too_long", r"cutoff", GOOD + "[repulsion]\nstrength = 1e-3\ncutoff = 5.0\n")
both("both_force_density_wrong_shape", r"force_density|shape",
     GOOD.replace("viscosity = 0.1666", 'viscosity = 0.1666\nforce_density = "fd:field"'),
     files={"fd.py": "import numpy as np\ndef field(shape):\n    return np.zeros((2, 2, 2, 3))\n"})
both("both_membrane_substeps_zero", r"membrane_substeps", GOOD + "[coupling]\nmembrane_substeps = 0\n")

# --- Output safety ---------------------------------------------------------------------------


RUN_ARGS = ["run", "scene.toml", "--no-progress"]
cli("output_non_empty_out", "output", "refused", r"not empty|notes\.txt",
    RUN_ARGS + ["--out", "out"], files={"scene.toml": GOOD, "out/notes.txt": "my notes\n"})
cli("output_out_is_a_file", "output", "refused", r"out\.txt|not a folder|exists",
    RUN_ARGS + ["--out", "out.txt"], files={"scene.toml": GOOD, "out.txt": "a file\n"})
cli("output_overwrite_with_foreign_file", "output", "refused", r"notes\.txt",
    RUN_ARGS + ["--out", "out", "--overwrite"], files={"scene.toml": GOOD},
    setup=[RUN_ARGS + ["--out", "out"], ("py", "open('out/notes.txt', 'w').write('mine')")])
cli("output_overwrite_holding_scene", "output", "refused", r"scene\.toml",
    ["run", "out/scene.toml", "--no-progress", "--out", "out", "--overwrite"], files={"out/scene.toml": GOOD})
cli("output_overwrite_previous_run", "output", "handled", None, RUN_ARGS + ["--out", "out", "--overwrite"],
    files={"scene.toml": GOOD.replace("steps = 5", "steps = 3")},
    setup=[["run", "scene.toml", "--no-progress", "--out", "out", "--steps", "2"]],
    post=lambda folder: None if json.loads((folder / "out/summary.json").read_text())["steps"] == 3
    else "summary.json is not the new run's")
cli("output_out_dot", "output", "refused", r"not empty|\.", RUN_ARGS + ["--out", "."], files={"scene.toml": GOOD})
def _second_default_folder(folder):
    found = sorted(p.parent.name for p in folder.glob("cortexflow-output*/summary.json"))
    if len(found) != 2 or found[0] != "cortexflow-output":
        return f"run folders {found}, expected cortexflow-output and one cortexflow-output-N"
    return None


cli("output_default_folder_taken", "output", "handled", None, RUN_ARGS, files={"scene.toml": GOOD},
    setup=[RUN_ARGS], post=_second_default_folder)
def _summary_text_clean(folder):
    summary = json.loads((folder / "out" / "summary.json").read_text())
    bad = [value for value in _leaves(summary) if isinstance(value, str) and re.search(r"[\x00-\x08\x0b-\x1f]", value)]
    return f"summary.json holds control characters in {bad!r}" if bad else None


def _leaves(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _leaves(v)
    elif isinstance(value, list):
        for v in value:
            yield from _leaves(v)
    else:
        yield value


cli("output_summary_clean_text", "output", "handled", None, RUN_ARGS + ["--out", "out"], files={"scene.toml": GOOD},
    post=_summary_text_clean, note="summary.json is read by people and scripts: no NUL or other control characters")
cli("output_overwrite_holding_checkpoint", "output", "refused", r"overwrite.*restart|restart.*overwrite",
    ["run", "base.toml", "--no-progress", "--out", "run1", "--overwrite", "--restart",
     "run1/checkpoints/checkpoint_0000000005.h5"],
    files={"base.toml": GOOD_CKPT}, setup=[["run", "base.toml", "--no-progress", "--out", "run1"]])
cli("output_steps_negative", "output", "refused", r"steps", RUN_ARGS + ["--out", "out", "--steps", "-3"],
    files={"scene.toml": GOOD})
cli("output_steps_not_a_number", "output", "refused", r"steps", RUN_ARGS + ["--out", "out", "--steps", "ten"],
    files={"scene.toml": GOOD})
py("output_h5md_existing_file", "output", "refused", r"traj\.h5",
   "open('traj.h5', 'w').write('precious')\ncf.io.H5MDWriter('traj.h5')")
py("output_h5md_append_missing", "output", "refused", r"missing\.h5",
   "cf.io.H5MDWriter('missing.h5', append_after_step=3)")
py("output_h5md_overwrite_and_append", "output", "refused", r"overwrite|append_after_step",
   "open('traj.h5', 'w').write('x')\ncf.io.H5MDWriter('traj.h5', overwrite=True, append_after_step=3)")
py("output_h5md_path_is_directory", "output", "refused", r"traj\.h5",
   "os.mkdir('traj.h5')\ns = box8()\nc = s.cells.add(ico(), position=(4, 4, 4))\n"
   "w = cf.io.H5MDWriter('traj.h5', overwrite=True)\nw(s)\nw.close()")
py("output_vtk_existing_series", "output", "refused", r"vtk|exists", """
s = box8()
s.lb = cf.LBFluid()
w = cf.io.VTKWriter('vtk')
w(s)
s.integrator.run(2)
w(s)
w2 = cf.io.VTKWriter('vtk')  # a second writer (another run) into the same folder
w2(s)
if 'timestep="0"' not in open('vtk/fluid.pvd').read():
    wrong("the second VTKWriter rewrote vtk/fluid.pvd: the step-0 entry of the first series is gone")
""")

# --- Checkpoints -----------------------------------------------------------------------------

MAKE_RUN = ["run", "base.toml", "--no-progress", "--out", "run1"]
CKPT = "run1/checkpoints/checkpoint_0000000005.h5"
RESTART = ["run", "base.toml", "--no-progress", "--out", "run2", "--restart"]
CKPT_FILES = {"base.toml": GOOD_CKPT.replace("steps = 5", "steps = 10")}


def _damage(code):
    return ("py", f"import shutil, os\nshutil.copy({CKPT!r}, 'damaged.h5')\n" + code)


cli("checkpoint_truncated", "checkpoints", "refused", r"damaged\.h5", RESTART + ["damaged.h5"], files=CKPT_FILES,
    setup=[MAKE_RUN, _damage("n = os.path.getsize('damaged.h5')\nos.truncate('damaged.h5', n // 2)")])
cli("checkpoint_flipped_byte", "checkpoints", "refused", r"damaged\.h5|CRC", RESTART + ["damaged.h5"],
    files=CKPT_FILES,
    setup=[MAKE_RUN, _damage(
        "import h5py, numpy as np\n"
        "f = h5py.File('damaged.h5', 'r')\nname = []\n"
        "f.visititems(lambda k, v: name.append(k) if isinstance(v, h5py.Dataset) and v.size > 30 "
        "and v.dtype.kind == 'f' else None)\n"
        "off = f[name[0]].id.get_offset()\nf.close()\n"
        "b = bytearray(open('damaged.h5', 'rb').read())\nb[off + 9] ^= 0x40\n"
        "open('damaged.h5', 'wb').write(bytes(b))")])
cli("checkpoint_nan_value", "checkpoints", "refused", r"damaged\.h5|NaN|finite|CRC", RESTART + ["damaged.h5"],
    files=CKPT_FILES,
    setup=[MAKE_RUN, _damage(
        "import h5py, numpy as np\nf = h5py.File('damaged.h5', 'r+')\nname = []\n"
        "f.visititems(lambda k, v: name.append(k) if isinstance(v, h5py.Dataset) and v.size > 30 "
        "and v.dtype.kind == 'f' else None)\n"
        "d = f[name[0]]\na = d[...]\na.flat[3] = np.nan\nd[...] = a\nf.close()")])
cli("checkpoint_foreign_hdf5", "checkpoints", "refused", r"foreign\.h5", RESTART + ["foreign.h5"], files=CKPT_FILES,
    setup=[("py", "import h5py, numpy as np\nf = h5py.File('foreign.h5', 'w')\n"
                  "f['data'] = np.arange(10.0)\nf.close()")])
cli("checkpoint_text_file", "checkpoints", "refused", r"notes\.h5", RESTART + ["notes.h5"],
    files=dict(CKPT_FILES, **{"notes.h5": "these are my notes\n"}))
cli("checkpoint_other_physics", "checkpoints", "refused", r"viscosity",
    ["run", "other.toml", "--no-progress", "--out", "run2", "--restart", CKPT],
    files=dict(CKPT_FILES, **{"other.toml": CKPT_FILES["base.toml"].replace("0.1666", "0.2")}), setup=[MAKE_RUN])
cli("checkpoint_other_cell", "checkpoints", "refused", r"radius|mesh|cell",
    ["run", "other.toml", "--no-progress", "--out", "run2", "--restart", CKPT],
    files=dict(CKPT_FILES, **{"other.toml": CKPT_FILES["base.toml"].replace("radius = 2.0", "radius = 1.8")}),
    setup=[MAKE_RUN])
cli("checkpoint_only_comments_changed", "checkpoints", "handled", None,
    ["run", "other.toml", "--no-progress", "--out", "run2", "--restart", CKPT],
    files=dict(CKPT_FILES, **{"other.toml": "# a comment\n" + CKPT_FILES["base.toml"]}), setup=[MAKE_RUN],
    post=lambda folder: None if json.loads((folder / "run2/summary.json").read_text())["steps"] == 10
    else "the restart did not reach step 10")
cli("checkpoint_failure_state", "checkpoints", "refused", r"failure|failed",
    ["run", "fail.toml", "--no-progress", "--out", "run2", "--restart", "runf/checkpoints/failure_0000000000.h5"],
    files={"fail.toml": scene(BOX, FLUID, CELL.replace("shear_modulus = 1e-3", "shear_modulus = 10.0"),
                              'reference = { type = "icosphere", radius = 1.0, subdivisions = 1 }\n', RUN,
                              CHECKPOINT)},
    setup=[["run", "fail.toml", "--no-progress", "--out", "runf"]])
cli("checkpoint_missing", "checkpoints", "refused", r"nothere\.h5", RESTART + ["nothere.h5"], files=CKPT_FILES)
cli("checkpoint_folder_without_checkpoints", "checkpoints", "refused", r"empty|checkpoint", RESTART + ["empty"],
    files=CKPT_FILES, setup=[("py", "import os; os.mkdir('empty')")])
cli("checkpoint_other_version", "checkpoints", "refused", r"version", RESTART + ["damaged.h5"], files=CKPT_FILES,
    setup=[MAKE_RUN, _damage(
        "import h5py\nf = h5py.File('damaged.h5', 'r+')\nfound = []\n"
        "def visit(name, obj):\n    for k in obj.attrs:\n        if 'version' in k: found.append((name, k))\n"
        "f.visititems(visit)\n"
        "for k in f.attrs:\n    if 'version' in k: found.append(('/', k))\n"
        "for name, k in found:\n    f[name].attrs[k] = '99.0.0'\n"
        "f.close()\nprint(found)")])
cli("checkpoint_restart_appends", "checkpoints", "handled", None,
    ["run", "base.toml", "--no-progress", "--restart", "run1"], files=CKPT_FILES,
    setup=[MAKE_RUN + ["--steps", "5"]],
    post=lambda folder: None if len(json.loads((folder / "run1/summary.json").read_text()).get("parts", [])) == 2
    else "summary.json does not list two parts")

# --- Reports ---------------------------------------------------------------------------------

for tag, content, expect, pattern in [
        ("empty_file", "", "refused", r"observables\.json"),
        ("empty_list", "[]\n", "refused", r"observables\.json|no records"),
        ("garbage", "\x00\x01garbage{", "refused", r"observables\.json"),
        ("a_dict", '{"time": 1}\n', "refused", r"observables\.json"),
        ("string_values", '[{"step": 0, "time": 0, "volume": "big"}, {"step": 1, "time": 1, "volume": "small"}]',
         "refused", r"observables\.json|volume"),
        ("nested_values", '[{"step": 0, "time": 0, "volume": {"a": 1}}]', "refused", r"observables\.json|volume"),
        ("nan_values", '[{"step": 0, "time": 0, "volume": NaN}, {"step": 1, "time": 1, "volume": 2.0}]',
         "handled", None),
        ("slash_in_key", '[{"step": 0, "time": 0, "a/b": 1.0}]', "handled", r"a/b|observables\.json"),
]:
    cli(f"report_{tag}", "reports", expect, pattern, ["plot", "out"], files={"out/observables.json": content})
cli("report_key_escapes_folder", "reports", "handled", r"\.\./escaped|observables\.json", ["plot", "out/inner"],
    files={"out/inner/observables.json": '[{"step": 0, "time": 0, "../escaped": 1.0}]'},
    post=lambda folder: "wrote out/escaped.png outside the output folder" if (folder / "out/escaped.png").exists()
    else None)
cli("report_missing_folder", "reports", "refused", r"nothere", ["plot", "nothere"])
cli("report_observables_is_a_directory", "reports", "refused", r"observables\.json", ["plot", "out"],
    setup=[("py", "import os; os.makedirs('out/observables.json')")])

# --- Read-only properties --------------------------------------------------------------------

for tag, body, pattern in [
        ("lb_kinematic_viscosity", "lb = cf.LBFluid()\nlb.kinematic_viscosity = 0.5", r"kinematic_viscosity.*read-only"),
        ("lb_agrid", "lb = cf.LBFluid()\nlb.agrid = 2.0", r"agrid.*read-only"),
        ("lb_tau", "lb = cf.LBFluid()\nlb.tau = 0.5", r"tau.*read-only"),
        ("system_step", "s = box8()\ns.step = 3", r"step.*read-only"),
        ("system_box_l", "s = box8()\ns.box_l = [9, 9, 9]", r"box_l.*read-only"),
        ("system_periodic", "s = box8()\ns.periodic = (False, False, False)", r"periodic.*read-only"),
        ("system_time", "s = box8()\ns.time = 5.0", r"time.*read-only"),
        ("system_seed", "s = box8()\ns.seed = 4", r"seed.*read-only"),
        ("cell_mesh", "s = box8()\nc = s.cells.add(ico(), position=(4, 4, 4))\nc.mesh = None", r"mesh.*read-only"),
        ("cell_node_count", "s = box8()\nc = s.cells.add(ico(), position=(4, 4, 4))\nc.node_count = 3",
         r"node_count.*read-only"),
]:
    py(f"readonly_{tag}", "read_only", "refused", pattern, body)
py("readonly_time_step_set_zero", "read_only", "refused", r"time_step", "s = box8()\ns.time_step = 0.0")
py("readonly_cell_positions_nan", "read_only", "refused", r"positions",
   "s = box8()\nc = s.cells.add(ico(), position=(4, 4, 4))\np = c.positions\np[0, 0] = np.nan\nc.positions = p")
py("readonly_cell_positions_wrong_shape", "read_only", "refused", r"positions",
   "s = box8()\nc = s.cells.add(ico(), position=(4, 4, 4))\nc.positions = np.zeros((3, 3))")


# --- Signals ---------------------------------------------------------------------------------


def _signal_case(text, signals, expected_rc):
    def function(folder):
        (folder / "long.toml").write_text(text)
        process = subprocess.Popen([CF, "run", "long.toml", "--no-progress", "--out", "out"], cwd=folder,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(2.0)
        for number in signals:
            process.send_signal(number)
            time.sleep(0.05)
        try:
            stdout, stderr = process.communicate(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            process.kill()
            stdout, stderr = process.communicate()
            return dict(outcome="crash", message=f"still running {TIMEOUT:g} s after the signal", stdout=stdout,
                        stderr=stderr, rc=None)
        raw = dict(rc=process.returncode, stdout=stdout, stderr=stderr)
        if process.returncode < 0:
            return dict(raw, outcome="crash", message=f"killed by {signal.Signals(-process.returncode).name}")
        problems = []
        if process.returncode != expected_rc:
            problems.append(f"exit status {process.returncode}, expected {expected_rc}")
        summary_path = folder / "out" / "summary.json"
        status = None
        if summary_path.exists():
            status = json.loads(summary_path.read_text()).get("status")
            if status != "interrupted":
                problems.append(f"summary.json status {status!r}")
        else:
            problems.append("no summary.json")
        checkpoints = sorted(p.name for p in (folder / "out" / "checkpoints").glob("checkpoint_*.h5"))
        if not checkpoints:
            problems.append("no checkpoint")
        last = stderr.strip().splitlines()[-1] if stderr.strip() else ""
        if "Traceback (most recent call last)" in stderr:
            problems.append("traceback on stderr")
        message = (f"exit {process.returncode}, status {status!r}, checkpoints {checkpoints}; stderr: {last}")
        if not problems:
            return dict(raw, outcome="handled", message=message)
        crashed = "Traceback (most recent call last)" in stderr and not summary_path.exists()
        return dict(raw, outcome="crash" if crashed else "unclear", message="; ".join(problems) + " -- " + message)
    return function


custom("signal_sigint_after_2s", "signals", "handled", None, _signal_case(LONG, [signal.SIGINT], 130))
custom("signal_sigterm_after_2s", "signals", "handled", None, _signal_case(LONG, [signal.SIGTERM], 143))
custom("signal_sigint_with_checkpoints", "signals", "handled", None,
       _signal_case(LONG + "[output.checkpoint]\nevery = 100000\n[output.h5md]\nevery = 100000\n", [signal.SIGINT],
                    130))
custom("signal_sigint_relaxation_no_fluid", "signals", "handled", None,
       _signal_case(LONG_NO_FLUID, [signal.SIGINT], 130),
       note="a scene without [fluid] relaxes the cells instead of running LB")


def _double_sigint(folder):
    """Two SIGINTs: the second stops at once; a clean exit (no traceback, a non-zero status)."""
    (folder / "long.toml").write_text(LONG)
    process = subprocess.Popen([CF, "run", "long.toml", "--no-progress", "--out", "out"], cwd=folder,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    process.send_signal(signal.SIGINT)
    process.send_signal(signal.SIGINT)
    try:
        stdout, stderr = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        process.kill()
        stdout, stderr = process.communicate()
        return dict(outcome="crash", message="still running after two SIGINTs", stdout=stdout, stderr=stderr)
    raw = dict(rc=process.returncode, stdout=stdout, stderr=stderr)
    last = stderr.strip().splitlines()[-1] if stderr.strip() else ""
    if process.returncode < 0:
        return dict(raw, outcome="crash", message=f"killed by {signal.Signals(-process.returncode).name}")
    if "Traceback (most recent call last)" in stderr:
        return dict(raw, outcome="unclear", message=f"exit {process.returncode}, traceback: {last}")
    if process.returncode == 0:
        return dict(raw, outcome="silent", message="exit 0 after two SIGINTs")
    return dict(raw, outcome="handled", message=f"exit {process.returncode}: {last}")


custom("signal_double_sigint", "signals", "handled", None, _double_sigint)


# ---------------------------------------------------------------------------------------------
# Cousins of the cases above that pass today: run only with --extended (the default catalogue
# keeps about ten per class).

EXTENDED = set("""
lb_kinematic_viscosity_negative lb_agrid_negative lb_tau_negative lb_density_nan lb_density_zero lb_kT_nan
lb_kT_inf lb_magic_parameter_negative lb_magic_parameter_inf lb_ext_force_density_nan lb_ext_force_density_two
lb_ext_force_density_string lb_collision_int lb_collision_unknown lb_precision_unknown lb_seed_negative
lb_seed_float lb_gamma_bulk_nan lb_gamma_even_outside lb_kT_low_density lb_relaxation_near_half_bgk_run
lb_viscosity_1e300 lb_single_tiny_body_force_large_tau lb_ext_force_setter_nan lb_velocity_nan_assigned
lb_agrid_not_dividing_box
system_box_negative system_box_inf system_time_step_negative system_time_step_string system_periodic_two
system_seed_float system_seed_bool system_box_l_numpy_ints
shape_wall_nan_normal shape_wall_positional shape_pipe_zero_axis shape_sphere_zero_radius
shape_bifurcation_spread_parallel shape_union_of_numbers interaction_neo_hookean_nan interaction_neo_hookean_method
interaction_helfrich_inf interaction_volume_zero interaction_area_negative interaction_active_nan
interaction_active_fit_order_3 interaction_active_nothing interaction_repulsion_negative shape_boundary_velocity_nan
mesh_icosphere_nan_radius mesh_icosphere_negative_subdivisions mesh_icosphere_fractional_subdivisions
mesh_rbc_inf_diameter mesh_platelet_zero_aspect mesh_capped_tube_negative_length mesh_periodic_tube_mode_0
mesh_unknown_keyword meshfile_open_surface_in_scene meshfile_scale_zero_in_scene
cell_position_nan cell_rotation_reflection
scene_misspelt_nested_key scene_steps_float scene_steps_negative scene_missing_mesh scene_inf_position
scene_unknown_unit scene_wrong_dimension scene_missing_observable_function scene_empty_file scene_binary_file
scene_rotation_not_orthonormal scene_mask_wrong_shape scene_missing_file scene_huge_kT
both_checkpoint_every_negative both_wall_time_negative
output_out_dot output_h5md_overwrite_and_append
checkpoint_text_file
report_a_dict report_garbage
readonly_lb_tau readonly_system_periodic readonly_cell_positions_wrong_shape
lb_agrid_inf lb_tau_nan lb_magic_parameter_zero lb_single_tiny_body_force_setter lb_kT_with_trt
lb_kinematic_viscosity_string lb_gamma_shear_outside
system_box_two_numbers system_time_step_nan system_seed_2_64
shape_wall_inf_dist shape_cylinder_negative_length shape_bifurcation_angle_400 interaction_skalak_negative_c
interaction_active_axial_no_axis
mesh_spheroid_negative_axis mesh_capped_tube_resolution_2 meshfile_index_out_of_range meshfile_duplicate_vertex
meshfile_garbage_off meshfile_two_spheres_in_scene
scene_misspelt_table scene_periodic_string scene_missing_run scene_type_not_string scene_missing_stop_module
scene_agrid_not_dividing_box scene_is_a_directory
output_h5md_append_missing both_membrane_substeps_zero both_check_every_zero
""".split())
_unknown = EXTENDED - {c["name"] for c in CASES}
if _unknown:
    raise SystemExit(f"hostile_inputs.py: EXTENDED names no case: {sorted(_unknown)}")
for _case in CASES:
    _case["extended"] = _case["name"] in EXTENDED


# ---------------------------------------------------------------------------------------------
# Running and classifying.

WRAPPER = r'''
import sys, warnings
_BODY = {body!r}


class _Wrong(Exception):
    pass


def wrong(message):
    raise _Wrong(message)


def _one_line(text):
    return str(text).replace("\r", " ").replace("\n", "\\n")


with warnings.catch_warnings(record=True) as _caught:
    warnings.simplefilter("always")
    try:
        import os
        import numpy as np
        import cortexflow as cf

        def box8(**kwargs):
            return cf.System(box_l=[8, 8, 8], time_step=1.0, **kwargs)

        def ico(r=2.0, n=1):
            return cf.meshes.icosphere(radius=r, subdivisions=n)

        exec(compile(_BODY, "<case>", "exec"), dict(cf=cf, np=np, os=os, wrong=wrong, box8=box8, ico=ico))
        _outcome = "OUTCOME:ok"
    except _Wrong as error:
        _outcome = "OUTCOME:wrong:" + _one_line(error)
    except BaseException as error:  # noqa: BLE001 - every exception is classified
        _outcome = f"OUTCOME:{{type(error).__name__}}:" + _one_line(error)
        print("OUTCOME_MRO:" + ",".join(c.__name__ for c in type(error).__mro__))
for _w in _caught:
    print(f"WARNING:{{_w.category.__name__}}:" + _one_line(_w.message))
print(_outcome, flush=True)
'''


def _write_files(folder, files):
    import numpy as np

    for name, content in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        elif content.startswith("NPY:"):
            np.save(path, np.full(int(content[4:]), 1e-3))
        elif content.startswith("NPYBOOL:"):
            np.save(path, np.zeros(tuple(int(n) for n in content[8:].split(",")), dtype=bool))
        else:
            path.write_text(content)


def _execute(argv, folder, timeout=TIMEOUT):
    started = time.perf_counter()
    try:
        done = subprocess.run(argv, cwd=folder, capture_output=True, text=True, timeout=timeout,
                              errors="replace", stdin=subprocess.DEVNULL)
        return dict(rc=done.returncode, stdout=done.stdout, stderr=done.stderr, timed_out=False,
                    seconds=time.perf_counter() - started)
    except subprocess.TimeoutExpired as error:
        def text(value):
            return value.decode(errors="replace") if isinstance(value, bytes) else (value or "")
        return dict(rc=None, stdout=text(error.stdout), stderr=text(error.stderr), timed_out=True,
                    seconds=time.perf_counter() - started)


def _command(entry):
    if isinstance(entry, tuple) and entry[0] == "py":
        return [PY, "-c", entry[1]]
    return [CF] + list(entry)


def _matches(pattern, message):
    return pattern is None or re.search(pattern, message, re.IGNORECASE | re.DOTALL) is not None


def _last_exception_line(stderr):
    """(type name, message) of the last 'Name: message' line after a traceback."""
    for line in reversed(stderr.strip().splitlines()):
        found = re.match(r"^([A-Za-z_][\w.]*(?:Error|Exception|Interrupt|Exit|Warning)?)(?::\s?(.*))?$", line)
        if found and not line.startswith(" "):
            return found.group(1).rsplit(".", 1)[-1], found.group(2) or ""
    return None, ""


def _cli_warnings(raw):
    found = re.findall(r"(?:RuntimeWarning|UserWarning): (.*)", raw["stderr"])
    found += [line[len("advice: "):] for line in raw["stdout"].splitlines() if line.startswith("advice: ")]
    return found


def classify_py(case, raw):
    """outcome, message for a Python snippet."""
    if raw["timed_out"]:
        return "crash", f"timeout after {TIMEOUT:g} s"
    if raw["rc"] is not None and raw["rc"] < 0:
        return "crash", f"killed by {signal.Signals(-raw['rc']).name}"
    lines = raw["stdout"].splitlines()
    outcome = next((line for line in reversed(lines) if line.startswith("OUTCOME:")), None)
    mro = next((line[len("OUTCOME_MRO:"):].split(",") for line in lines if line.startswith("OUTCOME_MRO:")), [])
    found_warnings = [line.split(":", 2)[2] for line in lines if line.startswith("WARNING:")]
    if outcome is None:
        last = raw["stderr"].strip().splitlines()[-1:] or ["no output"]
        return "crash", f"exit {raw['rc']} without an outcome: {last[0]}"
    _, kind, message = (outcome.split(":", 2) + [""])[:3]
    traceback = "Traceback (most recent call last)" in raw["stderr"]
    dump = SIGNATURE_DUMP.search(message) or SIGNATURE_DUMP.search(raw["stderr"])
    if kind == "ok" or kind == "wrong":
        if traceback or dump:
            return "unclear", "ran, but printed a traceback or signature dump: " + raw["stderr"].strip()[-300:]
        if kind == "wrong":
            return "silent", "wrong result without a message: " + message
        matching = [w for w in found_warnings if case["pattern"] is not None and _matches(case["pattern"], w)]
        if case["expect"] == "handled":
            return "handled", ("ok" + ("; warnings: " + " | ".join(found_warnings) if found_warnings else ""))
        if matching:
            return "warned", matching[0]
        if found_warnings:
            return "unclear", "warned, but not naming the problem: " + " | ".join(found_warnings)
        return "silent", "accepted without a message"
    message = f"{kind}: {message}"
    if not any(name in ACCEPTED_ERRORS for name in mro):
        return "crash", message
    if dump:
        return "unclear", "pybind11 signature dump: " + message
    if traceback:
        return "unclear", "traceback on stderr; " + message
    if _matches(case["pattern"], message):
        return "refused", message
    return "unclear", "message does not match /" + case["pattern"] + "/: " + message


def classify_cli(case, raw, command):
    """outcome, message for a cortexflow command."""
    if raw["timed_out"]:
        return "crash", f"timeout after {TIMEOUT:g} s"
    if raw["rc"] < 0:
        return "crash", f"killed by {signal.Signals(-raw['rc']).name}"
    stderr = raw["stderr"]
    traceback = "Traceback (most recent call last)" in stderr
    if traceback:
        name, message = _last_exception_line(stderr)
        text = f"{name}: {message}"
        if name not in ACCEPTED_ERRORS + ("FileExistsError", "FileNotFoundError", "IsADirectoryError",
                                          "NotADirectoryError", "PermissionError", "SceneError", "ArgumentError"):
            return "crash", f"exit {raw['rc']}, uncaught {text}"
        return "unclear", f"exit {raw['rc']}, traceback ending in {text}"
    prefix = f"cortexflow {command}: "
    refusal = next((line for line in stderr.splitlines() if line.startswith(prefix)), None)
    if raw["rc"] == 0:
        warned = _cli_warnings(raw)
        if case["expect"] == "handled":
            return "handled", "ok" + ("; warnings: " + " | ".join(warned) if warned else "")
        matching = [w for w in warned if _matches(case["pattern"], w)]
        if matching:
            return "warned", matching[0]
        if warned:
            return "unclear", "warned, but not naming the problem: " + " | ".join(warned)
        return "silent", "exit 0 without a message"
    if SIGNATURE_DUMP.search(stderr):
        return "unclear", "pybind11 signature dump: " + stderr.strip()[-300:]
    # A command line that does not parse is argparse's usage error: exit 2, "cortexflow run: error: ..."
    # (documented in cli.py); any other error exits 1 with "cortexflow run: ...".
    usage = next((line for line in stderr.splitlines() if line.startswith(prefix + "error: ")), None)
    if raw["rc"] == 2 and usage is not None and _matches(case["pattern"], usage):
        return "refused", usage
    if raw["rc"] != 1 or refusal is None:
        tail = " | ".join(stderr.strip().splitlines()[-2:])
        return "unclear", f"exit {raw['rc']} (documented: 1 with '{prefix}...', 2 for a usage error): {tail}"
    if _matches(case["pattern"], refusal):
        return "refused", refusal
    return "unclear", "message does not match /" + case["pattern"] + "/: " + refusal


def run_case(case):
    with tempfile.TemporaryDirectory(prefix="hostile_") as name:
        folder = pathlib.Path(name)
        _write_files(folder, case["files"])
        details = {}
        if case["kind"] == "py":
            (folder / "case.py").write_text(WRAPPER.format(body=case["body"]))
            raw = _execute([PY, "case.py"], folder)
            outcome, message = classify_py(case, raw)
        elif case["kind"] == "cli":
            setup = []
            for entry in case["setup"]:
                done = _execute(_command(entry), folder)
                setup.append(dict(command=_command(entry)[1:], rc=done["rc"], stderr=done["stderr"][-500:],
                                  stdout=done["stdout"][-300:]))
            details["setup"] = setup
            raw = _execute(_command(case["argv"]), folder)
            outcome, message = classify_cli(case, raw, case["argv"][0])
            problem = case["post"](folder) if case["post"] is not None else None
            if problem and outcome in ("handled", "refused", "warned"):
                outcome, message = "silent", "wrong result without a message: " + problem + (
                    "" if outcome == "handled" else "; and: " + message)
            elif problem:
                message += "; and: " + problem
        elif case["kind"] == "both":
            run_raw = _execute([CF, "run", "scene.toml", "--no-progress", "--out", "out"], folder)
            run_outcome, run_message = classify_cli(case, run_raw, "run")
            summary = folder / "out" / "summary.json"
            ran = summary.exists()
            run_status = json.loads(summary.read_text()).get("status") if ran else None
            raw = _execute([CF, "check", "scene.toml"], folder)
            check_outcome, check_message = classify_cli(case, raw, "check")
            details["run"] = dict(rc=run_raw["rc"], stderr=run_raw["stderr"][-1500:], outcome=run_outcome,
                                  message=run_message, summary_status=run_status)
            run_text = (f"run: {run_message}" + (f" (after steps: summary status {run_status!r})" if ran else
                                                  " (refused before the run)"))
            if check_outcome == "silent":
                outcome = "silent"
                message = "check accepted it; " + run_text
            else:
                outcome, message = check_outcome, f"check: {check_message}; {run_text}"
        else:
            raw = case["function"](folder)
            outcome, message = raw.pop("outcome"), raw.pop("message")
            raw.setdefault("timed_out", False)
    return dict(name=case["name"], cls=case["cls"], expect=case["expect"], outcome=outcome, message=message,
                pattern=case["pattern"], note=case.get("note", ""), input=_describe(case),
                rc=raw.get("rc"), stdout=raw.get("stdout", "")[-2000:], stderr=raw.get("stderr", "")[-3000:],
                seconds=round(raw.get("seconds", 0.0), 2), **details)


def _describe(case):
    if case["kind"] == "py":
        text = case["body"]
    elif case["kind"] == "cli":
        text = "cortexflow " + " ".join(case["argv"])
        if case["setup"]:
            text = "; ".join(" ".join(_command(e)[1:]) if not isinstance(e, tuple) else "python: " + e[1]
                             for e in case["setup"]) + "; then " + text
    elif case["kind"] == "both":
        text = "cortexflow run scene.toml --out out; cortexflow check scene.toml"
    else:
        text = (case["function"].__doc__ or case["name"]).strip()
    files = {name: (content if isinstance(content, str) else f"<{len(content)} bytes>")
             for name, content in case["files"].items()}
    return dict(command=text, files=files)


def _cell(text, width=100):
    text = " ".join(str(text).split())
    if len(text) > width:
        text = text[:width - 1] + "…"
    return text.replace("|", "\\|")


def table(results):
    lines = ["| case | class | expected | outcome | message |", "|---|---|---|---|---|"]
    for r in results:
        outcome = r["outcome"] if r["outcome"] == r["expect"] else f"**{r['outcome']}**"
        lines.append(f"| {r['name']} | {r['cls']} | {r['expect']} | {outcome} | {_cell(r['message'])} |")
    return "\n".join(lines)


def tallies(results):
    classes = list(dict.fromkeys(r["cls"] for r in results))
    lines = ["| class | cases | " + " | ".join(OUTCOMES) + " | as expected |", "|---|---:|" + "---:|" * (len(OUTCOMES) + 1)]
    for cls in classes + ["all"]:
        chosen = [r for r in results if cls in ("all", r["cls"])]
        counts = [sum(r["outcome"] == o for r in chosen) for o in OUTCOMES]
        expected = sum(r["outcome"] == r["expect"] for r in chosen)
        name = "**all**" if cls == "all" else cls
        lines.append(f"| {name} | {len(chosen)} | " + " | ".join(str(c) for c in counts) + f" | {expected} |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", default="/tmp/hostile_inputs.json", help="where the results go (JSON)")
    parser.add_argument("--only", default=None, help="comma-separated classes to run (default: all)")
    parser.add_argument("--case", action="append", default=[], help="run only this case (repeatable; a regex)")
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    parser.add_argument("--extended", action="store_true",
                        help=f"also the {len(EXTENDED)} cousins that passed when the catalogue was written")
    args = parser.parse_args(argv)
    chosen = [c for c in CASES if args.extended or args.case or not c["extended"]]
    if args.only:
        wanted = set(args.only.split(","))
        chosen = [c for c in chosen if c["cls"] in wanted]
    if args.case:
        chosen = [c for c in chosen if any(re.fullmatch(p, c["name"]) for p in args.case)]
    if args.list:
        for c in chosen:
            print(f"{c['name']}\t{c['cls']}\t{c['expect']}")
        return 0
    results = []
    started = time.perf_counter()
    for k, case in enumerate(chosen, start=1):
        try:
            result = run_case(case)
        except Exception as error:  # noqa: BLE001 - a broken case is reported, the catalogue goes on
            result = dict(name=case["name"], cls=case["cls"], expect=case["expect"], outcome="crash",
                          message=f"harness error: {type(error).__name__}: {error}", input=_describe(case))
        results.append(result)
        print(f"[{k}/{len(chosen)}] {case['name']}: {result['outcome']}", file=sys.stderr, flush=True)
    print(f"# Hostile inputs ({len(results)} cases, {time.perf_counter() - started:.0f} s)\n")
    print(table(results))
    print("\n## Tally\n")
    print(tallies(results))
    differing = [r for r in results if r["outcome"] != r["expect"] or r["outcome"] in ("silent", "unclear", "crash")]
    print(f"\n{len(differing)} cases differ from their expectation or are silent, unclear or crashed.")
    try:
        pathlib.Path(args.json).write_text(json.dumps(dict(results=results), indent=1) + "\n")
        print(f"results written to {args.json}")
    except OSError as error:
        print(f"hostile_inputs.py: cannot write {args.json}: {error}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except BaseException as error:  # noqa: BLE001 - the catalogue always exits 0
        print(f"hostile_inputs.py: stopped: {type(error).__name__}: {error}", file=sys.stderr)
    sys.exit(0)
