"""Bodies and their sectors as the kernels see them (the paper, Fig. 2; docs/design.md, "Ghosts").

Index 0 is the container, bodies are 1..B in scene order. A convex body is its faces: a point
a_k on each and the outward unit normal n_k, in the body's frame; ``Solids.offset`` moves the
frame. The *sector* of a point x is argmax_k (x - a_k) . n_k, so the sector boundaries are the
outward bisectors at the corners: sectors are data, not code.
"""
import warp as wp

# forward-only solver kernels: no adjoint code (half the compile time)
wp.set_module_options({"enable_backward": False})

#: sector index of a slot or a point that any fluid may serve (single-node ghosts, free probes)
ANY_SECTOR = wp.constant(-1)


@wp.struct
class Solids:
    """Bodies and their faces as the kernels see them (index 0 is the fixed container).

    offset    (B,) vec2   current displacement of each body from its reference [m]
    velocity  (B,) vec2   body velocity [m/s]
    accel     (B,) vec2   body acceleration [m/s^2]
    face_a    (F,) vec2   a point of each face, body frame [m]
    face_n    (F,) vec2   outward unit normal of each face
    face_first(B,) int32  first face of each body;  face_count (B,) int32
    moving    (M,) int32  the bodies with a prescribed motion
    """

    offset: wp.array(dtype=wp.vec2)
    velocity: wp.array(dtype=wp.vec2)
    accel: wp.array(dtype=wp.vec2)
    face_a: wp.array(dtype=wp.vec2)
    face_n: wp.array(dtype=wp.vec2)
    face_first: wp.array(dtype=wp.int32)
    face_count: wp.array(dtype=wp.int32)
    moving: wp.array(dtype=wp.int32)


@wp.func
def sector_of(x: wp.vec2, body: int, solids: Solids) -> int:
    """Sector (face index within the body) containing x: argmax_k (x - a_k) . n_k."""
    first = solids.face_first[body]
    xl = x - solids.offset[body]
    best = int(0)
    best_d = float(-1.0e30)
    for k in range(solids.face_count[body]):
        d = wp.dot(xl - solids.face_a[first + k], solids.face_n[first + k])
        if d > best_d:
            best_d = d
            best = k
    return best


@wp.func
def body_signed_distance(x: wp.vec2, body: int, solids: Solids) -> float:
    """max_k (x - a_k) . n_k: negative inside the convex body, positive outside (a lower bound
    of the distance there)."""
    first = solids.face_first[body]
    xl = x - solids.offset[body]
    d = float(-1.0e30)
    for k in range(solids.face_count[body]):
        d = wp.max(d, wp.dot(xl - solids.face_a[first + k], solids.face_n[first + k]))
    return d


@wp.func
def in_sector(x: wp.vec2, sector_body: int, sector: int, solids: Solids) -> bool:
    """True when x may contribute to an interpolation restricted to (sector_body, sector)."""
    if sector_body < 0 or sector < 0:
        return True
    return sector_of(x, sector_body, solids) == sector
