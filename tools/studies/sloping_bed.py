"""Still water over a container's sloping bed: kinetic energy, largest displacement, the slope's pressures.

    python -m tools.studies.sloping_bed --angle 26.565 [--shelf 0.15] [--t-end 3.5] [--device cpu]
        [--set NAME=VALUE ...] [--depth-bands]

The bed rises at ``angle`` degrees to a shelf at ``shelf`` m (under the 0.3 m of water by default;
above it, say 0.45, the slope is a beach with its shoreline). Prints the kinetic energy [J/m] and
the largest particle displacement [dx] at ten equal times, where the particle that moved most
started, the slope's probes against hydrostatic over the second half and the particles inside a
solid (tests/cases/sloping_bed.py; docs/known-issues.md, "Walls at an angle"). ``--depth-bands``:
at each time also the kinetic energy and the rms speed of the water by the still-water depth over
the bed where it is (``DEPTH_BANDS``, in dx), to find where a beach's disturbance sits.
"""
import argparse
import math

import numpy as np

from tests.cases import sloping_bed as sb
from tools.options import numerics_options


#: still-water depth bands over the bed [dx]: the film, a few particles, shallow, deep
DEPTH_BANDS = ((0.0, 2.0), (2.0, 4.0), (4.0, 10.0), (10.0, math.inf))


def depth_band_energies(d, angle, shelf):
    """[(band, particles, kinetic energy [J/m], rms speed [m/s])] of the fluid arrays d, each
    particle by the still-water depth over the bed at its x (``DEPTH_BANDS``)."""
    depth = (sb.H - sb.bed_height(d["x"], angle, shelf)) / sb.DX
    v2 = d["u"] ** 2 + d["w"] ** 2
    out = []
    for lo, hi in DEPTH_BANDS:
        m = (depth >= lo) & (depth < hi)
        out.append(((lo, hi), int(m.sum()), float(0.5 * np.sum(d["mass"][m] * v2[m])),
                    float(np.sqrt(v2[m].mean())) if m.any() else 0.0))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--angle", type=float, default=26.565)
    ap.add_argument("--shelf", type=float, default=0.15)
    ap.add_argument("--t-end", type=float, default=round(20 * math.sqrt(sb.H / sb.G), 2))
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--depth-bands", action="store_true", help="kinetic energy by still-water depth at each time")
    a = ap.parse_args(argv)
    res = sb.still_water(a.angle, a.t_end, a.shelf, device=a.device, states=a.depth_bands,
                         **numerics_options(a.set))
    print(f"bed sloping {a.angle} deg to a shelf at {a.shelf} m, {res['particles']} particles")
    for t, ke, disp in res["rows"]:
        print(f"  t = {t:5.2f} s  KE = {ke:.2e} J/m  max displacement {disp:.2f} dx")
    for t, d in res.get("states", []):
        bands = ", ".join(f"{lo:g}-{hi:g} dx: {ke:.1e} J/m ({n}, rms {v * 100:.2f} cm/s)"
                          for (lo, hi), n, ke, v in depth_band_energies(d, a.angle, a.shelf) if n)
        print(f"  t = {t:5.2f} s  by depth: {bands}")
    x, z, d = res["worst"]
    print(f"  moved most: the particle from ({x:.4f}, {z:.4f}) m, {d:.2f} dx")
    e = 100 * np.array(res["probes"])
    print(f"  slope: mean pressure {100 * res['faces'][0]:+.2f} % of hydrostatic, probes {e.min():+.2f} to {e.max():+.2f} %")
    print(f"  inside a solid: {res['inside']}")


if __name__ == "__main__":
    main()
