"""The README's multi-node figure: sectors, ghosts and their nodes for a thin plate (paper Figs. 2-3).

    python -m tools.validation.ghost_figure [--out docs/figures/multinode_plate.png]

A plate 4 dx thick and 12 dx long in open water (wsph.ghosts.body_ghosts, the code the solver
uses): the outward corner bisectors bounding its four sectors, every ghost coloured by its node
count (2 along the faces, 3 at the ends), and, for three chosen ghosts, their nodes joined to them.
"""
from __future__ import annotations

import argparse
import os

import numpy as np

from tools import REPO
from wsph.bodies import BodySpec, ContainerSpec, Layout
from wsph.geometry import Polygon
from wsph.ghosts import body_ghosts


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.validation.ghost_figure", description=__doc__.splitlines()[0])
    p.add_argument("--out", default=os.path.join(REPO, "docs", "figures", "multinode_plate.png"))
    args = p.parse_args(argv)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dx = 1.0
    x0, x1, z0, z1 = 0.0, 12.0, 0.0, 4.0
    plate = BodySpec("plate", Polygon([(x0, z0), (x1, z0), (x1, z1), (x0, z1)]))
    cont = ContainerSpec(Polygon([(-20, -20), (32, -20), (32, 24), (-20, 24)]), open_faces=())
    blk = body_ghosts(Layout(cont, [plate], dx, 4 * dx), 0, plate)
    count = np.sum(blk.sector >= 0, axis=1)
    fig = Figure(figsize=(7.0, 4.2), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.add_patch(__import__("matplotlib.patches", fromlist=["Rectangle"]).Rectangle(
        (x0, z0), x1 - x0, z1 - z0, fc="0.85", ec="k", lw=1.2, zorder=1))
    for cx, cz in ((x0, z0), (x1, z0), (x1, z1), (x0, z1)):  # outward bisectors: sector boundaries
        d = np.array([np.sign(cx - 0.5 * (x0 + x1)), np.sign(cz - 0.5 * (z0 + z1))])
        ax.plot([cx, cx + 6 * d[0]], [cz, cz + 6 * d[1]], "k--", lw=0.8, zorder=2)
    colours = {1: "tab:grey", 2: "tab:blue", 3: "tab:red"}
    for c in sorted(set(count)):
        m = count == c
        ax.scatter(blk.ref[m, 0], blk.ref[m, 1], s=16, c=colours.get(int(c), "k"), zorder=3,
                   label=f"ghost with {c} node{'s' if c > 1 else ''}")
    for g in (int(np.argmin(np.hypot(*(blk.ref - (6.5, 1.5)).T))),  # mid-plate: one node each side
              int(np.argmin(np.hypot(*(blk.ref - (0.5, 0.5)).T))),  # corner: three nodes
              int(np.argmin(np.hypot(*(blk.ref - (11.5, 2.5)).T)))):
        for k in np.flatnonzero(blk.sector[g] >= 0):
            n = blk.node[g, k]
            ax.plot([blk.ref[g, 0], n[0]], [blk.ref[g, 1], n[1]], "-", c="tab:green", lw=0.9, zorder=4)
            ax.scatter([n[0]], [n[1]], s=28, marker="x", c="tab:green", zorder=5)
    ax.scatter([], [], s=28, marker="x", c="tab:green", label="nodes of three ghosts")
    ax.set_aspect("equal")
    ax.set_xlim(-6, 18)
    ax.set_ylim(-6, 10)
    ax.set_xlabel("x / dx")
    ax.set_ylabel("z / dx")
    ax.set_title("multi-node ghosts of a plate 4 dx thick (dashed: sector boundaries)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, ncol=2)
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    fig.savefig(args.out)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
