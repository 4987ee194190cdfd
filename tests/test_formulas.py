"""FluidSolver.rates() against an independent float64 numpy reference of paper eq. 1-9.

The reference below is written from the equations (the paper's eq. 1-9 and docs/design.md, "Model"), not from
the kernels: r_ji = r_j - r_i, grad_i W_ij = F_ij r_ji, F = 2 w_norm/h^2 exp(-r^2/h^2),
W = w_norm (exp(-r^2/h^2) - e^-9) for r < R = 3h, V_j = m_j/rho_j, p = c0^2 (rho - rho0),

  du_i/dt  = [-sum (p_i + p_j) grad W V_j + alpha h c0 rho0 sum pi_ij grad W V_j]/rho_i + g
  drho_i/dt = -rho_i sum u_ji . grad W V_j + D_i,   D_i = delta h c0 sum psi_ji F_ij V_j
  dx_i/dt  = u_i + eps_x sum u_ji W V_j
  pi_ij = u_ji . r_ji / (r^2 + 0.01 h^2)
  G_i = M_i^-1 sum (rho_j - rho_i) grad W V_j,  M_i = sum grad W (x) r_ji V_j (L = I where
        det M_i <= renorm_min_det)
  Drho_ij = |rho_i - rho_j + rho0 |g|/c0^2 (z_i - z_j)|, beta = 1 / linear / 0 at
        drho_a rho0 / drho_m rho0
  psi_ji: mc 2(rho_j - rho_i); delta 2(rho_j - rho_i) - (G_j + G_i).r_ji;
          hybrid 2(rho_j - rho_i) - beta_ij (G_j + G_i).r_ji

Tolerances (float32 device vs float64 reference on the same float32 inputs).  Each
rate is a sum over ~45 neighbours of pair terms t_ij computed in float32; its rounding
error is bounded by ~n eps32 sum_j |t_ij| (worst case, n = 45, eps32 = 6e-8: 2.7e-6) and
is typically sqrt(n) eps32 sum |t_ij| ~ 4e-7.  So every rate is compared per particle
against its own absolute-sum scale S_i = sum_j |t_ij| (+ |g| or |u_i| where those are
added): |device - reference| <= TOL S_i with TOL = 1e-5, about 4x the worst-case bound
and ~25x the typical one.  A relative-to-max test (1e-4 max|b|, as first planned) would
be looser by orders of magnitude at interior particles, where the sums cancel.
"""
import math

import numpy as np
import pytest
import warp as wp

wp.config.quiet = True

from wsph.fluid import FluidSolver  # noqa: E402
from wsph.kernels.equations import beta_hybrid, density_jump  # noqa: E402
from wsph.kernels.numerics import FluidParams  # noqa: E402
from wsph.numerics import Numerics  # noqa: E402

TOL = 1e-5
E9 = math.exp(-9.0)
DX = 0.01
C0 = 20.0
RHO0 = 1000.0
G = 9.81

DEVICES = [
    "cpu",
    pytest.param("cuda", marks=[pytest.mark.cuda,
                                pytest.mark.skipif(not wp.is_cuda_available(), reason="no CUDA device")]),
]


