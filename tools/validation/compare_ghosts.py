"""The paper's cost comparison on the perforated breakwater (section "Wave interaction with a
perforated breakwater"): (a) dx = s/4 multi-node, (b) dx = s/8 classical, (c) dx = s/8 multi-node,
the same simulated span on the same device.

    python -m tools.validation.compare_ghosts --device cuda --t-end 2.0
    python -m tools.validation.compare_ghosts --device cpu --t-end 0.005     # a short span on the CPU

Reports particle counts, steps, wall time, the ratios the paper gives (run time of (a) about
20.5 % of (b); (c) about 2 % slower than (b)) and how close (a) and (b) are in the wall pressures.
Wall time excludes set-up and the first step (kernel compilation, CUDA graph capture).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

import warp as wp

import wsph
from tools import REPO
from wsph.simulation import Simulation

SCENE = os.path.join(REPO, "scenes", "perforated_breakwater.py")
CASES = (("a", "multi", 4), ("b", "classical", 8), ("c", "multi", 8))


def run_case(label, ghosts, per_s, device, t_end, s):
    sc = wsph.load_scene(SCENE, dx=s / per_s, ghosts=ghosts, t_end=t_end, output_every=t_end,
                         probe_every=t_end / 4)
    sim = Simulation(sc, device=device)
    sol = sim.solver
    sol.advance_to(min(t_end * 1e-3, 1e-4))  # warm-up: compile, capture
    wp.synchronize_device(sol.device)
    steps0, t0 = sol.step_count, time.perf_counter()
    sol.advance_to(t_end)
    wp.synchronize_device(sol.device)
    wall = time.perf_counter() - t0
    sample = sim.measure.sample()
    swl = {k: v for k, v in sample["pressure"].items() if k.startswith(("front_sea_", "front_chamber_", "rear_"))}
    return {"case": label, "ghosts": ghosts, "dx": sc.dx, "fluid": sol.n, "ghost_particles": sol.solids.n_ghosts,
            "steps": sol.step_count - steps0, "wall_s": wall, "t_end": t_end, "device": sol.device.name,
            "pressures": swl}


def closeness(a, b):
    """Mean and max |p_a - p_b| over the wall probes both runs have at (nearly) the same height."""
    za = {k: float(k.rsplit("_", 1)[1]) * a["dx"] for k in a["pressures"]}
    diffs = []
    for k, z in za.items():
        side = k.rsplit("_", 1)[0]
        cands = [(abs(float(kb.rsplit("_", 1)[1]) * b["dx"] - z), kb) for kb in b["pressures"]
                 if kb.rsplit("_", 1)[0] == side]
        if cands:
            dz, kb = min(cands)
            if dz <= 0.5 * a["dx"]:
                diffs.append(abs(a["pressures"][k] - b["pressures"][kb]))
    return (float(np.mean(diffs)), float(np.max(diffs))) if diffs else (float("nan"), float("nan"))


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.validation.compare_ghosts", description=__doc__.splitlines()[0])
    p.add_argument("--device", default=None)
    p.add_argument("--t-end", type=float, default=2.0)
    p.add_argument("--s", type=float, default=0.018, help="front-wall thickness [m]")
    p.add_argument("--out", default=os.path.join(REPO, "runs", "compare_ghosts.json"))
    args = p.parse_args(argv)
    wp.config.log_level = getattr(wp, "LOG_WARNING", 30)
    res = {}
    for label, ghosts, per_s in CASES:
        res[label] = run_case(label, ghosts, per_s, args.device, args.t_end, args.s)
        r = res[label]
        print(f"({label}) dx = s/{per_s} {ghosts:9s}: {r['fluid']} fluid + {r['ghost_particles']} ghosts, "
              f"{r['steps']} steps, {r['wall_s']:.2f} s on {r['device']}", flush=True)
    a, b, c = res["a"], res["b"], res["c"]
    mean_d, max_d = closeness(a, b)
    summary = {
        "time_a_over_b": a["wall_s"] / b["wall_s"], "saving_a_vs_b": 1 - a["wall_s"] / b["wall_s"],
        "time_c_over_b": c["wall_s"] / b["wall_s"], "particles_b_over_a": b["fluid"] / a["fluid"],
        "wall_pressure_mean_abs_diff_a_b_Pa": mean_d, "wall_pressure_max_abs_diff_a_b_Pa": max_d,
        "paper": {"time_a_over_b": 0.205, "time_c_over_b": 1.02},
    }
    print(f"run time (a)/(b) = {summary['time_a_over_b'] * 100:.1f} % (paper 20.5 %), "
          f"(c)/(b) = {summary['time_c_over_b'] * 100:.1f} % (paper 102 %), particles (b)/(a) = "
          f"{summary['particles_b_over_a']:.2f}; wall pressures (a) vs (b): mean |diff| {mean_d:.1f} Pa, "
          f"max {max_d:.1f} Pa")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out + ".tmp", "w") as f:
        json.dump({"cases": res, "summary": summary, "argv": sys.argv}, f, indent=1)
    os.replace(args.out + ".tmp", args.out)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
