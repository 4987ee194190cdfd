"""Solid boundaries on the device: ghost particles, node slots, bodies and their motion.

Set-up (numpy) follows DESIGN §2:

* the container's ghosts fill the lattice outside the fluid region within R of a
  wetted face, with one node: the mirror image across the nearest face, or the
  image through the corner point where the nearest point is a corner;
* a body's ghosts fill its inside within R of a wetted face. ``ghosts="multi"``
  gives one node per sector whose fluid reaches the ghost within R (the mirror
  image across that face, paper eq. 10); ``"classical"`` one node across the
  nearest face (through the corner on a bisector); ``"auto"`` is multi for
  static bodies and for moving bodies thinner than 2R, classical otherwise;
* a node inside a static solid is invalid. Where it falls inside a body that
  touches the container (a wall on the bed) or outside the container (a piston
  reaching below the bed), the ghost gets the image through the junction corner
  of each sector instead, so the fluid in a corner sees a full support;
* ghosts of the container or of static bodies that a moving body covers are
  hidden while covered (checked on the device at every stage).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from .errors import InputError
from .geometry import Polygon, body_lattice, lattice_in_box, line_intersection, mirror_across
from .kernels import ghosts as kg
from .motion import motion_table

K = 4  # node slots per ghost (kernels.ghosts.NODE_SLOTS)
GHOST_MODES = ("auto", "multi", "classical")
SLIP = ("free", "no")


@dataclass
class ContainerSpec:
    """The fluid region: inside of ``polygon``; ``open_faces`` carry no ghosts (a free top)."""

    polygon: Polygon
    open_faces: tuple = ()
    slip: str = "free"


@dataclass
class BodySpec:
    """A convex solid. ``wet_faces`` (indices) overrides the automatic wetted-face test."""

    name: str
    polygon: Polygon
    ghosts: str = "auto"
    slip: str = "free"
    motion: object = None
    wet_faces: tuple | None = None

    def __post_init__(self):
        if self.ghosts not in GHOST_MODES:
            raise InputError(f"body '{self.name}': ghosts must be one of {GHOST_MODES}, got {self.ghosts!r}")
        if self.slip not in SLIP:
            raise InputError(f"body '{self.name}': slip must be 'free' or 'no', got {self.slip!r}")
        if not self.polygon.is_convex():
            raise InputError(f"body '{self.name}': the polygon must be convex (split it into convex bodies)")

    @property
    def thickness(self) -> float:
        return self.polygon.min_width()


@dataclass
class GhostBlock:
    """Ghosts of one solid: positions (G, 2) and K node slots each."""

    ref: np.ndarray
    node: np.ndarray
    normal: np.ndarray
    sector: np.ndarray
    sector_body: np.ndarray
    body: int
    no_slip: bool
    mode: str = "classical"


def _pack(rows, n):
    """rows: per ghost a list of (node, normal, sector); -> K-slot arrays."""
    node = np.zeros((n, K, 2))
    normal = np.zeros((n, K, 2))
    sector = np.full((n, K), -2, dtype=np.int32)
    for g, slots in enumerate(rows):
        for k, (pn, nn, s) in enumerate(slots[:K]):
            node[g, k], normal[g, k], sector[g, k] = pn, nn, s
    return node, normal, sector


class Layout:
    """Geometry of a scene's solids and the fluid-region test used by every rule."""

    def __init__(self, container: ContainerSpec | None, bodies: list, dx: float, r_cut: float):
        self.container, self.bodies, self.dx, self.R = container, list(bodies), dx, r_cut
        self.static = [b for b in self.bodies if b.motion is None]

    def in_fluid(self, p, skip=None) -> np.ndarray:
        """Inside the container and outside every static body (other than ``skip``)."""
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        ok = self.container.polygon.contains(p) if self.container else np.ones(len(p), bool)
        for b in self.static:
            if b is not skip:
                ok &= ~np.all(b.polygon.signed(p) < 0, axis=1)
        return ok

    def body_wet_faces(self, b: BodySpec) -> np.ndarray:
        poly = b.polygon
        if b.wet_faces is not None:
            wet = np.zeros(poly.n_faces, bool)
            wet[list(b.wet_faces)] = True
            return wet
        probe = 0.5 * (poly.a + poly.b) + 0.5 * self.dx * poly.normals
        return self.in_fluid(probe, skip=b)

    def wet_on_opposite_sides(self, b: BodySpec) -> bool:
        """Water on two faces whose normals oppose (a plate, a wall): thinness matters."""
        n = b.polygon.normals[self.body_wet_faces(b)]
        return bool(len(n) > 1 and np.min(n @ n.T) < -0.5)

    def body_mode(self, b: BodySpec) -> str:
        s = b.thickness
        thin = s < 2 * self.R - 1e-9 * self.dx and self.wet_on_opposite_sides(b)
        if b.ghosts == "classical" and thin:
            raise InputError(
                f"body '{b.name}' is {s:.6g} m thick, thinner than two kernel radii 2R = {2 * self.R:.6g} m at "
                f"dx = {self.dx:.6g} m: classical ghosts need dx <= {s / 8:.6g} m (s/8); use ghosts='multi' or 'auto'")
        if b.ghosts == "auto":
            # static bodies: multi-node whatever their thickness (DESIGN §2: single-node behaviour
            # away from the corners follows from the geometry). At a convex corner a single node
            # across the nearest face leaves the ghosts of a dry face without support for the
            # water on the other face, which then flows into the body (tools/corner_jet.py: 3.55 dx
            # deep with classical ghosts, 0.75 dx with multi-node, 10 dx thick). Moving bodies
            # (the piston) keep the classical rule when thick.
            return "multi" if thin or b.motion is None else "classical"
        return b.ghosts

    # -- junction images ----------------------------------------------------------------
    def junction_slots(self, p, face_a, face_n, body_index, body):
        """Images of ghost p through the corners where the container face meets each wet face of ``body``."""
        out = []
        wet = self.body_wet_faces(body)
        for j in np.flatnonzero(wet):
            c = line_intersection(face_a, face_n, body.polygon.a[j], body.polygon.normals[j])
            if c is None:
                continue
            q = 2 * c - p
            if self.in_fluid(q)[0] and int(np.argmax(body.polygon.signed(q)[0])) == j:
                nn = (q - p) / max(np.linalg.norm(q - p), 1e-30)
                out.append((q, nn, int(j)))
        return out


