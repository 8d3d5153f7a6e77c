"""Platelet biogenesis: a tethered proplatelet in flow, ``cf.biogenesis`` (doc/platelet_biogenesis.md).

``proplatelet_scene(flow="uniform", velocity=..., orientation="parallel", **parameters)`` returns
the TOML text of a scene (run it with ``cortexflow run``, ``cortexflow.scenes.runner.run`` or
write it to a file): a capped tube of ``radius`` and ``length`` (tip to tip), tethered at its base
(the lowest ``base_fraction`` of its length) to fixed anchors, with an isotropic cortical tension
(or ``axial``/``azimuthal`` ones), Skalak elasticity, Helfrich bending, volume conservation and
the neck cutting of ``cf.Fragmentation``, in one of four flows, each set by one velocity:

| flow | ``orientation="parallel"`` (tube along the flow) | ``"perpendicular"`` (tube across it) |
|---|---|---|
| ``"none"`` | periodic box, fluid at rest | the same |
| ``"uniform"`` | velocity inlet upstream of the base, pressure outlet, lateral sides periodic | inlet and outlet on the faces across the tube |
| ``"shear"`` | walls moving at -U/2 and +U/2 either side of the tube's axis (shear rate U / H) | base on a wall at rest, the other moving at U (the tube spans the gap) |
| ``"poiseuille"`` | walls at rest, a body force giving the centre-line velocity U, tube on the centre line | base on one wall, the tube across the channel |

Parameters are SI strings (``cf.units``) or numbers in SI base units. Defaults (see the doc page
for their sources; the simulation paper's own values could not be read, physics-reference.md
sections 6 and 12): radius 0.75 um (platelets of 2-3 um from one drop per Rayleigh-Plateau
wavelength, about 4.1 R), length 30 radii, tension 50 uN/m, shear modulus a tenth of the tension
(the instability needs the drive above Y_s = 3 G_s for C = 1), bending modulus 0.02 tension R^2,
plasma (1.2 mPa s); lattice: 3 nodes per radius, units from ``lattice_units`` (the capillary
number and the mechanical ratios are matched, the negligible fluid inertia is not). Necks thinner
than 0.35 R (about one lattice spacing, what the immersed boundary resolves) are cut.
Microtubule sliding, two ways: ``sliding``, an extensile axial active stress s (N/m) that lowers
the axial cortical tension to tension - s (the azimuthal one stays): it lengthens the shaft where
2 (tension - s) < tension, i.e. s > tension / 2, everywhere along it; or ``elongation``, a
``TipForcePair`` force pushing tip and base apart. ``volume_modulus``: default 100 tension / R,
which holds the volume to 0.1 % over 25000 steps (10 tension / R let the immersed boundary's leak
take 10 %, and the thinner tube was cut sooner). ``tether_stiffness``: default 100 tension per node
(10 let the held rings crumple). ``downstream_in_radii``: the room between the tip and the
outlet in uniform flow along the tube (default 34: the tube grows by about 20 R before its first
cut at 7 mm/s and resolution 24; 14 let it reach the outlet at 14 mm/s). ``remesh=True`` (a ``[mesh_redistribution]`` with
collapses, splits and flips every 50 steps) keeps the mesh usable in runs of many ms.
"""

import math
import numbers

from . import units as _units

__all__ = ["FLOWS", "ORIENTATIONS", "proplatelet_scene", "lattice_units"]

FLOWS = ("none", "uniform", "shear", "poiseuille")
ORIENTATIONS = ("parallel", "perpendicular")

_DEFAULTS = {
    "radius": "0.75 um", "length_in_radii": 30.0, "width_in_radii": 6.0, "tension": "50 uN/m", "axial": None,
    "azimuthal": None,
    "shear_modulus": None, "area_dilation": 1.0, "bending_modulus": None, "viscosity": "1.2 mPa s",
    "nodes_per_radius": 3, "resolution": 16,
    "tether_stiffness": None, "base_fraction": 0.05, "neck_fraction": 0.35, "elongation": None, "sliding": None,
    "volume_modulus": None, "remesh": False, "downstream_in_radii": 34.0,
}


def _si(value, dimension, name):
    if isinstance(value, bool) or (not isinstance(value, str) and not (isinstance(value, (int, float))
                                                                       and math.isfinite(value))):
        raise ValueError(f"proplatelet_scene: {name} = {value!r} is not allowed; allowed: a finite number (SI) or "
                         "a string with units")
    return float(_units.parse_quantity(value, dimension, f"proplatelet_scene: {name}"))


