"""Monaghan's elliptical drop: the SPH free-surface flow against its exact solution.

Set-up (Monaghan 1994; Colagrossi & Landrini 2003): a circle of radius R0 = 1 m,
square lattice dx = R0/n, velocity u = -A0 x, w = A0 z with A0 = 1 1/s, the exact
initial pressure P0 (1 - r^2/R0^2) (no start-up acoustic wave), no gravity,
c0 = 10 m/s = 10 x the initial max speed (the rule of docs/design.md, "Model"). The drop is followed
until b has grown by 50 % (t = time_of_major_axis(1.5) = 0.4274 s); the semi-axes
are measured from the volume-weighted second moments, a = 2 sqrt(<x^2>),
b = 2 sqrt(<z^2>), at 10 equally spaced times, and compared with
wsph.analytic.elliptical_drop.

Measured on CPU (delta diffusion; max over the 10 times of |a_sph - a|/a, same for b):

    n    particles  steps   err a     err b
    20      1264     150    0.437 %   0.289 %
    40      5024     290    0.144 %   0.035 %
    80     20108     577    0.174 %   0.023 %     (tools/validation/drop_convergence.py, not run here)

and hybrid diffusion at n = 20 gives the same to 1e-3 % (no gravity: the density
jumps stay far below Drho_A = 3 kg/m^3, so hybrid is delta everywhere).

Tolerances and why:

* semi-axes within 2 % (the acceptance bound) - 4.5x the worst measured n = 20 error;
* mass: never written by the solver, so the float32 masses must be bitwise the
  initial ones and their sum identical;
* momentum: exactly zero in exact arithmetic (the pressure and viscous terms are
  antisymmetric in i, j; the set-up is symmetric). In float32 each velocity
  update is rounded to ~eps |u| (eps = 6e-8), independently per particle, so
  |P| random-walks as eps sqrt(4 S / N) M A0 R0 ~ 4e-8 M A0 R0 after S = 150
  RK4 steps of N = 1264 particles; we allow 1e-6 M A0 R0 (measured 5e-9);
* density: |rho/rho0 - 1| <= 1 % (the paper's weak-compressibility budget;
  the exact start is 0.5 %, measured peak 0.55 %);
* convergence: e = max(err a, err b) drops from n = 20 to n = 40 with observed
  order p = log2(e20/e40) = 1.60 measured; we assert p > 0.5. It is not a clean
  asymptotic order. At n = 20, 0.29 % of the error is the sampling error of the
  circle by the lattice at t = 0 (second moments of the cut lattice: +0.29 % at
  n = 20, -0.03 % at n = 40, +0.004 % at n = 80). From n = 40 on, the error
  stalls at a floor of ~0.15 % in a at the last times (p(40 -> 80) = -0.27)
  that does not depend on dx (n = 40 and n = 80 with XSPH and viscosity off:
  0.13 % and 0.15 % in a/a(0)). XSPH, viscosity and diffusion each move it by
  < 0.05 %. What stays at fixed c0 and h/dx: (1) weak compressibility - as the
  centre pressure falls from 500 to 275 Pa the SPH drop's area grows by about
  (mean p drop)/(rho0 c0^2) = 0.11 % (measured area error a b: +0.16 % at c0 = 10,
  +0.05 % at c0 = 40); (2) the kernel quadrature at h/dx = 4/3 on a lattice the
  flow stretches to 0.67 dx x 1.5 dx: sum r_ji (x) grad W_ij V_j has zz = 0.988
  there against 0.9989 at the start (numpy sum over the affine lattice), so the
  z pressure force is 1.1 % low at the end; that error converges only if h/dx
  grows as dx -> 0 (Quinlan, Basa & Lastiwka 2006, IJNME 66, 2064-2085).
  Hence the test stays at 20 -> 40 and asserts only
  p > 0.5 (i.e. e40 < 0.71 e20; measured e40 = 0.33 e20).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import warp as wp

from wsph import analytic
from wsph.fluid import FluidSolver
from wsph.numerics import Numerics

wp.config.quiet = True

R0, A0, RHO0, C0 = 1.0, 1.0, 1000.0, 10.0
T_END = analytic.time_of_major_axis(1.5, R0, A0)
TIMES = np.linspace(0.0, T_END, 11)
TOL_AXES = 0.02
TOL_MOMENTUM = 1e-6
TOL_DENSITY = 0.01
MIN_ORDER = 0.5


@functools.lru_cache(maxsize=None)
def drop_run(n: int, diffusion: str = "delta"):
    """Run the drop at dx = R0/n on the CPU; history of the measured quantities at TIMES."""
    d = analytic.elliptical_drop_particles(n, R0=R0, A0=A0, rho0=RHO0, c0=C0)
    num = Numerics(dx=d["dx"], rho0=RHO0, c0=C0, gravity=0.0, diffusion=diffusion)
    mass0 = d["mass"].astype(np.float32)
    s = FluidSolver(num, d["x"], d["u"], d["rho"], mass=d["mass"], device="cpu")
    hist = []
    for T in TIMES:
        if T > 0:
            s.advance_to(float(T))
        f = s.fluid()
        V = f["mass"].astype(np.float64) / f["rho"]
        a, b = analytic.ellipse_semi_axes(f["x"], f["z"], V)
        m = f["mass"].astype(np.float64)
        hist.append({
            "t": s.t, "a": a, "b": b,
            "P": (float(np.sum(m * f["u"])), float(np.sum(m * f["w"]))),
            "mass_equal": bool(np.array_equal(f["mass"][np.argsort(f["id"])], mass0)),
            "mass_sum": float(np.sum(f["mass"], dtype=np.float64)),
            "rho_dev": float(np.max(np.abs(f["rho"].astype(np.float64) / RHO0 - 1.0))),
        })
    t = np.array([h["t"] for h in hist])
    a_ex, b_ex, _ = analytic.elliptical_drop(t, R0, A0)
    err_a = np.abs(np.array([h["a"] for h in hist]) - a_ex) / a_ex
    err_b = np.abs(np.array([h["b"] for h in hist]) - b_ex) / b_ex
    return {"hist": hist, "t": t, "err_a": err_a, "err_b": err_b, "steps": s.step_count,
            "M": float(np.sum(mass0, dtype=np.float64)), "n_particles": len(mass0)}


# -- the exact solution itself ----------------------------------------------------------
def test_exact_solution_invariants():
    t = np.linspace(0.0, 2.0, 21)
    a, b, A = analytic.elliptical_drop(t, R0, A0)
    np.testing.assert_allclose(a * b, R0**2, rtol=1e-11)  # area conserved
    assert a[0] == b[0] == R0 and A[0] == A0
    # small t: a = R0 (1 - A0 t + A0^2 t^2 / 2 + ...) since A'(0) = 0
    ts = 1e-3
    a1, b1, A1 = analytic.elliptical_drop(ts, R0, A0)
    assert a1 == pytest.approx(R0 * math.exp(-A0 * ts), rel=1e-9)
    assert b1 == pytest.approx(R0 * math.exp(A0 * ts), rel=1e-9)
    tb = analytic.time_of_major_axis(1.5, R0, A0)
    assert analytic.elliptical_drop(tb, R0, A0)[1] == pytest.approx(1.5 * R0, rel=1e-12)
    assert tb > math.log(1.5) / A0  # A decays, so b lags the constant-A exponential
    # scaling: the solution in units of R0 and 1/A0 is universal
    a2, b2, A2 = analytic.elliptical_drop(t / 2.0, 3.0 * R0, 2.0 * A0)
    np.testing.assert_allclose(a2, 3.0 * a, rtol=1e-10)
    np.testing.assert_allclose(A2, 2.0 * A, rtol=1e-10)
    assert analytic.elliptical_drop_pressure_scale(0.0, R0, A0, RHO0) == pytest.approx(0.5 * RHO0 * A0**2 * R0**2)
    assert analytic.hydrostatic_pressure(2.0, 1000.0, 9.81) == pytest.approx(19620.0)


def test_particle_set():
    d = analytic.elliptical_drop_particles(20, R0=R0, A0=A0, rho0=RHO0, c0=C0)
    x = d["x"]
    assert len(x) == 1264 and d["dx"] == R0 / 20
    assert np.all(np.hypot(x[:, 0], x[:, 1]) < R0)
    np.testing.assert_allclose(x.mean(axis=0), 0.0, atol=1e-12)  # symmetric lattice
    np.testing.assert_allclose(d["rho"], RHO0 + d["p"] / C0**2)
    np.testing.assert_allclose(d["mass"] / d["rho"], d["dx"] ** 2)
    assert d["p"].max() <= 0.5 * RHO0 * A0**2 * R0**2 and d["p"].min() > 0


# -- SPH against the exact solution --------------------------------------------------------
@pytest.mark.parametrize("diffusion", ["delta", "hybrid"])
def test_semi_axes_follow_exact_solution(diffusion):
    r = drop_run(20, diffusion)
    for h, ea, eb in zip(r["hist"], r["err_a"], r["err_b"]):
        print(f"  [{diffusion}] t={h['t']:.4f} a={h['a']:.5f} ({100 * ea:.3f} %) b={h['b']:.5f} ({100 * eb:.3f} %)")
    assert r["t"][-1] == pytest.approx(T_END, abs=1e-6)
    assert r["err_a"].max() < TOL_AXES, f"a off by {100 * r['err_a'].max():.3f} %"
    assert r["err_b"].max() < TOL_AXES, f"b off by {100 * r['err_b'].max():.3f} %"
    # b really grew by 50 % (not a drop frozen near its start)
    assert r["hist"][-1]["b"] > 1.45 * R0


@pytest.mark.parametrize("diffusion", ["delta", "hybrid"])
def test_mass_momentum_density(diffusion):
    r = drop_run(20, diffusion)
    scale = r["M"] * A0 * R0
    for h in r["hist"]:
        assert h["mass_equal"], "particle masses changed"
        assert h["mass_sum"] == r["M"]
        P = math.hypot(*h["P"])
        assert P <= TOL_MOMENTUM * scale, f"t={h['t']:.3f}: |P| = {P:.3e} > {TOL_MOMENTUM} M A0 R0"
        assert h["rho_dev"] <= TOL_DENSITY
    print(f"  [{diffusion}] max |P|/(M A0 R0) = {max(math.hypot(*h['P']) for h in r['hist']) / scale:.2e},"
          f" max |rho/rho0 - 1| = {max(h['rho_dev'] for h in r['hist']):.4f}")


@pytest.mark.slow
def test_convergence_with_resolution():
    e = {}
    for n in (20, 40):
        r = drop_run(n, "delta")
        e[n] = max(r["err_a"].max(), r["err_b"].max())
        print(f"  n={n}: {r['n_particles']} particles, {r['steps']} steps,"
              f" max err a {100 * r['err_a'].max():.4f} %, b {100 * r['err_b'].max():.4f} %")
    p = math.log2(e[20] / e[40])
    print(f"  observed order p = log2(e20/e40) = {p:.2f}  (e20 = {100 * e[20]:.4f} %, e40 = {100 * e[40]:.4f} %)")
    assert e[40] < e[20]
    assert p > MIN_ORDER
