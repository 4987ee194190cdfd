"""Device-side maxima and the time step: nothing is copied to the host per step."""
import warp as wp

# forward-only solver kernels: no adjoint code (half the compile time)
wp.set_module_options({"enable_backward": False})

from .numerics import FluidParams, StepControl


@wp.kernel
def speed_accel_max(
    u: wp.array(dtype=wp.vec2),
    du_dt: wp.array(dtype=wp.vec2),
    block: int,
    stride: int,
    maxima: wp.array(dtype=float),
):
    """maxima[0] = max |u| [m/s], maxima[1] = max |du/dt| [m/s^2] (block reduce + one atomic per block).

    Launch with ``wp.launch_tiled``; ``block`` = block_dim and ``stride`` = total
    threads (on the CPU, one block of one thread loops over everything).
    """
    b, lane = wp.tid()
    i = b * block + lane
    vmax = float(0.0)
    amax = float(0.0)
    while i < u.shape[0]:
        vmax = wp.max(vmax, wp.length(u[i]))
        amax = wp.max(amax, wp.length(du_dt[i]))
        i += stride
    tv = wp.tile_max(wp.tile(vmax))
    ta = wp.tile_max(wp.tile(amax))
    if lane == 0:
        wp.atomic_max(maxima, 0, tv[0])
        wp.atomic_max(maxima, 1, ta[0])


@wp.func
def stable_time_step(u_max: float, a_max: float, prm: FluidParams, ctl: StepControl) -> float:
    """dt = min(C_a h/(c0 + |u|max), C_v h^2/nu_art, C_f sqrt(h/|a|max), skin/((1+2 eps_X)|u|max)).

    Acoustic and force criteria as in Monaghan (1992) and Antuono et al. (2010) for
    RK4 delta-SPH, the viscous one with nu_art = alpha h c0 / 8 (Monaghan 2005);
    the last keeps every particle within the neighbour grid's skin during a step.
    """
    dt = ctl.cfl_acoustic * prm.h / (prm.c0 + u_max)
    if ctl.nu_art > 0.0:
        dt = wp.min(dt, ctl.cfl_viscous * prm.h * prm.h / ctl.nu_art)
    if a_max > 0.0:
        dt = wp.min(dt, ctl.cfl_force * wp.sqrt(prm.h / a_max))
    if u_max > 0.0:
        dt = wp.min(dt, ctl.skin / ((1.0 + 2.0 * prm.eps_x) * u_max))
    return wp.min(dt, ctl.dt_max)


@wp.kernel
def choose_time_step(
    maxima: wp.array(dtype=float),
    prm: FluidParams,
    ctl: StepControl,
    time: wp.array(dtype=wp.float64),
    t_stop: wp.array(dtype=wp.float64),
    dt: wp.array(dtype=float),
    t_next: wp.array(dtype=wp.float64),
    dt_stable: wp.array(dtype=float),
):
    """dt = stable_time_step, clipped so that the step ends exactly on t_stop; resets maxima.

    dt_stable keeps the unclipped value (logs, host step estimates). t_next is the time at the end of the step: t_stop itself when the step was
    clipped (output times are hit exactly), t + dt otherwise. Once t = t_stop,
    dt = 0 and further steps leave the state unchanged. A step that would leave
    less than one dt before t_stop is split in two halves instead.
    """
    step = stable_time_step(maxima[0], maxima[1], prm, ctl)
    dt_stable[0] = step
    t = time[0]
    left = t_stop[0] - t
    if left <= wp.float64(0.0):
        dt[0] = 0.0
        t_next[0] = t
    elif wp.float64(step) >= left:
        dt[0] = float(left)
        t_next[0] = t_stop[0]
    else:
        if wp.float64(2.0 * step) > left:
            step = float(left * wp.float64(0.5))
        dt[0] = step
        t_next[0] = t + wp.float64(step)
    maxima[0] = 0.0
    maxima[1] = 0.0