# -- the independent reference --------------------------------------------------------
class Reference:
    """Paper eq. 1-9 in float64 numpy for particles x (N, 2), u (N, 2), rho (N,), m (N,)."""

    def __init__(self, num: Numerics, x, u, rho, m):
        self.num = num
        f64 = lambda a: np.asarray(a, dtype=np.float32).astype(np.float64)  # noqa: E731
        self.x, self.u, self.rho, self.m = f64(x), f64(u), f64(rho), f64(m)
        self.n = len(self.x)
        h = num.dx * 4.0 / 3.0
        self.h = h
        R2 = (3.0 * h) ** 2
        self.w_norm = 1.0 / (math.pi * h * h * (1.0 - 10.0 * E9))
        d = self.x[None, :, :] - self.x[:, None, :]  # d[i, j] = r_ji = x_j - x_i
        r2 = np.einsum("ijk,ijk->ij", d, d)
        np.fill_diagonal(r2, np.inf)
        # pairs within float32 rounding of R could be decided either way on the device
        self.ambiguous = int(np.count_nonzero(np.abs(r2 - R2) < 1e-5 * R2))
        i, j = np.nonzero(r2 < R2)
        self.i, self.j = i, j
        self.r = d[i, j]
        self.r2 = r2[i, j]
        self.F = 2.0 * self.w_norm / h**2 * np.exp(-self.r2 / h**2)
        self.W = self.w_norm * (np.exp(-self.r2 / h**2) - E9)
        self.gw = self.F[:, None] * self.r
        self.V = self.m[j] / self.rho[j]
        self.uji = self.u[j] - self.u[i]
        self.count = np.bincount(i, minlength=self.n)

    def sum(self, t):
        """sum over j of a pair quantity t (npairs,) or (npairs, k) -> (N,) or (N, k)."""
        if t.ndim == 1:
            return np.bincount(self.i, weights=t, minlength=self.n)
        return np.stack([np.bincount(self.i, weights=t[:, k], minlength=self.n) for k in range(t.shape[1])], axis=1)

    def abs_sum(self, t):
        return self.sum(np.abs(t)) if t.ndim == 1 else self.sum(np.abs(t)).max(axis=1)

    # paper eq. 1
    def pressure(self, rho):
        return self.num.c0**2 * (rho - self.num.rho0)

    def momentum(self):
        num, i, j = self.num, self.i, self.j
        p = self.pressure(self.rho)
        t_p = -(p[i] + p[j])[:, None] * self.gw * self.V[:, None]
        pi_ij = np.einsum("pk,pk->p", self.uji, self.r) / (self.r2 + 0.01 * self.h**2)
        t_v = num.alpha * self.h * num.c0 * num.rho0 * (pi_ij * self.V)[:, None] * self.gw
        g = np.array([0.0, -num.gravity])
        rate = (self.sum(t_p) + self.sum(t_v)) / self.rho[:, None] + g
        scale = (self.sum(np.abs(t_p)) + self.sum(np.abs(t_v))).max(axis=1) / self.rho + num.gravity
        return rate, scale

    def divergence(self):
        t = np.einsum("pk,pk->p", self.uji, self.gw) * self.V
        return self.sum(t), self.sum(np.abs(t))

    def xsph(self):
        t = self.uji * (self.W * self.V)[:, None]
        rate = self.u + self.num.eps_x * self.sum(t)
        scale = np.abs(self.u).max(axis=1) + self.num.eps_x * self.sum(np.abs(t)).max(axis=1)
        return rate, scale

    # paper eq. 5
    def gradient(self):
        M = np.zeros((self.n, 2, 2))
        np.add.at(M, self.i, self.gw[:, :, None] * self.r[:, None, :] * self.V[:, None, None])
        drho = self.rho[self.j] - self.rho[self.i]
        raw = self.sum(drho[:, None] * self.gw * self.V[:, None])
        raw_abs = self.sum(np.abs(drho)[:, None] * np.abs(self.gw) * self.V[:, None]).max(axis=1)
        det = np.linalg.det(M)
        ok = det > self.num.renorm_min_det
        Minv = np.where(ok[:, None, None], np.linalg.inv(np.where(ok[:, None, None], M, np.eye(2))), np.eye(2))
        G_ = np.einsum("nab,nb->na", Minv, raw)
        scale = np.linalg.norm(Minv, ord=2, axis=(1, 2)) * raw_abs
        return G_, ~ok, det, raw, scale

    # paper eq. 6-9
    def density_jump(self):
        num, i, j = self.num, self.i, self.j
        return np.abs(self.rho[i] - self.rho[j] + num.rho0 * num.gravity / num.c0**2 * (self.x[i, 1] - self.x[j, 1]))

    def beta(self):
        a, m = self.num.drho_a * self.num.rho0, self.num.drho_m * self.num.rho0
        return np.clip((m - self.density_jump()) / (m - a), 0.0, 1.0)

    def psi_parts(self, form):
        """(2 (rho_j - rho_i), the correction subtracted from it) per pair."""
        i, j = self.i, self.j
        base = 2.0 * (self.rho[j] - self.rho[i])
        if form in ("none", "mc"):
            return base, np.zeros_like(base)
        G_ = self.gradient()[0]
        corr = np.einsum("pk,pk->p", G_[j] + G_[i], self.r)
        if form == "hybrid":
            corr = self.beta() * corr
        return base, corr

    def diffusion(self, form):
        k = self.num.delta * self.h * self.num.c0
        if form == "none":
            return np.zeros(self.n), np.zeros(self.n)
        base, corr = self.psi_parts(form)
        t = (base - corr) * self.F * self.V
        scale = k * self.sum((np.abs(base) + np.abs(corr)) * self.F * self.V)
        return k * self.sum(t), scale


