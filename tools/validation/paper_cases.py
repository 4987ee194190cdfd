"""The paper's two cases (horizontal deck, Figs. 4-6; perforated breakwater, Figs. 7-10): run, then report.

    # on the GPU machine (only warp + numpy + python: nothing else is imported by `run`)
    python -m tools.validation.paper_cases run --case deck --device cuda --out runs/paper/deck
    python -m tools.validation.paper_cases run --case breakwater --device cuda --out runs/paper/breakwater
    # here (matplotlib): figures and the table of key numbers
    python -m tools.validation.paper_cases report --case deck --data runs/paper/deck --figures docs/figures
    python -m tools.validation.paper_cases report --case breakwater --data runs/paper/breakwater --figures docs/figures

    # a coarse look on the CPU (about a minute each on 2 cores)
    python -m tools.validation.paper_cases run --case deck --device cpu --out /tmp/deck --t-end 3.3 \
        --set dx=0.03 --set deck_thickness=0.12 --set L=3.0 --set deck_x=1.0 --set stroke_half=0.05 \
        --set deck_top_above_swl=0.15 --set paddle_start=sine --set ramp_periods=1.0 --set slam_speed=0 --set probe_every=0.01
    python -m tools.validation.paper_cases run --case breakwater --device cpu --out /tmp/bw --set dx=0.02 --set s=0.08 \
        --set L=1.6 --set B=0.4 --set d2=0.08 --set openings=0.16,0.34 --set H=0.06 --set T=0.9 \
        --set ramp_periods=1.0 --set c0=31 --set probe_every=0.01 --snap-every 0.02

``run`` builds the scene (``--set`` as for ``wsph run``) with the VTK, USD and PNG outputs off,
and runs it in a normal run folder ``OUT/run`` (config.json, log.jsonl, probes/*.csv,
checkpoints/) by successive ``Simulation.run(t_end=t_k)`` calls: each stops exactly at t_k
(dt is clipped on the device) and ends with a checkpoint. The targets t_k are the snapshot
instants and a segment grid (``--segment``, default 0.1 s simulated). Snapshots go to
``OUT/snapshots/snap_t<t>.npz``:

* deck: the paper's Fig. 5 instants (the scene's ``SNAPSHOTS``: 3.15, 3.27, 3.39, 3.45, 3.53 s, or
  ``--snapshots``); their span is the Fig. 6 window of the rear-deck pressure peak;
* breakwater: every ``--snap-every`` (0.01 s) over the window W = [t_a - m T, t_a + T + m T] of
  the first full wave cycle at the front wall, t_a = ramp_periods T + x_front / c_g (the
  envelope of the full-height waves leaves the paddle at x = 0 at the end of the ramp and
  travels at the linear group velocity c_g; m = ``--margin``, 0.25). The run ends at the end of
  W (unless ``--t-end``). Afterwards, from ``probes/dynamic_pressure.csv``, the instants of the
  largest dynamic pressure within W at the probe nearest the still-water level on the seaward
  face (``front_sea_NNN``) and on the rear wall (``rear_NNN``) are found, and only the two
  snapshots nearest them are kept (at most snap_every / 2 away from the instant; the wall-pressure
  profiles come from the probe rows at the instants themselves).

Resuming: if ``OUT/run`` holds a run, ``run`` continues it from its newest checkpoint
(``Simulation.resume``) with the plan saved in ``OUT/plan.json`` (the ``--set`` values must
be the same, or none; ``--fresh`` starts over). ``--wall-limit S`` stops cleanly (a checkpoint
at the end of the last segment) once S seconds of wall time have passed, exit code 75; the next
call with the same ``--out`` continues (in a 10-minute device call: ``--wall-limit 480``).
Exit codes: 0 done (or already complete), 75 not finished (run again), 2 bad input, 3 the run
left the model's validity (wsph.RunError). To carry a run between machines (at most 16 MiB a
file comes back from a device call): ``tar czf - OUT | split -b 15M - $OUT/run.tgz.``
(checkpoints included); for the report only: ``tar czf $OUT/deck.tgz --exclude=checkpoints OUT``.

``OUT/summary.json`` (written after every segment, ``complete`` true at the end)::

    case, scene (path), sets (the --set strings), params (every scene parameter), t_end [s],
    complete (bool), error (str or null: the error that stopped the latest session; a resumed session
    moves it into the session it stopped),
    device (warp alias), device_name (warp's name of the device), warp, particles, dx [m], c0 [m/s],
    steps, t [s] (simulated time reached), wall_s (sum over the sessions), sessions: [{device,
    device_name, t_start, t_stop, steps_start, steps_stop, wall_s[, error]}],
    geometry: {bodies: {name: [[x, z], ...]}, container: [[x, z], ...], probes: {name: [x, z]},
               patches: {name: [x0, x1, z0, z1]}, gauges: {name: x}, figure_bounds: [x0, x1, z0, z1],
               still_water [m], dx [m]},
    snapshots: [{t, file (relative to OUT), particles (inside figure_bounds), role}],
    deck: {window: [t0, t1], T [s], rear_deck_peak: {t, p [Pa], smoothed_5: {t, p}},
           rear_deck_first_water [s]}                                                   (deck)
    breakwater: {T, H, depth [m], t_ramp, c, cg [m/s], x_front, x_rear [m], t_arrival, margin_periods,
                 window: [t0, t1], front_swl: {probe, z, t, p_dyn [Pa], smoothed_5: {t, p_dyn}},
                 rear_swl: {...}, chamber_swl: {...}}                                     (breakwater)
    statistics: {quantity: {peak, t_peak, smoothed_5, smoothed_T20, impulse}}  (case_statistics)

(smoothed_5: the peak of a centred 5-sample running mean, to tell a single-sample acoustic spike
from a real peak; the instants and snapshots use the raw maximum.)

A snapshot ``.npz`` (compressed) holds t (float64), x, z, u, w, p (float32: m, m/s, Pa) of the
fluid particles inside the scene's ``figure_bounds``, and bounds, dx.

``spread DATA1 DATA2 ... [--out J]`` compares runs of one case that differ only in summation
order (``run --order-seed S``): for each quantity of ``case_statistics`` and each of its
statistics, the mean over the runs and the spread (max - min) / mean; the paper's quantities
are reported with the statistic whose spread stays below 10 %. A DATA folder without the run's
probe CSVs (a run kept in ``docs/results/``: ``summary.json`` alone) gives the statistics its
summary recorded, and then only this table is made. For the deck also the instant the
water first reaches the rear-deck square in the window (``first_wet``), each run's and their
spread in units of the period: the paper's Fig. 6 claim is a time ("close to 3.27 s"), and the
square's pressure, sparse water at c0 = 216 m/s, is no statistic; and at each Fig. 5 instant how
far the water reaches along the deck over its top and under it (``deck_water_extent``), each
run's and their range, the paper's Fig. 5 description as lengths.

``report`` (matplotlib Agg, no pyplot; PNGs reduced to 256 colours, 10-110 kB) writes into
``--figures`` (default ``DATA/figures``) and ``DATA/report.md`` (also printed: the key numbers as a markdown table):

* deck_fig5_t<t>.png       Fig. 5: particles coloured by u, velocity arrows, one file per instant
* deck_fig6_rear_pressure.png   Fig. 6: rear-deck patch pressure over the window, peak annotated
* deck_vertical_load.png   F_z on the deck over the run (window shaded, instants dotted)
* deck_front_spectrum.png  the "front" gauge and its amplitude spectrum, harmonics n/T marked
* breakwater_fig10_profiles.png  dynamic pressure vs z on the seaward face, the chamber face and the
                           rear wall at the two instants, with Goda (plain) on the seaward face and rear wall
* breakwater_fig10_diagram.png   the same drawn from each wall face as in the paper's Fig. 10
* breakwater_fig8_front.png, breakwater_fig9_rear.png   p and u fields at the two instants
* breakwater_loads.png     F_x on each front-wall piece and their sum; the rear wall's sum p_dyn dz
* breakwater_gauges.png    the three gauges with the window W
"""
from __future__ import annotations

import argparse
import glob
import io
import json
import math
import os
import sys
import time

import numpy as np

import wsph
from scenes.horizontal_deck import SNAPSHOTS as DECK_SNAPSHOTS
from tools import REPO
from tools.options import numerics_options
from tools.validation.series import running_mean
from wsph import waves
from wsph.bodies import BodySpec, penetration
from wsph.cli import ProgressDisplay
from wsph.geometry import Polygon
from wsph.output import atomic_write_bytes, atomic_write_json, read_probe_csv

SCENES = {
    "deck": os.path.join(REPO, "scenes", "horizontal_deck.py"),
    "breakwater": os.path.join(REPO, "scenes", "perforated_breakwater.py"),
}
EXIT_INCOMPLETE = 75
EPS_T = 1e-9


# ===================================================================================== run
def outputs_off(scene):
    """No VTK, USD or PNG (pyvista, pxr, matplotlib may be missing on the GPU machine)."""
    o = scene.output
    o.vtk = False
    o.usd = False
    o.figure_at = ()
    o.figures = 0
    return scene


def _geometry(scene) -> dict:
    return {
        "bodies": {b.name: np.asarray(b.polygon.vertices, float).tolist() for b in scene.bodies},
        "container": np.asarray(scene.container.polygon.vertices, float).tolist() if scene.container else None,
        "probes": {p.name: [float(p.x), float(p.z)] for p in scene.probes},
        "patches": {p.name: [float(v) for v in p.box] for p in scene.patches},
        "gauges": {g.name: float(g.x) for g in scene.gauges},
        "figure_bounds": [float(v) for v in scene.figure_bounds] if scene.figure_bounds else None,
        "still_water": scene.still_water,
        "dx": scene.dx,
    }


