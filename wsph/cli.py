"""The ``wsph`` command line.

    wsph run SCENE.py [--set name=value ...] [--device cpu|cuda] [--out DIR] [--t-end T] [--quiet] [--overwrite]
    wsph resume DIR [--t-end T] [--device D] [--quiet]
    wsph info

Exit codes: 0 done, 2 bad input (nothing written), 3 the run left the model's
validity (RunError; the last good checkpoint is kept), 130 interrupted (Ctrl-C;
``wsph resume`` continues from the last checkpoint).
"""
from __future__ import annotations

import argparse
import math
import os
import sys

from .errors import InputError, RunError
from .scene import parse_sets


class ProgressDisplay:
    """The command line's view of ``Simulation.run``'s progress (a ``progress`` callback): a tqdm
    bar on stderr (simulated time, steps, steps/s, ETA), or with ``quiet`` one line per output
    time."""

    def __init__(self, name: str, quiet: bool = False):
        self.name, self.quiet, self.bar = name, quiet, None

    def __call__(self, p) -> None:
        if self.quiet:
            if p.record is not None:
                r = p.record
                print(f"t = {r['t']:.4f} s  steps {r['steps']}  dt {r['dt']:.3g} s  mass {r['mass']:.6g} kg",
                      file=sys.stderr, flush=True)
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=p.t_end - p.t_start, unit="s", unit_scale=False, file=sys.stderr,
                            dynamic_ncols=True, mininterval=0.5, desc=self.name, initial=0.0,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| t = {n:.3f}/{total:.3f} s"
                                       "{postfix} [elapsed {elapsed}, ETA {remaining}]",
                            postfix="0 steps, 0 steps/s")
        self.bar.set_postfix_str(f"{p.steps} steps, {p.steps_per_second:.0f} steps/s", refresh=False)
        self.bar.update(max(min(p.t - p.t_start, self.bar.total) - self.bar.n, 0.0))  # redraws at most every mininterval

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _positive_time(text):
    """--t-end: checked in main, so that a bad value is one ``wsph: error:`` line, exit 2."""
    if text is None:
        return None
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"--t-end must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"--t-end must be > 0 s, got {text}")
    return v


def _parser():
    p = argparse.ArgumentParser(prog="wsph", description="2D delta-SPH for waves meeting coastal structures")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scene script")
    r.add_argument("scene", help="path to a scene script defining build(**params)")
    r.add_argument("--set", action="append", metavar="NAME=VALUE", help="scene parameter (repeatable)")
    r.add_argument("--device", default=None, help="cpu | cuda | cuda:N (default: cuda when present)")
    r.add_argument("--out", default=None, help="run folder (default runs/<scene name>)")
    r.add_argument("--t-end", default=None, help="simulated end time [s] (default: the scene's)")
    r.add_argument("--quiet", action="store_true", help="no progress bar: one log line per output")
    r.add_argument("--overwrite", action="store_true", help="replace a run already in the output folder")
    s = sub.add_parser("resume", help="continue a run from its last checkpoint")
    s.add_argument("folder")
    s.add_argument("--t-end", default=None, help="new simulated end time [s] (default: the run's)")
    s.add_argument("--device", default=None)
    s.add_argument("--quiet", action="store_true")
    sub.add_parser("info", help="versions and devices")
    return p


def _info():
    import platform

    import numpy as np
    import warp as wp

    from . import __version__

    print(f"wsph {__version__}  warp {wp.__version__}  numpy {np.__version__}  python {platform.python_version()}")
    for mod in ("pxr", "pyvista", "matplotlib", "tqdm"):
        try:
            m = __import__(mod)
            print(f"  {mod}: {getattr(m, '__version__', 'present')}")
        except ImportError:
            print(f"  {mod}: not installed")
    for d in wp.get_devices():
        extra = f", {d.total_memory / 2**30:.1f} GiB" if d.is_cuda else ""
        print(f"  device {d.alias}: {d.name}{extra}")


def _summary(sim, record):
    f = sim.folder
    print(f"done: t = {sim.t:.4f} s, {sim.solver.step_count} steps, {sim.solver.n} particles on {sim.device}")
    if f is not None:
        print(f"outputs in {f.path}/: config.json log.jsonl vtk/particles.pvd particles.usd figures/ checkpoints/")


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    import warp as wp

    # module-load and init lines are noise on a command line (warp >= 1.10: log_level)
    if hasattr(wp, "LOG_WARNING"):
        wp.config.log_level = wp.LOG_WARNING
    else:
        wp.config.quiet = True
    sim = None
    try:
        if args.command == "info":
            _info()
            return 0
        from .scene import load_scene
        from .simulation import Simulation

        t_end = _positive_time(getattr(args, "t_end", None))
        if args.command == "run":
            scene = load_scene(args.scene, _strings=parse_sets(args.set))
            if t_end is not None:
                scene.t_end = t_end
            out = args.out or os.path.join("runs", scene.name)
            sim = Simulation(scene, device=args.device, out=out, overwrite=args.overwrite,
                             command=["wsph"] + list(argv if argv is not None else sys.argv[1:]))
        else:
            sim = Simulation.resume(args.folder, device=args.device, t_end=t_end)
        display = ProgressDisplay(sim.scene.name, quiet=args.quiet)
        try:
            record = sim.run(progress=display)
        finally:
            display.close()
        _summary(sim, record)
        return 0
    except InputError as e:
        print(f"wsph: error: {e}", file=sys.stderr)
        return 2
    except RunError as e:
        print(f"wsph: {e}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        where = ""
        if sim is not None and sim.folder is not None:
            where = f" at t = {sim.t:.6g} s; continue with: wsph resume {sim.folder.path}"
        print(f"\nwsph: interrupted{where}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