# -- particle sets ----------------------------------------------------------------------
def jittered_patch(nx=20, nz=20, jitter=0.2, seed=11, origin=(0.83, 0.27), dx=DX):
    """nx x nz lattice of spacing dx at origin, each point moved by U(-jitter, jitter) dx."""
    rng = np.random.default_rng(seed)
    gx, gz = np.meshgrid(np.arange(nx) * dx, np.arange(nz) * dx, indexing="ij")
    x = np.column_stack([gx.ravel(), gz.ravel()]) + np.asarray(origin)
    if jitter:
        x += rng.uniform(-jitter * dx, jitter * dx, x.shape)
    return x, rng


def full_support(x, margin=4.0 * DX + 0.2 * DX):
    """Particles whose whole kernel support (R = 4 dx, plus the jitter) lies inside the patch."""
    lo, hi = x.min(axis=0) + margin, x.max(axis=0) - margin
    return np.all((x >= lo) & (x <= hi), axis=1)


def numerics(diffusion="hybrid", **kw):
    return Numerics(dx=DX, c0=C0, rho0=RHO0, gravity=G, diffusion=diffusion, **kw)


def solver_rates(num, x, u, rho, m, device):
    s = FluidSolver(num, x, u, rho, mass=m, device=device, use_graph=False)
    return s.rates()


def assert_close(got, ref, scale, what, tol=TOL):
    got = np.asarray(got, dtype=np.float64)
    err = np.abs(got - ref)
    if err.ndim == 2:
        err = err.max(axis=1)
    bound = tol * scale + 1e-30
    worst = int(np.argmax(err / bound))
    assert np.all(err <= bound), (
        f"{what}: particle {worst}: device {got[worst]} reference {ref[worst]} "
        f"err {err[worst]:.3e} > {bound[worst]:.3e} (scale {scale[worst]:.3e})")


@pytest.fixture(scope="module")
def random_set():
    """~400 particles: jittered lattice patch, random velocities (0.2 m/s), densities and
    masses within 1 % of rho0 and rho0 dx^2, gravity on."""
    x, rng = jittered_patch()
    n = len(x)
    u = rng.normal(0.0, 0.2, (n, 2))
    rho = RHO0 * (1.0 + rng.uniform(-0.01, 0.01, n))
    m = RHO0 * DX * DX * (1.0 + rng.uniform(-0.01, 0.01, n))
    return x, u, rho, m


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("form", ["none", "mc", "delta", "hybrid"])
def test_rates_match_reference(random_set, form, device):
    x, u, rho, m = random_set
    num = numerics(form)
    ref = Reference(num, x, u, rho, m)
    assert ref.ambiguous == 0, "a pair sits within float32 rounding of R: change the seed"
    assert 30 < ref.count.max() < 60
    out = solver_rates(num, x, u, rho, m, device)

    du, du_s = ref.momentum()
    assert_close(out["du_dt"], du, du_s, "du/dt")

    div, div_s = ref.divergence()
    D, D_s = ref.diffusion(form)
    assert_close(out["diffusion"], D, D_s + 1e-30, f"D_i ({form})")
    if form == "none":
        assert np.all(out["diffusion"] == 0.0)
    else:
        assert np.max(np.abs(D)) > 0.0
    rho64 = ref.rho
    assert_close(out["drho_dt"], -rho64 * div + D, rho64 * div_s + D_s, "drho/dt")
    # drho/dt = -rho div + D_i with the stored D_i
    cont = np.asarray(out["drho_dt"], np.float64) - np.asarray(out["diffusion"], np.float64)
    assert_close(cont, -rho64 * div, rho64 * div_s + D_s, "drho/dt - D_i")

    dx_dt, dx_s = ref.xsph()
    assert_close(out["dx_dt"], dx_dt, dx_s, "dx/dt")

    G_, fallback, det, raw, G_s = ref.gradient()
    assert np.min(np.abs(det - num.renorm_min_det)) > 1e-3, "det M too close to the guard"
    assert np.array_equal(out["renorm_fallback"].astype(bool), fallback)
    assert_close(out["grad_rho"], G_, G_s, "grad rho")