def breakwater_window(scene, margin=0.25) -> dict:
    """The first full wave cycle at the front wall: t_a = t_ramp + x_front / c_g, W = [t_a - m T, t_a + (1 + m) T]."""
    prm = scene.params
    T, h = float(prm["T"]), float(scene.still_water)
    t_ramp = float(prm["ramp_periods"]) * T
    k = waves.wave_number(T, h)
    c = 2 * math.pi / T / k
    cg = 0.5 * c * (1 + 2 * k * h / math.sinh(2 * k * h))
    x_front = float(min(min(v[0] for v in b.polygon.vertices) for b in scene.bodies if b.name.startswith("front_")))
    x_rear = float(np.max(scene.container.polygon.vertices[:, 0]))
    t_a = t_ramp + x_front / cg
    return {"T": T, "H": float(prm["H"]), "depth": h, "t_ramp": t_ramp, "c": c, "cg": cg, "x_front": x_front,
            "x_rear": x_rear, "t_arrival": t_a, "margin_periods": margin,
            "window": [t_a - margin * T, t_a + (1 + margin) * T]}


def _grid(t0, t1, step):
    k0, k1 = math.ceil(t0 / step - 1e-9), math.floor(t1 / step + 1e-9)
    return [round(k * step, 12) for k in range(max(k0, 1), k1 + 1)]


def make_plan(args) -> tuple:
    """(plan, scene) for a new run."""
    sets = wsph.parse_sets(args.set)
    strings, kw = dict(sets), {}
    if args.t_end is not None:
        kw["t_end"] = float(args.t_end)
    scene = wsph.load_scene(SCENES[args.case], _strings=strings, **kw)
    numerics = numerics_options(args.numerics)
    if numerics:
        scene.set_numerics(**numerics)  # recorded in config.json: a resume keeps them
    plan = {"case": args.case, "scene": SCENES[args.case], "sets": sets, "numerics": numerics, "t_end_arg": args.t_end}
    if args.case == "deck":
        snaps = (tuple(float(s) for s in args.snapshots.split(",")) if args.snapshots
                 else tuple(DECK_SNAPSHOTS))
        t_end = scene.t_end
        plan["snapshots"] = [round(t, 12) for t in snaps if t <= t_end + EPS_T]
        plan["deck"] = {"window": [min(snaps), max(snaps)], "T": float(scene.params["T"])}
    else:
        bw = breakwater_window(scene, args.margin)
        t_end = (float(args.t_end) if args.t_end is not None
                 else math.ceil(bw["window"][1] / args.snap_every - 1e-9) * args.snap_every)
        plan["snapshots"] = _grid(bw["window"][0], min(bw["window"][1], t_end), args.snap_every)
        plan["snap_every"] = args.snap_every
        plan["breakwater"] = bw
    plan["t_end"] = round(t_end, 12)
    plan["segment"] = args.segment
    scene.t_end = plan["t_end"]
    return plan, outputs_off(scene)


def _resume(run_dir, device, t_end):
    """Simulation.resume (it rebuilds the scene with the run's output schedule: outputs stay off)."""
    from wsph.simulation import Simulation

    return Simulation.resume(run_dir, device=device, t_end=t_end)


def _snap_name(t):
    return f"snap_t{t:07.4f}.npz"


def save_snapshot(sim, path, bounds) -> int:
    """x, z, u, w, p (float32) of the particles inside bounds, compressed; returns their count."""
    d = sim.fluid()
    x0, x1, z0, z1 = bounds
    m = (d["x"] >= x0) & (d["x"] <= x1) & (d["z"] >= z0) & (d["z"] <= z1)
    buf = io.BytesIO()
    np.savez_compressed(buf, t=np.float64(sim.t), bounds=np.asarray(bounds, np.float64), dx=np.float64(sim.scene.dx),
                        **{k: np.asarray(d[k][m], np.float32) for k in ("x", "z", "u", "w", "p")})
    atomic_write_bytes(path, buf.getvalue())
    return int(m.sum())


def _swl_probe(geometry, prefix, depth):
    names = [n for n in geometry["probes"] if n.startswith(prefix)]
    if not names:
        return None
    return min(names, key=lambda n: abs(geometry["probes"][n][1] - depth))


def _peak(t, v, window):
    sel = (t >= window[0] - EPS_T) & (t <= window[1] + EPS_T) & np.isfinite(v)
    if not sel.any():
        return None
    i = np.flatnonzero(sel)[np.argmax(v[sel])]
    return {"t": float(t[i]), "value": float(v[i])}


def first_wet(t, v, window) -> float | None:
    """The first instant in ``window`` at which the patch series ``v`` has a value (a patch with no
    fluid particle in it reads NaN): when the water reaches it. None if it stays dry."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    sel = (t >= window[0] - EPS_T) & (t <= window[1] + EPS_T) & np.isfinite(v)
    return float(t[sel][0]) if sel.any() else None


def series_statistics(t, v, window, period) -> dict | None:
    """Statistics of one time series over ``window``, from the least to the most reproducible
    (docs/design.md, "Summation order"): the raw maximum and its instant (peak, t_peak), the
    maximum of a centred running mean over 5 samples (smoothed_5) and over period / 20
    (smoothed_T20), and the impulse, the integral of the positive part [unit s]."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    pk = _peak(t, v, window)
    if pk is None:
        return None
    sel = (t >= window[0] - EPS_T) & (t <= window[1] + EPS_T)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    n20 = max(1, int(round(period / 20 / dt)))
    ts, vs = t[sel], np.nan_to_num(np.clip(v[sel], 0, None))
    return {"peak": pk["value"], "t_peak": pk["t"], "smoothed_5": _peak(t, running_mean(v, 5), window)["value"],
            "smoothed_T20": _peak(t, running_mean(v, n20), window)["value"],
            "impulse": float(np.sum(0.5 * (vs[1:] + vs[:-1]) * np.diff(ts))) if len(ts) > 1 else 0.0}


def case_statistics(out, summary) -> dict:
    """Every compared quantity of a run as ``series_statistics``: deck: the rear-deck patch
    pressure [Pa] and the vertical load on the deck [N/m] in the Fig. 6 window; breakwater: the
    dynamic pressure [Pa] at the probes nearest the still-water level on the seaward face, the
    chamber face and the rear wall, the horizontal load on the front wall (its pieces' sum) and
    on the rear wall (sum of p_dyn dz over its probes) [N/m], in the window W."""
    probes = os.path.join(out, "run", "probes")
    case, geo = summary["case"], summary["geometry"]
    series = {}
    if case == "deck":
        win, period = summary["deck"]["window"], float(summary["deck"]["T"])
        names, t, vals = read_probe_csv(os.path.join(probes, "patch.csv"))
        series["rear_deck_pressure"] = (t, vals[:, names.index("rear_deck")])
        names, t, vals = read_probe_csv(os.path.join(probes, "loads.csv"))
        if "deck.Fz" in names:
            series["deck_vertical_load"] = (t, vals[:, names.index("deck.Fz")])
    else:
        bw = summary["breakwater"]
        win, period = [bw["window"][0], min(bw["window"][1], summary["t"])], float(bw["T"])
        names, t, vals = read_probe_csv(os.path.join(probes, "dynamic_pressure.csv"))
        for key, prefix in (("seaward_swl", "front_sea_"), ("chamber_swl", "front_chamber_"), ("rear_swl", "rear_")):
            name = _swl_probe(geo, prefix, bw["depth"])
            if name:
                series[key] = (t, vals[:, names.index(name)])
        rear = [names.index(n) for n in names if n.startswith("rear_")]
        if rear:
            series["rear_wall_load"] = (t, np.nansum(vals[:, rear], axis=1) * summary["dx"])
        names, t, vals = read_probe_csv(os.path.join(probes, "loads.csv"))
        fx = [k for k, n in enumerate(names) if n.startswith("front_") and n.endswith(".Fx")]
        if fx:
            series["front_wall_load"] = (t, vals[:, fx].sum(axis=1))
    return {k: st for k, (t, v) in series.items() if (st := series_statistics(t, v, win, period)) is not None}


PROFILE_FACES = (("seaward", "front_sea_"), ("chamber", "front_chamber_"), ("rear", "rear_"))
PROFILE_STATISTICS = ("smoothed_5", "smoothed_T20", "impulse")


