"""Scene builders shared by the Python tests."""

import cortexflow as cf


def channel(width, collision="trt", force_density=1e-6, kinematic_viscosity=1.0 / 6.0, agrid=1.0,
            tau=1.0, density=1.0, length=1):
    """Plane channel: `width` fluid nodes between walls normal to y, halfway between nodes."""
    ny = width + 2
    system = cf.System(box_l=[length * agrid, ny * agrid, length * agrid], time_step=tau)
    lb = cf.LBFluid(agrid=agrid, tau=tau, density=density, kinematic_viscosity=kinematic_viscosity,
                    collision=collision, ext_force_density=(force_density, 0.0, 0.0))
    system.lb = lb
    lb.add_boundary(cf.shapes.Wall(normal=(0, 1, 0), dist=1.0 * agrid))
    lb.add_boundary(cf.shapes.Wall(normal=(0, -1, 0), dist=-(ny - 1.0) * agrid))
    return system, lb