@pytest.mark.parametrize("device", DEVICES)
def test_viscous_term_alone(random_set, device):
    """rho = rho0 everywhere: p = 0, D_i = 0, so du/dt = alpha h c0 rho0 sum pi_ij grad W
    V_j / rho0 + g is the viscous term alone, compared on its own scale (in the general
    case it is ~0.5 % of the momentum scale, too small for a 1e-5 test to see e.g. the
    eta^2 = 0.01 h^2 regularisation)."""
    x, u, _, m = random_set
    rho = np.full(len(x), RHO0)
    num = numerics("hybrid")
    ref = Reference(num, x, u, rho, m)
    out = solver_rates(num, x, u, rho, m, device)
    du, du_s = ref.momentum()
    visc_scale = du_s - num.gravity
    assert np.median(np.linalg.norm(du - [0.0, -G], axis=1)) > 0.1  # a real viscous signal [m/s^2]
    assert_close(out["du_dt"], du, visc_scale + 1e-6 * num.gravity, "viscous du/dt")
    assert np.all(out["diffusion"] == 0.0)


def test_reference_exercises_every_beta_band(random_set):
    """The random set has pairs in all three bands of paper Fig. 1 (so hybrid != delta, mc)."""
    x, u, rho, m = random_set
    b = Reference(numerics(), x, u, rho, m).beta()
    for frac in (np.mean(b == 1.0), np.mean((b > 0.0) & (b < 1.0)), np.mean(b == 0.0)):
        assert frac > 0.1


def test_reference_formulas_are_consistent(random_set):
    """Self-checks of the reference, so that agreement with the kernels is not a shared
    mistake: grad_i W_ij = -grad_j W_ji and F_ij = F_ji over the pair list, and
    det M = 1 (to the lattice accuracy of test_kernel, 1e-3) in the interior of a
    perfect lattice."""
    x, u, rho, m = random_set
    ref = Reference(numerics(), x, u, rho, m)
    # grad_i W_ij = -grad_j W_ji: the pair (j, i) has r_ij = -r_ji
    key = {(a, b): k for k, (a, b) in enumerate(zip(ref.i, ref.j))}
    swap = np.array([key[(b, a)] for a, b in zip(ref.i, ref.j)])
    assert np.allclose(ref.gw[swap], -ref.gw, rtol=0, atol=1e-12 * np.abs(ref.gw).max())
    assert np.allclose(ref.F[swap], ref.F)
    xl, _ = jittered_patch(jitter=0.0)
    lat = Reference(numerics(), xl, np.zeros_like(xl), np.full(len(xl), RHO0), np.full(len(xl), RHO0 * DX * DX))
    _, _, det, _, _ = lat.gradient()
    interior = lat.count == lat.count.max()
    assert abs(np.median(det[interior]) - 1.0) < 3e-3


# -- linear density field: renormalised gradient exact, delta/hybrid D_i vanish --------
A = np.array([50.0, -30.0])  # kg/m^4: rho varies by +-8 kg/m^3 (0.8 %) over the patch


@pytest.fixture(scope="module")
def linear_field():
    x, rng = jittered_patch(seed=12)
    centre = x.mean(axis=0)
    rho = RHO0 + (x - centre) @ A
    n = len(x)
    u = rng.normal(0.0, 0.01, (n, 2))  # small: beta depends on density only anyway
    m = np.full(n, RHO0 * DX * DX)
    out = {}
    for form in ("mc", "delta", "hybrid"):
        out[form] = solver_rates(numerics(form), x, u, rho, m, "cpu")
    ref = Reference(numerics(), x, u, rho, m)
    return x, rho, out, ref


