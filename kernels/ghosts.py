"""Fixed ghost particles (Marrone et al. 2011) with multi-node slots (the paper, eq. 10).

Every ghost g sits on the dx lattice inside a solid and has up to ``NODE_SLOTS``
interpolation nodes in the fluid. Slot k of ghost g is entry g * NODE_SLOTS + k
of the slot arrays. A slot belongs to a *sector* of a body: when fluid particle i
meets ghost g, it uses the slot whose sector contains i (``ghost_slot_for``).
Ghosts of classical (single-node) solids have one slot with sector ``bodies.ANY_SECTOR``
(sectors: ``bodies.sector_of``).

At every RK4 stage each slot takes pressure and velocity from the interpolation at its node
(``interpolation``), with the hydrostatic and wall-acceleration correction of the pressure and
a free- or no-slip mirror of the velocity (``write_ghost_slot``). A ghost, its nodes and their
mirror normals are fixed in their body's frame and follow its pose (``bodies.world_point``,
``bodies.world_direction``); the wall's velocity and acceleration are those of the body's
material point at the slot's foot, halfway between ghost and node (``bodies.wall_velocity``,
``bodies.wall_acceleration``: rigid motion with rotation; docs/design.md, "Rotating bodies").
"""
import functools

import warp as wp

# forward-only solver kernels: no adjoint code (half the compile time)
wp.set_module_options({"enable_backward": False})

from .bodies import (Solids, body_signed_distance, sector_of, wall_acceleration, wall_velocity, world_direction,
                     world_point)
from .equations import density_of_pressure
from .interpolation import (MODE_DRY, MODE_MLS, VELOCITY_MIN_DET_RATIOS, Interpolated, MlsSums, empty_mls_sums,
                            mls_solve, mls_sums, node_velocity, shepard_partial)
from .neighbours import FluidNeighbours
from .numerics import FluidParams

NODE_SLOTS = wp.constant(4)
# a fluid particle within FOOT_R0 dx of a ghost's foot wets that piece of wall, fading to dry at
# FOOT_R1 dx: a particle touching the wall (height <= dx/2, within dx/2 along it) wets the
# whole ghost column behind it; at rest the first dry foot above a still surface at a side
# wall is sqrt(5)/2 dx = 1.118 dx from the corner particle
FOOT_R0 = wp.constant(0.75)
FOOT_R1 = wp.constant(1.05)
# a node whose Shepard sum is below this share of its rest value is near a free surface: its MLS
# value there extrapolates a film or a surface layer, and its ghost takes no tension (p_g >= 0)
IMMERSED = wp.constant(0.9)
#: node-slot entry of a ghost that no node fills
EMPTY_SLOT = wp.constant(-2)
#: slot mode after the interpolation modes (``interpolation.MODE_*``): the ghost is covered by a
#: moving body this stage
MODE_HIDDEN = wp.constant(3)


