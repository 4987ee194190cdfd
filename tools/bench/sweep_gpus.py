"""A sweep's wall time on one GPU and on two: the same points, one after the other in one call.

The points (default: the perforated breakwater at its paper resolution, dx = s/4 = 4.5 mm, about
80 000 particles, over H = 0.08, 0.1 m and T = 1.0, 1.2 s, 3 s of simulated time each, no USD: about
40 s a point on an H100, from the paper case's 127.5 s for 10 s) run with ``wsph.sweep`` twice, into two fresh sweep folders:
with one worker on one GPU (``gpus=1``) and with one worker per GPU on two (``gpus=2``), so the ratio
of the two walls is what a second GPU buys a sweep (ideal: 2 for an even number of equal points).
Before either, one short run of the first point compiles the kernels into Warp's cache in this
process, so that neither sweep pays the compilation and both load the same cached modules.
``--local`` runs the same on CPU worker processes instead (1, then 2: a check of the tool
without a GPU; the two walls then share this machine's cores).

    python3 -m tools.bench.sweep_gpus [--out runs/bench/sweep_gpus.json] [--local]
        [--scene S] [--grid NAME=V1,V2 ...] [--set NAME=VALUE ...] [--t-end T] [--workers 1 2]

The JSON: the cards (Warp's names of the devices used) or the CPU, the points, and for each worker
count the sweep's wall time (cluster start included) and each point's wall time, device and status,
and ``speedup`` = wall(first count) / wall(last count).

On the GPU machine (no package index): Dask from the tarball of tools/bench/pack_dask.sh on
PYTHONPATH, with Warp's (tools/gpu_session.sh):
    tar xzf .devdask/dask-cp312.tar.gz -C /tmp && export PYTHONPATH=/tmp/site:$PYTHONPATH:$PWD
    python3 -m tools.bench.sweep_gpus --out $OUT/sweep_gpus.json
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import time

DEFAULT_SCENE = "perforated_breakwater"
DEFAULT_GRID = ["H=0.08,0.1", "T=1.0,1.2"]
DEFAULT_SETS = ["output_every=0.5"]
DEFAULT_T_END = 3.0


def _parser():
    p = argparse.ArgumentParser(prog="python3 -m tools.bench.sweep_gpus", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=os.path.join("runs", "bench", "sweep_gpus.json"), help="the JSON written")
    p.add_argument("--folder", default=None, help="where the sweep folders go (default: beside --out)")
    p.add_argument("--scene", default=DEFAULT_SCENE)
    p.add_argument("--grid", action="append", default=None, metavar="NAME=V1,V2", help=f"default {DEFAULT_GRID}")
    p.add_argument("--set", action="append", default=None, metavar="NAME=VALUE", help=f"default {DEFAULT_SETS}")
    p.add_argument("--t-end", type=float, default=DEFAULT_T_END)
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts, in order (default 1 2)")
    p.add_argument("--local", action="store_true", help="CPU worker processes instead of GPUs (a check of the tool)")
    return p


def _devices(local: bool, n: int) -> list:
    import warp as wp

    if local:
        return [platform.processor() or platform.machine() or "cpu"]
    return [wp.get_cuda_device(i).name for i in range(n)]


def _warm_up(scene, sets, point, folder, device) -> float:
    """One short run of ``point`` (a few probe and output times): the kernels compiled into the cache."""
    from wsph.simulation import Simulation

    t0 = time.time()
    sim = Simulation.from_script(scene, {**sets, **point}, t_end=0.05, usd=False, device=device, out=folder,
                                 overwrite=True)
    sim.run()
    sim.close()
    return time.time() - t0


def main(argv=None) -> int:
    a = _parser().parse_args(argv)
    from wsph.runtime import start_warp
    from wsph.scene import parse_sets
    from wsph.sweeps import Plan, parse_lists, sweep

    start_warp(banner=False)
    import warp as wp

    grid = parse_lists(a.grid or DEFAULT_GRID, "--grid")
    sets = parse_sets(a.set or DEFAULT_SETS)
    if not a.local and wp.get_cuda_device_count() < max(a.workers):
        print(f"sweep_gpus: {wp.get_cuda_device_count()} CUDA device(s) here, {max(a.workers)} needed "
              f"(--local: CPU workers)", file=sys.stderr)
        return 2
    folder = a.folder or os.path.join(os.path.dirname(os.path.abspath(a.out)), "sweep_gpus")
    plan = Plan(a.scene, sets=sets, grid=grid, t_end=a.t_end, usd=False).check()
    first = plan.points[0][1]
    device = "cpu" if a.local else "cuda:0"
    warm = _warm_up(a.scene, sets, first, os.path.join(folder, "warm_up"), device)
    result = {"scene": plan.scene, "grid": grid, "sets": sets, "t_end": a.t_end, "points": [n for n, _ in plan.points],
              "kind": "cpu workers" if a.local else "gpu workers", "devices": _devices(a.local, max(a.workers)),
              "host": platform.node(), "python": platform.python_version(), "warp": wp.__version__,
              "warm_up_s": warm, "runs": [], "command": ["python3", "-m", "tools.bench.sweep_gpus", *(argv or sys.argv[1:])]}
    for n in a.workers:
        out = os.path.join(folder, f"workers_{n}")
        shutil.rmtree(out, ignore_errors=True)
        t0 = time.time()
        table = sweep(a.scene, grid=grid, sets=sets, t_end=a.t_end, usd=False, out=out,
                      **({"local": n, "device": "cpu"} if a.local else {"gpus": n}))
        wall = time.time() - t0
        result["runs"].append({"workers": n, "wall_s": wall, "points": [
            {k: r.get(k) for k in ("point", "status", "error", "wall_s", "device", "worker", "steps", "particles")}
            for r in table]})
        print(f"{n} worker(s): {wall:.1f} s; points " + ", ".join(f"{r['point']} {r['status']} {r['wall_s']:.1f} s "
                                                                 f"on {r['device']}" for r in table), flush=True)
    walls = [r["wall_s"] for r in result["runs"]]
    result["speedup"] = walls[0] / walls[-1]
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    print(f"speedup {result['speedup']:.2f} ({a.workers[0]} -> {a.workers[-1]} workers, {result['devices']}); "
          f"{a.out}")
    bad = [p for r in result["runs"] for p in r["points"] if p["status"] != "done"]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
