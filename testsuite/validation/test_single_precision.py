"""Single precision: the same physics with float populations and kernels.

Floats carry populations of order w_i rho ~ 0.05 with a relative round-off of 6e-8, i.e. about
3e-9 absolute; a Poiseuille profile with a peak lattice velocity of 3.6e-3 is then resolved to
about 1e-4 relative (measured 3.5e-5 for TRT and 6.3e-5 for MRT): we require 1e-3. Equipartition
does not depend on the precision: 2 % as in double.
"""

import numpy as np
import pytest

import cortexflow as cf
from cortexflow.analysis import poiseuille


@pytest.mark.parametrize("collision", ["bgk", "trt", "mrt"])
def test_plane_poiseuille_in_single_precision(collision):
    ny = 18
    system = cf.System(box_l=[4, ny, 4], time_step=1.0)
    lb = cf.LBFluid(collision=collision, precision="single", ext_force_density=(1e-4, 0, 0))
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(ny - 1.0)))
    system.integrator.run(20000)
    y = np.arange(ny) + 0.5
    fluid = ~lb.boundary_mask[0, :, 0]
    exact = poiseuille.plane_profile(y, 1.0, ny - 1.0, 1e-4, 1.0, 1.0 / 6.0)
    # BGK at tau = 1 has its own O(H^-2) wall error, 1.8e-3 at H = 16 (see test_poiseuille.py).
    tolerance = 3e-3 if collision == "bgk" else 1e-3
    assert poiseuille.relative_l2_error(lb.velocity[0, :, 0, 0][fluid], exact[fluid]) < tolerance
    assert lb.get_params()["precision"] == "single"


def test_equipartition_in_single_precision():
    system = cf.System(box_l=[16, 16, 16], time_step=1.0, seed=4)
    lb = cf.LBFluid(collision="mrt", precision="single", kT=1e-4)
    system.lb = lb
    system.integrator.run(200)
    u2 = []
    for _ in range(100):
        system.integrator.run(10)
        u2.append((lb.velocity**2).mean(axis=(0, 1, 2)))
    assert np.mean(u2, axis=0) == pytest.approx([1e-4] * 3, rel=0.02)