@wp.struct
class Ghosts:
    """Ghost particles and their node slots (G ghosts, G * NODE_SLOTS slots).

    ref         (G,)  vec2   position in its body's frame [m]
    x           (G,)  vec2   current position [m]
    body        (G,)  int32  body that carries (moves) the ghost, 0 = container
    sector_body (G,)  int32  body whose sectors choose the slot, -1 = single slot
    no_slip     (G,)  int32  1: no-slip velocity in the viscous term
    volume      ghost volume dx^2 [m^2]: ghosts sit on a fixed lattice and never compress
    node_ref    (S,)  vec2   node position in the body frame [m]
    node_normal (S,)  vec2   mirror normal (face normal or ghost->node direction), body frame
    node_sector (S,)  int32  sector of the slot, ANY_SECTOR or EMPTY_SLOT
    p, rho      (S,)  float  ghost pressure [Pa] and density [kg/m^3] seen through the slot
    u_slip      (S,)  vec2   free-slip ghost velocity (divergence, pressure, XSPH) [m/s]
    u_visc      (S,)  vec2   ghost velocity of the body's condition (viscous term) [m/s]
    grad_rho    (S,)  vec2   ghost density gradient for the delta-SPH term [kg/m^4]
    mode        (S,)  int32  MODE_MLS, MODE_SHEPARD, MODE_DRY or MODE_HIDDEN
    weight      (S,)  float  volume weight of the slot, in [0, 1]: min(uncovered, wet) share of the
                             ghost's cell (``uncovered_share``, ``wet_share``)
    full_weight (S,)  float  Shepard sum sum_j W(x_n - x_j) V_j the node gets at rest in fluid that fills
                             the fluid region (container, bodies and sector cut it; no free surface) [-]
    foot_weight (S,)  float  the same at the slot's foot (x_g + x_n)/2 on the wall (1/2 on a flat wall) [-]
    wet_band    erf(dx / (2h)): the Shepard-ratio step between a node in the top fluid row and one
                a row above a flat free surface (``wet_share``)
    """

    ref: wp.array(dtype=wp.vec2)
    x: wp.array(dtype=wp.vec2)
    body: wp.array(dtype=wp.int32)
    sector_body: wp.array(dtype=wp.int32)
    no_slip: wp.array(dtype=wp.int32)
    volume: float
    node_ref: wp.array(dtype=wp.vec2)
    node_normal: wp.array(dtype=wp.vec2)
    node_sector: wp.array(dtype=wp.int32)
    p: wp.array(dtype=float)
    rho: wp.array(dtype=float)
    u_slip: wp.array(dtype=wp.vec2)
    u_visc: wp.array(dtype=wp.vec2)
    grad_rho: wp.array(dtype=wp.vec2)
    mode: wp.array(dtype=wp.int32)
    weight: wp.array(dtype=float)
    full_weight: wp.array(dtype=float)
    foot_weight: wp.array(dtype=float)
    wet_band: float


@wp.func
def ghost_slot_for(g: int, x_i: wp.vec2, ghosts: Ghosts, solids: Solids) -> int:
    """The slot of ghost g that fluid at x_i uses, or -1 when no valid node serves the pair."""
    sb = ghosts.sector_body[g]
    base = g * NODE_SLOTS
    if sb < 0:
        if ghosts.node_sector[base] == EMPTY_SLOT or ghosts.mode[base] == MODE_HIDDEN:
            return -1
        return base
    s = sector_of(x_i, sb, solids)
    for k in range(NODE_SLOTS):
        if ghosts.node_sector[base + k] == s:
            if ghosts.mode[base + k] == MODE_HIDDEN:
                return -1
            return base + k
    return -1


@wp.func
def uncovered_share(x: wp.vec2, own_body: int, spacing: float, solids: Solids) -> float:
    """Share of a ghost's lattice cell (side ``spacing``) that no moving body covers:
    clamp(1/2 + d/spacing, 0, 1) with d the signed distance to the moving body. A fixed
    ghost lattice slid under by a piston then keeps a continuous total ghost volume."""
    share = float(1.0)
    for m in range(solids.moving.shape[0]):
        b = solids.moving[m]
        if b != own_body:
            d = body_signed_distance(x, b, solids)
            share = wp.min(share, wp.clamp(0.5 + d / spacing, 0.0, 1.0))
    return share


@wp.func
def wet_share(shepard: float, full: float, band: float) -> float:
    """Wet share of a ghost's lattice cell, from the Shepard sum at its node.

    The ghost mirrors the fluid at its node, so its cell is as wet as the node's
    surroundings: with q = shepard / full (1 for a node in fluid that fills the region
    its wall and sector leave it) a flat free surface at a signed depth s above the node
    gives q = (1 + erf(s/h)) / 2, and clamp(1/2 + (q - 1/2) / erf(dx/2h), 0, 1) is 1 for
    a node in the top fluid row (s = dx/2), 0 one row above it, and 1/2 + s/dx to within
    1 % between. Deeper nodes (q > 0.71) get exactly 1.
    """
    if full <= 0.0 or band <= 0.0:
        return 1.0
    return wp.clamp(0.5 + (shepard / full - 0.5) / band, 0.0, 1.0)


@wp.func
def mirror(v: wp.vec2, n: wp.vec2) -> wp.vec2:
    """Reflection of v across the line with unit normal n."""
    return v - 2.0 * wp.dot(v, n) * n


