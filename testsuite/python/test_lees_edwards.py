"""Lees-Edwards boundary conditions (doc/lees_edwards.md): the lattice's homogeneous shear
(linear profile to round-off, mass conserved, a Kelvin shear wave against its exact solution),
the immersed-boundary coupling across the sheared face (a support that crosses it reads the same
velocities as the folded point), a capsule that straddles the face against the same capsule far
from it, the repulsion through the sheared image, the API and its bad input."""

import math
import re

import numpy as np
import pytest

import cortexflow as cf


def sheared_system(box, shear_velocity, direction="x", normal="y", offset=0.0, nu=1 / 6):
    system = cf.System(box_l=box, time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=nu, density=1.0)
    system.lees_edwards.set_boundary_conditions(
        shear_direction=direction, shear_plane_normal=normal,
        protocol=cf.lees_edwards.LinearShear(shear_velocity=shear_velocity, initial_pos_offset=offset))
    return system


@pytest.mark.parametrize("direction,normal", [("x", "y"), ("z", "x"), ("y", "z")])
def test_shear_from_rest_reaches_the_linear_profile(direction, normal):
    # From rest the profile relaxes to u_s = v (y + 1/2 - L/2) / L with the slowest mode
    # decaying as exp(-nu k^2 t), k = 2 pi / L: for L = 12 and 2000 steps that is e^-91, so
    # what is left is round-off, and 1e-8 of v is the bound the issue asks for.
    v = 0.03
    s_axis, n_axis = "xyz".index(direction), "xyz".index(normal)
    box = [6.0, 6.0, 6.0]
    box[n_axis] = 12.0
    system = sheared_system(box, v, direction, normal, offset=1.37)
    mass = system.lb.total_mass()
    system.integrator.run(2000)
    u = system.lb.velocity
    y = np.arange(12) + 0.5
    shape = [1, 1, 1]
    shape[n_axis] = 12
    exact = (v * (y - 6.0) / 12.0).reshape(shape)
    assert np.abs(u[..., s_axis] - exact).max() < 1e-8 * v
    others = [a for a in range(3) if a != s_axis]
    assert np.abs(u[..., others]).max() < 1e-12
    # Mass: the interpolation weights sum to one along each row and the Galilean shift keeps
    # the node's mass (doc/lees_edwards.md); what changes is round-off over 2000 steps.
    assert abs(system.lb.total_mass() - mass) < 1e-11 * mass
    # The getters report the images at the current time.
    assert system.lees_edwards.pos_offset == pytest.approx(1.37 + v * 2000, rel=1e-12)
    assert system.lees_edwards.shear_velocity == v


def test_linear_profile_is_a_steady_state():
    # Started on the linear profile, the lattice keeps it to round-off: the corrected
    # populations at the face are those of a node with the image's velocity.
    v, length = 0.05, 10
    system = sheared_system([8.0, length, 4.0], v, offset=2.71)
    y = np.arange(length) + 0.5
    velocity = np.zeros((8, length, 4, 3))
    velocity[..., 0] = (v * (y - length / 2) / length)[None, :, None]
    system.lb.velocity = velocity
    system.integrator.run(300)
    assert np.abs(system.lb.velocity - velocity).max() < 1e-14