def test_renormalised_gradient_exact_for_linear_field(linear_field):
    """G_i = a for every particle with det M above the guard, interior or not.

    M_i^-1 sum (a . r_ji) grad W V_j = M_i^-1 M_i a = a for any neighbour geometry.  The
    only error is float32: the density values themselves are stored in float32 (abs
    error eps_j <= ulp(1000)/2 = 3.05e-5 kg/m^3), which perturbs the raw sum by at most
    sum |eps_j - eps_i| |grad W| V_j; the bound below is ||M^-1|| times that, plus 1e-5 |a|
    for the arithmetic.
    """
    x, rho, out, ref = linear_field
    G_dev = out["delta"]["grad_rho"].astype(np.float64)
    fallback = out["delta"]["renorm_fallback"].astype(bool)
    _, fb_ref, det, _, _ = ref.gradient()
    assert np.array_equal(fallback, fb_ref)
    assert np.count_nonzero(~fallback) > 0.95 * len(x)
    rounding = 2.0 * 3.05e-5 * ref.sum(np.linalg.norm(ref.gw, axis=1) * ref.V)
    M = np.zeros((ref.n, 2, 2))
    np.add.at(M, ref.i, ref.gw[:, :, None] * ref.r[:, None, :] * ref.V[:, None, None])
    ok = ~fallback
    minv_norm = np.linalg.norm(np.linalg.inv(M[ok]), ord=2, axis=(1, 2))
    bound = minv_norm * rounding[ok] + 1e-5 * np.linalg.norm(A)
    err = np.linalg.norm(G_dev[ok] - A, axis=1)
    assert np.all(err <= bound), float(np.max(err / bound))
    # observed: |G - a| <= 5e-5 |a| everywhere (30 % of the bound), 1.9e-5 |a| where
    # the support is full; require 1e-4 |a| there
    interior = ok & full_support(x)
    assert np.max(np.linalg.norm(G_dev[interior] - A, axis=1)) < 1e-4 * np.linalg.norm(A)


def _pair_scale(ref):
    """S_i = delta h c0 sum |2 (rho_j - rho_i)| F V_j: the size of the terms psi weighs."""
    base, _ = ref.psi_parts("mc")
    return ref.num.delta * ref.h * ref.num.c0 * ref.sum(np.abs(base) * ref.F * ref.V)