@wp.func
def write_ghost_slot(s: int, g: int, b: int, xg: wp.vec2, xn: wp.vec2, share: float, res: Interpolated,
                     foot_sum: float, foot_r2: float, ghosts: Ghosts, solids: Solids, prm: FluidParams):
    """The ghost values of slot s from the MLS at its node and the Shepard sum at its foot."""
    if s % NODE_SLOTS == 0:
        ghosts.x[g] = xg
    if share <= 0.0:
        ghosts.weight[s] = share
        ghosts.mode[s] = MODE_HIDDEN
        return
    # A ghost mirrors the fluid at its node, and it stands behind a piece of wall, its foot
    # (halfway to the node; the corner point for a corner ghost). Its cell is wet when the node
    # is in water or the wall at its foot is wetted (Shepard sums against the rest-state
    # references, ``wet_share``), or a fluid particle is at the node (within 2/3 dx, fading to
    # dry at dx) or touches the wall at the foot (FOOT_R0, FOOT_R1): films, a surge front,
    # drops against a wall keep the wall behind them. Above a still surface node and foot
    # are both dry. min, not the product: near a moving body the node's Shepard deficit is
    # the body itself, already in ``share``.
    spacing = wp.sqrt(ghosts.volume)
    wet = wp.max(wet_share(res.weight, ghosts.full_weight[s], ghosts.wet_band),
                 wet_share(foot_sum, ghosts.foot_weight[s], ghosts.wet_band))
    wet = wp.max(wet, wp.clamp(3.0 - 3.0 * wp.sqrt(res.r2_min) / spacing, 0.0, 1.0))
    wet = wp.max(wet, wp.clamp((FOOT_R1 - wp.sqrt(foot_r2) / spacing) / (FOOT_R1 - FOOT_R0), 0.0, 1.0))
    ghosts.weight[s] = wp.min(share, wet)
    # the wall at the slot's foot, halfway between ghost and node: rigid motion is linear in the
    # position, so the foot's acceleration is the mean over the ghost-node segment (exact in the
    # pressure's line integral below) and 2 u_wall(foot) - u_n the no-slip image of a rigid flow
    foot = 0.5 * (xg + xn)
    uw = wall_velocity(foot, b, solids)
    acc = prm.gravity - wall_acceleration(foot, b, solids)
    c2 = prm.c0 * prm.c0
    un = res.u
    if res.mode == MODE_DRY:
        un = uw
    rho_n = density_of_pressure(res.p, prm)
    p_g = res.p + rho_n * wp.dot(acc, xg - xn)
    # A wall does not pull on a film: at a node near a free surface the linear MLS extrapolates
    # the film's profile into suction (-0.1 to -2 kPa), and the ghosts then drew a film moving
    # at 0.3 m/s towards a dry wall 0.25 dx into it within 0.12 s, one at 1 m/s 2.4 dx
    # (tests/test_walls.py::test_film_against_a_dry_wall_stays_out). Deeper nodes keep their tension (a paddle's suction stroke).
    if res.weight < IMMERSED * ghosts.full_weight[s]:
        p_g = wp.max(p_g, 0.0)
    n = world_direction(ghosts.node_normal[s], b, solids)
    ghosts.p[s] = p_g
    ghosts.rho[s] = density_of_pressure(p_g, prm)
    u_slip = un + 2.0 * wp.dot(uw - un, n) * n
    ghosts.u_slip[s] = u_slip
    if ghosts.no_slip[g] == 1:
        ghosts.u_visc[s] = 2.0 * uw - un
    else:
        ghosts.u_visc[s] = u_slip
    g_h = acc * (rho_n / c2)
    if res.mode == MODE_MLS:
        ghosts.grad_rho[s] = mirror(res.grad_p / c2 - g_h, n) + g_h
    else:
        ghosts.grad_rho[s] = g_h
    ghosts.mode[s] = res.mode


#: A node slot's sums as one vector, reduced over the lanes of its block in one pass
#: (``node_slot_sums``): entries [0, SLOT_SUMMED) are added (the MLS moment matrix's upper triangle
#: A00 A01 A02 A11 A12 A22, sum W b f V for f = p, u, w, the neighbour count, the foot's Shepard
#: sum), the rest take their minimum (the nearest squared distance at the node, the neighbours'
#: smallest (p, u, w) and their largest as minus the smallest of minus them, the foot's nearest
#: squared distance, and the ghost's uncovered share, the same on every lane). One reduction
#: instead of one a field: each tile reduction ends with a broadcast through shared memory and
#: two barriers, and fourteen of them were a large share of a slot's instructions (docs/design.md,
#: "Neighbour search": one reduction a node slot). Every entry is combined across the lanes in the
#: order its own reduction used, so the reduced sums are bitwise those of field-by-field reductions.
SlotSums = wp.types.vector(length=26, dtype=float)
SLOT_SUMMED = wp.constant(17)
SLOT_FOOT_SUM = wp.constant(16)
SLOT_FOOT_R2 = wp.constant(24)
SLOT_SHARE = wp.constant(25)


