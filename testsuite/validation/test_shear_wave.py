"""Shear-wave decay: a sinusoidal shear wave u_x = A sin(k y) in a periodic box decays as
exp(-nu k^2 t) (Krueger et al. 2017, sec. 4.3: the standard check that the scheme has the set
viscosity nu = c_s^2 (tau_lb - 1/2)). The lattice adds an O((k a)^2) dispersion error whose
coefficient depends on the relaxation time, so we require second-order convergence to the set
viscosity (error ratio 4 when the wavelength doubles; measured 3.9-4.1) and less than 1 % at a
wavelength of 64 nodes (measured at most 0.7 %, at nu = 0.5, tau_lb = 2).

The decay rate is measured after 0.2 decay times, once the non-equilibrium stress, absent from
the equilibrium initial state, has built up.
"""

import numpy as np
import pytest

import cortexflow as cf


def viscosity_error(wavelength, collision, kinematic_viscosity, agrid=1.0, tau=1.0):
    system = cf.System(box_l=[agrid, wavelength * agrid, agrid], time_step=tau)
    lb = cf.LBFluid(agrid=agrid, tau=tau, kinematic_viscosity=kinematic_viscosity,
                    collision=collision)
    system.lb = lb
    y = (np.arange(wavelength) + 0.5) * agrid
    k = 2 * np.pi / (wavelength * agrid)
    velocity = np.zeros((1, wavelength, 1, 3))
    velocity[0, :, 0, 0] = 1e-4 * np.sin(k * y)
    lb.velocity = velocity
    decay_time = 1.0 / (kinematic_viscosity * k * k)
    system.integrator.run(int(round(0.2 * decay_time / tau)))
    start = lb.velocity[0, :, 0, 0] @ np.sin(k * y)
    steps = int(round(0.5 * decay_time / tau))
    system.integrator.run(steps)
    end = lb.velocity[0, :, 0, 0] @ np.sin(k * y)
    measured = -np.log(end / start) / (k * k * steps * tau)
    return measured / kinematic_viscosity - 1.0


@pytest.mark.parametrize("collision", ["bgk", "trt", "mrt"])
@pytest.mark.parametrize("kinematic_viscosity", [0.02, 1.0 / 6.0, 0.5])
def test_shear_wave_decays_with_the_set_viscosity(collision, kinematic_viscosity):
    coarse = viscosity_error(32, collision, kinematic_viscosity)
    fine = viscosity_error(64, collision, kinematic_viscosity)
    assert abs(fine) < 0.01
    if abs(coarse) > 1e-5:  # BGK at tau_lb = 1 is already exact to 1e-6: no ratio to take
        assert 3.5 < coarse / fine < 4.5


@pytest.mark.parametrize("collision", ["trt", "mrt"])
def test_shear_wave_in_physical_units(collision):
    # nu = 0.5 with agrid = 0.5 and tau = 0.05 is nu_lb = 0.1.
    assert abs(viscosity_error(64, collision, 0.5, agrid=0.5, tau=0.05)) < 0.01


@pytest.mark.parametrize("collision", ["trt", "mrt"])
@pytest.mark.parametrize("kinematic_viscosity", [0.02, 1.0 / 6.0, 0.5])
def test_shear_wave_viscosity_within_half_a_percent_at_wavelength_128(collision,
                                                                       kinematic_viscosity):
    # The 0.5 %: met at wavelength 64 for nu <= 1/6 and at 128 for all (measured at
    # most 0.17 %, at nu = 0.5).
    assert abs(viscosity_error(128, collision, kinematic_viscosity)) < 0.005
