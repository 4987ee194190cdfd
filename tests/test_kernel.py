"""The smoothing kernel (wsph.kernels.smoothing) evaluated through Warp test kernels.

W(r) = w_norm (exp(-r^2/h^2) - e^-9) for r < R = 3h, 0 beyond, h = 4/3 dx,
w_norm = 1/(pi h^2 (1 - 10 e^-9)); grad_i W_ij = F_ij r_ji, F = 2 w_norm/h^2 exp(-r^2/h^2).

Every value is computed by ``kernel_w`` / ``kernel_grad_w`` on the device in float32;
the references are float64 numpy.  Scale-free forms are used (W dx^2, grad W dx^3) so
that one tolerance serves every dx.
"""
import math

import numpy as np
import pytest
import warp as wp

wp.config.quiet = True

from wsph.kernels.numerics import FluidParams  # noqa: E402
from wsph.kernels.smoothing import kernel_grad_w, kernel_w  # noqa: E402
from wsph.numerics import Numerics  # noqa: E402

DEVICE = "cpu"
E9 = math.exp(-9.0)
# dx values: unit, the paper's two resolutions (deck H_d/4, caisson s/4), and two others
DXS = [1.0, 0.05, 0.01, 0.0045, 0.002875]


# -- test kernels ---------------------------------------------------------------------
@wp.kernel
def eval_w_grad(r_ji: wp.array(dtype=wp.vec2), prm: FluidParams,
                w: wp.array(dtype=float), g: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    r = r_ji[i]
    r2 = wp.dot(r, r)
    w[i] = kernel_w(r2, prm)
    g[i] = kernel_grad_w(r, r2, prm)


@wp.kernel
def eval_w_r2(r2: wp.array(dtype=float), prm: FluidParams, w: wp.array(dtype=float)):
    i = wp.tid()
    w[i] = kernel_w(r2[i], prm)


@wp.kernel
def lattice_sums(x: wp.array(dtype=wp.vec2), xi: wp.vec2, vol: float, prm: FluidParams,
                 sum_w: wp.array(dtype=float), sum_g: wp.array(dtype=wp.vec2),
                 sum_m: wp.array(dtype=wp.mat22)):
    """Sums over j of W V, grad_i W V and r_ji (x) grad_i W V in float32, as the fluid passes do."""
    sw = float(0.0)
    sg = wp.vec2(0.0, 0.0)
    sm = wp.mat22(0.0, 0.0, 0.0, 0.0)
    for j in range(x.shape[0]):
        r_ji = x[j] - xi
        r2 = wp.dot(r_ji, r_ji)
        if r2 < prm.r_cut2:
            g = kernel_grad_w(r_ji, r2, prm)
            sw += kernel_w(r2, prm) * vol
            sg += g * vol
            sm += wp.outer(r_ji, g) * vol
    sum_w[0] = sw
    sum_g[0] = sg
    sum_m[0] = sm


def params(dx):
    return Numerics(dx=dx, c0=10.0).kernel_params()


def w_and_grad(r_ji, prm):
    r = wp.array(np.asarray(r_ji, dtype=np.float32).reshape(-1, 2), dtype=wp.vec2, device=DEVICE)
    w = wp.zeros(r.shape[0], dtype=float, device=DEVICE)
    g = wp.zeros(r.shape[0], dtype=wp.vec2, device=DEVICE)
    wp.launch(eval_w_grad, dim=r.shape[0], inputs=[r, prm], outputs=[w, g], device=DEVICE)
    return w.numpy().astype(np.float64), g.numpy().astype(np.float64)


def w_of_r2(r2, prm):
    a = wp.array(np.asarray(r2, dtype=np.float32), dtype=float, device=DEVICE)
    w = wp.zeros(a.shape[0], dtype=float, device=DEVICE)
    wp.launch(eval_w_r2, dim=a.shape[0], inputs=[a, prm], outputs=[w], device=DEVICE)
    return w.numpy().astype(np.float64)


def w_reference(r, dx):
    """The kernel's formula in float64 (independent of the Warp code)."""
    h = 4.0 / 3.0 * dx
    wn = 1.0 / (math.pi * h * h * (1.0 - 10.0 * E9))
    return np.where(r < 3.0 * h, wn * (np.exp(-(r / h) ** 2) - E9), 0.0)


# -- geometry -------------------------------------------------------------------------
@pytest.mark.parametrize("dx", DXS)
def test_smoothing_length_and_radius(dx):
    num = Numerics(dx=dx, c0=10.0)
    prm = num.kernel_params()
    assert num.h == pytest.approx(4.0 / 3.0 * dx, rel=1e-14)
    assert num.r_cut == pytest.approx(4.0 * dx, rel=1e-14)
    # the struct holds float32: compare to float32 rounding
    assert prm.h == pytest.approx(4.0 / 3.0 * dx, rel=1e-7)
    assert prm.r_cut == pytest.approx(4.0 * dx, rel=1e-7)
    # the pair test is r^2 < R^2 (1 - 1e-4): lattice neighbours exactly 4 dx away are
    # excluded on every particle alike instead of by float32 rounding (grad W(R) != 0)
    assert prm.r_cut2 == pytest.approx(16.0 * dx * dx * (1.0 - 1e-4), rel=1e-7)
    assert prm.r_cut2 < (4.0 * dx) ** 2 * (1 - 0.5e-4) and prm.r_cut2 > (4.0 * dx * (1 - 1e-4)) ** 2
    assert prm.inv_h2 == pytest.approx(9.0 / (16.0 * dx * dx), rel=1e-7)
    assert prm.w_shift == pytest.approx(E9, rel=1e-7)
    assert prm.w_norm == pytest.approx(1.0 / (math.pi * (4.0 / 3.0 * dx) ** 2 * (1.0 - 10.0 * E9)), rel=1e-7)
    assert prm.r_search == pytest.approx(4.0 * dx + num.skin_over_dx * dx, rel=1e-7)


# -- values at and near the cut --------------------------------------------------------
@pytest.mark.parametrize("dx", DXS)
def test_w_vanishes_at_and_beyond_cut(dx):
    prm = params(dx)
    R2 = np.float32(prm.r_cut2)
    w = w_of_r2([R2, np.nextafter(R2, np.float32(np.inf)), 1.5 * R2, 100.0 * R2], prm)
    assert np.all(w == 0.0)
    # grad W is 0 beyond R too
    R = 4.0 * dx
    _, g = w_and_grad([[R * 1.001, 0.0], [0.0, -2.0 * R], [R, R]], prm)
    assert np.all(g == 0.0)


@pytest.mark.parametrize("dx", DXS)
def test_w_continuous_to_zero_inside_cut(dx):
    """W(r) -> 0 as r -> R from inside: W(R^2 (1 - e)) ~ w_norm e^-9 9 e, linear in e.

    The float32 evaluation exp(-r^2/h^2) - e^-9 cancels near R, leaving an absolute error
    of about one ulp of e^-9 (~1e-11 w_norm); the bound below is 2x the linearised value
    plus 1e-9 w_norm, and W must not go negative by more than that rounding.
    """
    prm = params(dx)
    R2 = 9.0 / float(prm.inv_h2)  # the kernel radius (3h)^2; the pair test cuts at R2 (1 - 1e-4)
    wn = float(prm.w_norm)
    eps = np.array([1e-1, 1e-2, 1e-3, 2e-4])
    w = w_of_r2(R2 * (1.0 - eps), prm)
    expected = wn * (np.exp(-9.0 * (1.0 - eps)) - E9)
    assert np.all(np.abs(w - expected) <= 1e-6 * np.abs(expected) + 1e-9 * wn)
    assert np.all(np.diff(w) < 0)  # monotone decreasing to the cut
    # just inside the pair cut W is w_norm e^-9 (9e-4) ~ 1.1e-7 w_norm: the jump the cut makes
    w_last = w_of_r2([np.nextafter(np.float32(prm.r_cut2), np.float32(0.0))], prm)[0]
    assert 0.0 <= w_last <= 1.05 * wn * E9 * 9.0 * 1e-4 + 1e-9 * wn


# -- normalisation ----------------------------------------------------------------------
@pytest.mark.parametrize("dx", DXS)
def test_radial_integral_is_one(dx):
    """Integral over the disc of 2 pi r W(r) dr = 1.

    Gauss-Legendre with 64 nodes on [0, R] integrates this entire function to ~1e-15
    (float64 formula); the values W(r) the Warp kernel returns at those nodes are float32
    (relative error ~1e-7 each), so their quadrature must give 1 to 1e-6.
    """
    R = 4.0 * dx
    t, wq = np.polynomial.legendre.leggauss(64)
    r = 0.5 * R * (t + 1.0)
    wq = 0.5 * R * wq
    ref = np.sum(wq * 2.0 * math.pi * r * w_reference(r, dx))
    assert abs(ref - 1.0) < 1e-12
    prm = params(dx)
    w_dev, _ = w_and_grad(np.stack([r, np.zeros_like(r)], axis=1), prm)
    integral = np.sum(wq * 2.0 * math.pi * r * w_dev)
    assert abs(integral - 1.0) < 1e-6
    # the device values are the formula (float32 rounding only)
    assert np.allclose(w_dev, w_reference(r, dx), rtol=2e-6, atol=1e-6 * float(prm.w_norm))


# -- lattice sums -----------------------------------------------------------------------
def lattice(dx, n=6):
    k = np.arange(-n, n + 1, dtype=np.float64)
    X, Z = np.meshgrid(k * dx, k * dx, indexing="ij")
    return np.stack([X.ravel(), Z.ravel()], axis=1)


def device_lattice_sums(x, xi, dx, prm):
    xa = wp.array(np.asarray(x, dtype=np.float32), dtype=wp.vec2, device=DEVICE)
    sw = wp.zeros(1, dtype=float, device=DEVICE)
    sg = wp.zeros(1, dtype=wp.vec2, device=DEVICE)
    sm = wp.zeros(1, dtype=wp.mat22, device=DEVICE)
    wp.launch(lattice_sums, dim=1, inputs=[xa, wp.vec2(*map(float, xi)), float(dx * dx), prm],
              outputs=[sw, sg, sm], device=DEVICE)
    return float(sw.numpy()[0]), sg.numpy()[0].astype(np.float64), sm.numpy()[0].astype(np.float64)


def reference_lattice_sums(dx):
    """float64 sums over the symmetric lattice (particle at the origin)."""
    x = lattice(dx)
    h = 4.0 / 3.0 * dx
    r2 = np.sum(x * x, axis=1)
    inside = r2 < (3.0 * h) ** 2
    x, r2 = x[inside], r2[inside]
    wn = 1.0 / (math.pi * h * h * (1.0 - 10.0 * E9))
    f = 2.0 * wn / h**2 * np.exp(-r2 / h**2)
    V = dx * dx
    sw = np.sum(wn * (np.exp(-r2 / h**2) - E9)) * V
    m = np.einsum("na,nb,n->ab", x, x, f) * V
    return sw, m


@pytest.mark.parametrize("dx", DXS)
def test_lattice_sums(dx):
    """Interior particle of a square lattice of spacing dx, full support (V = dx^2).

    Lattice accuracy (float64, measured on the 45 lattice points with |r| < 4 dx, the
    same for every dx since everything scales with dx):

    * sum W V = 1 + 9.7e-7.  The Gaussian part alone would converge spectrally
      (Poisson summation: error ~ 4 exp(-pi^2 (h/dx)^2) = 1e-7) but the cut and the
      e^-9 shift leave ~1e-6; tolerance 5e-6 = 5x that.  float32 accumulation of 45
      terms of size <= 0.18 adds < 1e-6.
    * sum grad W V = 0 exactly by the lattice's point symmetry (pairs +r, -r cancel
      term by term in float32 too, since the offsets are symmetric); what remains is
      float32 accumulation: tolerance 1e-6 x sum |grad W| V.
    * sum r_ji (x) grad_i W V = I - 1.06e-3 I.  This is NOT spectral: F = 2 w_norm/h^2
      exp(-r^2/h^2) jumps from 2 w_norm e^-9/h^2 to 0 at R, and the four axis points at
      exactly r = 4 dx = R are excluded (r^2 < R^2 fails), each worth
      F(R) R^2 V = 4.0e-4 to one diagonal entry.  Had float32 rounding of r^2 vs R^2
      admitted them, the error would be -2.7e-4.  Tolerance 2e-3 on each entry covers
      both cases; the off-diagonal entries are 0 by symmetry (tolerance 1e-6).
    """
    prm = params(dx)
    sw, sg, sm = device_lattice_sums(lattice(dx), (0.0, 0.0), dx, prm)
    ref_w, ref_m = reference_lattice_sums(dx)

    # the float64 reference itself is within the lattice accuracy stated above
    assert abs(ref_w - 1.0) < 5e-6
    assert np.all(np.abs(np.diag(ref_m) - 1.0) < 2e-3)
    assert abs(ref_m[0, 1]) < 1e-12

    assert abs(sw - 1.0) < 5e-6
    assert abs(sw - ref_w) < 1e-6
    _, g = w_and_grad(lattice(dx), prm)
    g_scale = np.sum(np.linalg.norm(g, axis=1)) * dx * dx  # sum |grad W| V  [1/m]
    assert np.all(np.abs(sg) <= 1e-6 * g_scale)
    assert np.all(np.abs(np.diag(sm) - 1.0) < 2e-3)
    assert abs(sm[0, 1]) < 1e-6 and abs(sm[1, 0]) < 1e-6
    # float32 device = float64 lattice sum, with the two axis points at exactly R on an
    # axis either both excluded or both admitted (2 F(R) R^2 V = 7.95e-4 on that entry)
    f_r_r2_v = 2.0 * E9 * 18.0 * 9.0 / (16.0 * math.pi * (1.0 - 10.0 * E9))
    for a in range(2):
        assert min(abs(sm[a, a] - ref_m[a, a]), abs(sm[a, a] - ref_m[a, a] - f_r_r2_v)) < 1e-5


def test_lattice_sums_at_absolute_coordinates():
    """The same lattice around x_i = (12.3, -4.7) m, dx = 1 cm, r_ji = x_j - x_i in float32.

    This is how the solver sees a lattice: positions are absolute float32 values.  Two
    effects the origin-centred test hides:
    * r_ji carries the rounding of |x| (ulp(12.3) = 9.5e-7 m = 1e-4 dx), so sum W V
      is accurate to ~1e-5 instead of 1e-6: tolerance 5e-5;
    * the lattice points at exactly |r_ji| = R are admitted or not by float32 rounding
      of r^2 vs R^2, independently for +r and -r.  Since F(R) != 0 (grad W jumps at R),
      one point admitted without its mirror leaves sum grad W V = F(R) R V = 1.0e-4 / dx
      (0.4 % of the largest single term).  Tolerance: 1.5 x that for one axis point,
      per component.
    """
    dx = 0.01
    prm = params(dx)
    xi = np.array([12.3, -4.7])
    x = (lattice(dx) + xi).astype(np.float32)
    sw, sg, sm = device_lattice_sums(x, xi.astype(np.float32), dx, prm)
    f_r_r_v = 2.0 * E9 * 4.0 * 9.0 / (4.0 / 3.0) ** 2 / (16.0 * math.pi * (1.0 - 10.0 * E9)) / dx
    assert abs(sw - 1.0) < 5e-5
    assert np.all(np.abs(sg) <= 1.5 * f_r_r_v)
    assert np.all(np.abs(np.diag(sm) - 1.0) < 2e-3)


def test_lattice_sums_partial_support_shepard_deficit():
    """Sanity check that the lattice sums detect a truncated support.

    Half lattice z >= 0 (the row z = 0 included): sum W V = 1/2 + (row z = 0)/2 = 0.71.
    """
    dx = 0.01
    prm = params(dx)
    x = lattice(dx)
    x = x[x[:, 1] >= 0.0]
    sw, sg, sm = device_lattice_sums(x, (0.0, 0.0), dx, prm)
    assert 0.68 < sw < 0.74
    assert sg[1] > 0.1 / dx  # grad W points into the half with the neighbours


# -- gradient against finite differences ------------------------------------------------
@pytest.mark.parametrize("dx", DXS)
def test_grad_w_matches_finite_differences(dx):
    """grad W from kernel_grad_w vs central differences of kernel_w, both float32.

    Central differences with step d = 1e-2 h: truncation error d^2 W'''/6 is about
    1e-4 x (h^2 W''' / W') ~ 1e-4 relative; rounding error eps32 W / d ~ 6e-8 x 100 x
    (W / (h W')) ~ 1e-5 relative to max |grad W| (0.86 w_norm / h).  Tolerance:
    1e-3 |grad W| + 1e-4 max |grad W|, i.e. ~10x the estimated error, relative where
    grad W is not tiny (near r = 0 it vanishes linearly and only the absolute part counts).
    Observed: max error 8e-5 max |grad W| for every dx (9 % of the tolerance).
    Points closer to R than 2d are left out: grad W is discontinuous there by design
    (F(R) = 2 w_norm e^-9 / h^2 != 0, the truncated Gaussian).
    """
    prm = params(dx)
    h = 4.0 / 3.0 * dx
    R = 3.0 * h
    rng = np.random.default_rng(7)
    n = 400
    rad = rng.uniform(0.0, R - 4e-2 * h, n)
    ang = rng.uniform(0.0, 2.0 * math.pi, n)
    p = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)
    # r_ji = -r_ij: the gradient w.r.t. r_i of W(|r_i - r_j|) is -d/d(r_ji) of W(|r_ji|)
    d = 1e-2 * h
    _, g = w_and_grad(p, prm)
    fd = np.zeros_like(p)
    for a in range(2):
        e = np.zeros(2)
        e[a] = d
        wp_, _ = w_and_grad(p + e, prm)
        wm_, _ = w_and_grad(p - e, prm)
        # the step is the float32 difference actually taken
        step = (p + e).astype(np.float32).astype(np.float64)[:, a] - (p - e).astype(np.float32).astype(np.float64)[:, a]
        fd[:, a] = -(wp_ - wm_) / step
    gmax = np.max(np.linalg.norm(g, axis=1))
    assert gmax == pytest.approx(2.0 / h * math.sqrt(0.5) * math.exp(-0.5) * float(prm.w_norm), rel=2e-2)
    err = np.abs(fd - g)
    assert np.all(err <= 1e-3 * np.abs(g) + 1e-4 * gmax), float(np.max(err / (np.abs(g) + 1e-1 * gmax)))
    # direction convention: grad_i W_ij points from i to j (along +r_ji)
    assert np.all(np.sum(g * p, axis=1) >= 0.0)