def _q(value, unit):
    """A TOML string of a quantity: "value unit"."""
    return '"' + repr(float(value)) + " " + unit + '"'


def _vector(values, unit):
    return "[" + ", ".join(_q(v, unit) for v in values) + "]"


def lattice_units(radius, tension, viscosity, nodes_per_radius, capillary_velocity=0.03, lattice_viscosity=1 / 6):
    """The scene's unit system (a ``cf.units.Units``): one length unit dx = radius / nodes_per_radius;
    the time and mass units such that the LB fluid (density 1, kinematic viscosity
    ``lattice_viscosity``) has the dynamic viscosity ``viscosity`` and the tension's capillary
    velocity zeta / mu is ``capillary_velocity`` lattice units per step.

    At the Reynolds numbers of the marrow's sinusoids (Re = rho U R / mu < 0.01) the fluid's
    inertia plays no part: the dynamics depend on the capillary number Ca = mu U / zeta and the
    ratios of tension, elasticity and bending, and time scales with mu R / zeta. The scene
    matches those exactly and resolves time in steps of dt = dx capillary_velocity / (zeta / mu);
    its fluid density is then not the blood's (the LB's Reynolds number, about 0.1, stays small).
    A capillary velocity of 0.03 keeps the Mach number of the tension-driven flow below 0.05."""
    dx = radius / nodes_per_radius
    dt = dx * capillary_velocity / (abs(tension) / viscosity)
    mass = viscosity * dx * dt / lattice_viscosity
    return _units.Units(length=dx, time=dt, mass=mass)


