"""Damping zones on the device (``wsph.absorption``): the velocity relaxed towards rest after each RK4 step."""
import warp as wp

# forward-only solver kernels: no adjoint code (half the compile time)
wp.set_module_options({"enable_backward": False})


@wp.func
def damping_rate(x: float, zone: wp.vec3) -> float:
    """sigma(x) = strength xi^2, xi = (x - x0) / (x1 - x0) clipped to [0, 1] (0 before x0);
    zone = (x0, x1, strength) (``wsph.absorption.DampingZone.rate``)."""
    xi = (x - zone[0]) / (zone[1] - zone[0])
    if xi <= 0.0:
        return 0.0
    xi = wp.min(xi, 1.0)
    return zone[2] * xi * xi


@wp.kernel
def relax_velocity(x: wp.array(dtype=wp.vec2), dt: wp.array(dtype=float), zones: wp.array(dtype=wp.vec3),
                   u: wp.array(dtype=wp.vec2)):
    """u <- u exp(-sigma(x) dt), sigma the sum over the zones: du/dt = -sigma u integrated exactly
    over the step, after the RK4 update (operator splitting; stable for any sigma dt)."""
    i = wp.tid()
    s = float(0.0)
    for k in range(zones.shape[0]):
        s += damping_rate(x[i][0], zones[k])
    if s > 0.0:
        u[i] = u[i] * wp.exp(-s * dt[0])
