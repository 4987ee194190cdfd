"""Solid geometry in numpy: polygons, ghost lattices and interpolation nodes (set-up only).

Conventions: polygons are counter-clockwise, so the outward normal of the edge
a -> b is (b - a) rotated by -90 degrees. A *body* is a convex polygon (solid
inside, fluid outside); the *container* is a simple polygon whose inside is the
fluid region (solid outside), with some faces open (a free top, say).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .limits import check_lattice

#: [m] a point this close to a face line is on it. The set-up's decisions (inside or outside a
#: solid, which sector a node serves) read signed distances that are rounded sums; a point that
#: lies on a face exactly (a lattice site's mirror image across a face at 45 degrees, say) has a
#: signed distance of +-1e-17 m whose sign depends on how the host's numpy orders the sum, so two
#: machines built different ghost layouts from the same scene (docs/design.md, "Ghosts": ties).
#: Every such test resolves a point within ON_FACE of a face one fixed way.
ON_FACE = 1e-9


def _vertices(vertices) -> np.ndarray:
    try:
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError):
        raise InputError("a polygon's vertices must be (x, z) pairs of numbers") from None
    if not np.all(np.isfinite(v)):
        raise InputError("a polygon's vertices must be finite numbers")
    return v


def _faces_meeting(v: np.ndarray):
    """The first pair (i, j) of faces of the closed polygon v (faces v[k] -> v[k+1]) that cross,
    touch or overlap other than at the vertex two neighbouring faces share; None for a simple
    polygon. Lengths are compared with 1e-9 of the polygon's size."""
    n = len(v)
    a, b = v, np.roll(v, -1, axis=0)
    d = b - a
    tol = 1e-9 * float(np.max(np.ptp(v, axis=0)))

    def cross(p, q):
        return p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]

    # neighbouring faces overlap where the second turns straight back along the first
    d2 = np.roll(d, -1, axis=0)
    ln = np.linalg.norm(d, axis=1) * np.linalg.norm(d2, axis=1)
    fold = (np.abs(cross(d, d2)) <= 1e-9 * ln) & (np.sum(d * d2, axis=1) < 0)
    if fold.any():
        k = int(np.flatnonzero(fold)[0])
        return k, (k + 1) % n

    def near(p, a0, d0):  # distance of points p to segments a0 + t d0, t in [0, 1]
        t = np.clip(np.sum((p - a0) * d0, axis=-1) / np.sum(d0 * d0, axis=-1), 0.0, 1.0)
        return np.linalg.norm(p - (a0 + t[..., None] * d0), axis=-1) <= tol

    chunk = max(1, 250_000 // max(n, 1))  # (chunk, n) arrays of a few MB
    j = np.arange(n)
    for i0 in range(0, n, chunk):
        i = np.arange(i0, min(n, i0 + chunk))[:, None]
        pair = (j[None] > i + 1) & ~((i == 0) & (j[None] == n - 1))  # faces that share no vertex
        if not pair.any():
            continue
        ai, bi, di = a[i], b[i], d[i]
        aj, bj, dj = a[None], b[None], d[None]
        o1, o2 = cross(di, aj - ai), cross(di, bj - ai)
        o3, o4 = cross(dj, ai - aj), cross(dj, bi - aj)
        meet = (o1 * o2 < 0) & (o3 * o4 < 0)  # a proper crossing
        meet |= near(aj, ai, di) | near(bj, ai, di) | near(ai, aj, dj) | near(bi, aj, dj)  # touching
        meet &= pair
        if meet.any():
            r, c = np.argwhere(meet)[0]
            return int(i[r, 0]), int(c)
    return None


def _ccw(vertices) -> tuple[np.ndarray, bool]:
    """The vertices counter-clockwise, and whether that reversed the given order. Refuses what is
    not a simple polygon of positive area: fewer than 3 distinct vertices, a face of zero length,
    collinear vertices, faces that cross or touch (self-intersecting)."""
    v = _vertices(vertices)
    if len(v) < 3:
        raise InputError(f"a polygon needs at least 3 vertices, got {len(v)}")
    distinct = len(np.unique(v, axis=0))
    if distinct < 3:
        raise InputError(f"degenerate polygon: {distinct} distinct vertices, a polygon needs at least 3")
    size = float(np.max(np.ptp(v, axis=0)))
    step = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
    if np.any(step <= 1e-12 * size):
        k = int(np.flatnonzero(step <= 1e-12 * size)[0])
        raise InputError(f"degenerate polygon: face {k} has zero length (vertex {k} repeats vertex "
                         f"{(k + 1) % len(v)}); give each vertex once, the polygon closes itself")
    sv = np.linalg.svd(v - v.mean(axis=0), compute_uv=False)
    if sv[-1] <= 1e-9 * sv[0]:
        raise InputError("degenerate polygon (zero area): its vertices lie on one line")
    meet = _faces_meeting(v)
    if meet is not None:
        i, j = meet
        n = len(v)
        raise InputError(f"self-intersecting polygon: face {i} ({v[i][0]:.6g}, {v[i][1]:.6g}) -> "
                         f"({v[(i + 1) % n][0]:.6g}, {v[(i + 1) % n][1]:.6g}) meets face {j} ({v[j][0]:.6g}, "
                         f"{v[j][1]:.6g}) -> ({v[(j + 1) % n][0]:.6g}, {v[(j + 1) % n][1]:.6g}); faces may "
                         f"only share the vertex between neighbours")
    area = polygon_area(v)
    if abs(area) <= 1e-12 * size * size:
        raise InputError("degenerate polygon (zero area)")
    return (v, False) if area > 0 else (v[::-1].copy(), True)


def polygon_area(v) -> float:
    """Signed area of the polygon with vertices v (N, 2) [m^2]: positive counter-clockwise."""
    v = np.asarray(v, dtype=np.float64).reshape(-1, 2)
    if len(v) < 3:
        return 0.0
    return float(0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))