def container_ghosts(lay: Layout, origin) -> GhostBlock:
    cont = lay.container
    poly, dx, R = cont.polygon, lay.dx, lay.R
    wet = np.array([k not in cont.open_faces for k in range(poly.n_faces)])
    pts = lattice_in_box(poly.vertices.min(0) - R, poly.vertices.max(0) + R, dx, origin)
    dseg = poly.segment_distance(pts)
    dseg[:, ~wet] = np.inf
    keep = ~poly.contains(pts) & (dseg.min(axis=1) < R)
    for b in lay.static:
        keep &= ~np.all(b.polygon.signed(pts) < 0, axis=1)
    pts, dseg = pts[keep], dseg[keep]
    k = np.argmin(dseg, axis=1)
    a, n = poly.a[k], poly.normals[k]
    d = poly.b[k] - a
    t = np.einsum("nk,nk->n", pts - a, d) / np.sum(d * d, axis=1)
    nodes = pts - 2 * np.einsum("nk,nk->n", pts - a, n)[:, None] * n
    normals = n.copy()
    nf = poly.n_faces
    signed = poly.signed(pts)
    for end, nb in ((t <= 0.0, (k - 1) % nf), (t >= 1.0, (k + 1) % nf)):
        corner = end & wet[nb] & (signed[np.arange(len(pts)), nb] > 0)
        v = np.where((t <= 0.0)[:, None], poly.a[k], poly.b[k])
        nodes[corner] = 2 * v[corner] - pts[corner]
        dv = nodes[corner] - pts[corner]
        normals[corner] = dv / np.linalg.norm(dv, axis=1, keepdims=True)
    valid = lay.in_fluid(nodes)
    rows = [[(nodes[g], normals[g], -1)] if valid[g] else [] for g in range(len(pts))]
    sector_body = np.full(len(pts), -1, dtype=np.int32)
    for g in np.flatnonzero(~valid):
        for bi, b in enumerate(lay.bodies):
            if b.motion is None and np.all(b.polygon.signed(nodes[g:g + 1])[0] < 0):
                slots = lay.junction_slots(pts[g], poly.a[k[g]], poly.normals[k[g]], bi + 1, b)
                if slots:
                    rows[g], sector_body[g] = slots, bi + 1
    keep = np.array([len(r) > 0 for r in rows], dtype=bool)  # a ghost no node serves takes no part
    node, normal, sector = _pack([r for r in rows if r], int(keep.sum()))
    return GhostBlock(pts[keep], node, normal, sector, sector_body[keep], body=0, no_slip=cont.slip == "no")