def profile_statistics(out, summary) -> dict:
    """The breakwater's Fig. 10 as statistics: for each face (seaward, chamber, rear wall) and each
    probe up it (z [m]), the peaks of the 5-sample and the T/20 running means of the dynamic
    pressure [Pa] in the window W and its impulse [Pa s] (``series_statistics``), and each one's
    mean over the probes away from the openings ("away_mean"; the paper finds agreement with the
    design method "at the rear wall and at the front wall away from the holes"): on the front
    faces the probes farther than the openings' height d2 from every end of a piece but the bed;
    on the rear wall every probe. "goda_away_mean": plain Goda's pressure (``wsph.goda``) averaged
    over the same probes, beside the peaks (seaward face and rear wall)."""
    geo, bw = summary["geometry"], summary["breakwater"]
    win, period = [bw["window"][0], min(bw["window"][1], summary["t"])], float(bw["T"])
    d2 = float(summary["params"]["d2"])
    ends = [z for name, v in geo["bodies"].items() if name.startswith("front_")
            for z in (min(p[1] for p in v), max(p[1] for p in v)) if z > 1e-9]
    goda = _goda(summary)
    names, t, vals = read_probe_csv(os.path.join(out, "run", "probes", "dynamic_pressure.csv"))
    out_faces = {}
    for face, prefix in PROFILE_FACES:
        cols = sorted((n for n in names if n.startswith(prefix)), key=lambda n: geo["probes"][n][1])
        if not cols:
            continue
        z = np.array([geo["probes"][n][1] for n in cols])
        per = {st: np.full(len(cols), np.nan) for st in PROFILE_STATISTICS}
        for k, n in enumerate(cols):
            stats = series_statistics(t, vals[:, names.index(n)], win, period)
            for st in PROFILE_STATISTICS:
                per[st][k] = np.nan if stats is None else stats[st]
        away = np.ones(len(z), bool) if face == "rear" else np.array([all(abs(zz - e) > d2 for e in ends) for zz in z])
        row = {"z": z.tolist(), "away": away.tolist(),
               "goda_away_mean": float(np.mean(goda.profile(z[away] - bw["depth"])))
               if away.any() and face != "chamber" else None}  # Goda's is the seaward and the rear pressure
        for st in PROFILE_STATISTICS:
            ok = away & np.isfinite(per[st])
            row[st] = per[st].tolist()
            row[st + "_away_mean"] = float(per[st][ok].mean()) if ok.any() else None
        out_faces[face] = row
    return out_faces


def finish_deck(out, summary):
    names, t, vals = read_probe_csv(os.path.join(out, "run", "probes", "patch.csv"))
    win = summary["deck"]["window"]
    v = vals[:, names.index("rear_deck")]
    pk, sm = _peak(t, v, win), _peak(t, running_mean(v, 5), win)
    summary["deck"]["rear_deck_peak"] = None if pk is None else {
        "t": pk["t"], "p": pk["value"], "smoothed_5": {"t": sm["t"], "p": sm["value"]} if sm else None}
    summary["deck"]["rear_deck_first_water"] = first_wet(t, v, win)
    summary["statistics"] = case_statistics(out, summary)


def finish_breakwater(out, summary):
    """Instants of the SWL maxima on the seaward face and the rear wall; keep the two nearest snapshots."""
    bw, geo = summary["breakwater"], summary["geometry"]
    names, t, vals = read_probe_csv(os.path.join(out, "run", "probes", "dynamic_pressure.csv"))
    win = [bw["window"][0], min(bw["window"][1], summary["t"])]
    for key, prefix in (("front_swl", "front_sea_"), ("rear_swl", "rear_"), ("chamber_swl", "front_chamber_")):
        name = _swl_probe(geo, prefix, bw["depth"])
        pk = _peak(t, vals[:, names.index(name)], win) if name else None
        bw[key] = None if pk is None else {"probe": name, "z": geo["probes"][name][1], "t": pk["t"], "p_dyn": pk["value"]}
        if pk is not None:  # for judging single-sample spikes (acoustic noise): the peak of a 5-sample running mean
            sm = _peak(t, running_mean(vals[:, names.index(name)], 5), win)
            bw[key]["smoothed_5"] = {"t": sm["t"], "p_dyn": sm["value"]} if sm else None
    snaps = [s for s in summary["snapshots"] if os.path.exists(os.path.join(out, s["file"]))]
    keep = {}
    for key, role in (("front_swl", "front"), ("rear_swl", "rear")):
        if bw.get(key) and snaps:
            s = min(snaps, key=lambda s: abs(s["t"] - bw[key]["t"]))
            keep.setdefault(s["file"], []).append(role)
    for s in snaps:
        if s["file"] not in keep:
            os.remove(os.path.join(out, s["file"]))
    summary["snapshots"] = [dict(s, role=",".join(keep[s["file"]])) for s in snaps if s["file"] in keep]
    summary["statistics"] = case_statistics(out, summary)


def _new_summary(plan, sim) -> dict:
    sc = sim.scene
    return {"case": plan["case"], "scene": plan["scene"], "sets": plan["sets"], "params": sc.params,
            "t_end": plan["t_end"], "complete": False, "error": None, "particles": sim.solver.n, "dx": sc.dx,
            "c0": sim.numerics.c0, "geometry": _geometry(sc), "sessions": [], "wall_s": 0.0, "snapshots": [],
            plan["case"]: dict(plan[plan["case"]])}


def cmd_run(args) -> int:
    import warp as wp

    if not args.verbose:  # warp >= 1.19 has log_level (its `quiet` is gone: setting it does nothing)
        wp.config.quiet = True
        if hasattr(wp.config, "log_level"):
            wp.config.log_level = getattr(wp, "LOG_WARNING", 30)
    from wsph.simulation import Simulation

    out = os.path.abspath(args.out)
    run_dir = os.path.join(out, "run")
    plan_path, summary_path = os.path.join(out, "plan.json"), os.path.join(out, "summary.json")
    os.makedirs(os.path.join(out, "snapshots"), exist_ok=True)
    resuming = os.path.isfile(os.path.join(run_dir, "config.json")) and os.path.isfile(plan_path) and not args.fresh
    if args.fresh:
        for f in glob.glob(os.path.join(out, "snapshots", "snap_t*.npz")):
            os.remove(f)
        for f in (summary_path, plan_path):
            if os.path.exists(f):
                os.remove(f)
    if resuming:
        with open(plan_path) as f:
            plan = json.load(f)
        sets = wsph.parse_sets(args.set)
        numerics = numerics_options(args.numerics)
        if plan["case"] != args.case or (sets and sets != plan["sets"]) or (
                numerics and numerics != plan.get("numerics", {})) or (
                args.t_end is not None and float(args.t_end) != plan["t_end"]):
            raise wsph.InputError(f"{out} holds a {plan['case']} run with --set {plan['sets']} --numerics "
                                  f"{plan.get('numerics', {})} to t = {plan['t_end']} s: resume it with the same "
                                  f"options (or none), or use --fresh / another --out")
        if os.path.isfile(summary_path):
            with open(summary_path) as f:
                if json.load(f).get("complete"):
                    print(f"{out} holds a complete {plan['case']} run: nothing to do (--fresh to start over)",
                          file=sys.stderr)
                    return 0
        sim = _resume(run_dir, args.device, plan["t_end"])
        if os.path.isfile(summary_path):
            with open(summary_path) as f:
                summary = json.load(f)
        else:  # killed during the first segment
            summary = _new_summary(plan, sim)
        if summary.get("error") and summary["sessions"]:  # the error that stopped the last session is its own
            summary["sessions"][-1]["error"] = summary["error"]
        summary["error"] = None
        print(f"resuming {run_dir} at t = {sim.t:.4f} s ({sim.solver.step_count} steps)", file=sys.stderr, flush=True)
    else:
        plan, scene = make_plan(args)
        atomic_write_json(plan_path, plan)
        sim = Simulation(scene, device=args.device, out=run_dir, overwrite=args.fresh or os.path.isdir(run_dir),
                         order_seed=args.order_seed)
        summary = _new_summary(plan, sim)
    sim.scene.checkpoint_every_wall = args.checkpoint_wall
    dev = wp.get_device(sim.device)
    summary.update(device=sim.device, device_name=dev.name, warp=wp.__version__)
    session = {"device": sim.device, "device_name": dev.name, "t_start": sim.t, "steps_start": sim.solver.step_count,
               "t_stop": sim.t, "steps_stop": sim.solver.step_count, "wall_s": 0.0}
    summary["sessions"].append(session)
    wall0 = time.time()
    bounds = summary["geometry"]["figure_bounds"]
    done = {s["file"] for s in summary["snapshots"]}

    def write_summary():
        session.update(t_stop=sim.t, steps_stop=sim.solver.step_count, wall_s=time.time() - wall0)
        summary.update(t=sim.t, steps=sim.solver.step_count, wall_s=sum(s["wall_s"] for s in summary["sessions"]))
        atomic_write_json(summary_path, summary)

    def snapshot(t_k):
        rel = os.path.join("snapshots", _snap_name(t_k))
        n = save_snapshot(sim, os.path.join(out, rel), bounds)
        summary["snapshots"] = [s for s in summary["snapshots"] if s["file"] != rel] + [
            {"t": sim.t, "file": rel, "particles": n, "role": ""}]
        done.add(rel)
        print(f"snapshot t = {sim.t:.4f} s: {n} particles -> {rel}", file=sys.stderr, flush=True)

    snaps = set(plan["snapshots"])
    pause = args.pause_at if args.pause_at is not None and args.pause_at < plan["t_end"] - EPS_T else None
    targets = sorted(snaps | set(_grid(0.0, plan["t_end"], plan["segment"])) | {plan["t_end"]}
                     | ({pause} if pause is not None else set()))
    rc = 0
    try:
        for t_k in targets:
            is_snap = t_k in snaps
            rel = os.path.join("snapshots", _snap_name(t_k))
            if t_k <= sim.t + EPS_T:  # reached before (a resumed run)
                if is_snap and rel not in done:
                    if abs(sim.t - t_k) <= EPS_T:
                        snapshot(t_k)  # killed between the checkpoint and the snapshot
                    else:
                        print(f"warning: snapshot t = {t_k} s was lost (resumed at t = {sim.t} s)", file=sys.stderr)
                continue
            if args.wall_limit is not None and time.time() - wall0 > args.wall_limit:
                rc = EXIT_INCOMPLETE
                break
            sim.run(t_end=t_k, progress=None if args.silent else ProgressDisplay(sim.scene.name, quiet=True))
            if is_snap:
                snapshot(t_k)
            write_summary()
            if pause is not None and abs(t_k - pause) <= EPS_T:
                rc = EXIT_INCOMPLETE
                break
    except wsph.RunError as e:
        summary["error"] = str(e)
        write_summary()
        print(f"paper_cases: run error: {e}", file=sys.stderr)
        return 3
    if rc == EXIT_INCOMPLETE:
        write_summary()
        why = "--pause-at" if pause is not None and abs(sim.t - pause) <= EPS_T else "--wall-limit"
        print(f"paper_cases: stopped at t = {sim.t:.4f} s after {time.time() - wall0:.0f} s wall ({why}): "
              f"run the same command again to continue", file=sys.stderr)
        return rc
    summary["snapshots"].sort(key=lambda s: s["t"])
    (finish_deck if args.case == "deck" else finish_breakwater)(out, summary)
    summary["complete"] = True
    write_summary()
    print(json.dumps({k: summary[k] for k in ("case", "t", "steps", "particles", "wall_s", "device_name")}))
    print(json.dumps(summary.get(args.case)), flush=True)
    return 0


