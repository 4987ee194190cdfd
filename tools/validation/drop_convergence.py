"""Convergence of Monaghan's elliptical drop with resolution (validation report).

Runs the drop (R0 = 1 m, A0 = 1 1/s, no gravity, c0 = 10 m/s) at dx = R0/n for each
``--n``, from t = 0 until b has grown by 50 % (t = time_of_major_axis(1.5)),
measures the semi-axes from the volume-weighted second moments of the particles
(a = 2 sqrt(<x^2>), b = 2 sqrt(<z^2>)) at ``--samples`` equally spaced times, and
compares them with the exact solution (wsph.analytic.elliptical_drop).

Two errors are reported per axis:

* ``err``: max_t |a_sph - a| / a against the exact drop of radius R0;
* ``shape``: the same against the exact drop of the lattice's own radius
  R_eff = a_sph(0) (b_sph(0)) - the ODE scales with R0, so this is
  max_t |a_sph(t)/a_sph(0) - a(t)/R0| / (a(t)/R0). It removes the initial
  sampling error of a square lattice cut by a circle (0.29 % at n = 20,
  -0.03 % at n = 40, 0.004 % at n = 80), which is not monotone in n, and leaves
  the error of the SPH dynamics.

The observed order is log2(e_n / e_2n) between consecutive resolutions.

    python -m tools.validation.drop_convergence --n 20 40 80 --device cpu \
        --out runs/validation/drop_convergence.json
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np


def run_drop(n, device="cpu", diffusion="delta", c0=10.0, samples=10, R0=1.0, A0=1.0, rho0=1000.0, ratio=1.5):
    """Run one resolution; return a dict of the measured history and errors."""
    import warp as wp

    from wsph import analytic
    from wsph.fluid import FluidSolver
    from wsph.numerics import Numerics

    wp.config.quiet = True
    wp.init()
    d = analytic.elliptical_drop_particles(n, R0=R0, A0=A0, rho0=rho0, c0=c0)
    num = Numerics(dx=d["dx"], rho0=rho0, c0=c0, gravity=0.0, diffusion=diffusion)
    solver = FluidSolver(num, d["x"], d["u"], d["rho"], mass=d["mass"], device=device)
    t_end = analytic.time_of_major_axis(ratio, R0, A0)
    times = np.linspace(0.0, t_end, samples + 1)
    mass0 = d["mass"].astype(np.float32).sum(dtype=np.float64)
    rows = []
    wall = time.perf_counter()
    for T in times:
        if T > 0:
            solver.advance_to(float(T))
        f = solver.fluid()
        V = f["mass"].astype(np.float64) / f["rho"]
        a, b = analytic.ellipse_semi_axes(f["x"], f["z"], V)
        m = f["mass"].astype(np.float64)
        rows.append({
            "t": solver.t, "steps": solver.step_count, "a": a, "b": b,
            "rho_min": float(f["rho"].min()), "rho_max": float(f["rho"].max()),
            "Px": float(np.sum(m * f["u"])), "Pz": float(np.sum(m * f["w"])),
            "mass": float(m.sum()),
        })
    wall = time.perf_counter() - wall
    t = np.array([r["t"] for r in rows])
    a_ex, b_ex, _ = analytic.elliptical_drop(t, R0, A0)
    a_sph = np.array([r["a"] for r in rows])
    b_sph = np.array([r["b"] for r in rows])
    for r, ae, be in zip(rows, a_ex, b_ex):
        r["a_exact"], r["b_exact"] = float(ae), float(be)
    rel = lambda num_, ex: np.abs(num_ - ex) / ex  # noqa: E731
    M = float(np.sum(d["mass"]))
    return {
        "n": n, "dx": d["dx"], "particles": len(d["x"]), "steps": rows[-1]["steps"], "t_end": float(t_end),
        "diffusion": diffusion, "c0": c0, "device": str(solver.device), "wall_s": wall,
        "err_a": float(rel(a_sph, a_ex).max()), "err_b": float(rel(b_sph, b_ex).max()),
        "shape_a": float(rel(a_sph / a_sph[0], a_ex / R0).max()),
        "shape_b": float(rel(b_sph / b_sph[0], b_ex / R0).max()),
        "initial_a": float(a_sph[0] / R0 - 1.0), "initial_b": float(b_sph[0] / R0 - 1.0),
        "mass_drift": float(rows[-1]["mass"] - mass0),
        "max_momentum_over_MAR": float(max(math.hypot(r["Px"], r["Pz"]) for r in rows) / (M * A0 * R0)),
        "history": rows,
    }


def observed_orders(results, key):
    out = [None]
    for lo, hi in zip(results[:-1], results[1:]):
        ratio = hi["n"] / lo["n"]
        e0, e1 = lo[key], hi[key]
        out.append(math.log(e0 / e1) / math.log(ratio) if e0 > 0 and e1 > 0 else None)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m tools.validation.drop_convergence", description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[20, 40, 80], help="particles per radius (dx = R0/n)")
    ap.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: cuda when present)")
    ap.add_argument("--diffusion", default="delta", choices=["none", "mc", "delta", "hybrid"])
    ap.add_argument("--c0", type=float, default=10.0, help="sound speed [m/s] (10 x max speed)")
    ap.add_argument("--samples", type=int, default=10, help="comparison times after t = 0")
    ap.add_argument("--out", default="runs/validation/drop_convergence.json")
    args = ap.parse_args(argv)

    import warp as wp

    device = args.device or ("cuda" if wp.is_cuda_available() else "cpu")
    results = []
    for n in sorted(args.n):
        r = run_drop(n, device=device, diffusion=args.diffusion, c0=args.c0, samples=args.samples)
        results.append(r)
        print(f"  n={n}: {r['particles']} particles, {r['steps']} steps, {r['wall_s']:.1f} s", file=sys.stderr)
    orders = {k: observed_orders(results, k) for k in ("err_a", "err_b", "shape_a", "shape_b")}
    fmt = lambda v: "   -" if v is None else f"{v:5.2f}"  # noqa: E731
    print(f"elliptical drop, R0 = 1, A0 = 1, c0 = {args.c0:g}, diffusion = {args.diffusion}, device = {device},"
          f" t = 0 .. {results[0]['t_end']:.4f} s (b = 1.5 R0)")
    print(f"{'n':>4} {'particles':>9} {'steps':>6} {'err a %':>8} {'err b %':>8} {'p_a':>5} {'p_b':>5}"
          f" {'shape a %':>9} {'shape b %':>9} {'p_a':>5} {'p_b':>5} {'|P|/MAR':>8}")
    for i, r in enumerate(results):
        print(f"{r['n']:>4} {r['particles']:>9} {r['steps']:>6} {100 * r['err_a']:8.4f} {100 * r['err_b']:8.4f}"
              f" {fmt(orders['err_a'][i])} {fmt(orders['err_b'][i])}"
              f" {100 * r['shape_a']:9.4f} {100 * r['shape_b']:9.4f}"
              f" {fmt(orders['shape_a'][i])} {fmt(orders['shape_b'][i])} {r['max_momentum_over_MAR']:8.1e}")
    out = {"case": "elliptical_drop", "R0": 1.0, "A0": 1.0, "c0": args.c0, "diffusion": args.diffusion,
           "device": device, "results": results, "observed_order": orders}
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=1)
        print(f"wrote {args.out}")
    return out


if __name__ == "__main__":
    main()
