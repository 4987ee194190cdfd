"""The still tank at one resolution for several kernel tails (docs/open/still-tank-drift.md).

    python tools/still_tank_kernels.py [--dx 0.005] [--device cuda] [--t-end 3.5]
        [--variants 0@3,3@3,1@3.2] [--diffusion hybrid] [--length 0.5] [--set alpha=0.05]
        [--every 0.25] [--out results.json]

A variant ``n@r`` is ``Numerics(kernel_tail_order=n, kernel_radius_over_h=r)``: W and its
first n derivatives vanish at R = r h. Each runs ``validate.still_tank`` (the case of
``make validate``) and prints the bottom probe's error against rho0 g H over the last 20 % of
the run, the largest |z - z0| of single particles and of the row means away from the side walls
(in dx), where the largest sits (row from the bed, column from the nearer side wall) and the
wall time; ``--every`` prints the largest |z - z0| along the run as well.
"""
import argparse
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import validate  # noqa: E402  (imports wsph through tools/checkout)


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
    sets = {k: float(v) for k, v in (kv.split("=") for kv in a.set)}
    res = []
    for v in a.variants.split(","):
        n, r = v.split("@")
        num = dict(sets, kernel_tail_order=int(n), kernel_radius_over_h=float(r))
        res.append(validate.still_tank(a.device, "full", a.diffusion, dx=a.dx, gated=False, t_end=a.t_end,
                                       history_every=a.every or a.t_end, length=a.length, numerics=num))
        r_ = res[-1]
        if a.every:
            for t, dz, speed, row, col in r_["history"]:
                print(f"  {n}@{r} t = {t:.2f} s: max|dz| {dz:.3f} dx (row {row}, column {col}), "
                      f"max speed {speed:.2e} m/s", flush=True)
        print(f"tail {n} at R = {r} h: bottom {r_['p_bottom_error'] * 100:+.3f} %, max|dz| {r_['max_abs_dz_over_dx']:.3f} dx "
              f"(row {r_['max_row']}, column {r_['max_col_from_wall']} from the wall), row means "
              f"{r_['max_abs_row_drift_over_dx']:.3f} dx, max|dx| {r_['max_abs_dx_over_dx']:.3f} dx, "
              f"inside {r_['inside_solids']}, {r_['steps']} steps, {r_['wall_s']:.1f} s", flush=True)
        if a.out:
            with open(a.out, "w") as f:
                json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
