"""The set-up packing next to faces off the lattice (``wsph.packing``; docs/design.md, "Packing
next to a face off the lattice").

1. The boundary integral of the kernel along a segment matches a quadrature of W.
2. The residual F_i h (the Shepard sum's gradient with the outside of the water counted as
   filled): a body on lattice lines is left as it is (every point stays where the lattice put
   it); a square turned 37 degrees, a triangle turned 20 degrees and a plate 4 dx thick turned
   37 degrees are packed to a residual no larger than that of the square on lattice lines
   (measured: 0.013-0.014 against 0.022 there, 0.07-0.11 before packing), with the particle
   count kept, no point inside a solid and none nearer than 0.35 dx to a face (the wall contact
   acts below dx/4: the packed water never starts in it).
3. The packing is an option (``pack=True``), off by default: beside a static body the ghosts on
   the fluid's lattice leave the unpacked water at rest (tests/test_turned_walls.py).
"""
import math

import numpy as np
import pytest

import wsph
import wsph.packing as pk
from tests.cases import turned_body as tb
from wsph.geometry import Polygon

DX, L, H = tb.DX, tb.L, tb.H


def scene(kind, angle):
    return tb.build(kind, angle, fill=False)[0]


def residual(x, poly):
    """|F_i| h of the points within R of the body (``wsph.packing``'s residual)."""
    num = wsph.Numerics(dx=DX)
    region = Polygon(np.array([(0.0, 0.0), (L, 0.0), (L, H), (0.0, H)]))
    band = np.flatnonzero(np.min(poly.segment_distance(x), axis=1) < num.r_cut)
    i, j = pk.band_pairs(x, band, num.r_cut)
    F = pk.shepard_gradient(x, band, i, j, pk.region_segments(region, [poly]), DX, num.h, num.r_cut, num.w_norm)
    return np.hypot(*F.T) * num.h


def test_segment_integral_matches_quadrature():
    num = wsph.Numerics(dx=DX)
    h, R, w_norm = num.h, num.r_cut, num.w_norm
    a, b = np.array([0.1, 0.2]), np.array([0.13, 0.23])
    pts = np.array([[0.11, 0.2], [0.12, 0.24], [0.1, 0.2], [0.16, 0.2], [0.2, 0.3]])
    s = np.linspace(0.0, 1.0, 20001)
    y = a + s[:, None] * (b - a)
    seg = np.hypot(*(b - a))
    for p, got in zip(pts, pk.segment_kernel_integral(pts, a, b, h, R, w_norm)):
        r2 = np.sum((y - p) ** 2, axis=1)
        w = np.where(r2 < R * R, w_norm * (np.exp(-r2 / h**2) - math.exp(-9.0)), 0.0)
        assert got == pytest.approx(np.trapezoid(w, s) * seg, rel=1e-5, abs=1e-6 / h)


def test_bodies_on_lattice_lines_are_left_as_they_are():
    sc = wsph.Scene(name="square", dx=DX, t_end=0.5, still_water=H)
    sc.tank(0.0, L, 0.0, 0.5)
    sc.rectangle("b", 0.24, 0.36, 0.09, 0.21)
    lat = sc.lattice(0.0, L, 0.0, H)
    np.testing.assert_array_equal(sc.fluid_outside_solids(lat), sc.fluid_outside_solids(lat, pack=True))


@pytest.mark.parametrize("kind, angle", [("square", 37.0), ("triangle", 20.0), ("plate", 37.0)])
def test_packing_next_to_a_turned_body(kind, angle):
    ref = scene("square", 0.0)
    lat = ref.lattice(0.0, L, 0.0, H)
    on_lines = residual(ref.fluid_outside_solids(lat), ref.bodies[0].polygon).max()
    sc = scene(kind, angle)
    poly = sc.bodies[0].polygon
    raw = sc.fluid_outside_solids(lat)
    x = sc.fluid_outside_solids(lat, pack=True)
    assert len(x) == len(raw)
    assert residual(raw, poly).max() > 3 * on_lines  # the cut lattice: far from uniform
    assert residual(x, poly).max() <= on_lines
    assert np.all(np.max(poly.signed(x), axis=1) > 0)
    assert np.min(poly.segment_distance(x)) > 0.35 * DX
    far = np.min(poly.segment_distance(raw), axis=1) > wsph.Numerics(dx=DX).r_cut + DX
    np.testing.assert_array_equal(x[far], raw[far])  # only the band next to the faces moves