def test_diffusion_for_linear_field(linear_field):
    """delta and hybrid (beta = 1 everywhere here) D_i vanish for a linear field; mc does not.

    psi_delta = 2 a.r_ji - (G_i + G_j).r_ji = 0 when G_i = G_j = a, i.e. at every particle
    whose neighbours (and itself) all have det M above the guard.  Residual: float32
    storage of rho (|2(eps_j - eps_i)| <= 1.2e-4 vs |2 a.r| ~ 1) and the error of G: we
    require |D_i| <= 5e-4 S_i (observed max 8.8e-5 S_i).

    psi_mc = 2 a.r_ji gives D_i = 2 delta h c0 a . sum grad W V_j: zero only where the
    neighbourhood is point-symmetric.  At the patch edge (a quarter or more of the support
    missing) it is O(1): median |D_i| > 0.1 S_i (observed 0.25); in the jittered interior
    it is a jitter-sized fraction (observed median 0.035 S_i).
    """
    x, rho, out, ref = linear_field
    S = _pair_scale(ref)
    beta = ref.beta()
    assert np.all(beta == 1.0), "the linear field must stay in the delta band (Drho < drho_a)"
    fb = out["delta"]["renorm_fallback"].astype(bool)
    clean = ~np.bincount(ref.i, weights=fb[ref.j].astype(float), minlength=ref.n).astype(bool) & ~fb
    assert np.count_nonzero(clean) > 0.9 * len(x)
    for form in ("delta", "hybrid"):
        D = out[form]["diffusion"].astype(np.float64)
        assert np.all(np.abs(D[clean]) <= 5e-4 * S[clean]), (form, float(np.max(np.abs(D[clean]) / S[clean])))
    assert np.array_equal(out["delta"]["diffusion"], out["hybrid"]["diffusion"])

    D_mc = out["mc"]["diffusion"].astype(np.float64)
    # mc is exactly 2 delta h c0 a . sum grad W V (reference), to float32
    sum_gw = ref.sum(ref.gw * ref.V[:, None])
    mc_ref = 2.0 * ref.num.delta * ref.h * ref.num.c0 * (sum_gw @ A)
    assert np.all(np.abs(D_mc - mc_ref) <= 1e-4 * S)
    edge = ref.count < 0.75 * ref.count.max()  # at least a quarter of the support missing
    interior = full_support(x)
    assert np.count_nonzero(edge) > 40 and np.count_nonzero(interior) > 20
    ratio = np.abs(D_mc) / S
    # at the edge mc's D_i is O(1) of its scale (observed: median 0.25, 1.0 at corners,
    # where every psi_ji has the same sign); smaller on the edges normal to the weaker
    # component of a
    assert np.median(ratio[edge]) > 0.1 and np.max(ratio[edge]) > 0.5
    # and orders of magnitude above delta's residual there (observed ratio ~3000)
    D_delta = out["delta"]["diffusion"].astype(np.float64)
    assert np.median(np.abs(D_mc[edge])) > 100.0 * np.max(np.abs(D_delta[edge]))
    # interior of the jittered set (full support): smaller but not zero, since the
    # +-0.2 dx jitter breaks the point symmetry (observed: median 0.035, max 0.14)
    assert 5e-3 < np.median(ratio[interior]) < 0.2


@pytest.mark.parametrize("dx,origin", [(1.0 / 64.0, (0.5, 0.25)), (DX, (0.83, 0.27))],
                         ids=["exact-offsets", "generic-positions"])
def test_mc_in_perfect_lattice_interior(dx, origin):
    """On an unjittered lattice with uniform volumes (m_j = rho_j dx^2, V_j = dx^2) sum
    grad W V = 0 at interior particles by point symmetry, so mc's D_i = 2 delta h c0
    a . sum grad W V vanishes there for a linear field ...

    (with m = rho0 dx^2 instead, V_j = m/rho_j varies along a and sum grad W V =
    -a/rho0 (1 + O(dx)), which gives mc a D_i of 9e-4 S_i even on a perfect lattice)

    ... except for the lattice neighbours at exactly |r_ji| = R = 4 dx on the two axes.
    grad W does not vanish at R (F(R) = 2 w_norm e^-9 / h^2), and whether r^2 < R^2 holds
    for them is decided by the rounding of x_j - x_i, separately for +R and -R.  One
    unpaired axis point leaves sum grad W V = F(R) R V = 9.94e-5 / dx along that axis,
    so |D_i| <= B_i = 2 delta h c0 F(R) R V (|a_x| + |a_z|) (~1.6e-4 S_i here).
    * dx = 1/64 at origin (0.5, 0.25): every position and difference is exact in float32,
      the axis points are excluded symmetrically, and D_i = 0 to float32 noise: 1e-4 S_i.
    * dx = 1 cm at (0.83, 0.27): positions are rounded, the +-R points are admitted
      asymmetrically at many particles; D_i stays within B_i, plus 1e-4 S_i for the
      float32 rounding of positions (offsets like 3.999996 dx) and densities (observed
      4.5e-5 S_i at the worst particle, whose two unpaired axis points give exactly B_i).
    """
    x, _ = jittered_patch(jitter=0.0, origin=origin, dx=dx)
    rho = (RHO0 + (x - x.mean(axis=0)) @ A).astype(np.float32).astype(np.float64)
    m = rho * dx * dx
    num = Numerics(dx=dx, c0=C0, rho0=RHO0, gravity=G, diffusion="mc")
    out = solver_rates(num, x, np.zeros_like(x), rho, m, "cpu")
    ref = Reference(num, x, np.zeros_like(x), rho, m)
    S = _pair_scale(ref)
    interior = full_support(x, margin=4.0 * dx - 1e-9)
    assert np.count_nonzero(interior) >= 100
    D = np.abs(out["diffusion"].astype(np.float64))
    h = 4.0 / 3.0 * dx
    w_norm = 1.0 / (math.pi * h * h * (1.0 - 10.0 * E9))
    f_r_r_v = 2.0 * w_norm * E9 / h**2 * (4.0 * dx) * dx * dx  # F(R) R V, V = dx^2
    B = 2.0 * num.delta * h * num.c0 * f_r_r_v * np.sum(np.abs(A))
    exact = dx == 1.0 / 64.0
    bound = 1e-4 * S[interior] + (0.0 if exact else 1.05 * B)
    assert np.all(D[interior] <= bound), float(np.max(D[interior] / bound))