def cmd_branch(args) -> int:
    """A copy of a run at its newest checkpoint with its particles in another order in memory
    (``wsph.simulation.reorder_state``, ids kept): ``run --out NEW`` then continues it. Two runs
    that share everything up to the checkpoint and differ only in summation order after it
    measure the spread of the quantities that come after it (docs/design.md, "Summation order")
    at the cost of the span after it. The copy's plan and summary record where it branched."""
    import shutil

    from wsph.run_folder import RunFolder
    from wsph.simulation import reorder_state

    src, dst = os.path.abspath(args.source), os.path.abspath(args.out)
    for f in ("plan.json", os.path.join("run", "config.json")):
        if not os.path.isfile(os.path.join(src, f)):
            raise wsph.InputError(f"{src} is not a paper_cases run folder: it has no {f}")
    if os.path.exists(dst) and (not os.path.isdir(dst) or os.listdir(dst)):
        raise wsph.InputError(f"{dst} exists and is not an empty folder: branch into a new one")
    folder = RunFolder.open(os.path.join(src, "run"))
    cks = folder.checkpoints()
    if not cks:
        raise wsph.InputError(f"{src} holds no checkpoint to branch from")
    try:
        state, meta = RunFolder.check_checkpoint(cks[-1], folder.checked_config()["particles"])
    except ValueError as e:
        raise wsph.InputError(f"{cks[-1]} {e}") from None
    t0 = float(state["time"][0])
    if args.at is not None and abs(t0 - args.at) > 1e-6:
        raise wsph.InputError(f"{src}'s newest checkpoint is at t = {t0:.6f} s, not at --at {args.at} s "
                              f"(run it with --pause-at {args.at} first)")
    if os.path.isdir(dst):
        os.rmdir(dst)  # empty (checked above)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns(".lock", "checkpoints"))
    copy = RunFolder.open(os.path.join(dst, "run"))
    copy.save_checkpoint(reorder_state(state, args.order_seed), meta)
    with open(os.path.join(dst, "plan.json")) as f:
        plan = json.load(f)
    plan["branch"] = {"from": src, "t": t0, "order_seed": int(args.order_seed)}
    atomic_write_json(os.path.join(dst, "plan.json"), plan)
    summary_path = os.path.join(dst, "summary.json")
    if os.path.isfile(summary_path):
        with open(summary_path) as f:
            summary = json.load(f)
        for s in summary.get("snapshots", []):  # a resume keeps what lies before the checkpoint
            if s["t"] > t0 + EPS_T:
                os.remove(os.path.join(dst, s["file"]))
        summary["snapshots"] = [s for s in summary.get("snapshots", []) if s["t"] <= t0 + EPS_T]
        summary.update(complete=False, error=None, branch=plan["branch"])
        atomic_write_json(summary_path, summary)
    print(f"branched {src} at t = {t0:.4f} s into {dst} with order seed {args.order_seed}: "
          f"continue with: run --case {plan['case']} --out {dst}", file=sys.stderr)
    return 0


# ===================================================================================== report
def _figure(w_in, h_in, dpi):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w_in, h_in), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path, dpi):
    """PNG at ``path``, reduced to an adaptive 256-colour palette (Pillow, a matplotlib dependency):
    particle pictures are 2-3 times smaller so, with no visible change."""
    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    buf.seek(0)
    img = Image.open(buf).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    atomic_write_bytes(path, out.getvalue())
    kb = os.path.getsize(path) / 1024
    print(f"  {path} ({kb:.0f} kB)", file=sys.stderr)
    return path


def _probes(data):
    out = {}
    for path in sorted(glob.glob(os.path.join(data, "run", "probes", "*.csv"))):
        names, t, vals = read_probe_csv(path)
        out[os.path.splitext(os.path.basename(path))[0]] = {"t": t, **{n: vals[:, k] for k, n in enumerate(names)}}
    return out


def _load_snap(data, s):
    with np.load(os.path.join(data, s["file"])) as z:
        return {k: z[k] for k in z.files}


def inside_solids(geometry, snap, dx, skip=("piston",)) -> dict:
    """{body: (count, deepest [dx])} of the snapshot's particles inside each static body (the
    piston's polygon is its rest position, so it is skipped)."""
    bodies = [BodySpec(name, Polygon(np.asarray(v, float))) for name, v in geometry["bodies"].items()
              if name not in skip]
    depth, solid = penetration(np.c_[snap["x"], snap["z"]], None, bodies)
    out = {}
    for k, b in enumerate(bodies, start=1):
        inside = solid == k
        if inside.any():
            out[b.name] = (int(inside.sum()), float(depth[inside].max() / dx))
    return out


DECK_LAYER = 4  # [dx] the water layer over and under the deck counted by ``deck_water_extent``


def deck_water_extent(geometry, snap, dx, layer=DECK_LAYER) -> dict:
    """Fig. 5's description as lengths along the deck from its leading edge [m]: "over", how far
    the water on the deck's top reaches (the paper: "the wave over the deck arrives at the rear of
    the deck", at 3.39 s), and "under", how far its underside is wetted (at 3.15 s "a portion of
    the flow arrives at about the half of the lower zone of the deck"). Each is the start of the
    first bin 2 dx long, counted from the leading edge, with no particle of the snapshot within
    ``layer`` dx of that face, so spray farther along does not count; the deck's length where
    every bin holds water."""
    x0, x1, bottom, top = _deck_box(geometry)
    x, z = np.asarray(snap["x"], float), np.asarray(snap["z"], float)
    edges = np.arange(x0, x1 + 1e-12, 2.0 * dx)
    out = {}
    for side, band in (("over", (top, top + layer * dx)), ("under", (bottom - layer * dx, bottom))):
        sel = (z > band[0]) & (z < band[1]) & (x > x0) & (x < x1)
        counts, _ = np.histogram(x[sel], np.append(edges, x1))
        dry = np.flatnonzero(counts == 0)
        out[side] = float(edges[dry[0]] - x0) if len(dry) else float(x1 - x0)
    return out


def _deck_box(geometry) -> tuple:
    """(x0, x1, bottom, top) [m] of the deck's polygon."""
    v = np.asarray(geometry["bodies"]["deck"], float)
    return float(v[:, 0].min()), float(v[:, 0].max()), float(v[:, 1].min()), float(v[:, 1].max())


def deck_length(geometry) -> float:
    """The deck's length [m]."""
    x0, x1, _, _ = _deck_box(geometry)
    return x1 - x0


def deck_extents(data, summary) -> list:
    """``deck_water_extent`` at each Fig. 5 snapshot of a deck run: [{t, over, under}]."""
    return [{"t": s["t"], **deck_water_extent(summary["geometry"], _load_snap(data, s), summary["dx"])}
            for s in summary["snapshots"]]


def _inside_rows(data, summary) -> list:
    """Report rows: particles inside solids at each snapshot, and the largest count that the
    run's log.jsonl gives at an output (runs made since it records them)."""
    rows = []
    for s in summary["snapshots"]:
        found = inside_solids(summary["geometry"], _load_snap(data, s), summary["dx"])
        n = sum(c for c, _ in found.values())
        rows.append((f"particles inside solids at t = {s['t']:.3f} s (snapshot)",
                     f"{n}" + (" (" + ", ".join(f"{k}: {c}, deepest {d:.2f} dx" for k, (c, d) in found.items()) + ")"
                               if found else "")))
    log = os.path.join(data, "run", "log.jsonl")
    if os.path.exists(log):
        with open(log) as f:
            recs = [json.loads(line) for line in f if line.strip()]
        counted = [r for r in recs if "particles_inside_solids" in r]
        if counted:
            worst = max(counted, key=lambda r: r["particles_inside_solids"])
            rows.append(("particles inside solids at the outputs (log.jsonl): largest count",
                         f"{worst['particles_inside_solids']} at t = {worst['t']:.3f} s "
                         f"({sum(r['particles_inside_solids'] > 0 for r in counted)} of {len(counted)} outputs)"))
        rows += _compressibility_rows(recs)
        rows += _escaped_rows(recs)
    return rows


def _escaped_rows(recs) -> list:
    """Report row of the spray that left the flume through an open face and was retired
    (docs/design.md, "Spray that leaves the flume"): the last output's ``particles_escaped`` and
    ``mass_escaped`` of log.jsonl, with its share of the water (mass + mass_escaped), and the first
    output that had any; logs of runs made before they were recorded give no row."""
    have = [r for r in recs if "particles_escaped" in r and "mass_escaped" in r]
    if not have:
        return []
    last = have[-1]
    total = float(last.get("mass", 0.0)) + float(last["mass_escaped"])
    share = float(last["mass_escaped"]) / total if total > 0 else 0.0
    first = next((r for r in have if r["particles_escaped"] > 0), None)
    return [("spray that left the flume, retired (log.jsonl): at the last output",
             f"{last['particles_escaped']} particles, {last['mass_escaped']:.4g} kg/m ({share:.2g} of the water)"
             + (f", the first by t = {first['t']:.3f} s" if first else ""))]