def body_ghosts(lay: Layout, bi: int, b: BodySpec) -> GhostBlock:
    poly, dx, R = b.polygon, lay.dx, lay.R
    mode = lay.body_mode(b)
    wet = lay.body_wet_faces(b)
    pts = body_lattice(poly, dx)
    if lay.container is not None:
        pts = pts[lay.container.polygon.contains(pts) | (b.motion is not None)]
    dseg = poly.segment_distance(pts)
    dseg[:, ~wet] = np.inf
    pts, dseg = pts[dseg.min(axis=1) < R], dseg[dseg.min(axis=1) < R]
    signed = poly.signed(pts)
    rows = []
    for g, p in enumerate(pts):
        if mode == "multi":
            cand = [int(j) for j in np.flatnonzero(dseg[g] < R)]
        else:
            s = np.where(wet, signed[g], -np.inf)
            cand = [int(np.argmax(s))]
        slots = []
        for j in cand:
            q = mirror_across(p, poly.a[j], poly.normals[j])[0]
            nn = poly.normals[j]
            if mode == "classical":
                s = np.where(wet, signed[g], -np.inf)
                order = np.argsort(s)[::-1]
                if len(order) > 1 and s[order[0]] - s[order[1]] < 1e-6 * dx and abs(order[0] - order[1]) in (1, poly.n_faces - 1):
                    shared = poly.b[order[0]] if (order[0] + 1) % poly.n_faces == order[1] else poly.a[order[0]]
                    q = 2 * shared - p
                    nn = (q - p) / np.linalg.norm(q - p)
            sector = j if mode == "multi" else -1
            if lay.in_fluid(q, skip=b)[0]:
                slots.append((q, nn, sector))
            elif lay.container is not None and not lay.container.polygon.contains(q[None])[0]:
                cp = lay.container.polygon
                kc = int(np.argmin(cp.segment_distance(q)[0]))
                c = line_intersection(cp.a[kc], cp.normals[kc], poly.a[j], poly.normals[j])
                if c is not None:
                    q2 = 2 * c - p
                    if lay.in_fluid(q2, skip=b)[0]:
                        slots.append((q2, (q2 - p) / np.linalg.norm(q2 - p), sector))
        rows.append(slots)
    keep = np.array([len(r) > 0 for r in rows], dtype=bool)
    node, normal, sector = _pack([r for r in rows if r], int(keep.sum()))
    sb = np.full(int(keep.sum()), bi + 1 if mode == "multi" else -1, dtype=np.int32)
    return GhostBlock(pts[keep], node, normal, sector, sb, body=bi + 1, no_slip=b.slip == "no", mode=mode)


def full_node_weights(container, bodies, node, sector, sector_body, numerics, origin=(0.0, 0.0),
                      chunk=4096) -> np.ndarray:
    """Per slot, the Shepard sum sum_j W(x_n - x_j) V_j at the point node[s] over the fluid lattice at
    rest, origin + (i + 1/2, j + 1/2) dx with V_j = dx^2, that fills the fluid region (inside the
    container, outside every body, moving ones at rest; only the slot's sector of a sector
    body) with no free surface: the reference of ``kernels.ghosts.wet_share``. 1 to 1e-6 for
    a point with a full disc; about (1 + erf(d/h)) / 2 for a point d from a flat wall (1/2 on it).
    node (S, 2), sector (S,), sector_body (S,); empty slots (sector -2) get 0. Vectorised over
    ``chunk`` slots at a time."""
    dx = numerics.dx
    r2max = numerics.r_cut2_pairs
    m = int(math.ceil(numerics.r_cut / dx)) + 1
    off = np.stack(np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1), indexing="ij"), -1).reshape(-1, 2)
    org = np.asarray(origin, dtype=np.float64)
    node = np.asarray(node, dtype=np.float64).reshape(-1, 2)
    sector = np.asarray(sector).reshape(-1)
    sector_body = np.asarray(sector_body).reshape(-1)
    out = np.zeros(len(node))
    used = np.flatnonzero(sector != -2)
    for c in range(0, len(used), chunk):
        sl = used[c:c + chunk]
        q = node[sl]
        pts = org + (np.floor((q - org) / dx)[:, None, :] + off[None] + 0.5) * dx  # (n, M, 2)
        r2 = np.sum((pts - q[:, None, :]) ** 2, axis=2)
        ok = r2 < r2max
        flat = pts.reshape(-1, 2)
        if container is not None:
            ok &= container.polygon.contains(flat).reshape(ok.shape)
        for bi, b in enumerate(bodies):
            sg = b.polygon.signed(flat)
            ok &= ~np.all(sg < 0, axis=1).reshape(ok.shape)
            mine = (sector_body[sl] == bi + 1) & (sector[sl] >= 0)
            if mine.any():
                best = np.argmax(sg, axis=1).reshape(ok.shape)
                ok[mine] &= best[mine] == sector[sl][mine, None]
        out[sl] = np.sum(np.where(ok, numerics.kernel_w(r2), 0.0), axis=1) * dx**2
    return out