@pytest.mark.parametrize("dx", DXS)
def test_grad_w_analytic(dx):
    """grad_i W = 2 w_norm/h^2 exp(-r^2/h^2) r_ji and W in float64 vs the float32 kernel.

    The inputs are float32-representable, so the only differences are float32 arithmetic:
    r^2 (relative 1e-7, i.e. up to 9e-7 in the exponent at r = R), exp (1-2 ulp) and the
    products.  Tolerance 3e-6 relative + 3e-7 of the maximum (observed: ~10x below).
    """
    prm = params(dx)
    h = 4.0 / 3.0 * dx
    wn = 1.0 / (math.pi * h * h * (1.0 - 10.0 * E9))
    rng = np.random.default_rng(3)
    p = rng.uniform(-3.0 * h, 3.0 * h, (500, 2)).astype(np.float32).astype(np.float64)
    r2 = np.sum(p * p, axis=1)
    ref = np.where((r2 < 9.0 * h * h)[:, None], 2.0 * wn / h**2 * np.exp(-r2 / h**2)[:, None] * p, 0.0)
    w, g = w_and_grad(p, prm)
    gmax = np.max(np.linalg.norm(ref, axis=1))
    assert np.all(np.abs(g - ref) <= 3e-6 * np.abs(ref) + 3e-7 * gmax)
    w_ref = w_reference(np.sqrt(r2), dx)
    assert np.all(np.abs(w - w_ref) <= 3e-6 * w_ref + 3e-8 * wn)