def proplatelet_scene(flow="uniform", velocity="1 mm/s", orientation="parallel", steps=20000, check_every=100,
                      every=None, seed=0, **parameters):
    """The scene (TOML text) of a tethered proplatelet in ``flow`` at ``velocity`` (module
    docstring). ``steps``: run length; ``every``: output interval (default steps / 40)."""
    if flow not in FLOWS:
        raise ValueError(f"proplatelet_scene: flow = {flow!r} is not allowed; allowed: {', '.join(FLOWS)}")
    if orientation not in ORIENTATIONS:
        raise ValueError(f"proplatelet_scene: orientation = {orientation!r} is not allowed; allowed: "
                         f"{', '.join(ORIENTATIONS)}")
    unknown = set(parameters) - set(_DEFAULTS)
    if unknown:
        raise ValueError(f"proplatelet_scene: unknown parameter(s) {', '.join(sorted(unknown))}; allowed: "
                         f"{', '.join(sorted(_DEFAULTS))}")
    p = dict(_DEFAULTS, **parameters)
    radius = _si(p["radius"], "length", "radius")
    tension = _si(p["tension"], "tension", "tension")
    viscosity = _si(p["viscosity"], "dynamic_viscosity", "viscosity")
    speed = _si(velocity, "velocity", "velocity")
    for name in ("radius", "viscosity"):
        if not locals()[name] > 0:
            raise ValueError(f"proplatelet_scene: {name} = {p[name]!r} is not allowed; allowed: > 0")
    if speed < 0:
        raise ValueError(f"proplatelet_scene: velocity = {velocity!r} is not allowed; allowed: >= 0")
    shear_modulus = _si(p["shear_modulus"], "tension", "shear_modulus") if p["shear_modulus"] is not None \
        else 0.1 * abs(tension)
    bending = _si(p["bending_modulus"], "energy", "bending_modulus") if p["bending_modulus"] is not None \
        else 0.02 * abs(tension) * radius ** 2
    # 100 tension per node: at 10 the held rings next to the free tube were pulled 0.5 lattice
    # spacings off their anchors by the tension and drag, crumpled into a fold of 124 degrees
    # over 9000-17000 steps (resolution 24, uniform flow 7 mm/s) and the fit failed there after
    # the first cut; at 100 the worst fold there stays at 23 degrees (doc/platelet_biogenesis.md).
    stiffness = _si(p["tether_stiffness"], "tension", "tether_stiffness") if p["tether_stiffness"] is not None \
        else 100.0 * abs(tension)
    volume_modulus = _si(p["volume_modulus"], "pressure", "volume_modulus") if p["volume_modulus"] is not None \
        else 100.0 * abs(tension) / radius
    sliding = _si(p["sliding"], "tension", "sliding") if p["sliding"] is not None else 0.0
    if p["volume_modulus"] is not None and not volume_modulus > 0:
        raise ValueError(f"proplatelet_scene: volume_modulus = {p['volume_modulus']!r} is not allowed; allowed: > 0")
    if sliding < 0:
        raise ValueError(f"proplatelet_scene: sliding = {p['sliding']!r} is not allowed; allowed: >= 0 (an "
                         "extensile axial stress; a contractile one is a larger axial tension)")
    if not isinstance(p["remesh"], bool):
        raise ValueError(f"proplatelet_scene: remesh = {p['remesh']!r} is not allowed; allowed: True or False")
    n = int(p["nodes_per_radius"])
    if tension == 0:
        raise ValueError("proplatelet_scene: tension = 0 is not allowed; the unit system follows its capillary "
                         "velocity (a tube without contractility: give a small tension with axial/azimuthal, or use "
                         "cf.units directly)")
    units = lattice_units(radius, tension, viscosity, n)
    dx = radius / n
    fluid_density = units.mass / dx ** 3  # the LB density 1
    length = float(p["length_in_radii"]) * radius
    # Box (in units of dx): the tube along z for parallel flows, across the flow otherwise.
    r = n
    tube = int(round(length / dx))
    width = float(p["width_in_radii"])
    if not (math.isfinite(width) and width >= 4.0):
        raise ValueError(f"proplatelet_scene: width_in_radii = {p['width_in_radii']!r} is not allowed; allowed: "
                         ">= 4 (the box's width across the tube, in radii)")
    lateral = int(round(width * r))
    given = p["downstream_in_radii"]
    downstream = float(given) * r if isinstance(given, numbers.Real) and not isinstance(given, bool) else math.nan
    if not (math.isfinite(downstream) and downstream >= 2 * r):
        raise ValueError(f"proplatelet_scene: downstream_in_radii = {given!r} is not allowed; allowed: >= 2 (the "
                         "room between the tip and the outlet of uniform flow along the tube, in radii)")
    lines = ["# Generated by cortexflow.biogenesis.proplatelet_scene "
             f"(flow = {flow!r}, velocity = {speed!r} m/s, orientation = {orientation!r})", "",
             "# Units: Ca = mu U / zeta and the tension / elasticity / bending ratios as given; time in steps of",
             f"# {units.time!r} s (cf.biogenesis.lattice_units); the LB density is not the blood's (Re << 1).",
             "[units]", f'length = "{units.length!r} m"', f'time = "{units.time!r} s"', f'mass = "{units.mass!r} kg"', ""]
    boundaries, inlets, outlets = [], [], []
    body_force = [0.0, 0.0, 0.0]
    rotation = None
    base = 2 * r  # lattice nodes between the base's end and the box face (or the wall)
    perpendicular = orientation == "perpendicular" and flow != "none"
    if not perpendicular:
        # Tube along z; flow (if any) along z.
        size = [lateral, lateral, tube + base + (round(downstream) if flow == "uniform" else base + 4 * r)]
        periodic = [True, True, flow != "uniform"]
        centre = [size[0] / 2, size[1] / 2, base + tube / 2]
        if flow == "uniform":
            inlets.append(("z-", [0.0, 0.0, speed]))
            outlets.append("z+")
        elif flow in ("shear", "poiseuille"):
            size[1] = 8 * r
            periodic = [True, False, True]
            centre[1] = size[1] / 2
            if flow == "shear":
                boundaries.append(((0, 1, 0), 1.0, [0.0, 0.0, -speed / 2]))
                boundaries.append(((0, -1, 0), -(size[1] - 1.0), [0.0, 0.0, speed / 2]))
            else:
                boundaries.append(((0, 1, 0), 1.0, [0.0, 0.0, 0.0]))
                boundaries.append(((0, -1, 0), -(size[1] - 1.0), [0.0, 0.0, 0.0]))
                gap = (size[1] - 2.0) * dx
                body_force = [0.0, 0.0, 8.0 * viscosity * speed / gap ** 2]
    else:
        # Flow along x; the tube along y (rotated from z), its base at y = base.
        rotation = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
        span = tube + base + 4 * r
        if flow == "uniform":
            # Downstream room for the whole tube: held at its base it bends with the flow like
            # a flag, its tip swinging towards the outlet (16 R in all gave way within 0.5 ms).
            size = [9 * r + tube, span, lateral]
            periodic = [False, True, True]
            inlets.append(("x-", [speed, 0.0, 0.0]))
            outlets.append("x+")
            centre = [5 * r, base + tube / 2, size[2] / 2]
        else:
            size = [12 * r, span, lateral]
            periodic = [True, False, True]
            centre = [size[0] / 2, base + tube / 2, size[2] / 2]
            top = [speed, 0.0, 0.0] if flow == "shear" else [0.0, 0.0, 0.0]
            boundaries.append(((0, 1, 0), 1.0, [0.0, 0.0, 0.0]))
            boundaries.append(((0, -1, 0), -(size[1] - 1.0), top))
            if flow == "poiseuille":
                gap = (size[1] - 2.0) * dx
                body_force = [8.0 * viscosity * speed / gap ** 2, 0.0, 0.0]
    lines += ["[box]", "size = " + _vector([c * dx for c in size], "m"),
              f"periodic = [{', '.join('true' if q else 'false' for q in periodic)}]", f"seed = {int(seed)}", "",
              "[fluid]", f'viscosity = "{viscosity / fluid_density!r} m^2/s"', f'density = "{fluid_density!r} kg/m^3"',
              "body_force = " + _vector(body_force, "N/m^3"), ""]
    for normal, dist, wall_velocity in boundaries:
        lines += ["[[boundaries]]", 'type = "wall"', f"normal = [{', '.join(str(c) for c in normal)}]",
                  f'dist = "{dist * dx!r} m"', "velocity = " + _vector(wall_velocity, "m/s"), ""]
    for face, inflow in inlets:
        lines += ["[[inlets]]", f'face = "{face}"', "velocity = " + _vector(inflow, "m/s"), ""]
    for face in outlets:
        lines += ["[[outlets]]", f'face = "{face}"', ""]
    lines += ["[[cells]]", "position = " + _vector([c * dx for c in centre], "m")]
    if rotation is not None:
        lines.append(f"rotation = {rotation}")
    lines += [f'mesh = {{ type = "capped_tube", radius = "{radius!r} m", length = "{length!r} m", '
              f'resolution = {int(p["resolution"])} }}', "",
              "[[cells.interactions]]", 'type = "skalak"', f'shear_modulus = "{shear_modulus!r} N/m"',
              f"area_dilation = {float(p['area_dilation'])!r}", "",
              "[[cells.interactions]]", 'type = "helfrich_bending"', f'bending_modulus = "{bending!r} J"', "",
              "[[cells.interactions]]", 'type = "volume_conservation"',
              f'modulus = "{volume_modulus!r} Pa"', "",
              "[[cells.interactions]]", 'type = "active_stress"']
    if p["axial"] is not None or p["azimuthal"] is not None or sliding > 0:
        # Microtubule sliding: an extensile stress along the axis lowers the axial tension.
        axial = _si(p["axial"] if p["axial"] is not None else tension, "tension", "axial") - sliding
        azimuthal = _si(p["azimuthal"] if p["azimuthal"] is not None else tension, "tension", "azimuthal")
        lines += [f'axial = "{axial!r} N/m"', f'azimuthal = "{azimuthal!r} N/m"', "axis = [0, 0, 1]"
                  if rotation is None else "axis = [0, 1, 0]"]
    else:
        lines.append(f'tension = "{tension!r} N/m"')
    lines += ["", "[[cells.interactions]]", 'type = "tether"', f'stiffness = "{stiffness!r} N/m"',
              f"base_fraction = {float(p['base_fraction'])!r}", 'end = "z-"', ""]
    if p["elongation"] is not None:
        force = _si(p["elongation"], "force", "elongation")
        lines += ["[[cells.interactions]]", 'type = "tip_force_pair"', f'force = "{force!r} N"', 'end = "z+"',
                  "fraction = 0.05", ""]
    every = every or max(1, steps // 40)
    if p["remesh"]:
        lines += ["[mesh_redistribution]", "every = 50", "strength = 0.5", "passes = 3", "remesh = true",
                  "collapse_ratio = 0.5", "split_ratio = 1.6", ""]
    lines += ["[fragmentation]", f'minimum_neck_radius = "{float(p["neck_fraction"]) * radius!r} m"',
              f"check_every = {int(check_every)}", "",
              "[run]", f"steps = {int(steps)}", f"check_every = {int(check_every)}", "",
              "[observables]", 'cells = ["volume", "area", "centroid", "swellings", "thinnest_neck"]', "",
              "[output.h5md]", f"every = {int(every)}", ""]
    return "\n".join(lines)