def _empty(dtype, device, n=0):
    return wp.zeros(n, dtype=dtype, device=device)


class SolidSet:
    """The device side of a scene's solids: ghosts, node slots, bodies, motions, ghost cells.

    ``blocks`` are the GhostBlocks built by ``build_ghost_blocks``; the container is
    body 0, bodies are 1..B in scene order.
    """

    MIN_NEIGHBOURS = 6
    MIN_DET_RATIO = 1e-3
    #: CUDA threads sharing one node slot's neighbour loops (one warp); WSPH_GHOST_LANES=1 gives
    #: the one-thread-per-slot launch (a fallback and a baseline for tools/bench.py)
    GHOST_LANES = int(os.environ.get("WSPH_GHOST_LANES", "32"))

    def __init__(self, container, bodies, blocks, numerics, device, t_end, r_search):
        self.device = device
        self.ghost_lanes = self.GHOST_LANES if wp.get_device(device).is_cuda else 1
        self.container, self.bodies, self.blocks = container, list(bodies), blocks
        self.numerics = numerics
        nb = len(self.bodies) + 1
        polys = [container.polygon if container else None] + [b.polygon for b in self.bodies]
        face_a, face_n, first, count = [], [], [], []
        for i, poly in enumerate(polys):
            first.append(len(face_a))
            if i == 0 or poly is None:
                count.append(0)  # the container is never a sector body nor moving
                continue
            face_a += list(poly.a)
            face_n += list(poly.normals)
            count.append(poly.n_faces)
        s = kg.Solids()
        s.offset = _empty(wp.vec2, device, nb)
        s.velocity = _empty(wp.vec2, device, nb)
        s.accel = _empty(wp.vec2, device, nb)
        s.face_a = wp.array(np.array(face_a, dtype=np.float32).reshape(-1, 2), dtype=wp.vec2, device=device)
        s.face_n = wp.array(np.array(face_n, dtype=np.float32).reshape(-1, 2), dtype=wp.vec2, device=device)
        s.face_first = wp.array(np.array(first, dtype=np.int32), dtype=wp.int32, device=device)
        s.face_count = wp.array(np.array(count, dtype=np.int32), dtype=wp.int32, device=device)
        moving = [i + 1 for i, b in enumerate(self.bodies) if b.motion is not None]
        s.moving = wp.array(np.array(moving, dtype=np.int32), dtype=wp.int32, device=device)
        self.solids = s
        # The ghosts are sorted once by (group, cell): group 0 the fixed ghosts, group m the ghosts
        # of the m-th moving body, queried in that body's frame (wsph.neighbours.ghost_cells).
        from .neighbours import ghost_cells

        ref = np.concatenate([b.ref for b in blocks]) if blocks else np.zeros((0, 2))
        body = np.concatenate([np.full(len(b.ref), b.body) for b in blocks]) if blocks else np.zeros(0, int)
        group_of_body = {bi: m + 1 for m, bi in enumerate(moving)}
        group = np.array([group_of_body.get(int(bi), 0) for bi in body], dtype=np.int64)
        order, self.cells = ghost_cells(ref, group, [0] + moving, r_search, device)
        self._make_ghosts(blocks, numerics, device, order)
        self._make_motion(t_end)
        if self.n_ghosts:
            self.set_kinematics_at_rest()
            wp.launch(kg.ghost_positions, dim=self.n_ghosts, device=self.device, inputs=[self.ghosts, self.solids])

    # -- set-up -----------------------------------------------------------------------
    def _make_ghosts(self, blocks, numerics, device, order):
        """Upload the ghosts of all blocks in the given order (per ghost; slots follow their ghost)."""
        ref = np.concatenate([b.ref for b in blocks])[order] if blocks else np.zeros((0, 2))
        n = len(ref)
        self.n_ghosts = n
        self.host_ref = ref

        def cat(key, shape):  # per-ghost first axis (slot arrays are (G, K, ...))
            return np.concatenate([getattr(b, key) for b in blocks])[order].reshape(shape)
        g = kg.Ghosts()
        f32 = lambda a: np.ascontiguousarray(a, dtype=np.float32)  # noqa: E731
        i32 = lambda a: np.ascontiguousarray(a, dtype=np.int32)  # noqa: E731
        g.ref = wp.array(f32(ref), dtype=wp.vec2, device=device)
        g.x = wp.array(f32(ref), dtype=wp.vec2, device=device)
        body = np.concatenate([np.full(len(b.ref), b.body) for b in blocks])[order] if blocks else np.zeros(0)
        noslip = np.concatenate([np.full(len(b.ref), int(b.no_slip)) for b in blocks])[order] if blocks else np.zeros(0)
        g.body = wp.array(i32(body), dtype=wp.int32, device=device)
        g.sector_body = wp.array(i32(cat("sector_body", (-1,)) if blocks else []), dtype=wp.int32, device=device)
        g.no_slip = wp.array(i32(noslip), dtype=wp.int32, device=device)
        g.volume = float(numerics.dx**2)
        if blocks:
            node, normal, sector = cat("node", (-1, 2)), cat("normal", (-1, 2)), cat("sector", (-1,))
        else:
            node, normal, sector = np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
        self.host_sector = sector.reshape(-1, K) if n else np.zeros((0, K))
        g.node_ref = wp.array(f32(node), dtype=wp.vec2, device=device)
        g.node_normal = wp.array(f32(normal), dtype=wp.vec2, device=device)
        g.node_sector = wp.array(i32(sector), dtype=wp.int32, device=device)
        self.active_slots = wp.array(i32(np.flatnonzero(np.asarray(sector).reshape(-1) != kg.EMPTY_SLOT)),
                                     dtype=wp.int32, device=device)
        ns = n * K
        g.p = _empty(float, device, ns)
        g.rho = wp.full(ns, numerics.rho0, dtype=float, device=device)
        g.u_slip = _empty(wp.vec2, device, ns)
        g.u_visc = _empty(wp.vec2, device, ns)
        g.grad_rho = _empty(wp.vec2, device, ns)
        g.mode = _empty(wp.int32, device, ns)
        g.weight = wp.full(ns, 1.0, dtype=float, device=device)
        sb_slot = np.repeat(cat("sector_body", (-1,)), K) if blocks else np.zeros(0)
        self.host_full_weight = full_node_weights(self.container, self.bodies, node.reshape(-1, 2),
                                                  np.asarray(sector).reshape(-1), sb_slot, numerics)
        g.full_weight = wp.array(f32(self.host_full_weight), dtype=float, device=device)
        # the ghost's foot on the wall, halfway to its node (the corner point for a corner ghost)
        foot = 0.5 * (np.repeat(ref, K, axis=0) + node.reshape(-1, 2)) if n else np.zeros((0, 2))
        self.host_foot_weight = full_node_weights(self.container, self.bodies, foot,
                                                  np.asarray(sector).reshape(-1), sb_slot, numerics)
        g.foot_weight = wp.array(f32(self.host_foot_weight), dtype=float, device=device)
        g.wet_band = math.erf(0.5 * numerics.dx / numerics.h)
        self.ghosts = g

    def _make_motion(self, t_end):
        moving = [(i + 1, b.motion) for i, b in enumerate(self.bodies) if b.motion is not None]
        self.n_moving = len(moving)
        dev = self.device
        bodies, first, count, dts, wraps, d, v, a = [], [], [], [], [], [], [], []
        self.max_displacement = 0.0
        for bi, motion in moving:
            step, di, vi, ai, w0, wp_ = motion_table(motion)
            bodies.append(bi)
            first.append(len(d))
            count.append(len(di))
            dts.append(step)
            wraps.append((w0, wp_))
            self.max_displacement = max(self.max_displacement, float(np.max(np.linalg.norm(di - di[0], axis=1))))
            d += list(di)
            v += list(vi)
            a += list(ai)
        as_vec = lambda x: wp.array(np.array(x, dtype=np.float32).reshape(-1, 2), dtype=wp.vec2, device=dev)  # noqa: E731
        self.motion = dict(
            body=wp.array(np.array(bodies, dtype=np.int32), dtype=wp.int32, device=dev),
            first=wp.array(np.array(first, dtype=np.int32), dtype=wp.int32, device=dev),
            count=wp.array(np.array(count, dtype=np.int32), dtype=wp.int32, device=dev),
            dt=wp.array(np.array(dts, dtype=np.float32), dtype=float, device=dev),
            wrap=as_vec(wraps), d=as_vec(d), v=as_vec(v), a=as_vec(a))

    # -- per step / stage ----------------------------------------------------------------
    def set_kinematics_at_rest(self):
        zero = wp.zeros(1, dtype=wp.float64, device=self.device)
        self.kinematics(zero, wp.zeros(1, dtype=float, device=self.device), 0.0)

    def kinematics(self, time, dt, c_stage):
        if self.n_moving:
            m = self.motion
            wp.launch(kg.body_kinematics, dim=self.n_moving, device=self.device,
                      inputs=[time, dt, float(c_stage), m["body"], m["first"], m["count"], m["dt"], m["wrap"],
                              m["d"], m["v"], m["a"], self.solids])

    def begin_step(self, time, dt):
        """Nothing to do per step: the ghost cells are fixed and bodies move at every stage."""

    def refresh(self, cells, state, prm, time, dt, c_stage):
        """Bodies at t + c dt, then MLS at every node and the ghost values (every RK stage)."""
        if not self.n_ghosts:
            return
        self.kinematics(time, dt, c_stage)
        lanes = self.ghost_lanes
        wp.launch_tiled(kg.update_ghosts, dim=[self.active_slots.shape[0]], block_dim=lanes, device=self.device,
                        inputs=[self.active_slots, lanes, cells, state.x, state.u, state.rho, state.mass,
                                self.ghosts, self.solids, prm, self.MIN_NEIGHBOURS, self.MIN_DET_RATIO])

    def mode_counts(self) -> dict:
        """Node slots by interpolation mode (MLS, Shepard fallback, dry, hidden)."""
        mode = self.ghosts.mode.numpy().reshape(-1, K)
        used = self.host_sector != kg.EMPTY_SLOT
        m = mode[used]
        return {"mls": int(np.sum(m == kg.MODE_MLS)), "shepard": int(np.sum(m == kg.MODE_SHEPARD)),
                "dry": int(np.sum(m == kg.MODE_DRY)), "hidden": int(np.sum(m == kg.MODE_HIDDEN))}