@wp.func
def pack_slot_sums(m: MlsSums, foot: wp.vec2, share: float) -> SlotSums:
    """A lane's MLS sums at the node, its (Shepard sum, nearest squared distance) at the foot and
    the ghost's uncovered share as one ``SlotSums`` (A is symmetric: its upper triangle; the count
    exact in float32 below 2^24)."""
    return SlotSums(m.a[0, 0], m.a[0, 1], m.a[0, 2], m.a[1, 1], m.a[1, 2], m.a[2, 2],
                    m.bp[0], m.bp[1], m.bp[2], m.bu[0], m.bu[1], m.bu[2], m.bw[0], m.bw[1], m.bw[2],
                    float(m.count), foot[0],
                    m.r2_min, m.lo[0], m.lo[1], m.lo[2], -m.hi[0], -m.hi[1], -m.hi[2], foot[1], share)


@wp.func
def combine_slot_sums(a: SlotSums, b: SlotSums) -> SlotSums:
    """Two lanes' ``SlotSums`` combined: the summed entries added, the others their minimum."""
    out = a
    for k in range(SLOT_SUMMED):
        out[k] = a[k] + b[k]
    for k in range(SLOT_SUMMED, 26):
        out[k] = wp.min(a[k], b[k])
    return out


@wp.func
def unpack_mls_sums(t: SlotSums) -> MlsSums:
    """The MLS moment sums of a reduced ``SlotSums`` (``pack_slot_sums`` inverted)."""
    out = MlsSums()
    out.a = wp.mat33(t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5])
    out.bp = wp.vec3(t[6], t[7], t[8])
    out.bu = wp.vec3(t[9], t[10], t[11])
    out.bw = wp.vec3(t[12], t[13], t[14])
    out.count = int(t[15])
    out.r2_min = t[17]
    out.lo = wp.vec3(t[18], t[19], t[20])
    out.hi = wp.vec3(-t[21], -t[22], -t[23])
    return out


@functools.cache
def node_slot_sums(search: str, min_blocks_per_sm: int = 0):
    """The sums of every node slot in use at this stage, the first half of a ghost refresh
    (``update_ghosts`` the second): the MLS moment sums at the node over its sector's fluid
    (``interpolation.mls_sums``), the Shepard sum at the foot, halfway between ghost and node
    (``interpolation.shepard_partial``), and the ghost's share not covered by a moving body
    (``uncovered_share``), into ``sums[k]`` for slot ``active_slots[k]`` (a ``SlotSums``); a
    covered ghost (share 0) has no sums.

    Launched tiled: one block of ``lanes`` threads a slot in use; the lanes share the node's and
    the foot's neighbour loops (the rows of cells split among them) and the block combines their
    parts in one reduction (``combine_slot_sums``); lane 0 writes. A thread per slot left the GPU
    nearly idle: a few thousand threads each running two loops of ~100 candidates (0.55 ms per
    step on an H100 whatever the particle count). On the CPU lanes = 1. The fluid is found by
    ``search`` (one of NEIGHBOUR_SEARCHES).

    ``min_blocks_per_sm`` > 0: CUDA launch bounds of (32 threads, that many blocks an SM), which
    cap the registers (65536 / (32 n) a thread: 64 at n = 32, where the block limit of an SM is)
    at the price of spills (``SolidSet.GHOST_MIN_BLOCKS``; none by default).
    """
    node_sums = mls_sums(search, split_rows=True)  # 32 lanes a slot: the rows split among them
    foot_sums = shepard_partial(search, split_rows=True)

    bounds = {"launch_bounds": (32, min_blocks_per_sm)} if min_blocks_per_sm > 0 else {}

    @wp.kernel(module="unique", enable_backward=False, **bounds)
    def node_slot_sums(
        active_slots: wp.array(dtype=wp.int32),
        lanes: int,
        nb: FluidNeighbours,
        x: wp.array(dtype=wp.vec2),
        u: wp.array(dtype=wp.vec2),
        rho: wp.array(dtype=float),
        mass: wp.array(dtype=float),
        ghosts: Ghosts,
        solids: Solids,
        prm: FluidParams,
        sums: wp.array(dtype=SlotSums),
    ):
        blk, lane = wp.tid()
        s = active_slots[blk]
        sector = ghosts.node_sector[s]
        g = s // NODE_SLOTS
        b = ghosts.body[g]
        xg = world_point(ghosts.ref[g], b, solids)
        xn = world_point(ghosts.node_ref[s], b, solids)
        share = uncovered_share(xg, b, wp.sqrt(ghosts.volume), solids)
        sb = ghosts.sector_body[g]
        part = empty_mls_sums()
        foot = wp.vec2(0.0, 1.0e30)
        if share > 0.0:
            part = node_sums(xn, nb, x, u, rho, mass, sb, sector, solids, prm, lane, lanes)
            foot = foot_sums(0.5 * (xg + xn), nb, x, rho, mass, sb, sector, solids, prm, lane, lanes)
        # one block reduction of every lane's part (``combine_slot_sums``); lane 0 writes it
        total = wp.tile_reduce(combine_slot_sums, wp.tile(pack_slot_sums(part, foot, share), preserve_type=True))[0]
        if lane == 0:
            sums[blk] = total

    return node_slot_sums


