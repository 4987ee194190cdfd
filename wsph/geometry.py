"""Solid geometry in numpy: polygons, ghost lattices and interpolation nodes (set-up only).

Conventions: polygons are counter-clockwise, so the outward normal of the edge
a -> b is (b - a) rotated by -90 degrees. A *body* is a convex polygon (solid
inside, fluid outside); the *container* is a simple polygon whose inside is the
fluid region (solid outside), with some faces open (a free top, say).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError


def _ccw(vertices) -> np.ndarray:
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    if len(v) < 3:
        raise InputError("a polygon needs at least 3 vertices")
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if abs(area) < 1e-14:
        raise InputError("degenerate polygon (zero area)")
    return v if area > 0 else v[::-1].copy()


@dataclass
class Polygon:
    """A polygon with faces a_k -> b_k and outward unit normals n_k."""

    vertices: np.ndarray

    def __post_init__(self):
        self.vertices = _ccw(self.vertices)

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

    def contains(self, p, tol=1e-9) -> np.ndarray:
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


def mirror_across(p, a, n) -> np.ndarray:
    """Images of points p across the line through a with unit normal n."""
    p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
    return p - 2.0 * ((p - a) @ n)[:, None] * n[None]


def line_intersection(a1, n1, a2, n2):
    """Intersection of lines {x: (x - a1).n1 = 0} and {x: (x - a2).n2 = 0}, or None if parallel."""
    m = np.array([n1, n2])
    if abs(np.linalg.det(m)) < 1e-12:
        return None
    return np.linalg.solve(m, np.array([a1 @ n1, a2 @ n2]))


def lattice_in_box(lo, hi, dx, origin=(0.0, 0.0)) -> np.ndarray:
    """Points origin + (i + 1/2, j + 1/2) dx inside the box [lo, hi]."""
    ox, oz = origin
    i0, i1 = int(np.floor((lo[0] - ox) / dx)) - 1, int(np.ceil((hi[0] - ox) / dx)) + 1
    j0, j1 = int(np.floor((lo[1] - oz) / dx)) - 1, int(np.ceil((hi[1] - oz) / dx)) + 1
    xs = ox + dx * (np.arange(i0, i1) + 0.5)
    zs = oz + dx * (np.arange(j0, j1) + 0.5)
    X, Z = np.meshgrid(xs, zs)
    pts = np.c_[X.ravel(), Z.ravel()]
    keep = (pts[:, 0] >= lo[0]) & (pts[:, 0] <= hi[0]) & (pts[:, 1] >= lo[1]) & (pts[:, 1] <= hi[1])
    return pts[keep]


def body_lattice(poly: Polygon, dx: float) -> np.ndarray:
    """Lattice of spacing dx in the body's frame (axes along face 0, offset dx/2 from vertex 0), inside it."""
    e1 = poly.b[0] - poly.a[0]
    e1 = e1 / np.linalg.norm(e1)
    e2 = np.array([-e1[1], e1[0]])  # inward for a CCW polygon
    rel = poly.vertices - poly.a[0]
    s, t = rel @ e1, rel @ e2
    ii = np.arange(int(np.floor(s.min() / dx)) - 1, int(np.ceil(s.max() / dx)) + 1)
    jj = np.arange(int(np.floor(t.min() / dx)) - 1, int(np.ceil(t.max() / dx)) + 1)
    S, T = np.meshgrid(dx * (ii + 0.5), dx * (jj + 0.5))
    pts = poly.a[0] + S.ravel()[:, None] * e1 + T.ravel()[:, None] * e2
    return pts[np.all(poly.signed(pts) < -1e-9 * dx, axis=1)]