@dataclass
class Polygon:
    """A simple polygon with faces a_k -> b_k and outward unit normals n_k, stored counter-clockwise.

    ``reversed`` records that the given vertices were clockwise and were reversed; ``face_index``
    maps a face as given (vertices[k] -> vertices[k + 1] in the given order) to the stored one.
    """

    vertices: np.ndarray
    reversed: bool = field(default=False, init=False)

    def __post_init__(self):
        self.vertices, self.reversed = _ccw(self.vertices)

    def face_index(self, k) -> int:
        """The stored index of face k of the vertices as given: for a reversed polygon the edge
        v[k] -> v[k + 1] of the given order is the stored face n - 2 - k (mod n), run backwards."""
        n = self.n_faces
        try:
            ok = float(k).is_integer() and 0 <= int(k) < n and not isinstance(k, bool)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise InputError(f"face {k!r} does not exist: the polygon's faces are 0..{n - 1} "
                             f"(face k runs from vertex k to vertex k + 1)")
        k = int(k)
        return (n - 2 - k) % n if self.reversed else k

    @property
    def a(self) -> np.ndarray:
        return self.vertices

    @property
    def b(self) -> np.ndarray:
        return np.roll(self.vertices, -1, axis=0)

    @property
    def normals(self) -> np.ndarray:
        d = self.b - self.a
        n = np.c_[d[:, 1], -d[:, 0]]
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    @property
    def n_faces(self) -> int:
        return len(self.vertices)

    def signed(self, p) -> np.ndarray:
        """(N, F) signed distances of points p to the face lines (positive outside)."""
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        return np.einsum("nfk,fk->nf", p[:, None, :] - self.a[None], self.normals)

    def segment_distance(self, p) -> np.ndarray:
        """(N, F) distances of points p to the face segments."""
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        a, d = self.a[None], (self.b - self.a)[None]
        t = np.clip(np.einsum("nfk,nfk->nf", p[:, None] - a, d) / np.sum(d * d, axis=2), 0.0, 1.0)
        return np.linalg.norm(p[:, None] - (a + t[..., None] * d), axis=2)

    def contains(self, p, tol=ON_FACE) -> np.ndarray:
        """Points strictly inside (ray casting; works for non-convex polygons)."""
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        x, z = p[:, 0:1], p[:, 1:2]
        a, b = self.a[None], self.b[None]
        cond = (a[..., 1] > z) != (b[..., 1] > z)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[..., 0] + (z - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
        inside = np.sum(cond & (x < xc), axis=1) % 2 == 1
        return inside & (self.segment_distance(p).min(axis=1) > tol)

    def is_convex(self) -> bool:
        d1 = self.b - self.a
        d2 = np.roll(d1, -1, axis=0)
        return bool(np.all(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] > -1e-12))

    def min_width(self) -> float:
        """Thickness of a convex polygon: min over faces of the largest depth of a vertex behind it."""
        return float(np.min(np.max(-self.signed(self.vertices), axis=0)))


def clip_to_convex(subject, clip: Polygon) -> np.ndarray:
    """The part of the polygon ``subject`` (vertices (N, 2), simple, convex or not) inside the convex
    polygon ``clip`` (Sutherland-Hodgman): vertices (M, 2) whose shoelace area is the area in
    common; M = 0 when they share none."""
    out = np.asarray(subject, dtype=np.float64).reshape(-1, 2)
    for a, n in zip(clip.a, clip.normals):
        if len(out) == 0:
            break
        s = (out - a) @ n  # > 0 outside this face
        nxt, sn = np.roll(out, -1, axis=0), np.roll(s, -1)
        pts = []
        for p, q, sp, sq in zip(out, nxt, s, sn):
            if sp <= 0:
                pts.append(p)
            if (sp < 0 < sq) or (sq < 0 < sp):
                pts.append(p + (q - p) * (sp / (sp - sq)))
        out = np.array(pts, dtype=np.float64).reshape(-1, 2)
    return out