def _compressibility_rows(recs) -> list:
    """Report rows of the weakly-compressible regime (docs/design.md, "Model"): the largest max |u| / c0
    and the largest shares of particles beyond 1 % and 5 % of the still water's hydrostatic density
    over the outputs of log.jsonl (runs made since it records them)."""
    rows = []
    mach = [r for r in recs if "mach_max" in r]
    if mach:
        worst = max(mach, key=lambda r: r["mach_max"])
        rows.append(("max |u| / c0 at the outputs (log.jsonl): largest", f"{worst['mach_max']:.3f} at t = {worst['t']:.3f} s"))
    for key, label in (("density_share_over_1pc", "1 %"), ("density_share_over_5pc", "5 %")):
        have = [r for r in recs if key in r]
        if have:
            worst = max(have, key=lambda r: r[key])
            rows.append((f"share of particles beyond {label} of the hydrostatic density (log.jsonl): largest",
                         f"{worst[key]:.3g} at t = {worst['t']:.3f} s"))
    return rows


def _draw_solids(ax, geometry, skip=("piston",), color="0.35"):
    from matplotlib.patches import Polygon as MPoly

    for name, v in geometry["bodies"].items():
        if name not in skip:
            ax.add_patch(MPoly(np.asarray(v), closed=True, facecolor=color, edgecolor="k", lw=0.5, zorder=4))
    if geometry.get("container"):
        v = np.asarray(geometry["container"])
        ax.plot(np.r_[v[:, 0], v[0, 0]], np.r_[v[:, 1], v[0, 1]], color="k", lw=1.5, zorder=4)


def _particles(ax, snap, field, bounds, dx, w_ax_in, cmap, vmin, vmax, quiver_n=0):
    """Squares of side dx coloured by ``field`` (rasterized); optional velocity arrows."""
    x0, x1, z0, z1 = bounds
    side_pt = dx * w_ax_in / (x1 - x0) * 72.0 + 0.4
    sc = ax.scatter(snap["x"], snap["z"], c=snap[field], s=side_pt**2, marker="s", linewidths=0, cmap=cmap, vmin=vmin,
                    vmax=vmax, rasterized=True)
    if quiver_n and snap["x"].size:
        cell = (x1 - x0) / quiver_n
        ij = np.stack([np.floor(snap["x"] / cell), np.floor(snap["z"] / cell)], axis=1).astype(np.int64)
        idx = np.unique(ij, axis=0, return_index=True)[1]
        u, w = snap["u"][idx], snap["w"][idx]
        q = ax.quiver(snap["x"][idx], snap["z"][idx], u, w, color="k", width=0.0012, scale_units="xy",
                      scale=max(float(np.nanpercentile(np.hypot(u, w), 99)), 1e-6) / (1.2 * cell), zorder=5)
        ref = float(f"{max(float(np.nanpercentile(np.hypot(u, w), 99)), 1e-6):.1g}")
        ax.quiverkey(q, 0.9, 1.03, ref, f"{ref:g} m/s", labelpos="E", coordinates="axes", fontproperties={"size": 7})
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_aspect("equal")
    return sc


def _field_figure(path, panels, bounds, geometry, dx, dpi, title, marks=()):
    """One or more stacked particle panels: panels = [(snap, field, label, cmap, vmin, vmax, quiver_n)]."""
    x0, x1, z0, z1 = bounds
    w_ax = 7.0
    h_ax = w_ax * (z1 - z0) / (x1 - x0)
    left, right, top, gap, bottom = 0.7, 1.2, 0.45, 0.45, 0.45
    fh = top + len(panels) * h_ax + (len(panels) - 1) * gap + bottom
    fw = left + w_ax + right
    fig = _figure(fw, fh, dpi)
    for k, (snap, field, label, cmap, vmin, vmax, qn) in enumerate(panels):
        yb = fh - top - (k + 1) * h_ax - k * gap
        ax = fig.add_axes((left / fw, yb / fh, w_ax / fw, h_ax / fh))
        cax = fig.add_axes(((left + w_ax + 0.15) / fw, yb / fh, 0.15 / fw, h_ax / fh))
        sc = _particles(ax, snap, field, bounds, dx, w_ax, cmap, vmin, vmax, qn)
        _draw_solids(ax, geometry)
        for (mx, mz) in marks:
            ax.plot(mx, mz, marker="o", ms=4, mfc="none", mec="m", mew=1.2, zorder=6)
        fig.colorbar(sc, cax=cax, label=label)
        cax.tick_params(labelsize=7)
        ax.tick_params(labelsize=7)
        ax.set_ylabel("z [m]", fontsize=8)
        if k == len(panels) - 1:
            ax.set_xlabel("x [m]", fontsize=8)
        ax.set_title(title if k == 0 else "", fontsize=9, loc="left")
    return _save(fig, path, dpi)


def _sym_limit(values, q=99.5):
    v = np.concatenate([np.abs(np.asarray(a, float)) for a in values]) if values else np.zeros(1)
    v = v[np.isfinite(v)]
    return float(np.percentile(v, q)) if v.size else 1.0


def _mark_times(ax, times, color="0.6"):
    for t in times:
        ax.axvline(t, color=color, lw=0.6, ls=":", zorder=1)


def report_deck(data, figs, summary, pr, dpi):
    files, rows = [], []
    geo, dx = summary["geometry"], summary["dx"]
    bounds = geo["figure_bounds"]
    win = summary["deck"]["window"]
    T = summary["deck"]["T"]
    snaps = [(s, _load_snap(data, s)) for s in summary["snapshots"]]
    umax = _sym_limit([d["u"] for _, d in snaps]) if snaps else 1.0
    for s, d in snaps:
        files.append(_field_figure(os.path.join(figs, f"deck_fig5_t{s['t']:.3f}.png"),
                                   [(d, "u", "u [m/s]", "RdBu_r", -umax, umax, 45)], bounds, geo, dx, dpi,
                                   f"horizontal deck, t = {s['t']:.3f} s: u and velocity ({s['particles']} particles, "
                                   f"dx = {dx * 1e3:.3g} mm)"))
    snap_t = [s["t"] for s, _ in snaps]
    # Fig. 6: rear-deck pressure
    t, p = pr["patch"]["t"], pr["patch"]["rear_deck"]
    pad = 0.02 * (win[1] - win[0])
    sel = (t >= win[0] - pad) & (t <= win[1] + pad)
    if sel.sum() < 2:
        sel = np.ones_like(t, bool)
    fig = _figure(6.4, 3.6, dpi)
    ax = fig.add_axes((0.12, 0.14, 0.84, 0.76))
    ax.plot(t[sel], p[sel], ".-", ms=3, color="C0", lw=1.2, label="SPH: mean p in the H_d square at the rear face")
    if not np.isfinite(p[sel]).any():
        ax.text(0.5, 0.5, "no fluid in the patch over this span", transform=ax.transAxes, ha="center", color="C3")
    pk = summary["deck"].get("rear_deck_peak")
    if pk:
        ax.plot(pk["t"], pk["p"], "o", color="C3")
        ax.annotate(f"peak {pk['p']:.0f} Pa\nat t = {pk['t']:.3f} s", (pk["t"], pk["p"]), xytext=(10, -25),
                    textcoords="offset points", fontsize=8, color="C3")
    ax.axvline(3.27, color="C2", lw=0.8, ls="--", label="paper: peak near t = 3.27 s")
    _mark_times(ax, snap_t)
    if sel.sum() >= 2:
        ax.set_xlim(t[sel][0], t[sel][-1])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("p [Pa]")
    ax.set_title("Fig. 6: pressure at the rear of the deck (dotted: Fig. 5 instants)", fontsize=9, loc="left")
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    files.append(_save(fig, os.path.join(figs, "deck_fig6_rear_pressure.png"), dpi))
    # vertical load
    ld = pr["loads"]
    fig = _figure(6.4, 3.4, dpi)
    ax = fig.add_axes((0.13, 0.15, 0.83, 0.75))
    ax.plot(ld["t"], ld["deck.Fz"], lw=1.0, color="C0", label="F_z on the deck")
    ax.axvspan(win[0], win[1], color="C1", alpha=0.12, label="Fig. 5-6 window")
    _mark_times(ax, snap_t)
    i = int(np.nanargmax(np.abs(ld["deck.Fz"]))) if np.isfinite(ld["deck.Fz"]).any() else None
    if i is not None:
        ax.plot(ld["t"][i], ld["deck.Fz"][i], "o", color="C3", ms=4)
        ax.annotate(f"{ld['deck.Fz'][i]:.0f} N/m at {ld['t'][i]:.3f} s", (ld["t"][i], ld["deck.Fz"][i]), xytext=(8, 0),
                    textcoords="offset points", fontsize=8, color="C3")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("F_z [N/m]")
    ax.set_title("vertical load on the deck (per metre of width; + up)", fontsize=9, loc="left")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    files.append(_save(fig, os.path.join(figs, "deck_vertical_load.png"), dpi))
    # front gauge spectrum
    g = pr["gauges"]
    tg, eta = g["t"], g["front"]
    ok = np.isfinite(eta)
    tg, eta = tg[ok], eta[ok]
    amp = np.abs(eta - eta[0])  # the first reading is the rest level
    start = tg[np.argmax(amp > 0.05 * amp.max())] if amp.max() > 0 else tg[0]
    if tg[-1] - start < T:
        start = tg[0]
    sel = tg >= start
    f, A = waves.spectrum(tg[sel], eta[sel] - eta[sel].mean())
    harm = None
    if tg[-1] - tg[0] >= T:
        harm = waves.harmonic_amplitudes(tg, eta, T, n_harmonics=4)
    fig = _figure(6.4, 5.0, dpi)
    ax = fig.add_axes((0.13, 0.58, 0.83, 0.36))
    ax.plot(g["t"], g["front"], lw=0.9, label=f"front gauge (x = {geo['gauges']['front']:.2f} m)")
    if "mid_flume" in g:
        ax.plot(g["t"], g["mid_flume"], lw=0.7, color="0.5", label=f"mid_flume (x = {geo['gauges']['mid_flume']:.2f} m)")
    ax.axvspan(start, tg[-1], color="C1", alpha=0.1, label="spectrum span")
    ax.set_xlabel("t [s]", fontsize=8)
    ax.set_ylabel("eta [m]", fontsize=8)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    ax.set_title(f"wave gauge in front of the deck; amplitude spectrum of the shaded span, mean removed "
                 f"(T = {T:g} s)", fontsize=8, loc="left")
    ax = fig.add_axes((0.13, 0.09, 0.83, 0.36))
    ax.semilogy(f[1:], np.maximum(A[1:], 1e-7), lw=1.0, color="C0")
    fmax = min(f[-1], 6.0 / T)
    ax.set_ylim(max(1e-6, 1e-4 * A[1:].max()), 2 * A[1:].max())
    for n in range(1, 6):
        if n / T <= fmax:
            ax.axvline(n / T, color="C3", lw=0.7, ls="--")
            ax.text(n / T, 0.97, f" {n}/T", transform=ax.get_xaxis_transform(), fontsize=7, color="C3", va="top")
    ax.set_xlim(0, fmax)
    ax.set_xlabel("f [Hz]", fontsize=8)
    ax.set_ylabel("amplitude [m]", fontsize=8)
    ax.grid(alpha=0.3)
    files.append(_save(fig, os.path.join(figs, "deck_front_spectrum.png"), dpi))
    for e in deck_extents(data, summary):
        rows.append((f"water along the deck from its leading edge at t = {e['t']:.3f} s (snapshot)",
                     f"over the top {e['over']:.3f} m, under it {e['under']:.3f} m (of {deck_length(geo):.3f} m)"))
    rows.append(("rear-deck pressure peak (Fig. 6 window)",
                 f"{pk['p']:.1f} Pa at t = {pk['t']:.3f} s (paper: near 3.27 s)" if pk else "n/a"))
    if i is not None:
        rows.append(("largest F_z (absolute) on the deck", f"{ld['deck.Fz'][i]:.1f} N/m at t = {ld['t'][i]:.3f} s"))
    rows.append(("front gauge: max eta, min eta", f"{np.max(eta):.4f} m, {np.min(eta):.4f} m"))
    if harm is not None:
        rows.append(("front gauge harmonics A1..A4 (last whole periods)", ", ".join(f"{a:.4f}" for a in harm) + " m"))
    return files, rows


