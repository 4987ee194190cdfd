"""How strong should a damping zone one wavelength long be? A linear long-wave model of the zone.

    python -m tools.studies.damping_zone [--periods 1.0 1.5] [--h 0.3] [--length 1.0]

Question: ``scene.damping_zone`` relaxes the velocity at a rate sigma = strength xi^2 over its
length (``wsph.absorption``). Too weak and the wave reaches the wall behind it and comes back; too
strong and the zone's own gradient reflects it. Which strength (``DEFAULT_DAMPING_STRENGTH``)?

Model: one frequency w, the linear long-wave equations with the momentum damped,
    -i w eta + h_e u_x = 0,   -i w u + g eta_x = -sigma(x) u,
with the equivalent depth h_e = c^2 / g (c = L / T the linear celerity: the wave has its true
wavelength), integrated (RK4, 4000 steps) from the wall at the zone's end (u = 0) to its start,
where the solution splits into the waves a e^{i(kx - wt)} and b e^{-i(kx + wt)}: Kr = |b| / |a|.
It damps u uniformly over the depth as the SPH zone does, but ignores the vertical structure of
a wave of kh ~ 1 and the particles' noise, so it ranks strengths rather than predicts Kr.

Found (h = 0.3 m, zone one wavelength long), Kr for strength 2 / 5 / 10 / 15 / 20 / 30 / 50 1/s:
T = 1.0 s: 0.53 / 0.20 / 0.050 / 0.019 / 0.024 / 0.054 / 0.098;
T = 1.5 s: 0.38 / 0.096 / 0.019 / 0.032 / 0.054 / 0.089 / 0.14.
The minimum is near strength x T ~ 10-15; 10 1/s (the default) keeps both periods at or below
5 %, and any strength from about 8 to 30 1/s below 10 % (7: 0.11 at T = 1.0 s; 35: 0.10 at 1.5 s). Longer periods want a weaker zone (or a
longer one): a rule of thumb is strength ~ 12 / T.
"""
from __future__ import annotations

import argparse

import numpy as np


def reflection(T, h, strength, length_in_wavelengths=1.0, n=4000, g=9.81):
    """Kr of the long-wave model above."""
    from wsph import waves

    lam = waves.wavelength(T, h, g)
    c = lam / T
    he, w = c * c / g, 2 * np.pi / T
    Lz = length_in_wavelengths * lam

    def f(x, y):
        s = strength * (x / Lz) ** 2
        return np.array([(1j * w - s) * y[1] / g, 1j * w * y[0] / he])

    y, step = np.array([1.0 + 0j, 0.0 + 0j]), -Lz / n  # (eta, u) at the wall
    for i in range(n, 0, -1):
        x = i * Lz / n
        k1 = f(x, y)
        k2 = f(x + step / 2, y + step / 2 * k1)
        k3 = f(x + step / 2, y + step / 2 * k2)
        k4 = f(x + step, y + step * k3)
        y = y + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    eta, u = y
    Z = g * (w / c) / w  # u = Z (a - b) for eta = a + b
    return float(abs((eta - u / Z) / (eta + u / Z)))


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.studies.damping_zone", description=__doc__.split("\n\n")[0])
    p.add_argument("--periods", type=float, nargs="+", default=[1.0, 1.5])
    p.add_argument("--h", type=float, default=0.3)
    p.add_argument("--length", type=float, default=1.0, help="the zone's length in wavelengths")
    p.add_argument("--strengths", type=float, nargs="+", default=[2, 5, 10, 15, 20, 30, 50])
    args = p.parse_args(argv)
    for T in args.periods:
        print(f"T = {T} s: " + ", ".join(f"{s:g} 1/s: Kr {reflection(T, args.h, s, args.length):.3f}"
                                         for s in args.strengths))


if __name__ == "__main__":
    main()