def common_area(subject, clip: Polygon) -> float:
    """Area [m^2] that the polygon ``subject`` (vertices) and the convex polygon ``clip`` share."""
    return abs(polygon_area(clip_to_convex(subject, clip)))


def segment_inside(p, q, poly: Polygon, margin: float) -> float:
    """Length [m] of the segment p -> q that lies more than ``margin`` inside the convex polygon
    ``poly`` (0 for a segment along a face or outside)."""
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    d = q - p
    t0, t1 = 0.0, 1.0
    for a, n in zip(poly.a, poly.normals):
        f0, fd = float((p - a) @ n) + margin, float(d @ n)  # inside: f0 + t fd < 0
        if fd == 0.0:
            if f0 >= 0.0:
                return 0.0
            continue
        t = -f0 / fd
        if fd > 0:
            t1 = min(t1, t)
        else:
            t0 = max(t0, t)
    return max(t1 - t0, 0.0) * float(np.linalg.norm(d))


def mirror_across(p, a, n) -> np.ndarray:
    """Images of points p across the line through a with unit normal n."""
    p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
    return p - 2.0 * ((p - a) @ n)[:, None] * n[None]


def wedge_image(p, first, second, accept, max_reflections=6):
    """The image of point p in a wedge of fluid between two lines that meet at a corner, by
    reflections across the lines in turn, ``first`` = (a, n) then ``second``, then ``first``
    again ...; the first image for which ``accept(q)`` holds, or None after ``max_reflections``.

    Two reflections compose into the rotation about the corner by twice the angle between the
    lines, so the images of the solid's side fill a wedge of angle theta after ceil(pi / theta)
    reflections (theta >= 30 degrees for the default 6). For a right-angled corner the second image
    is the point reflection 2 c - p through the corner; in an acute fluid corner the point
    reflection of a point under the corner's tip lands inside the solid, the folded image does not
    (docs/design.md, "Junctions with the container")."""
    q = np.asarray(p, dtype=np.float64)
    lines = (first, second)
    for k in range(max_reflections):
        a, n = lines[k % 2]
        q = mirror_across(q, np.asarray(a, dtype=np.float64), np.asarray(n, dtype=np.float64))[0]
        if accept(q):
            return q
    return None


def line_intersection(a1, n1, a2, n2):
    """Intersection of lines {x: (x - a1).n1 = 0} and {x: (x - a2).n2 = 0}, or None if parallel."""
    m = np.array([n1, n2])
    if abs(np.linalg.det(m)) < 1e-12:
        return None
    return np.linalg.solve(m, np.array([a1 @ n1, a2 @ n2]))


def lattice_in_box(lo, hi, dx, origin=(0.0, 0.0), what="a lattice") -> np.ndarray:
    """Points origin + (i + 1/2, j + 1/2) dx inside the box [lo, hi]; ``what`` names it in the
    error if it would not fit the host's memory (``wsph.limits.check_lattice``)."""
    check_lattice(lo, hi, dx, what)
    ox, oz = origin
    i0, i1 = int(np.floor((lo[0] - ox) / dx)) - 1, int(np.ceil((hi[0] - ox) / dx)) + 1
    j0, j1 = int(np.floor((lo[1] - oz) / dx)) - 1, int(np.ceil((hi[1] - oz) / dx)) + 1
    xs = ox + dx * (np.arange(i0, i1) + 0.5)
    zs = oz + dx * (np.arange(j0, j1) + 0.5)
    X, Z = np.meshgrid(xs, zs)
    pts = np.c_[X.ravel(), Z.ravel()]
    keep = (pts[:, 0] >= lo[0]) & (pts[:, 0] <= hi[0]) & (pts[:, 1] >= lo[1]) & (pts[:, 1] <= hi[1])
    return pts[keep]


def body_lattice(poly: Polygon, dx: float, what="a body's lattice") -> np.ndarray:
    """Lattice of spacing dx in the body's frame (axes along face 0, offset dx/2 from vertex 0), inside it."""
    e1 = poly.b[0] - poly.a[0]
    e1 = e1 / np.linalg.norm(e1)
    e2 = np.array([-e1[1], e1[0]])  # inward for a CCW polygon
    rel = poly.vertices - poly.a[0]
    s, t = rel @ e1, rel @ e2
    check_lattice((s.min(), t.min()), (s.max(), t.max()), dx, what)
    ii = np.arange(int(np.floor(s.min() / dx)) - 1, int(np.ceil(s.max() / dx)) + 1)
    jj = np.arange(int(np.floor(t.min() / dx)) - 1, int(np.ceil(t.max() / dx)) + 1)
    S, T = np.meshgrid(dx * (ii + 0.5), dx * (jj + 0.5))
    pts = poly.a[0] + S.ravel()[:, None] * e1 + T.ravel()[:, None] * e2
    return pts[np.all(poly.signed(pts) < -1e-9 * dx, axis=1)]
