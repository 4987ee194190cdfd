"""Wall probes against the water beside them while a dam-break surge hits the far wall.

    python -m tools.studies.dam_wall_probes [--n 20] [--device cpu]

The dam break of ``scenes/dam_break.py`` (a = 0.1 m, n particles across the column) runs to
T = t sqrt(2 g / a) = 9. On the far wall (x = 6 a) it puts MLS probes at z = 0.1, 0.3, 0.6 a and,
beside each, a patch of the particles within 2 dx of the wall and dx of the probe's height. Both
are smoothed over 0.05 sqrt(2 a / g); printed per height: the peaks and their times, the ratio of
the peaks, the ratio of the impulses over T = 4-6 (the impact and the run-up), and the smoothed
series every 0.28 T.
"""
import argparse
import math

import numpy as np

HEIGHTS = (0.1, 0.3, 0.6)  # probe heights on the far wall [a]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--device", default="cpu")
    a_ = ap.parse_args(argv)
    import warp as wp

    wp.config.quiet = True
    import wsph

    a, n = 0.1, a_.n
    dx, L = a / n, 6 * a
    scale = math.sqrt(2 * 9.81 / a)
    every = 0.002
    sc = wsph.load_scene("scenes/dam_break.py", a=a, n=n, t_end=9.0 / scale, probe_every=every, output_every=1.0)
    for k, z in enumerate(HEIGHTS):
        sc.probe(f"w{k}", L, z * a)
        sc.patch(f"p{k}", L - 2 * dx, L, z * a - dx, z * a + dx)
    sim = wsph.Simulation(sc, device=a_.device)
    sim.run()
    pr = sim.probes()
    T = pr["pressure"]["t"] * scale
    nw = max(1, int(round(0.05 * math.sqrt(2 * a / 9.81) / every)))
    ker = np.ones(nw) / nw
    imp = (T > 4.0) & (T < 6.0)
    for k, z in enumerate(HEIGHTS):
        p, q = np.nan_to_num(pr["pressure"][f"w{k}"]), np.nan_to_num(pr["patch"][f"p{k}"])
        ps, qs = np.convolve(p, ker, "same"), np.convolve(q, ker, "same")
        print(f"z = {z:.1f} a: probe peak {ps.max():.0f} Pa at T = {T[np.argmax(ps)]:.2f}, patch peak {qs.max():.0f} Pa "
              f"at T = {T[np.argmax(qs)]:.2f}; peaks {ps.max() / qs.max():.2f}, impulses (T 4-6) "
              f"{p[imp].sum() / q[imp].sum():.2f}")
        sel = np.flatnonzero(imp)[::int(round(0.28 / (every * scale)))]
        print("   T    ", np.round(T[sel], 2))
        print("   probe", np.round(ps[sel]))
        print("   patch", np.round(qs[sel]))


if __name__ == "__main__":
    main()