@functools.cache
def update_ghosts(velocity: str = "mls"):
    """The ghost values of every node slot in use from its sums (``node_slot_sums``), a thread a
    slot: MLS at the node, then the ghost's values (docs/design.md, "Ghosts"). A thread a slot, not
    lane 0 of the sums' block: the solve and the values are serial work, which a block of 32 lanes
    would run on one (the sums' kernel then also held the registers of both).

    ``velocity`` (``Numerics.ghost_velocity``): "mls", u_n from the node's first-order fit with
    p_n; "shepard", u_n the Shepard mean sum W u_j V_j / sum W V_j of the node's neighbours, p_n
    still MLS; "conditioned", the fit's u_n where its moment matrix is well conditioned, else the
    Shepard mean (``interpolation.node_velocity``, ``VELOCITY_MIN_DET_RATIOS``).

    weight = min(uncovered share, wet share of the cell: node or foot in water, or a particle at
    the node or touching the wall at the foot).

    p_g = p_n + rho_n (g - a_wall) . (r_g - r_n), rho_g = rho0 + p_g / c0^2;
    free slip u_g = u_n + 2 ((u_wall - u_n) . n) n; no slip u_g = 2 u_wall - u_n;
    u_wall, a_wall: the body's rigid motion at the foot (r_g + r_n)/2, a + alpha x r - omega^2 r
    for the acceleration (Marrone et al. 2011 with the wall's acceleration; n turned with the body);
    G_g = mirror(G_n - G_h) + G_h with the hydrostatic gradient G_h = rho_n (g - a)/c0^2.
    """

    @wp.kernel(module="unique", enable_backward=False)
    def update_ghosts(
        active_slots: wp.array(dtype=wp.int32),
        sums: wp.array(dtype=SlotSums),
        ghosts: Ghosts,
        solids: Solids,
        prm: FluidParams,
        min_neighbours: int,
        min_det_ratio: float,
    ):
        k = wp.tid()
        s = active_slots[k]
        g = s // NODE_SLOTS
        b = ghosts.body[g]
        xg = world_point(ghosts.ref[g], b, solids)
        xn = world_point(ghosts.node_ref[s], b, solids)
        total = sums[k]
        moments = unpack_mls_sums(total)
        res = mls_solve(moments, min_neighbours, min_det_ratio)
        if wp.static(velocity != "mls"):
            res.u = node_velocity(moments, res, wp.static(VELOCITY_MIN_DET_RATIOS.get(velocity, 0.0)))
        write_ghost_slot(s, g, b, xg, xn, total[SLOT_SHARE], res, total[SLOT_FOOT_SUM], total[SLOT_FOOT_R2],
                         ghosts, solids, prm)

    return update_ghosts


@wp.kernel
def ghost_positions(ghosts: Ghosts, solids: Solids):
    """x_g: its rest position ref placed by its body's pose (``bodies.world_point``)."""
    g = wp.tid()
    ghosts.x[g] = world_point(ghosts.ref[g], ghosts.body[g], solids)