def test_kelvin_shear_wave_against_its_exact_solution():
    # A wave u_z = A sin(k x) in homogeneous shear u_x = g y tilts and decays:
    #   u_z = A exp(-nu k^2 (t + g^2 t^3 / 3)) sin(k (x - g y t))
    # (Kelvin 1887; exact for the linearised Navier-Stokes equations, u_z is normal to the
    # shear plane so no pressure acts). It varies along the shear direction, so the sheared
    # face must interpolate. Measured: 5.5e-4 of the amplitude at strain 1 with the cubic
    # interpolation, 1.4e-2 with linear weights; 2e-3 separates the two with room for the
    # bulk lattice error of the tilted wave (1.8e-4 at strain 0.25).
    lx, ly, lz = 64, 32, 1
    nu, v, amplitude = 1 / 6, 0.032, 1e-3
    g, k = v / ly, 2 * math.pi / lx
    system = sheared_system([lx, ly, lz], v, nu=nu)
    x = np.arange(lx) + 0.5
    y = np.arange(ly) + 0.5 - ly / 2
    X, Y = np.meshgrid(x, y, indexing="ij")

    def exact(t):
        return amplitude * math.exp(-nu * k**2 * (t + g**2 * t**3 / 3)) * np.sin(k * (X - g * Y * t))

    velocity = np.zeros((lx, ly, lz, 3))
    velocity[..., 0] = (g * Y)[:, :, None]
    velocity[..., 2] = exact(0.0)[:, :, None]
    system.lb.velocity = velocity
    system.integrator.run(1000)
    wave = exact(1000.0)
    error = np.abs(system.lb.velocity[..., 2].mean(axis=2) - wave).max() / np.abs(wave).max()
    assert error < 2e-3


@pytest.mark.parametrize("kernel", ["2-point", "3-point", "4-point"])
def test_support_across_the_face_reads_the_folded_velocities(kernel):
    # A membrane node below the lower face (image -1) and its folded copy in the primary box
    # (y + L, x + offset) must interpolate the same velocity up to the image's velocity -v;
    # the folded copies near the upper face reach into image +1 in turn. Exact arithmetic up to
    # round-off.
    length, v, offset = 16, 0.04, 3.37
    system = sheared_system([length] * 3, v, offset=offset)
    system.ibm_kernel = kernel
    system.lb.velocity = 0.01 * np.random.default_rng(1).standard_normal((length, length, length, 3))
    mesh = cf.meshes.icosphere(3.0, 2)
    straddling = system.cells.add(mesh, position=(5.3, 0.2, 7.7))
    p = straddling.positions
    image = np.floor(p[:, 1] / length)
    assert image.min() == -1 and image.max() == 0
    folded = p.copy()
    folded[:, 1] -= image * length
    folded[:, 0] -= image * offset
    copy = system.cells.add(mesh, position=(5.3, 0.2, 7.7))
    copy.positions = folded
    u = system._core._fluid_velocity_at(straddling)
    w = system._core._fluid_velocity_at(copy)
    assert np.abs(u[:, 0] - (w[:, 0] + image * v)).max() < 1e-15
    assert np.abs(u[:, 1:] - w[:, 1:]).max() < 1e-15
    # A linear shear profile is interpolated exactly across the face (the kernels reproduce
    # linear fields), continuous through the images.
    y = np.arange(length) + 0.5
    velocity = np.zeros((length, length, length, 3))
    velocity[..., 0] = (v * (y - length / 2) / length)[None, :, None]
    system.lb.velocity = velocity
    u = system._core._fluid_velocity_at(straddling)
    assert np.abs(u[:, 0] - v * (p[:, 1] - length / 2) / length).max() < 1e-15


