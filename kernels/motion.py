"""Prescribed body motion on the device: the motion tables of ``wsph.motion`` interpolated at
each RK4 stage time."""
import warp as wp

# forward-only solver kernels: no adjoint code (half the compile time)
wp.set_module_options({"enable_backward": False})

from .bodies import Solids


@wp.kernel
def body_kinematics(
    time: wp.array(dtype=wp.float64),
    dt: wp.array(dtype=float),
    c_stage: float,
    motion_body: wp.array(dtype=wp.int32),
    motion_first: wp.array(dtype=wp.int32),
    motion_count: wp.array(dtype=wp.int32),
    motion_dt: wp.array(dtype=float),
    motion_wrap: wp.array(dtype=wp.vec2),
    table_d: wp.array(dtype=wp.vec2),
    table_v: wp.array(dtype=wp.vec2),
    table_a: wp.array(dtype=wp.vec2),
    solids: Solids,
):
    """Displacement, velocity, acceleration of each moving body at t + c dt (linear in the table).

    motion_wrap = (t_w, P): beyond t_w + P the motion repeats with period P (0: held at the end).
    """
    m = wp.tid()
    b = motion_body[m]
    tw = wp.float64(motion_wrap[m][0])
    period = wp.float64(motion_wrap[m][1])
    t64 = time[0] + wp.float64(c_stage * dt[0])
    if period > wp.float64(0.0) and t64 > tw + period:
        t64 = tw + wp.mod(t64 - tw, period)
    t = float(t64)
    q = wp.max(t / motion_dt[m], 0.0)
    n = motion_count[m]
    i = wp.min(int(q), n - 2)
    w = wp.min(q - float(i), 1.0)
    k = motion_first[m] + i
    solids.offset[b] = table_d[k] * (1.0 - w) + table_d[k + 1] * w
    solids.velocity[b] = table_v[k] * (1.0 - w) + table_v[k + 1] * w
    solids.accel[b] = table_a[k] * (1.0 - w) + table_a[k + 1] * w