# -- beta and the density jump (paper eq. 6-9, Fig. 1) ------------------------------------
@wp.kernel
def eval_beta(drho: wp.array(dtype=float), prm: FluidParams, out: wp.array(dtype=float)):
    i = wp.tid()
    out[i] = beta_hybrid(drho[i], prm)


@wp.kernel
def eval_jump(rho_i: wp.array(dtype=float), rho_j: wp.array(dtype=float), z_i: wp.array(dtype=float),
              z_j: wp.array(dtype=float), prm: FluidParams, out: wp.array(dtype=float)):
    k = wp.tid()
    out[k] = density_jump(rho_i[k], rho_j[k], z_i[k], z_j[k], prm)


def _launch(kernel, arrays, prm, n):
    ins = [wp.array(np.asarray(a, dtype=np.float32), dtype=float, device="cpu") for a in arrays]
    out = wp.zeros(n, dtype=float, device="cpu")
    wp.launch(kernel, dim=n, inputs=[*ins, prm], outputs=[out], device="cpu")
    return out.numpy().astype(np.float64)


def test_beta_paper_fig1():
    """beta at Drho = 0, 0.3 %, 0.45 %, 0.6 %, 1 % of rho0 -> 1, 1, 0.5, 0, 0 (defaults
    drho_a = 0.3 %, drho_m = 0.6 %), plus points inside the ramp and beyond 2 %."""
    prm = numerics().kernel_params()
    frac = np.array([0.0, 0.003, 0.0045, 0.006, 0.01, 0.0035, 0.0055, 0.02, 0.001])
    b = _launch(eval_beta, [frac * RHO0], prm, len(frac))
    expected = np.array([1.0, 1.0, 0.5, 0.0, 0.0, 5.0 / 6.0, 1.0 / 6.0, 0.0, 1.0])
    assert np.allclose(b, expected, rtol=0, atol=1e-6)
    # other thresholds, other rho0: beta scales with rho0
    num = Numerics(dx=DX, c0=C0, rho0=1025.0, drho_a=0.002, drho_m=0.008)
    b = _launch(eval_beta, [np.array([0.0, 0.002, 0.005, 0.008, 0.009]) * 1025.0], num.kernel_params(), 5)
    assert np.allclose(b, [1.0, 1.0, 0.5, 0.0, 0.0], rtol=0, atol=1e-6)


def test_density_jump_hydrostatic_pairs_vanish():
    """Two particles at rest in hydrostatic equilibrium, rho = rho0 + rho0 g (z_s - z)/c0^2
    (paper eq. 7), have Drho_ij = 0 (eq. 9), whatever their depths.  float32: rho ~ 1000
    is stored to 6.1e-5, so the jump is zero to ~2e-4 kg/m^3 (vs Drho_A = 3 kg/m^3)."""
    num = numerics()
    prm = num.kernel_params()
    rng = np.random.default_rng(5)
    z_s = 0.65
    zi = rng.uniform(0.0, z_s, 200)
    zj = rng.uniform(0.0, z_s, 200)
    rho_h = lambda z: RHO0 + RHO0 * G * (z_s - z) / C0**2  # noqa: E731
    jump = _launch(eval_jump, [rho_h(zi), rho_h(zj), zi, zj], prm, 200)
    assert np.max(np.abs(rho_h(zi) - rho_h(zj))) > 10.0  # the static difference is large
    assert np.all(jump < 2e-4)
    # a dynamic excess is measured as such, in either order
    jump = _launch(eval_jump, [rho_h(zi) + 4.0, rho_h(zj), zi, zj], prm, 200)
    assert np.allclose(jump, 4.0, atol=2e-4)
    jump = _launch(eval_jump, [rho_h(zi), rho_h(zj) + 4.0, zi, zj], prm, 200)
    assert np.allclose(jump, 4.0, atol=2e-4)