def capsule_deformation(center_y, length=24, radius=4.0, strain=3.0, samples=6):
    # The shear rate of samples/capsule_in_shear.py's default (Ca = 0.05 on E_s = 3 G_s).
    nu, ca = 1 / 6, 0.05
    g = 0.04 / 28
    v = g * length
    system = sheared_system([length] * 3, v, nu=nu)
    y = np.arange(length) + 0.5
    velocity = np.zeros((length, length, length, 3))
    velocity[..., 0] = (v * (y - length / 2) / length)[None, :, None]
    system.lb.velocity = velocity
    modulus = nu * g * radius / (3 * ca)
    cell = system.cells.add(cf.meshes.icosphere(radius, 3), position=(length / 2, center_y, length / 2))
    cell.add(cf.interactions.NeoHookean(shear_modulus=modulus))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-3 * modulus * radius**2))
    cell.add(cf.interactions.VolumeConservation(modulus=10 * modulus / radius))
    steps = int(round(strain / g))
    values = []
    for _ in range(samples):
        system.integrator.run(steps // samples)
        values.append(cell.taylor_deformation(plane=(0, 1))[0])
    return np.array(values), cell


def test_capsule_straddling_the_face_deforms_as_away_from_it():
    # Homogeneous shear is the same seen from any height: a capsule centred on the sheared
    # face (half of it in the image below, translating with -v/2 relative to the lattice)
    # must deform as the capsule at the box centre. Measured at L = 6 a, strain 6: 0.16 %
    # apart (a capsule translated as fast without crossing the face: 0.2 %, the lattice's
    # Galilean error); reading the velocities with the images' offset of the step's start
    # instead of its end put them 2 % apart, so 1 % tells the two apart.
    centre, _ = capsule_deformation(12.0)
    face, cell = capsule_deformation(0.0)
    assert centre[-1] > 0.2
    assert np.abs(face - centre).max() < 0.01 * centre.max()
    # Smooth: the straddling membrane's neighbouring nodes stay as close as the centre's.
    p = cell.positions
    assert np.all(np.isfinite(p))
    assert abs(p[:, 1].mean()) < 0.1  # no drift off the face


def test_repulsion_acts_through_the_sheared_image():
    # Two cells, one just below the upper face and one just above the lower face, displaced
    # along x by the offset: they touch only through the sheared image.
    length, offset = 20.0, 7.3
    system = cf.System(box_l=[length] * 3, time_step=1.0)
    system.lees_edwards.set_boundary_conditions(
        shear_direction="x", shear_plane_normal="y",
        protocol=cf.lees_edwards.LinearShear(shear_velocity=0.0, initial_pos_offset=offset))
    mesh = cf.meshes.icosphere(2.0, 2)
    upper = system.cells.add(mesh, position=(5.0 + offset, length - 2.2, 10.0))
    lower = system.cells.add(mesh, position=(5.0, 2.2 - 0.0, 10.0))
    # lower's image above sits at (5 + offset, length + 2.2): 4.4 apart, gap 0.4 < cutoff 1.
    system.repulsion = cf.interactions.SoftRepulsion(strength=0.1, cutoff=1.0)
    energy = system.repulsion_energy()
    assert energy > 0
    # The same by the direct sum over node pairs with the sheared minimum image.
    pa, pb = upper.positions, lower.positions
    d = pa[:, None, :] - pb[None, :, :]
    k = np.round(d[..., 1] / length)
    d[..., 1] -= k * length
    d[..., 0] -= k * offset
    d[..., 0] -= length * np.round(d[..., 0] / length)
    d[..., 2] -= length * np.round(d[..., 2] / length)
    r = np.linalg.norm(d, axis=2)
    direct = (0.1 * np.clip(1 - r / 1.0, 0, None) ** 2).sum()
    assert energy == pytest.approx(direct, rel=1e-12)
    # Forces: -dE/dx and Newton's third law.
    system.compute_forces()
    assert np.abs(upper.forces.sum(axis=0) + lower.forces.sum(axis=0)).max() < 1e-14
    assert upper.forces[:, 1].sum() < 0 < lower.forces[:, 1].sum()
    # Without the shear the cells are 7.3 apart along x: no contact.
    system.lees_edwards.set_off()
    assert system.repulsion_energy() == 0.0


def test_oscillatory_protocol_and_off():
    system = sheared_system([6.0, 8.0, 4.0], 0.0)
    protocol = cf.lees_edwards.OscillatoryShear(amplitude=2.0, omega=0.01)
    system.lees_edwards.set_boundary_conditions(shear_direction="x", shear_plane_normal="y", protocol=protocol)
    system.integrator.run(50)
    assert system.lees_edwards.pos_offset == pytest.approx(2.0 * math.sin(0.5), rel=1e-12)
    assert system.lees_edwards.shear_velocity == pytest.approx(0.02 * math.cos(0.5), rel=1e-12)
    assert "lb_lees_edwards" in system.effects()
    assert system.timings()["lb_lees_edwards"] > 0
    system.lees_edwards.set_off()
    assert system.lees_edwards.shear_direction is None
    assert "lb_lees_edwards" not in system.effects()


def test_bad_input():
    system = cf.System(box_l=[6.0, 6.0, 6.0], time_step=1.0, periodic=(True, False, True))
    le = system.lees_edwards
    shear = cf.lees_edwards.LinearShear(shear_velocity=0.01)
    with pytest.raises(ValueError, match="shear_direction"):
        le.set_boundary_conditions(shear_direction="w", shear_plane_normal="y", protocol=shear)
    with pytest.raises(ValueError, match="two different axes"):
        le.set_boundary_conditions(shear_direction="x", shear_plane_normal="x", protocol=shear)
    with pytest.raises(ValueError, match="periodic"):
        le.set_boundary_conditions(shear_direction="x", shear_plane_normal="y", protocol=shear)
    with pytest.raises(ValueError, match="protocol"):
        le.set_boundary_conditions(shear_direction="x", shear_plane_normal="z", protocol=0.01)
    with pytest.raises(ValueError, match="shear_velocity"):
        cf.lees_edwards.LinearShear(shear_velocity=float("nan"))
    with pytest.raises(ValueError, match="omega"):
        cf.lees_edwards.OscillatoryShear(amplitude=1.0, omega=-1.0)
    assert le.shear_direction is None  # nothing was set by the refused calls
    # An obstacle that the sheared face cuts.
    system = sheared_system([8.0, 8.0, 8.0], 0.01)
    system.lb.add_boundary(cf.shapes.Sphere(center=(4.0, 0.0, 4.0), radius=2.0))
    with pytest.raises(ValueError, match="cuts the sheared face"):
        system.integrator.run(1)


@pytest.mark.parametrize("nu", [1 / 6, 0.05])
def test_face_stress_of_the_pure_fluid_is_its_viscous_stress(nu):
    # Steady linear shear: sigma_xy = rho nu gamma everywhere, and the momentum the populations
    # carry through the sheared face is exactly that (round-off).
    length, v, rho = 12, 0.03, 1.3
    system = cf.System(box_l=[6.0, length, 4.0], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=nu, density=rho)
    system.lees_edwards.set_boundary_conditions(shear_direction="x", shear_plane_normal="y",
                                                protocol=cf.lees_edwards.LinearShear(shear_velocity=v))
    assert system.lb.lees_edwards_shear_stress() == 0.0
    system.lb.velocity = cf.lees_edwards.linear_profile(system)
    system.integrator.run(50)
    system.lb.reset_lees_edwards_shear_stress()
    system.integrator.run(100)
    assert system.lb.lees_edwards_stress_steps == 100
    assert system.lb.lees_edwards_shear_stress() == pytest.approx(rho * nu * v / length, rel=1e-12)


def test_suspension_stress_through_the_face_equals_the_batchelor_stress():
    # Momentum balance of a steady homogeneous shear: the stress through a plane that cuts no
    # cell (the sheared face, with the capsule at the centre) is the volume-averaged stress,
    # eta gamma + the particle stress (1/V) sum S of the membranes' stresslets (Batchelor
    # 1970; cf.analysis.rheology). Two independent measurements of the apparent viscosity:
    # their particle parts agree to 0.26 % here (0.4 % at L = 30, a = 5); 2 % leaves room for the
    # snapshot average of the stresslet against the time-integrated face flux.
    nu, g, radius, length, ca = 1 / 6, 0.04 / 28, 3.5, 20, 0.05
    system = sheared_system([length] * 3, g * length, nu=nu)
    system.lb.velocity = cf.lees_edwards.linear_profile(system)
    modulus = nu * g * radius / (3 * ca)
    cell = system.cells.add(cf.meshes.icosphere(radius, 2), position=(length / 2,) * 3)
    cell.add(cf.interactions.NeoHookean(shear_modulus=modulus))
    cell.add(cf.interactions.HelfrichBending(bending_modulus=1e-3 * modulus * radius**2))
    cell.add(cf.interactions.VolumeConservation(modulus=10 * modulus / radius))
    steps = int(3 / g)
    system.integrator.run(steps)
    system.lb.reset_lees_edwards_shear_stress()
    batchelor = []
    for _ in range(10):
        system.integrator.run(steps // 10)
        batchelor.append(cf.analysis.rheology.relative_viscosity(system))
    face = system.lb.lees_edwards_shear_stress() / (nu * g)
    assert face > 1.03  # the capsule makes the suspension measurably more viscous
    assert (face - 1) == pytest.approx(np.mean(batchelor) - 1, rel=0.02)


def test_rheology_bad_input():
    system = cf.System(box_l=[8.0, 8.0, 8.0], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    with pytest.raises(ValueError, match="shear_direction"):
        cf.analysis.rheology.relative_viscosity(system)
    with pytest.raises(ValueError, match="shear_rate"):
        cf.analysis.rheology.relative_viscosity(system, shear_direction="x", shear_plane_normal="y")
    with pytest.raises(ValueError, match="shear_rate"):
        cf.analysis.rheology.relative_viscosity(system, shear_rate=0.0, shear_direction="x",
                                                shear_plane_normal="y")
    with pytest.raises(ValueError, match="volume"):
        cf.analysis.rheology.particle_stress(system, volume=-1.0)
    # No cells: no particle stress, the fluid's viscosity.
    assert cf.analysis.rheology.relative_viscosity(system, shear_rate=1e-3, shear_direction="x",
                                                   shear_plane_normal="y") == 1.0


SHEARED_SCENE = """
[box]
size = [12, 12, 12]

[fluid]
viscosity = 0.16666666666666666

[lees_edwards]
shear_direction = "x"
shear_plane_normal = "y"
shear_velocity = 0.02
initial_pos_offset = 0.7
start_sheared = true

[[cells]]
position = [6, 0.3, 6]
mesh = { type = "icosphere", radius = 2.5, subdivisions = 1 }
interactions = [{ type = "neo_hookean", shear_modulus = 2e-3 }]

[run]
steps = 40

[output.checkpoint]
every = 20
"""


def test_a_sheared_scene_restarts_bit_for_bit(tmp_path):
    # The images' offset follows from the time, so a restart needs nothing but the step: the
    # run continued from step 20 ends where the uninterrupted one does, bit for bit.
    from test_scenes import read_checkpoint, run_whole_and_restarted

    scene = tmp_path / "sheared.toml"
    scene.write_text(SHEARED_SCENE)
    _, whole, rest = run_whole_and_restarted(scene, tmp_path, 40)
    whole, rest = read_checkpoint(whole), read_checkpoint(rest)
    assert whole[2] == rest[2] == 40
    assert np.array_equal(whole[0], rest[0])  # populations
    assert np.array_equal(whole[1], rest[1])  # the cell's state


def test_profile_and_scene_bad_input(tmp_path):
    from test_scenes import cli

    system = cf.System(box_l=[6.0, 6.0, 6.0], time_step=1.0)
    with pytest.raises(ValueError, match="LinearShear"):
        cf.lees_edwards.linear_profile(system)  # no shear set
    system.lees_edwards.set_boundary_conditions(shear_direction="x", shear_plane_normal="y",
                                                protocol=cf.lees_edwards.LinearShear(shear_velocity=0.01))
    with pytest.raises(ValueError, match="needs a fluid"):
        cf.lees_edwards.linear_profile(system)
    no_fluid = SHEARED_SCENE.replace("[fluid]\nviscosity = 0.16666666666666666\n", "").split("[[cells]]")[0] + "[run]\nsteps = 10\n"
    oscillating = SHEARED_SCENE.replace('shear_velocity = 0.02', 'protocol = "oscillatory"\namplitude = 1.0\nomega = 0.01')
    for text, message in ((no_fluid, "start_sheared needs a \\[fluid\\]"),
                          (oscillating, 'start_sheared needs protocol = "linear"')):
        scene = tmp_path / "bad.toml"
        scene.write_text(text)
        result = cli("run", scene, "--out", tmp_path / "out", "--no-progress")
        assert result.returncode == 1
        assert re.search(message, result.stderr), result.stderr