def _goda(summary):
    from wsph.goda import goda_pressures

    bw = summary["breakwater"]
    top = max(v[1] for k, vs in summary["geometry"]["bodies"].items() if k.startswith("front_") for v in vs)
    return goda_pressures(bw["H"], bw["depth"], T=bw["T"], h_c=top - bw["depth"], rho=1000.0)


def _profiles(summary, pr, t_sel):
    """{face: (z, p_dyn)} at the probe row nearest t_sel, faces front_sea, front_chamber, rear."""
    geo = summary["geometry"]
    dp = pr["dynamic_pressure"]
    i = int(np.argmin(np.abs(dp["t"] - t_sel)))
    out = {}
    for face in ("front_sea_", "front_chamber_", "rear_"):
        names = sorted((n for n in geo["probes"] if n.startswith(face)), key=lambda n: geo["probes"][n][1])
        out[face.rstrip("_")] = (np.array([geo["probes"][n][1] for n in names]), np.array([dp[n][i] for n in names]))
    return out, float(dp["t"][i])


def _gaps(z, p, step):
    """NaN between points further apart than step (no line drawn across an opening)."""
    if z.size < 2:
        return z, p
    cut = np.flatnonzero(np.diff(z) > step) + 1
    return np.insert(z.astype(float), cut, np.nan), np.insert(p.astype(float), cut, np.nan)