def test_hybrid_equals_delta_in_hydrostatic_state():
    """A hydrostatic column (rho from eq. 7) is in the delta band everywhere: the hybrid
    term then equals delta-SPH's (paper: 'preserve the hydrostatic pressure')."""
    x, rng = jittered_patch(seed=14)
    z_s = x[:, 1].max() + 0.5 * DX
    rho = RHO0 + RHO0 * G * (z_s - x[:, 1]) / C0**2
    m = np.full(len(x), RHO0 * DX * DX)
    u = np.zeros_like(x)
    d = solver_rates(numerics("delta"), x, u, rho, m, "cpu")["diffusion"]
    hy = solver_rates(numerics("hybrid"), x, u, rho, m, "cpu")["diffusion"]
    assert np.all(Reference(numerics(), x, u, rho, m).beta() == 1.0)
    assert np.array_equal(d, hy)


# -- renormalisation fallback -----------------------------------------------------------
def test_renorm_fallback_for_isolated_particles():
    """Particles with few neighbours have det M <= renorm_min_det: flagged, and G is the
    raw sum sum (rho_j - rho_i) grad W V_j (L = I).  Particles of the patch are not."""
    x, rng = jittered_patch(nx=12, nz=12, seed=15)
    trio = np.array([[3.0, 3.0], [3.0 + DX, 3.0], [3.0 + 0.5 * DX, 3.0 + 0.8 * DX]])  # 2 neighbours each
    pair = np.array([[-2.0, 1.0], [-2.0 + 1.5 * DX, 1.0 + 0.5 * DX]])  # 1 neighbour each
    lone = np.array([[5.0, -1.0]])  # no neighbour
    xs = np.vstack([x, trio, pair, lone])
    n = len(xs)
    rho = RHO0 * (1.0 + rng.uniform(-0.005, 0.005, n))
    m = np.full(n, RHO0 * DX * DX)
    u = rng.normal(0.0, 0.1, (n, 2))
    num = numerics("delta")
    out = solver_rates(num, xs, u, rho, m, "cpu")
    ref = Reference(num, xs, u, rho, m)
    G_ref, fb_ref, det, raw, G_s = ref.gradient()
    fb = out["renorm_fallback"].astype(bool)
    iso = np.arange(len(x), n)
    assert np.all(fb[iso]) and np.all(fb_ref[iso])
    assert np.all(ref.count[iso[:3]] == 2) and np.all(ref.count[iso[3:5]] == 1) and ref.count[iso[5]] == 0
    assert np.all(det[iso] < 0.5 * num.renorm_min_det)
    interior = full_support(x)
    assert np.count_nonzero(interior) >= 4
    assert not np.any(fb[:len(x)][interior])
    assert np.array_equal(fb, fb_ref)
    # fallback G = raw sum (to float32), and the lone particle gets 0
    G_dev = out["grad_rho"].astype(np.float64)
    raw_scale = ref.sum(np.abs(rho[ref.j] - rho[ref.i]) * np.linalg.norm(ref.gw, axis=1) * ref.V)
    assert np.all(np.linalg.norm(G_dev[iso] - raw[iso], axis=1) <= TOL * raw_scale[iso] + 1e-30)
    assert np.all(np.linalg.norm(raw[iso[:5]], axis=1) > 0.0)
    assert np.all(G_dev[iso[5]] == 0.0)
    # the isolated particles still get finite rates: gravity only for the lone one
    assert np.all(np.isfinite(out["du_dt"])) and np.all(np.isfinite(out["drho_dt"]))
    assert np.allclose(out["du_dt"][iso[5]], [0.0, -G], atol=1e-6)
    assert out["drho_dt"][iso[5]] == 0.0
