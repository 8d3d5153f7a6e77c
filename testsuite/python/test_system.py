"""System, integrator and the effect pipeline."""

import numpy as np
import pytest

import cortexflow as cf


def test_system_stores_its_parameters():
    system = cf.System(box_l=[4, 5, 6], time_step=0.5, periodic=(True, False, True), seed=3)
    assert np.allclose(system.box_l, [4, 5, 6])
    assert system.time_step == 0.5
    assert system.periodic == (True, False, True)
    assert system.seed == 3
    assert system.step == 0 and system.lb is None


def test_empty_system_runs_and_counts_steps():
    system = cf.System(box_l=[4, 4, 4], time_step=0.1)
    system.integrator.run(10)
    assert system.step == 10
    assert system.time == pytest.approx(1.0)
    assert system.effects() == []
    assert system.timings() == {}


def test_pipeline_holds_only_enabled_effects():
    system = cf.System(box_l=[4, 6, 4], time_step=1.0)
    system.lb = cf.LBFluid()
    # Periodic box without boundaries: no bounce-back effect at all (periodicity is closed
    # inside the kernel).
    assert system.effects() == ["lb_collide_stream", "lb_stability_check"]
    system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    assert system.effects() == ["lb_collide_stream", "lb_bounce_back", "lb_stability_check"]


def test_timings_are_seconds_per_step_of_each_effect():
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    system.lb = cf.LBFluid()
    system.integrator.run(200)
    timings = system.timings()
    assert set(timings) == {"lb_collide_stream", "lb_stability_check"}
    assert all(t > 0.0 for t in timings.values())
    assert system.call_counts() == {"lb_collide_stream": 200, "lb_stability_check": 2}
    system.reset_timings()
    assert set(system.call_counts().values()) == {0}
    assert all(t == 0.0 for t in system.timings().values())


def test_lb_runs_every_k_steps_when_tau_is_k_time_steps():
    system = cf.System(box_l=[4, 4, 4], time_step=0.25)
    system.lb = cf.LBFluid(tau=1.0, kinematic_viscosity=1.0)
    system.integrator.run(12)
    assert system.call_counts()["lb_collide_stream"] == 3


def test_progress_bar_runs_all_steps(capsys):
    system = cf.System(box_l=[4, 4, 4], time_step=1.0)
    system.lb = cf.LBFluid()
    system.integrator.run(250, progress=True)
    assert system.step == 250
    assert "250/250" in capsys.readouterr().err


def test_unstable_run_raises_runtime_error():
    system = cf.System(box_l=[4, 6, 4], time_step=1.0)
    # A lattice force of 0.5 per step drives the velocity far beyond the speed of sound.
    system.lb = cf.LBFluid(kinematic_viscosity=0.01, ext_force_density=(0.5, 0, 0))
    system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    # The state is checked every 100 steps, at the end of each interval.
    with pytest.raises(RuntimeError, match="unstable by step 100: peak velocity"):
        system.integrator.run(150)


def test_random_high_velocity_blows_up_with_a_clear_error():
    system = cf.System(box_l=[8, 8, 8], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1e-4)
    rng = np.random.default_rng(0)
    system.lb.velocity = rng.uniform(-0.5, 0.5, size=(8, 8, 8, 3))
    with pytest.raises(RuntimeError, match="unstable"):
        system.integrator.run(500)


def test_run_until_steady_reports_steps_and_failure():
    system = cf.System(box_l=[1, 10, 1], time_step=1.0)
    system.lb = cf.LBFluid(ext_force_density=(1e-6, 0, 0))
    system.lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    system.lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-9.0))
    steps = system.integrator.run_until_steady(tolerance=1e-9, check_every=100)
    assert steps % 100 == 0 and system.step == steps
    with pytest.raises(RuntimeError, match="max_steps"):
        system.integrator.run_until_steady(tolerance=1e-30, check_every=10, max_steps=20)


def test_build_info_names_the_libraries():
    info = cf.build_info()
    for key in ("version", "eigen", "boost", "fftw", "hdf5", "mpi"):
        assert info[key]
    assert "parallel" in info["hdf5"]
    assert cf.__version__ == info["version"]


def test_thread_count_can_be_set():
    before = cf.get_num_threads()
    cf.set_num_threads(1)
    assert cf.get_num_threads() == 1
    cf.set_num_threads(before)
    with pytest.raises(ValueError, match="threads"):
        cf.set_num_threads(0)


def test_mpi_traffic_is_zero_on_one_rank_and_checks_its_argument():
    # One rank sends nothing, whatever runs (testsuite/mpi/test_mpi_traffic.py counts ranks').
    system = cf.System(box_l=[8.0, 8.0, 8.0], time_step=1.0)
    system.lb = cf.LBFluid(kinematic_viscosity=1 / 6)
    system.integrator.run(3, progress=False)
    traffic = cf.mpi_traffic(reset=True)
    assert set(traffic) == {"halo_bytes", "halo_messages", "exchange_bytes", "exchange_calls", "neighbour_bytes",
                            "neighbour_messages", "reduce_bytes", "reduce_calls", "broadcast_bytes", "broadcast_calls",
                            "gather_bytes", "gather_calls"}
    assert not any(traffic.values())
    with pytest.raises(ValueError, match="reset = 1 is not allowed"):
        cf.mpi_traffic(reset=1)