def report_breakwater(data, figs, summary, pr, dpi):
    files, rows = [], []
    geo, dx, bw = summary["geometry"], summary["dx"], summary["breakwater"]
    depth = bw["depth"]
    gd = _goda(summary)
    pieces = sorted((k for k in geo["bodies"] if k.startswith("front_")), key=lambda k: int(k.split("_")[1]))
    z_top = max(v[1] for k in pieces for v in geo["bodies"][k])
    instants = [(key, lab) for key, lab in (("front_swl", "front-face SWL max"), ("rear_swl", "rear-wall SWL max"))
                if bw.get(key)]
    prof = {key: _profiles(summary, pr, bw[key]["t"]) for key, _ in instants}
    zg = np.linspace(0.0, z_top, 400)
    pg = gd.profile(zg - depth)
    # Fig. 10 as profiles: three panels
    fig = _figure(8.0, 4.4, dpi)
    titles = {"front_sea": "front wall, seaward face", "front_chamber": "front wall, chamber face", "rear": "rear wall"}
    axes = []
    for k, face in enumerate(("front_sea", "front_chamber", "rear")):
        ax = fig.add_axes((0.08 + k * 0.31, 0.12, 0.27, 0.78), sharey=axes[0] if axes else None)
        axes.append(ax)
        if face != "rear":
            for name in pieces:
                v = np.asarray(geo["bodies"][name])
                ax.axhspan(v[:, 1].min(), v[:, 1].max(), color="0.85", zorder=0)
        for j, (key, lab) in enumerate(instants):
            z, p = _gaps(*prof[key][0][face], 1.5 * dx)
            ax.plot(p, z, ".-", ms=2.5, lw=1.0, color=f"C{j}", label=f"SPH t = {prof[key][1]:.3f} s ({lab})")
        if face != "front_chamber":
            ax.plot(pg, zg, "k--", lw=1.0, label=f"Goda (plain), H = {bw['H']:g} m")
        ax.axhline(depth, color="C2", lw=0.6, ls=":")
        ax.axvline(0, color="0.5", lw=0.5)
        ax.set_title(titles[face], fontsize=9)
        ax.set_xlabel("dynamic pressure [Pa]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.set_ylim(0, z_top)
    axes[0].set_ylabel("z above the bed [m] (dotted: SWL)", fontsize=8)
    axes[0].legend(fontsize=6, loc="upper left")
    fig.suptitle("Fig. 10: dynamic pressure along the walls at the two instants (grey: solid parts)", fontsize=9)
    files.append(_save(fig, os.path.join(figs, "breakwater_fig10_profiles.png"), dpi))
    # Fig. 10 as the paper draws it: pressure offset from each face, positive on the wetted (external) side
    xs = min(v[0] for k in pieces for v in geo["bodies"][k])
    xr = max(v[0] for k in pieces for v in geo["bodies"][k])
    xw = bw["x_rear"]
    allp = np.concatenate([prof[k][0][f][1] for k, _ in instants for f in prof[k][0]] or [np.zeros(1)])
    allp = np.abs(allp[np.isfinite(allp)])
    pref = max(gd.p1, float(np.percentile(allp, 90)) if allp.size else 0.0, 1.0)  # robust: spikes may stick out
    scale = 0.3 * (xw - xr) / pref  # m per Pa
    if instants:
        left_ext = max([gd.p1] + [float(np.nanmax(np.r_[0.0, prof[k][0]["front_sea"][1]])) for k, _ in instants])
        xlo, xhi = xs - scale * left_ext - 0.05, xw + 0.06
        zhi = z_top + 0.05
        w_ax = 4.6
        h_ax = w_ax * zhi / (xhi - xlo)
        fw, fh = 0.5 + len(instants) * (w_ax + 0.4), h_ax + 1.0
        fig = _figure(fw, fh, dpi)
        bar = 10 ** math.floor(math.log10(pref))
        bar = bar * (5 if 5 * bar <= pref else 2 if 2 * bar <= pref else 1)
        for j, (key, lab) in enumerate(instants):
            ax = fig.add_axes(((0.5 + j * (w_ax + 0.4)) / fw, 0.55 / fh, w_ax / fw, h_ax / fh))
            _draw_solids(ax, geo)
            ax.fill_betweenx([0, zhi], xw, xw + 0.03, color="0.35", zorder=4)
            for face, x0, sgn, col in (("front_sea", xs, -1, "C0"), ("front_chamber", xr, 1, "C1"), ("rear", xw, -1, "C3")):
                z, p = _gaps(*prof[key][0][face], 1.5 * dx)
                ax.plot(x0 + sgn * scale * p, z, ".-", ms=2, lw=1.0, color=col, zorder=5)
                ax.fill_betweenx(z, x0, x0 + sgn * scale * p, color=col, alpha=0.25, lw=0, zorder=3)
            ax.plot(xs - scale * pg, zg, "k--", lw=0.9, label="Goda (plain)", zorder=5)
            ax.plot(xw - scale * pg, zg, "k--", lw=0.9, zorder=5)
            ax.axhline(depth, color="C2", lw=0.6, ls=":")
            ax.plot([xlo + 0.03, xlo + 0.03 + scale * bar], [zhi - 0.08] * 2, "k-", lw=2)
            ax.text(xlo + 0.03 + 0.5 * scale * bar, zhi - 0.07, f"{bar:g} Pa", ha="center", va="bottom", fontsize=7)
            ax.set_xlim(xlo, xhi)
            ax.set_ylim(0, zhi)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
            ax.set_xlabel("x [m]", fontsize=8)
            ax.set_title(f"t = {prof[key][1]:.3f} s ({lab})", fontsize=8)
            if j == 0:
                ax.set_ylabel("z [m]", fontsize=8)
                ax.legend(fontsize=7, loc="lower left")
        fig.suptitle("Fig. 10: dynamic pressure drawn from each wall face (+ on the wetted side, - into the wall)",
                     fontsize=9)
        files.append(_save(fig, os.path.join(figs, "breakwater_fig10_diagram.png"), dpi))
    # Figs. 8-9: pressure and horizontal velocity fields
    bounds = geo["figure_bounds"]
    snaps = {r: (s, _load_snap(data, s)) for s in summary["snapshots"] for r in s["role"].split(",") if r}
    pmax_f = 1000.0 * 9.81 * (depth + bw["H"])
    umax = _sym_limit([d["u"] for _, d in snaps.values()]) if snaps else 1.0
    for role, fig_no, key in (("front", 8, "front_swl"), ("rear", 9, "rear_swl")):
        if role not in snaps:
            continue
        s, d = snaps[role]
        mark = [tuple(geo["probes"][bw[key]["probe"]])]
        files.append(_field_figure(
            os.path.join(figs, f"breakwater_fig{fig_no}_{role}.png"),
            [(d, "p", "p [Pa]", "viridis", 0.0, pmax_f, 0), (d, "u", "u [m/s]", "RdBu_r", -umax, umax, 0)],
            bounds, geo, dx, dpi,
            f"Fig. {fig_no}: t = {s['t']:.3f} s (max SWL dynamic pressure on the "
            f"{'front face' if role == 'front' else 'rear wall'} "
            f"at {bw[key]['t']:.3f} s, o): a) p, b) u", marks=mark))
    # loads on the wall pieces, and the rear wall from its probes
    ld, dp = pr["loads"], pr["dynamic_pressure"]
    win = bw["window"]
    fig = _figure(6.6, 5.2, dpi)
    ax = fig.add_axes((0.12, 0.56, 0.84, 0.37))
    tot = 0
    for k, name in enumerate(pieces):
        v = np.asarray(geo["bodies"][name])
        ax.plot(ld["t"], ld[f"{name}.Fx"], lw=0.8, label=f"{name} (z {v[:, 1].min():.3f}-{v[:, 1].max():.3f} m)")
        tot = tot + ld[f"{name}.Fx"]
    ax.plot(ld["t"], tot, "k", lw=1.0, label="front wall, total")
    ax.set_ylabel("F_x [N/m]", fontsize=8)
    ax.set_title("horizontal loads on the front-wall pieces (+ shoreward)", fontsize=9, loc="left")
    ax.legend(fontsize=6, ncol=2)
    ax2 = fig.add_axes((0.12, 0.08, 0.84, 0.37), sharex=ax)
    rear = sorted((n for n in geo["probes"] if n.startswith("rear_")), key=lambda n: geo["probes"][n][1])
    fr = sum(np.nan_to_num(dp[n]) for n in rear) * dx
    ax2.plot(dp["t"], fr, color="C3", lw=1.0, label="rear wall: sum of p_dyn dz over its probes")
    fg = gd.horizontal_force()
    ax2.axhline(fg, color="k", ls="--", lw=0.8, label=f"Goda (plain) force {fg:.0f} N/m")
    ax2.set_xlabel("t [s]", fontsize=8)
    ax2.set_ylabel("F_x [N/m]", fontsize=8)
    ax2.legend(fontsize=7)
    for a in (ax, ax2):
        a.axvspan(win[0], win[1], color="C1", alpha=0.12)
        _mark_times(a, [bw[k]["t"] for k, _ in instants])
        a.grid(alpha=0.3)
        a.tick_params(labelsize=7)
    files.append(_save(fig, os.path.join(figs, "breakwater_loads.png"), dpi))
    # gauges, to check the window
    g = pr["gauges"]
    fig = _figure(6.6, 3.0, dpi)
    ax = fig.add_axes((0.1, 0.16, 0.87, 0.72))
    for name in ("offshore", "front", "chamber"):
        if name in g:
            ax.plot(g["t"], g[name], lw=0.8, label=f"{name} (x = {geo['gauges'][name]:.2f} m)")
    ax.axvspan(win[0], win[1], color="C1", alpha=0.12, label="analysis window W")
    ax.axvline(bw["t_arrival"], color="C1", lw=0.8)
    _mark_times(ax, [bw[k]["t"] for k, _ in instants], color="k")
    ax.set_xlabel("t [s]", fontsize=8)
    ax.set_ylabel("eta [m]", fontsize=8)
    ax.legend(fontsize=6, ncol=2, loc="upper left")
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=7)
    ax.set_title(f"wave gauges; t_a = ramp + x_front / c_g = {bw['t_arrival']:.2f} s", fontsize=9, loc="left")
    files.append(_save(fig, os.path.join(figs, "breakwater_gauges.png"), dpi))
    for key, lab in (("front_swl", "front (seaward) face"), ("chamber_swl", "front wall, chamber face"),
                     ("rear_swl", "rear wall")):
        v = bw.get(key)
        sm = (v or {}).get("smoothed_5")
        rows.append((f"max SWL dynamic pressure, {lab} (probe {v['probe']}, z = {v['z']:.4f} m)" if v else f"SWL, {lab}",
                     (f"{v['p_dyn']:.1f} Pa at t = {v['t']:.3f} s" if v else "n/a")
                     + (f" (5-sample running mean: {sm['p_dyn']:.1f} Pa at {sm['t']:.3f} s)" if sm else "")))
    rows.append(("Goda (plain): p1 at SWL, p2 at bed, eta*", f"{gd.p1:.1f} Pa, {gd.p2:.1f} Pa, {gd.eta_star:.3f} m"))
    rows.append(("analysis window W (t_a)", f"[{win[0]:.3f}, {win[1]:.3f}] s (t_a = {bw['t_arrival']:.3f} s, "
                                            f"c_g = {bw['cg']:.3f} m/s)"))
    return files, rows


def _within(path, folder) -> bool:
    """Whether ``path`` lies inside ``folder``."""
    return os.path.commonpath([os.path.abspath(path), os.path.abspath(folder)]) == os.path.abspath(folder)


def figures_folder(data, figures=None) -> str:
    """Where ``report`` draws a run's figures: ``figures`` if given, else ``DATA/figures``, beside
    the run (so a report of a new run never overwrites the published ones in docs/figures)."""
    return os.path.abspath(figures) if figures else os.path.join(os.path.abspath(data), "figures")


def cmd_report(args) -> int:
    data = os.path.abspath(args.data)
    with open(os.path.join(data, "summary.json")) as f:
        summary = json.load(f)
    if summary["case"] != args.case:
        raise wsph.InputError(f"{data} holds a {summary['case']} run, not {args.case}")
    figures = figures_folder(data, args.figures)
    os.makedirs(figures, exist_ok=True)
    pr = _probes(data)
    print(f"figures of {data}:", file=sys.stderr)
    fn = report_deck if args.case == "deck" else report_breakwater
    files, rows = fn(data, figures, summary, pr, args.dpi)
    head = [("device", f"{summary.get('device_name')} ({summary.get('device')}, warp {summary.get('warp')})"),
            ("particles, dx", f"{summary['particles']}, {summary['dx'] * 1e3:.4g} mm (c0 = {summary['c0']:.3g} m/s)"),
            ("simulated, steps, wall", f"{summary.get('t', 0):.3f} s, {summary.get('steps')}, "
                                       f"{summary.get('wall_s', 0):.0f} s in {len(summary.get('sessions', []))} session(s)"),
            ("complete", str(summary.get("complete")) + (f" (error: {summary['error']})" if summary.get("error") else ""))]
    sets = " ".join(f"--set {k}={v}" for k, v in summary.get("sets", {}).items()) or "(scene defaults)"
    md = [f"# {summary['case']}: {os.path.basename(summary['scene'])} {sets}", "", "| quantity | value |", "|---|---|"]
    md += [f"| {k} | {v} |" for k, v in head + rows + _inside_rows(data, summary)]
    md += ["", "Figures:", ""] + [f"* `{os.path.relpath(p, data) if _within(p, data) else p}`" for p in files]
    if summary["snapshots"]:
        md += ["", "Snapshots: " + ", ".join(
            f"t = {s['t']:.3f} s ({s['particles']} particles{', ' + s['role'] if s.get('role') else ''})"
            for s in summary["snapshots"])]
    text = "\n".join(md) + "\n"
    with open(os.path.join(data, "report.md"), "w") as f:
        f.write(text)
    print(text)
    return 0


# ===================================================================================== spread
STATISTICS = ("peak", "smoothed_5", "smoothed_T20", "impulse")


def spread_of(values) -> dict:
    """{values, mean, spread} of one statistic over runs: spread = (max - min) / |mean|."""
    v = np.asarray(values, float)
    m = float(v.mean())
    return {"values": v.tolist(), "mean": m, "spread": float((v.max() - v.min()) / abs(m)) if m else float("inf")}


def spread_table(runs: list) -> dict:
    """{quantity: {statistic: ``spread_of``}} over runs of one case (each a ``case_statistics``
    dict)."""
    return {q: {st: spread_of([r[q][st] for r in runs]) for st in STATISTICS + ("t_peak",)}
            for q in sorted(set.intersection(*(set(r) for r in runs)))}