# -- the kernel's tail (Numerics.kernel_tail_order, kernel_radius_over_h) ------------------
@pytest.mark.parametrize("order,radius", [(0, 3.0), (1, 3.0), (3, 3.0), (1, 3.2), (2, 3.5)])
def test_kernel_tail_vanishes_at_r_with_its_derivatives_and_integrates_to_one(order, radius):
    """W = w_norm (exp(-s) - P(s)), s = r^2/h^2, P the Taylor polynomial of exp(-s) at (R/h)^2 to
    ``order``: W and dW/dr vanish at R (dW/dr only from order 1), the disc integral is 1, and the
    device's W and grad W equal the float64 formula to float32 accuracy. Order 0 at R = 3h is the paper's
    shifted Gaussian, w_norm = 1/(pi h^2 (1 - 10 e^-9)) to float32."""
    num = Numerics(dx=0.01, c0=10.0, kernel_tail_order=order, kernel_radius_over_h=radius)
    h, R = num.h, num.r_cut
    if (order, radius) == (0, 3.0):
        assert num.w_tail == (E9, 0.0, 0.0, 0.0)
        assert np.float32(num.w_norm) == np.float32(1.0 / (math.pi * h * h * (1.0 - 10.0 * E9)))
    t0, t1, t2, t3 = num.w_tail

    def w64(r):
        s = (r / h) ** 2
        return num.w_norm * (np.exp(-s) - (t0 + s * (t1 + s * (t2 + s * t3))))

    r = np.linspace(0.0, R, 400001)
    assert abs(np.trapezoid(w64(r) * 2 * np.pi * r, r) - 1.0) < 1e-8
    w_peak = num.w_norm
    assert abs(w64(R)) < 1e-12 * w_peak
    e = 1e-6 * h
    slope = (w64(R) - w64(R - e)) / e  # dW/dr at R from inside
    if order >= 1:
        assert abs(slope) < 1e-6 * w_peak / h
    else:
        assert slope == pytest.approx(-2.0 * R / h**2 * w_peak * E9, rel=1e-4)
    # the device (float32) against the formula, at points inside R
    prm = num.kernel_params()
    rr = np.linspace(0.0, 0.999 * R, 257)
    r_ji = np.stack([rr * 0.6, rr * 0.8], axis=1).astype(np.float32)
    w = wp.zeros(len(rr), dtype=float, device=DEVICE)
    g = wp.zeros(len(rr), dtype=wp.vec2, device=DEVICE)
    wp.launch(eval_w_grad, dim=len(rr), inputs=[wp.array(r_ji, dtype=wp.vec2, device=DEVICE), prm, w, g], device=DEVICE)
    assert np.allclose(w.numpy(), w64(rr), rtol=0, atol=4e-7 * w_peak)
    dwdr = (w64(rr + 1e-7 * h) - w64(rr - 1e-7 * h)) / (2e-7 * h)
    g_ref = -dwdr[:, None] * np.stack([np.full_like(rr, 0.6), np.full_like(rr, 0.8)], axis=1)  # grad_i = -dW/dr r_ji/r
    assert np.allclose(g.numpy(), g_ref, rtol=0, atol=2e-6 * w_peak / h)
    assert np.allclose(num.kernel_w(rr**2), np.where(rr**2 < num.r_cut2_pairs, w64(rr), 0.0), rtol=0, atol=1e-15 * w_peak)


def test_kernel_tail_rejects_bad_values():
    from wsph.errors import InputError

    for bad in ({"kernel_tail_order": 4}, {"kernel_tail_order": 1.5}, {"kernel_tail_order": True},
                {"kernel_radius_over_h": 2.0}, {"kernel_radius_over_h": float("nan")}):
        with pytest.raises(InputError):
            Numerics(dx=0.01, **bad)
