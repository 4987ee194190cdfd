"""The still tank at one resolution for several kernel tails.

    python -m tools.studies.still_tank_kernels [--dx 0.005] [--device cuda] [--t-end 3.5]
        [--variants 0@3,3@3,1@3.2] [--diffusion hybrid] [--length 0.5] [--set alpha=0.05]
        [--depth 0.3] [--every 0.25] [--out results.json]

A variant ``n@r`` is ``Numerics(kernel_tail_order=n, kernel_radius_over_h=r)``: W and its
first n derivatives vanish at R = r h. Each runs ``tools.validation.validate.still_tank`` (the
case of ``make validate``) and prints the bottom probe's error against rho0 g H over the last
20 % of the run, the largest |z - z0| of single particles and of the row means away from the side walls
(in dx), where the largest sits (row from the bed, column from the nearer side wall) and the
wall time; ``--every`` prints the largest |z - z0| along the run as well.

Question: is the rearrangement of single particles at H/dx = 60 the kernel's (the lattice
instability of ``tools.studies.lattice_stiffness``), and does a lattice-stable tail cure it?
Found (H100, 3.5 s, hybrid): with the paper's kernel it is a burst that comes earlier the finer dx
is: quiet to the end at 10 mm (0.065 dx), until 1.5 s at 7.5 mm (0.674 dx at 3.5 s), 1.0 s at
5 mm (0.810 dx), 0.5 s at 3.5 mm (0.738 dx); alpha = 0.05 gives 1.05 dx, eps_X = 0 0.85 dx, a
tank twice as long 1.82 dx. At dx = 5 mm, n@R: 0@3 0.810 dx (bottom +0.589 %), 3@3 0.957 dx (no
burst, but the particles at the side wall under the surface drift about 0.29 dx/s), 1@3.2 1.985
dx, 1@3.5 1.780 dx, 0@3.5 2.265 dx, the largest at the side wall under the surface. The wall
model was built with the paper's kernel; the paper's kernel stays and ``make validate`` gates
the still tank at H/dx = 30 (docs/known-issues.md, "Still tank: the square lattice rearranges at
fine resolution").
"""
import argparse
import json
import math

import wsph
from tools.validation import validate


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.studies.still_tank_kernels", description=__doc__.splitlines()[0])
    p.add_argument("--dx", type=float, default=0.005)
    p.add_argument("--device", default="cuda")
    p.add_argument("--t-end", type=float, default=round(20 * math.sqrt(0.3 / 9.81), 3))
    p.add_argument("--variants", default="0@3,3@3,1@3.2")
    p.add_argument("--diffusion", default="hybrid")
    p.add_argument("--every", type=float, default=None)
    p.add_argument("--length", type=float, default=0.5, help="tank length L [m]")
    p.add_argument("--depth", type=float, default=0.3, help="water depth H [m] (a multiple of dx)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="a Numerics override (float)")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    sets = {k: float(v) for k, v in wsph.parse_sets(a.set).items()}
    res = []
    for v in a.variants.split(","):
        n, r = v.split("@")
        num = dict(sets, kernel_tail_order=int(n), kernel_radius_over_h=float(r))
        res.append(validate.still_tank(a.device, "full", a.diffusion, dx=a.dx, gated=False, t_end=a.t_end,
                                       history_every=a.every or a.t_end, length=a.length, numerics=num,
                                       depth=a.depth))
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
