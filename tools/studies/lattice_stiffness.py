"""The row-slide stiffness of the still tank's square lattice.

    python -m tools.studies.lattice_stiffness [--dx 0.005] [--rows 0,10,40] [--device cpu]
    python -m tools.studies.lattice_stiffness --modes [--tails 0,1,2,3] [--radii 3,3.1,3.2,3.25,3.3,3.5]

Question: why do single particles of the still tank rearrange at H/dx = 60 (up to 0.81 dx after
20 sqrt(H/g)) when nothing moves at H/dx = 30?

1. Lattice sum (numpy): a row of particles displaced by delta along x, relative to the rows above
   and below, feels -(2 p / rho) d/d(delta) sum_j W V_j, i.e. a stiffness kappa = (2 p / rho) S''
   with S'' = sum over the lattice sites off the row of d^2 W / dx^2. For a kernel whose lattice sum
   is translation invariant S'' = 0; the Gaussian cut at R = 3h (h = 4/3 dx) gives S'' dx^2 =
   -1.46e-3 (a negative stiffness: the slide grows), the uncut Gaussian -1.1e-6.
   ``--modes``: every Bloch mode of the infinite square lattice at uniform pressure p, for the
   kernel tails of ``Numerics.kernel_tail_order`` / ``kernel_radius_over_h``: the restoring matrix
   sum_j H_W(r_j) (1 - cos k.r_j) V + beta V^2 G G^T (H_W the Hessian of W, G = sum_j grad W
   sin(k.r_j), the continuity-pressure coupling, beta = rho c0^2 / (2 p) = 50 at the bed of a
   tank with c0 = 10 sqrt(g H)); its most negative eigenvalue over the Brillouin zone, in the
   units of S'' dx^2 ("stable": none below 0). No solver involved.
2. The solver (static, u = 0, densities as built): each listed row of the still tank is shifted by
   0.01, 0.05 and 0.1 dx and the change of its mean du/dt over the columns 8 dx or more from the
   side walls is printed with kappa = (du/dt) / shift [1/s^2] and the prediction of 1. from the
   row's hydrostatic pressure.

Found: the square lattice under pressure is unstable to row slides because the kernel is cut.
The lattice sum gives S'' dx^2 = -1.461e-3 for the Gaussian cut at 3h (-1.1e-6 uncut, 1300 times
smaller), which predicts kappa = 341.1, 283.8 and 111.8 1/s^2 at rows 0, 10 and 40 (dx = 5 mm);
the solver gives 339.9-346.7, 282.9-288.6 and 111.8-114.0 for shifts of 0.01-0.1 dx (CPU), a
growth rate proportional to 1/dx. ``--modes``: the paper's tail (n = 0) has unstable modes at
every R/h tried (-3.4e-3 at 3h, -4.3e-5 at 3.5h); n = 3 at 3h, n = 1 at 3.2h and 3.5h, n = 2 at
3.5h are stable. In the solver n = 3 at 3h removes the burst, but the particles at the side wall
under the surface drift instead (the wall model was built with the paper's kernel), so the
paper's kernel stays and ``make validate`` gates the still tank at H/dx = 30
(``tools.studies.still_tank_kernels``; docs/known-issues.md, "Still tank: the square lattice
rearranges at fine resolution").
"""
import argparse
import math
import os

import numpy as np

from tools import REPO


def lattice_s2(cut=True, h_over_dx=4.0 / 3.0):
    """S'' dx^2 of the normalised Gaussian (cut and shifted at R = 3h, or not) on the unit lattice."""
    from wsph.numerics import Numerics

    num = Numerics(dx=1.0, h_over_dx=h_over_dx)
    m = 8
    sites = np.array([(i, j) for i in range(-m, m + 1) for j in range(-m, m + 1) if j != 0], dtype=float)

    def w(p):
        r2 = np.sum(p * p, axis=-1)
        return num.kernel_w(r2) if cut else np.exp(-r2 / num.h**2) / (math.pi * num.h**2)

    e = 1e-3
    ex = np.array([e, 0.0])
    return float(np.sum((w(sites + ex) - 2.0 * w(sites) + w(sites - ex)) / e**2))