def deck_arrivals(data: list, summaries: list) -> dict | None:
    """{values, spread_over_T}: the instant the water first reaches the rear-deck square in the
    Fig. 6 window (``first_wet``) for each deck run of ``data`` (run folders, with their
    ``summaries``), and their range over the period; None if the square stays dry in one of them."""
    values, period = [], None
    for d, summary in zip(data, summaries):
        names, t, vals = read_probe_csv(os.path.join(d, "run", "probes", "patch.csv"))
        values.append(first_wet(t, vals[:, names.index("rear_deck")], summary["deck"]["window"]))
        period = float(summary["deck"]["T"])
    if any(v is None for v in values):
        return None
    return {"values": values, "spread_over_T": (max(values) - min(values)) / period}


def extent_spread(data: list, summaries: list) -> list:
    """[{t, over: {values, range}, under: {values, range}}]: ``deck_water_extent`` at each Fig. 5
    instant the deck runs of ``data`` share, each run's value and their range [m] (spread over
    the deck's length is range / length)."""
    per = [{round(e["t"], 6): e for e in deck_extents(d, s)} for d, s in zip(data, summaries)]
    out = []
    for t in sorted(set.intersection(*(set(p) for p in per))):
        row = {"t": t}
        for side in ("over", "under"):
            v = [p[t][side] for p in per]
            row[side] = {"values": v, "range": max(v) - min(v)}
        out.append(row)
    return out


def profile_spread(data: list, summaries: list) -> dict:
    """{face: {statistic: {values, mean, spread, probe_spread_median}, goda_away_mean}} over
    breakwater runs (run folders ``data`` with their ``summaries``): for each of
    ``PROFILE_STATISTICS`` the mean over the probes away from the openings
    (``profile_statistics``) in each run with its ``spread_of``, and the median over the face's
    probes of each probe's own spread."""
    runs = [profile_statistics(d, summary) for d, summary in zip(data, summaries)]
    out = {}
    for face in sorted(set.intersection(*(set(r) for r in runs))):
        out[face] = {"goda_away_mean": runs[0][face]["goda_away_mean"]}
        for st in PROFILE_STATISTICS:
            per = np.array([r[face][st] for r in runs], float)
            mp = per.mean(axis=0)
            ok = np.isfinite(per).all(axis=0) & (np.abs(mp) > 0)
            out[face][st] = {**spread_of([r[face][st + "_away_mean"] for r in runs]),
                             "probe_spread_median": float(np.median((per.max(axis=0) - per.min(axis=0))[ok] / np.abs(mp[ok])))
                             if ok.any() else None}
    return out


def cmd_spread(args) -> int:
    summaries = []
    for d in args.data:
        with open(os.path.join(d, "summary.json")) as f:
            summaries.append(json.load(f))
    cases = {s["case"] for s in summaries}
    if len(cases) != 1 or len(summaries) < 2:
        raise wsph.InputError(f"spread needs two or more runs of one case, got {len(summaries)} of {sorted(cases)}")
    # a run kept without its probe CSVs (docs/results/) gives the statistics its summary recorded
    full = [os.path.isdir(os.path.join(d, "run", "probes")) for d in args.data]
    runs = [case_statistics(d, s) if f else s["statistics"] for d, s, f in zip(args.data, summaries, full)]
    table = spread_table(runs)
    arrivals = deck_arrivals(args.data, summaries) if "deck" in cases and all(full) else None
    profiles = profile_spread(args.data, summaries) if "breakwater" in cases and all(full) else None
    extents = extent_spread(args.data, summaries) if "deck" in cases and all(
        os.path.exists(os.path.join(d, s["file"])) for d, sm in zip(args.data, summaries) for s in sm["snapshots"]) else None
    lines = [f"| quantity | {' | '.join(STATISTICS)} | t_peak [s] |", "|---" * (len(STATISTICS) + 2) + "|"]
    for q, row in table.items():
        cells = [f"{row[st]['mean']:.4g} ({100 * row[st]['spread']:.1f} %)" for st in STATISTICS]
        lines.append(f"| {q} | {' | '.join(cells)} | {', '.join(f'{x:.3f}' for x in row['t_peak']['values'])} |")
    print(f"{len(runs)} runs of the {cases.pop()}: mean (spread = (max - min) / mean)")
    print("\n".join(lines))
    if arrivals:
        print(f"\nwater first in the rear-deck square: {', '.join(f'{x:.3f}' for x in arrivals['values'])} s "
              f"(range {100 * arrivals['spread_over_T']:.1f} % of T; the paper's pressure peak: close to 3.27 s)")
    if extents:
        length = deck_length(summaries[0]["geometry"])
        print(f"\nFig. 5: water along the deck from its leading edge [m] over its top and under it "
              f"(range over the runs; the deck is {length:.3f} m long)")
        print("| t [s] | over the top | under it |\n|---|---|---|")
        for e in extents:
            cells = [f"{', '.join(f'{x:.3f}' for x in e[s]['values'])} ({e[s]['range']:.3f})" for s in ("over", "under")]
            print(f"| {e['t']:.3f} | {' | '.join(cells)} |")
    if profiles:
        print("\nFig. 10 profiles: each statistic's mean over the probes away from the openings (spread; the "
              "median of each probe's own spread), and plain Goda's pressure over the same probes")
        print(f"| face | {' | '.join(PROFILE_STATISTICS)} | Goda [Pa] |\n" + "|---" * (len(PROFILE_STATISTICS) + 2) + "|")
        for face, row in profiles.items():
            cells = [f"{row[st]['mean']:.4g} ({100 * row[st]['spread']:.1f} %; {100 * row[st]['probe_spread_median']:.0f} %)"
                     for st in PROFILE_STATISTICS]
            goda = row["goda_away_mean"]
            print(f"| {face} | {' | '.join(cells)} | {'' if goda is None else f'{goda:.4g}'} |")
    if args.out:
        atomic_write_json(args.out, {"runs": [os.path.abspath(d) for d in args.data], "table": table,
                                     **({"rear_deck_first_water": arrivals} if arrivals else {}),
                                     **({"deck_water_extent": extents} if extents else {}),
                                     **({"profiles": profiles} if profiles else {})})
    return 0


# ===================================================================================== main
def _parser():
    p = argparse.ArgumentParser(prog="python -m tools.validation.paper_cases", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a case (warp + numpy only)")
    r.add_argument("--case", choices=sorted(SCENES), required=True)
    r.add_argument("--device", default=None, help="cpu | cuda | cuda:N (default: cuda when present)")
    r.add_argument("--out", required=True, help="output folder (run folder in OUT/run)")
    r.add_argument("--set", action="append", metavar="NAME=VALUE", help="scene parameter (repeatable)")
    r.add_argument("--numerics", action="append", default=[], metavar="NAME=VALUE",
                   help="a Numerics option after the scene's own (cfl_acoustic=1.5, say; repeatable)")
    r.add_argument("--t-end", type=float, default=None,
                   help="simulated end [s] (deck: the scene's, 3.6; breakwater: the end of the window)")
    r.add_argument("--snapshots", default=None, help="deck: comma-separated snapshot times [s] (default: the scene's)")
    r.add_argument("--snap-every", type=float, default=0.01, help="breakwater: snapshot interval in the window [s]")
    r.add_argument("--margin", type=float, default=0.25, help="breakwater: window margin [periods]")
    r.add_argument("--segment", type=float, default=0.1, help="simulated span between checkpoints [s]")
    r.add_argument("--wall-limit", type=float, default=None, help="stop (resumably, exit 75) after this wall time [s]")
    r.add_argument("--pause-at", type=float, default=None, metavar="T",
                   help="stop (resumably, exit 75) at simulated time T [s], with a checkpoint there (to branch)")
    r.add_argument("--checkpoint-wall", type=float, default=120.0, help="checkpoint at least this often [s wall]")
    r.add_argument("--fresh", action="store_true", help="start over even if OUT holds a run")
    r.add_argument("--order-seed", type=int, default=None,
                   help="shuffle the particles' order in memory (another summation order, same physics)")
    r.add_argument("--silent", action="store_true", help="no line per output time")
    r.add_argument("--verbose", action="store_true", help="warp's messages (module loads)")
    q = sub.add_parser("report", help="figures and key numbers (matplotlib)")
    q.add_argument("--case", choices=sorted(SCENES), required=True)
    q.add_argument("--data", required=True, help="the --out folder of run")
    q.add_argument("--figures", default=None,
                   help="folder of the figures (default DATA/figures: a run's report never overwrites the "
                        "published figures in docs/figures unless told to)")
    q.add_argument("--dpi", type=int, default=110)
    b = sub.add_parser("branch", help="copy a run at its newest checkpoint with its particles in another order")
    b.add_argument("source", help="the --out folder of run")
    b.add_argument("--out", required=True, help="the new folder (then: run --case CASE --out NEW)")
    b.add_argument("--order-seed", type=int, required=True, help="the new order's seed")
    b.add_argument("--at", type=float, default=None, metavar="T",
                   help="refuse unless the newest checkpoint is at simulated time T [s]")
    d = sub.add_parser("spread", help="the spread of each statistic over runs of one case (e.g. order seeds)")
    d.add_argument("data", nargs="+", help="--out folders of run")
    d.add_argument("--out", default=None, help="write the table as json")
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        return {"run": cmd_run, "report": cmd_report, "spread": cmd_spread, "branch": cmd_branch}[args.command](args)
    except wsph.InputError as e:
        print(f"paper_cases: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
