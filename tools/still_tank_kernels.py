"""The still tank at one resolution for several kernel tails (docs/open/still-tank-drift.md).

    python tools/still_tank_kernels.py [--dx 0.005] [--device cuda] [--t-end 3.5]
        [--variants 0@3,3@3,1@3.2] [--diffusion hybrid] [--length 0.5] [--set alpha=0.05]
        [--every 0.25] [--out results.json]

A variant ``n@r`` is ``Numerics(kernel_tail_order=n, kernel_radius_over_h=r)``: W and its
first n derivatives vanish at R = r h. Per variant it prints the bottom probe's error against
rho0 g H over the last 20 % of the run, the largest |z - z0| of single particles and of row means
(in dx), where the largest sits (row from the bed, column from the nearer side wall) and the
wall time; ``--every`` prints the largest |z - z0| along the run as well.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import checkout  # noqa: E402,F401  (plain checkouts: kernels/ as wsph.kernels)


def run_variant(dx, order, radius, device, t_end, diffusion, every=None, length=0.5, sets=None):
    import warp as wp

    import wsph
    from wsph.simulation import Simulation

    H, L, g = 0.3, length, 9.81
    sc = wsph.load_scene(os.path.join(ROOT, "scenes", "still_tank.py"), dx=dx, L=L, diffusion=diffusion, t_end=t_end)
    sc.set_numerics(kernel_tail_order=order, kernel_radius_over_h=radius, **(sets or {}))
    sim = Simulation(sc, device=device)
    d0 = sim.fluid()
    z0, x0 = d0["z"].copy(), d0["x"].copy()
    rows = np.round(z0 / dx - 0.5).astype(int)
    cols = np.minimum(np.round(x0 / dx - 0.5), np.round((L - x0) / dx - 0.5)).astype(int)
    history = []
    wall = time.time()
    t_marks = np.append(np.arange(every, t_end - 1e-9, every), t_end) if every else [t_end]
    for t in t_marks:
        sim.run(t_end=float(min(t, t_end)), progress=False)
        d = sim.fluid()
        dz = np.abs(d["z"] - z0) / dx
        k = int(np.argmax(dz))
        speed = float(np.hypot(d["u"], d["w"]).max())
        history.append((float(t), float(dz.max()), int(rows[k]), int(cols[k]), speed))
        if every:
            print(f"  {order}@{radius} t = {t:.2f} s: max|dz| {dz.max():.3f} dx (row {rows[k]}, column {cols[k]}), "
                  f"max speed {speed:.2e} m/s", flush=True)
    wall = time.time() - wall
    d = sim.fluid()
    dz = (d["z"] - z0) / dx
    k = int(np.argmax(np.abs(dz)))
    row_means = np.array([dz[rows == r].mean() for r in np.unique(rows)])
    pr = sim.probes()["pressure"]
    late = pr["t"] >= 0.8 * pr["t"][-1]
    return {
        "kernel_tail_order": order, "kernel_radius_over_h": radius, "dx": dx, "diffusion": diffusion,
        "device": wp.get_device(device).name, "particles": sim.solver.n, "steps": sim.solver.step_count,
        "t_end": t_end, "wall_s": wall,
        "p_bottom_error": float(pr["bottom"][late].mean() / (1000 * g * H) - 1),
        "max_abs_dz_over_dx": float(np.abs(dz).max()), "max_row": int(rows[k]), "max_col_from_wall": int(cols[k]),
        "max_abs_row_mean_over_dx": float(np.abs(row_means).max()),
        "max_abs_dx_over_dx": float(np.abs(d["x"] - x0).max() / dx),
        "inside_solids": sim.particles_inside_solids(), "history": history,
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dx", type=float, default=0.005)
    p.add_argument("--device", default="cuda")
    p.add_argument("--t-end", type=float, default=round(20 * math.sqrt(0.3 / 9.81), 3))
    p.add_argument("--variants", default="0@3,3@3,1@3.2")
    p.add_argument("--diffusion", default="hybrid")
    p.add_argument("--every", type=float, default=None)
    p.add_argument("--length", type=float, default=0.5, help="tank length L [m]")
    p.add_argument("--set", action="append", default=[], help="NAME=VALUE, a Numerics override (float)")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    res = []
    for v in a.variants.split(","):
        n, r = v.split("@")
        sets = {k: float(v) for k, v in (kv.split("=") for kv in a.set)}
        res.append(run_variant(a.dx, int(n), float(r), a.device, a.t_end, a.diffusion, a.every, a.length, sets))
        res[-1].update(length=a.length, sets=sets)
        r_ = res[-1]
        print(f"tail {n} at R = {r} h: bottom {r_['p_bottom_error'] * 100:+.3f} %, max|dz| {r_['max_abs_dz_over_dx']:.3f} dx "
              f"(row {r_['max_row']}, column {r_['max_col_from_wall']} from the wall), row means "
              f"{r_['max_abs_row_mean_over_dx']:.3f} dx, max|dx| {r_['max_abs_dx_over_dx']:.3f} dx, "
              f"inside {r_['inside_solids']}, {r_['steps']} steps, {r_['wall_s']:.1f} s", flush=True)
        if a.out:
            with open(a.out, "w") as f:
                json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
