"""Particle packing at set-up: the fluid's lattice relaxed next to faces that are not on it.

A lattice block cut by a face that is not a lattice line (a tilted body, a face off the
multiples of dx) leaves particles at any distance from the face, from almost 0 to dx, in a
pattern that repeats along it. The ghosts mirror that pattern, the pressure it gives is not the
hydrostatic one, and the water starts to move (docs/design.md, "Packing next to a face off the
lattice"). ``pack_near_faces`` moves the particles near such faces until their
kernel-weighted number density is uniform (Lind et al. 2012's shifting, iterated as in the
relaxation of SPHinXsys, Zhu et al. 2021), with everything outside the water's region counted as
filled: the filled outside enters as a boundary integral of the kernel, exact for polygons, so
a face at any angle pushes as a wall on a lattice line would; a short barrier (``face_barrier``)
keeps a crowded particle dx/2 clear of a face.

The residual that the packing drives to zero, for a particle i of the region F (block minus
solids), is the gradient of its Shepard sum with the outside of F filled:

    F_i = sum_j V_j grad_i W_ij + int_{outside F} grad_x W(x_i - y) dy,
    int_{outside F} grad_x W dy = oint_{dF} W(x_i - y) n_out dS          (divergence theorem),

each particle moving by -beta h^2 F_i per iteration (at most ``max_step`` dx). On a lattice
whose faces are lattice lines F_i vanishes to the quadrature error of the lattice sum (|F_i| h
up to 0.022 by a body's corners), and those blocks are left as they are.
"""
from __future__ import annotations

import math

import numpy as np

from .geometry import Polygon, clip_to_convex

#: per-iteration displacement -BETA h^2 F_i (F_i [1/m]); BETA = 0.1 with h = 4/3 dx moves a
#: particle that sits 0.1 dx off its equilibrium by about 0.02 dx per iteration
BETA = 0.1
#: the largest displacement per iteration [dx]
MAX_STEP = 0.05
#: stop when no particle moves more than this per iteration [dx]
TOLERANCE = 1e-4
MAX_ITERATIONS = 800


def _erf(x):
    """erf(x), Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7); numpy has none."""
    x = np.asarray(x, dtype=np.float64)
    s = np.sign(x)
    a = np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t
               + 0.254829592) * t * np.exp(-a * a)
    return s * y


def segment_kernel_integral(x, a, b, h, r_cut, w_norm):
    """int_a^b W(|x - y|) dS for points x (N, 2) and the segment a -> b, W the cut Gaussian
    w_norm (exp(-r^2/h^2) - exp(-(R/h)^2)) for r < R: the Gaussian part in closed form,
    e^{-d^2/h^2} sqrt(pi) h / 2 (erf(s1/h) - erf(s0/h)), less the shift over the chord inside R."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    L = float(np.hypot(*(b - a)))
    if L == 0.0:
        return np.zeros(len(x))
    t = (b - a) / L
    rel = x - a
    s = rel @ t
    d2 = np.maximum(np.sum(rel * rel, axis=1) - s * s, 0.0)
    s0, s1 = -s, L - s
    half = np.sqrt(np.maximum(r_cut**2 - d2, 0.0))
    lo, hi = np.maximum(s0, -half), np.minimum(s1, half)
    chord = np.maximum(hi - lo, 0.0)
    gauss = np.exp(-d2 / h**2) * (0.5 * math.sqrt(math.pi) * h) * (_erf(hi / h) - _erf(lo / h))
    return w_norm * np.where(chord > 0, gauss - math.exp(-(r_cut / h) ** 2) * chord, 0.0)


def boundary_term(x, segments, h, r_cut, w_norm):
    """int_{outside F} grad_x W(x - y) dy = sum over the boundary segments of F (a, b, n_out)
    of n_out int W dS, for points x (N, 2); [1/m]."""
    out = np.zeros((len(x), 2))
    for a, b, n in segments:
        lo, hi = np.minimum(a, b) - r_cut, np.maximum(a, b) + r_cut
        near = (x[:, 0] >= lo[0]) & (x[:, 0] <= hi[0]) & (x[:, 1] >= lo[1]) & (x[:, 1] <= hi[1])
        if near.any():
            out[near] += segment_kernel_integral(x[near], a, b, h, r_cut, w_norm)[:, None] * n[None]
    return out


#: strength of the barrier that keeps packed particles dx/2 clear of a solid's faces, in units of
#: 1/h of the residual F (the kernel terms of a crowded particle reach about 0.3 / h)
BARRIER = 0.25


def face_barrier(x, solids, dx, h):
    """-n BARRIER (1 - d / (dx/2))^2 / h for points x closer than dx/2 to a solid (d: distance
    to its nearest face segment, n: away from it), 0 beyond: where the kernel terms of a crowd
    balance the boundary integral's bounded push with a particle almost on a face (beside an
    acute corner), this holds the particle where the lattice would put it."""
    out = np.zeros((len(x), 2))
    r0 = 0.5 * dx
    for s in solids:
        for a, b in zip(s.a, s.b):
            e = b - a
            t = np.clip((x - a) @ e / float(e @ e), 0.0, 1.0)
            v = x - (a + t[:, None] * e)
            d = np.hypot(*v.T)
            near = (d < r0) & (d > 0)
            if near.any():
                out[near] -= (BARRIER / h * (1.0 - d[near] / r0) ** 2 / d[near])[:, None] * v[near]
    return out


def region_segments(region: Polygon, solids) -> list:
    """The boundary of F = region minus the solids, as (a, b, n_out of F) segments: the region's
    faces with their outward normals, and each solid clipped to the (convex) region with its
    normals reversed (int_F = int_region - sum int_{solid in region}, the solids not overlapping)."""
    segs = [(a, b, n) for a, b, n in zip(region.a, region.b, region.normals)]
    for s in solids:
        part = clip_to_convex(s.vertices, region)
        if len(part) < 3:
            continue
        for a, b in zip(part, np.roll(part, -1, axis=0)):
            d = b - a
            L = float(np.hypot(*d))
            if L > 0:
                segs.append((a, b, -np.array([d[1], -d[0]]) / L))  # part is counter-clockwise
    return segs


def on_lattice(a, b, dx, origin=(0.0, 0.0), tol=1e-6) -> bool:
    """A face that is a lattice line: axis-aligned on a multiple of dx from the lattice's origin
    (the lattice points sit at (i + 1/2, j + 1/2) dx)."""
    for k in (0, 1):
        if abs(a[k] - b[k]) <= tol * dx:
            c = (0.5 * (a[k] + b[k]) - origin[k]) / dx
            return abs(c - round(c)) <= tol
    return False


def off_lattice_faces(solids, dx) -> list:
    """(a, b) of the solids' faces that are not lattice lines."""
    return [(a, b) for s in solids for a, b in zip(s.a, s.b) if not on_lattice(a, b, dx)]