def build_solids(container, bodies, numerics, device, t_end, origin=(0.0, 0.0), r_search=None):
    """GhostBlocks for the container and every body, uploaded as a SolidSet."""
    lay = Layout(container, bodies, numerics.dx, numerics.r_cut)
    blocks = []
    if container is not None:
        blocks.append(container_ghosts(lay, origin))
    for i, b in enumerate(bodies):
        blocks.append(body_ghosts(lay, i, b))
    r_search = r_search or numerics.r_cut + numerics.skin_over_dx * numerics.dx
    return SolidSet(container, bodies, blocks, numerics, device, t_end, r_search)


def empty_solids(device):
    """Zero-size Ghosts and Solids structs for scenes without walls."""
    s = SolidSet.__new__(SolidSet)
    s.device, s.container, s.bodies, s.blocks = device, None, [], []
    s.n_ghosts, s.n_moving, s.max_displacement = 0, 0, 0.0
    from .neighbours import ghost_cells

    _, s.cells = ghost_cells(np.zeros((0, 2)), np.zeros(0, int), [0], 1.0, device)
    sol = kg.Solids()
    for name, dt in (("offset", wp.vec2), ("velocity", wp.vec2), ("accel", wp.vec2), ("face_a", wp.vec2),
                     ("face_n", wp.vec2), ("face_first", wp.int32), ("face_count", wp.int32), ("moving", wp.int32)):
        setattr(sol, name, _empty(dt, device))
    g = kg.Ghosts()
    for name, dt in (("ref", wp.vec2), ("x", wp.vec2), ("body", wp.int32), ("sector_body", wp.int32),
                     ("no_slip", wp.int32), ("node_ref", wp.vec2), ("node_normal", wp.vec2),
                     ("node_sector", wp.int32), ("p", float), ("rho", float), ("u_slip", wp.vec2),
                     ("u_visc", wp.vec2), ("grad_rho", wp.vec2), ("mode", wp.int32), ("weight", float),
                     ("full_weight", float), ("foot_weight", float)):
        setattr(g, name, _empty(dt, device))
    g.volume = 0.0
    g.wet_band = 0.0
    s.solids, s.ghosts = sol, g
    s.host_sector = np.zeros((0, K))
    s.active_slots = _empty(wp.int32, device)
    s.ghost_lanes = 1
    return s