def worst_mode(order, radius, beta=50.0, m=10, nk=41, h_over_dx=4.0 / 3.0):
    """(most negative eigenvalue, (k_x, k_z) dx / pi) of the square lattice's restoring matrix for
    the kernel tail (order, R/h); eigenvalue 0.0 and None when every sampled mode is stable."""
    from wsph.numerics import Numerics

    num = Numerics(dx=1.0, h_over_dx=h_over_dx, kernel_tail_order=order, kernel_radius_over_h=radius)
    i, j = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1), indexing="ij")
    keep = (i != 0) | (j != 0)
    x, z = i[keep].astype(float), j[keep].astype(float)
    e = 1e-4

    def w(a, b):
        return num.kernel_w(a * a + b * b)

    hxx = (w(x + e, z) - 2 * w(x, z) + w(x - e, z)) / e**2
    hzz = (w(x, z + e) - 2 * w(x, z) + w(x, z - e)) / e**2
    hxz = (w(x + e, z + e) - w(x + e, z - e) - w(x - e, z + e) + w(x - e, z - e)) / (4 * e * e)
    gx, gz = -(w(x + e, z) - w(x - e, z)) / (2 * e), -(w(x, z + e) - w(x, z - e)) / (2 * e)
    worst, where = 0.0, None
    for kx in np.linspace(-np.pi, np.pi, nk):
        for kz in np.linspace(-np.pi, np.pi, nk):
            if kx == 0 and kz == 0:
                continue
            ph = kx * x + kz * z
            c, sn = 1 - np.cos(ph), np.sin(ph)
            mat = np.array([[np.sum(hxx * c), np.sum(hxz * c)], [np.sum(hxz * c), np.sum(hzz * c)]])
            g = np.array([np.sum(gx * sn), np.sum(gz * sn)])
            lam = np.linalg.eigvalsh(mat + beta * np.outer(g, g))[0]
            if lam < worst:
                worst, where = float(lam), (round(float(kx / np.pi), 3), round(float(kz / np.pi), 3))
    return worst, where


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.studies.lattice_stiffness", description=__doc__.splitlines()[0])
    p.add_argument("--modes", action="store_true", help="the Bloch-mode table for kernel tails (no solver)")
    p.add_argument("--tails", default="0,1,2,3")
    p.add_argument("--radii", default="3,3.1,3.2,3.25,3.3,3.5")
    p.add_argument("--dx", type=float, default=0.005)
    p.add_argument("--rows", default="0,10,40")
    p.add_argument("--device", default="cpu")
    a = p.parse_args(argv)
    if a.modes:
        radii = [float(r) for r in a.radii.split(",")]
        print("tail order | " + " | ".join(f"R = {r:g} h" for r in radii))
        for n in (int(v) for v in a.tails.split(",")):
            cells = []
            for r in radii:
                lam, k = worst_mode(n, r)
                cells.append("stable" if lam == 0.0 else f"{lam:+.1e} at k dx/pi = {k}")
            print(f"{n} | " + " | ".join(cells), flush=True)
        return
    s_cut, s_full = lattice_s2(True), lattice_s2(False)
    print(f"lattice sum S'' dx^2: Gaussian cut at 3h {s_cut:+.4e}, uncut {s_full:+.4e}")

    import wsph
    from wsph.simulation import Simulation

    H, g, dx = 0.3, 9.81, a.dx
    sc = wsph.load_scene(os.path.join(REPO, "scenes", "still_tank.py"), dx=dx, t_end=1.0)
    sim = Simulation(sc, device=a.device)
    s = sim.solver
    st0 = s.save_state()
    ids = st0["ids"]
    x0 = st0["x"].astype(np.float64)
    row = np.round(x0[:, 1] / dx - 0.5).astype(int)
    col = np.round(x0[:, 0] / dx - 0.5).astype(int)
    inner = (col >= 8) & (col <= col.max() - 8)
    base = s.rates()["du_dt"]  # id order
    row_id = np.empty_like(row)
    row_id[ids] = row
    inner_id = np.empty_like(inner)
    inner_id[ids] = inner
    for r in (int(v) for v in a.rows.split(",")):
        depth = H - (r + 0.5) * dx
        predicted = -2.0 * g * depth * s_cut / dx**2
        for frac in (0.01, 0.05, 0.1):
            s.load_state(st0)
            xs = st0["x"].copy()
            xs[row == r, 0] += frac * dx
            s.state.x.assign(xs.astype(np.float32))
            acc = (s.rates()["du_dt"] - base)[(row_id == r) & inner_id, 0].mean()
            print(f"row {r:3d} (depth {depth:.3f} m) shifted {frac:.2f} dx: mean du/dt {acc:+.4e} m/s^2, "
                  f"kappa {acc / (frac * dx):+8.1f} 1/s^2 (lattice sum: {predicted:+8.1f})", flush=True)


if __name__ == "__main__":
    main()