def _segment_distance(x, a, b):
    d = b - a
    t = np.clip((x - a) @ d / float(d @ d), 0.0, 1.0)
    return np.hypot(*(x - (a + t[:, None] * d)).T)


def _neighbour_pairs(xb, xa, radius):
    """Pairs (i of xb, j of xa) closer than radius (numpy cell list of size radius)."""
    c = radius
    ka = np.floor(xa / c).astype(np.int64)
    kb = np.floor(xb / c).astype(np.int64)
    lo = ka.min(axis=0) - 1
    nz = int(ka[:, 1].max() - lo[1] + 3)
    key = (ka[:, 0] - lo[0]) * nz + (ka[:, 1] - lo[1])
    order = np.argsort(key, kind="stable")
    skey = key[order]
    I, J = [], []
    for ox in (-1, 0, 1):
        for oz in (-1, 0, 1):
            k = (kb[:, 0] + ox - lo[0]) * nz + (kb[:, 1] + oz - lo[1])
            s = np.searchsorted(skey, k, "left")
            e = np.searchsorted(skey, k, "right")
            cnt = e - s
            tot = int(cnt.sum())
            if tot == 0:
                continue
            i = np.repeat(np.arange(len(xb)), cnt)
            off = np.arange(tot) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            I.append(i)
            J.append(order[np.repeat(s, cnt) + off])
    I, J = np.concatenate(I), np.concatenate(J)
    r2 = np.sum((xb[I] - xa[J]) ** 2, axis=1)
    keep = r2 < radius * radius
    return I[keep], J[keep]


def shepard_gradient(x, idx, I, J, segments, dx, h, r_cut, w_norm):
    """F_i (the module's residual, [1/m]) of the points x[idx], from their neighbour pairs
    (I into idx, J into x, i != j): sum_j V_j grad_i W_ij with V = dx^2, plus the boundary integral
    of the filled outside (``boundary_term``)."""
    xi = x[idx]
    r = x[J] - xi[I]  # r_ji
    r2 = np.sum(r * r, axis=1)
    f = np.where(r2 < r_cut * r_cut, 2.0 * w_norm / h**2 * np.exp(-r2 / h**2), 0.0)
    fr = dx * dx * f[:, None] * r
    F = np.c_[np.bincount(I, fr[:, 0], len(idx)), np.bincount(I, fr[:, 1], len(idx))]
    return F + boundary_term(xi, segments, h, r_cut, w_norm)


def band_pairs(x, idx, radius):
    """Neighbour pairs (I into idx, J into x) of the points x[idx] closer than radius, self excluded."""
    I, J = _neighbour_pairs(x[idx], x, radius)
    keep = idx[I] != J
    return I[keep], J[keep]


def pack_near_faces(x, region: Polygon, solids, dx, h, r_cut, w_norm, beta=BETA, max_step=MAX_STEP,
                    tolerance=TOLERANCE, max_iterations=MAX_ITERATIONS):
    """Relax the points of x (N, 2) that lie within R + dx of a solid face that is not a lattice
    line, in the region F = ``region`` (convex, the block's cells) minus ``solids`` (Polygons);
    the others stay. ``w_norm``: the kernel's normalisation (``Numerics.w_norm``). Returns
    (x packed, number of iterations, largest last step [dx])."""
    x = np.array(x, dtype=np.float64).reshape(-1, 2)
    faces = off_lattice_faces(solids, dx)
    if not faces or len(x) == 0:
        return x, 0, 0.0
    band = np.zeros(len(x), bool)
    for a, b in faces:
        band |= _segment_distance(x, a, b) < r_cut + dx
    idx = np.flatnonzero(band)
    if len(idx) == 0:
        return x, 0, 0.0
    segs = region_segments(region, solids)
    skin = dx
    ref = x[idx].copy()
    I = J = None
    step = 0.0
    it = 0
    lim = max_step * dx
    for it in range(1, max_iterations + 1):
        if I is None or np.max(np.hypot(*(x[idx] - ref).T)) > 0.5 * skin:
            ref = x[idx].copy()
            I, J = band_pairs(x, idx, r_cut + skin)
        F = shepard_gradient(x, idx, I, J, segs, dx, h, r_cut, w_norm) + face_barrier(x[idx], solids, dx, h)
        dxi = -beta * h * h * F
        mag = np.hypot(*dxi.T)
        dxi *= np.minimum(1.0, lim / np.maximum(mag, 1e-300))[:, None]
        x[idx] += dxi
        step = float(np.max(np.minimum(mag, lim))) / dx
        if step < tolerance:
            break
    return x, it, step
