"""Validation of the wall model against hydrostatics, a dam break and piston and flap wave generation.

    python -m tools.validation.validate run    [--device cuda] [--size full|ci] [--out runs/validation] [--only still,dam,impact,sensors,turned,flume,flap,wall,absorption,irregular]
    python -m tools.validation.validate report [--out runs/validation]

``run`` simulates (needs only warp, numpy and wsph: it runs on the GPU machine) and
writes ``results.json``; ``report`` (matplotlib) turns it into ``report.md`` with one
PNG per comparison. ``make validate`` does both on the default device.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np

import warp as wp

import wsph
from scenes.dam_break import runup, surge_front
from tools import REPO
from tools.validation.report import MM_T, MM_Z
from tools.options import numerics_options
from tools.validation.wall_impact import (LOBOVSKY_SENSORS, band_statistics, impact_reference, impact_sph_reference,
                                          impact_statistics, lobovsky_bands)
from wsph import waves
from wsph.numerics import FLUME_ALPHA, GHOST_VELOCITIES
from wsph.simulation import Simulation

SCENES = os.path.join(REPO, "scenes")
USE_GRAPH = True  # --no-graph: plain launches on CUDA

#: the dam break goes on past the Martin & Moyce span (T <= 3.4) to this T = t sqrt(2 g / a): the
#: surge reaches the far wall (6 a) at about T = 4.3, runs up it and falls back
DAM_IMPACT_END = 10.0

#: the validation's cases, in the order ``run`` runs them (``--only`` picks a subset)
CASES = "still,wall,dam,turned,impact,sensors,flume,flap,absorption,irregular"

SIZES = {
    "full": dict(tank_dx=0.01, tank_dx_finer=0.005, dam_n=60, flume_dx=0.01, flume_L=8.0, wall_s=0.02, impact_n=80, sensors_n=80,
                 absorption_periods=20, irregular_waves=200),
    "mid": dict(tank_dx=0.015, tank_dx_finer=None, dam_n=40, flume_dx=0.015, flume_L=7.0, wall_s=0.04, impact_n=40, sensors_n=40,
                absorption_periods=20, irregular_waves=100),
    "ci": dict(tank_dx=0.02, tank_dx_finer=None, dam_n=20, flume_dx=0.02, flume_L=5.0, wall_s=0.08, impact_n=20, sensors_n=20,
               absorption_periods=10, irregular_waves=20),
    "smoke": dict(tank_dx=0.03, tank_dx_finer=None, dam_n=10, flume_dx=0.03, flume_L=3.0, wall_s=0.12, impact_n=10, sensors_n=10,
                  absorption_periods=5, irregular_waves=10),
}
# absorption and irregular run at the size's flume_dx: their rows are the flume's, with a damping
# zone (tools/validation/absorption.py, tools/validation/irregular_sea.py)
# The still tank is gated at the flume's dx (H/dx = 30 in both): the walls are checked at the
# resolution the waves are validated at. tank_dx_finer (H/dx = 60) is run and shown, not gated:
# there single particles rearrange by the lattice mechanism of docs/known-issues.md ("Still tank: the
# square lattice rearranges at fine resolution").


def case_scene(script, numerics, **params):
    """The scene ``scenes/<script>`` built with ``params``, then ``numerics`` (``--numerics``) set."""
    sc = wsph.load_scene(os.path.join(SCENES, script), **params)
    if numerics:
        sc.set_numerics(**numerics)
    return sc


# -- still tank ------------------------------------------------------------------------------
def still_tank(device, size, diffusion, dx=None, gated=True, history_every=0.25, t_end=None, length=0.5,
               numerics=None, depth=0.3):
    """The still tank (L = ``length``, water H = ``depth`` deep) over 20 sqrt(H/g) unless ``t_end``; ``numerics``:
    Numerics overrides. ``history`` holds (t, max |z - z0| / dx, max speed, its row from the bed,
    its column from the nearer side wall) every ``history_every`` seconds."""
    dx = dx or SIZES[size]["tank_dx"]
    H, g, L = depth, 9.81, length
    t_end = t_end or round(20 * math.sqrt(H / g), 3)
    sc = case_scene("still_tank.py", numerics, dx=dx, L=L, H=H, diffusion=diffusion, t_end=t_end)
    sim = Simulation(sc, device=device)
    d0 = sim.fluid()
    x0, z0 = d0["x"].copy(), d0["z"].copy()
    rows = np.round(z0 / dx - 0.5).astype(int)
    cols = np.minimum(np.round(x0 / dx - 0.5), np.round((L - x0) / dx - 0.5)).astype(int)
    wall = time.time()
    history = []
    for t in np.append(np.arange(history_every, t_end - 1e-9, history_every), t_end):
        sim.run(t_end=float(t))
        d = sim.fluid()
        k = int(np.argmax(np.abs(d["z"] - z0)))
        history.append((float(t), float(abs(d["z"][k] - z0[k]) / dx), float(np.hypot(d["u"], d["w"]).max()),
                        int(rows[k]), int(cols[k])))
    wall = time.time() - wall
    pr = sim.probes()["pressure"]
    t, pb = pr["t"], pr["bottom"]
    late = t >= 0.8 * t[-1]
    dz = d["z"] - z0
    interior = (d["x"] > 4 * dx) & (d["x"] < L - 4 * dx)
    k = int(np.argmax(np.abs(dz)))
    row_means = [float(dz[interior & (rows == r)].mean() / dx) for r in np.unique(rows[interior])]
    deep = interior & (z0 < H - 8 * dx)
    return {
        "case": "still_tank", "diffusion": diffusion, "dx": dx, "length": L, "numerics": dict(numerics or {}),
        "gated": gated, "history": history,
        "particles": sim.solver.n, "t_end": float(t[-1]),
        "steps": sim.solver.step_count, "wall_s": wall, "device": wp.get_device(device).name,
        "t": t.tolist(), "p_bottom": pb.tolist(), "rho0gH": 1000 * g * H,
        "p_bottom_late_mean": float(pb[late].mean()), "p_bottom_error": float(pb[late].mean() / (1000 * g * H) - 1),
        "max_abs_dz_over_dx": float(np.abs(dz).max() / dx), "max_row": int(rows[k]), "max_col_from_wall": int(cols[k]),
        "max_abs_dx_over_dx": float(np.abs(d["x"] - x0).max() / dx),
        "max_abs_dz_interior_over_dx": float(np.abs(dz[interior]).max() / dx),
        "max_abs_row_drift_over_dx": float(np.max(np.abs(row_means))),
        # None in a tank shallower than 2R (8 dx): no water that deep
        "max_abs_dz_below_2R_over_dx": float(np.abs(dz[deep]).max() / dx) if deep.any() else None,
        "mean_dz_over_dx": float(dz.mean() / dx),
        "inside_solids": sim.particles_inside_solids(),
    }


# -- thin wall (multi-node) ------------------------------------------------------------------------
def thin_wall(device, size, ghosts, dx_per_s, numerics=None):
    """Wall of thickness s on the bed, water 0.30 m / 0.20 m: multi-node at s/4 or classical at s/8."""
    s = SIZES[size]["wall_s"]
    dx = s / dx_per_s
    rg, h1, h2 = 1000 * 9.81, 0.30, 0.20
    sc = case_scene("thin_wall_tank.py", numerics, s=s, dx=dx, ghosts=ghosts, t_end=3.0, output_every=1.0)
    sim = Simulation(sc, device=device, use_graph=USE_GRAPH)
    wall = time.time()
    sim.run()
    wall = time.time() - wall
    pr = sim.probes()
    t = pr["pressure"]["t"]
    late = t >= 0.7 * t[-1]
    p = {k: float(v[late].mean()) for k, v in pr["pressure"].items() if k != "t"}
    fx = float(pr["loads"]["wall.Fx"][late].mean())
    eta = {k: float(np.abs(v - v[0]).max()) for k, v in pr["gauges"].items() if k != "t"}
    return {
        "case": "thin_wall", "ghosts": ghosts, "s": s, "dx": dx, "particles": sim.solver.n,
        "ghost_particles": sim.solver.solids.n_ghosts, "steps": sim.solver.step_count, "wall_s": wall,
        "device": wp.get_device(device).name, "pressures": p,
        "errors": {"left_bottom": p["left_bottom"] / (rg * h1) - 1, "right_bottom": p["right_bottom"] / (rg * h2) - 1,
                   "wall_left_0.25h1": p["wall_left_0.25h1"] / (rg * h1 * 0.75) - 1,
                   "wall_right_0.25h2": p["wall_right_0.25h2"] / (rg * h2 * 0.75) - 1},
        "Fx": fx, "Fx_expected": rg * (h1**2 - h2**2) / 2, "Fx_error": fx / (rg * (h1**2 - h2**2) / 2) - 1,
        "level_change_over_dx": {k: v / dx for k, v in eta.items()}, "inside_solids": sim.particles_inside_solids(),
        "unserved_pairs": sim.solver.diagnostics()["unserved_ghost_pairs"],
    }


# -- dam break ---------------------------------------------------------------------------------
def dam_break(device, size, numerics=None):
    n = SIZES[size]["dam_n"]
    a = 0.1
    sc = case_scene("dam_break.py", numerics, a=a, n=n)
    sim = Simulation(sc, device=device)
    dx = a / n
    scale = math.sqrt(2 * 9.81 / a)
    Ts, Zs, inside = [], [], 0
    # after Martin & Moyce's span (T <= 3.4) the surge hits the far wall (Z = 6 at about T = 4.3),
    # runs up it and falls back: every 0.1 T to T = DAM_IMPACT_END, the particles inside or through
    # a wall (a particle more than R through one stops the run with its id and place) and the run-up
    impact = {"T": [], "runup": [], "inside": []}
    wall = time.time()
    for k in range(1, int(round(DAM_IMPACT_END * 10)) + 1):
        T = 0.1 * k
        sim.solver.advance_to(T / scale)
        d = sim.fluid()
        n_in = sim.particles_inside_solids(fluid=d)  # inside a solid or through a wall
        if k < 35:
            Ts.append(T)
            Zs.append(surge_front(d, dx, a))
            inside = max(inside, n_in)
        else:
            impact["T"].append(T)
            impact["runup"].append(runup(d, dx, a))
            impact["inside"].append(n_in)
    wall = time.time() - wall
    Ts, Zs = np.array(Ts), np.array(Zs)
    T_sim = np.interp(MM_Z, Zs, Ts)
    use = np.array(MM_Z) >= 1.44
    shift = float(np.mean(np.array(MM_T)[use] - T_sim[use]))
    err = (T_sim[use] + shift - np.array(MM_T)[use]) / np.array(MM_T)[use]
    return {
        "case": "dam_break", "n": n, "dx": dx, "particles": sim.solver.n, "steps": sim.solver.step_count,
        "wall_s": wall, "device": wp.get_device(device).name, "T": Ts.tolist(), "Z": Zs.tolist(),
        "T_sim_at_MM_Z": T_sim.tolist(), "time_shift": shift, "max_rel_error_T": float(np.abs(err).max()),
        "errors": err.tolist(), "inside_solids": inside,
        "impact": impact, "impact_inside_solids": int(max(impact["inside"])),
        "runup_max": float(max(impact["runup"])), "tank_height": float(sc.params["tank_height"]),
    }


# -- dam break against a wall with pressure sensors (tools/validation/wall_impact.py) ------------
def _sensors_run(sc, device, sensors):
    """Run a ``scenes/dam_break_wall.py`` scene to its end: particles inside solids or through a
    wall every 0.1 sqrt(H/g), and at each sensor the wall probe (MLS), the wall estimate and the
    water beside it as p / (rho g H) against t sqrt(g/H)."""
    sim = Simulation(sc, device=device, use_graph=USE_GRAPH)
    H, g, rho0 = sc.params["n"] * sc.dx, sim.numerics.gravity, sim.numerics.rho0  # (dx = H / n)
    inside = []
    wall = time.time()
    k = 0
    while sim.solver.t < sc.t_end - 1e-9:
        k += 1
        sim.run(t_end=min(sc.t_end, 0.1 * k * math.sqrt(H / g)))
        inside.append(sim.particles_inside_solids())
    wall = time.time() - wall
    pr = sim.probes()
    scale = rho0 * g * H
    series = {s: {"probe": np.nan_to_num(pr["pressure"][s] / scale).tolist(),
                  "wall_probe": np.nan_to_num(pr["pressure"][f"{s}_wall"] / scale).tolist(),
                  "water": np.nan_to_num(pr["patch"][f"{s}_water"] / scale).tolist()} for s in sensors}
    return {"n": sc.params["n"], "H": H, "dx": sc.dx, "particles": sim.solver.n, "steps": sim.solver.step_count,
            "wall_s": wall, "device": wp.get_device(device).name, "c0": sim.numerics.c0,
            "density_band": sc.density_band, "t": (pr["pressure"]["t"] * math.sqrt(g / H)).tolist(),
            "inside": inside, "inside_solids": int(max(inside))}, series


def dam_break_wall(device, size, numerics=None):
    """``scenes/dam_break_wall.py`` (column 2H x H, H = 0.6 m, tank 5.366 H) to 7 sqrt(H/g): the
    wall probe P1 (MLS and the wall estimate) and the water beside it against Buchner's sensor P1."""
    n = SIZES[size]["impact_n"]
    sc = case_scene("dam_break_wall.py", numerics, n=n)
    r, series = _sensors_run(sc, device, ["P1"])
    ts = np.array(r["t"])
    rt, rp = impact_reference()
    st_, sp_ = impact_sph_reference()
    p1 = series["P1"]
    return {"case": "dam_break_wall", **r, **p1,
            "stats": {"experiment": impact_statistics(rt, rp, smooth=False),
                      "sph_reference": impact_statistics(st_, sp_, smooth=False),
                      **{k: impact_statistics(ts, v) for k, v in p1.items()}}}


def dam_break_sensors(device, size, numerics=None, n=None):
    """``scenes/dam_break_wall.py`` with ``experiment="lobovsky"`` (H = 0.3 m, tank 1.61 m) to 7
    sqrt(H/g): at each of the sensors S1-S4 the wall probe (MLS and the wall estimate) and the
    water beside it, with the statistics of the experiment's bands (``wall_impact.lobovsky_bands``).
    ``n``: particles over H (default: the size's)."""
    n = n or SIZES[size]["sensors_n"]
    sc = case_scene("dam_break_wall.py", numerics, n=n, experiment="lobovsky")
    r, series = _sensors_run(sc, device, LOBOVSKY_SENSORS)
    ts = np.array(r["t"])
    bands = lobovsky_bands()
    return {"case": "dam_break_sensors", **r, "series": series,
            "stats": {s: {"experiment": band_statistics(bands[s]),
                          **{k: impact_statistics(ts, v) for k, v in series[s].items()}} for s in LOBOVSKY_SENSORS}}


# -- walls at an angle ---------------------------------------------------------------------------
def turned_walls(device):
    """Still water beside turned bodies (``tests.cases.turned_body.CASES`` over 20 sqrt(H/g)) and
    over a container's sloping bed (``tests.cases.sloping_bed.ANGLES``, the same span), the same
    slopes and a 1:10 one as beaches with each ghost velocity (``sloping_bed.BEACH_ANGLES``,
    ``sloping_bed.beach_verdict``), and the plate
    leaning on the bed (``tests.cases.leaning_plate.ANGLES``): the rows of the report's
    "Walls at an angle" (the same runs as tests/test_turned_walls.py)."""
    from tests.cases import leaning_plate
    from tests.cases import sloping_bed
    from tests.cases import turned_body as tb

    bodies, plates = [], []
    for kind, angle, ghosts in tb.CASES:
        t0 = time.time()
        r = tb.still_water(kind, angle, tb.FULL_SPAN, ghosts, device=device)
        bodies.append({"kind": kind, "angle": angle, "ghosts": ghosts, "dx": tb.DX, "t_end": tb.FULL_SPAN,
                       "particles": r["particles"], "faces": [float(e) for e in r["faces"]],
                       "max_displacement_dx": max(d for _, _, d in r["rows"]),
                       "ke_first": r["rows"][0][1], "ke_last": r["rows"][-1][1], "inside": r["inside"],
                       "wall_s": time.time() - t0})
        print(f"turned {kind} {angle:g} {ghosts}: faces {np.round(np.array(r['faces']) * 100, 2).tolist()} %, "
              f"{bodies[-1]['max_displacement_dx']:.3f} dx", flush=True)
    for angle in sloping_bed.ANGLES:  # the container's own wall at an angle: its slope's probes as one face
        t0 = time.time()
        r = sloping_bed.still_water(angle, tb.FULL_SPAN, device=device)
        bodies.append({"kind": "sloping bed", "angle": angle, "ghosts": "container", "dx": sloping_bed.DX,
                       "t_end": tb.FULL_SPAN, "particles": r["particles"], "faces": [float(e) for e in r["faces"]],
                       "max_displacement_dx": max(d for _, _, d in r["rows"]),
                       "ke_first": r["rows"][0][1], "ke_last": r["rows"][-1][1], "inside": r["inside"],
                       "wall_s": time.time() - t0})
        print(f"sloping bed {angle:g}: slope {r['faces'][0] * 100:+.2f} %, {bodies[-1]['max_displacement_dx']:.3f} dx",
              flush=True)
    beaches = []
    for angle in sloping_bed.BEACH_ANGLES:  # the same slopes (and 1:10) up through the surface: a shoreline on the wall
        for velocity in GHOST_VELOCITIES:
            t0 = time.time()
            row = {"angle": angle, "ghost_velocity": velocity, "dx": sloping_bed.DX, "t_end": tb.FULL_SPAN}
            try:
                r = sloping_bed.still_water(angle, tb.FULL_SPAN, shelf=sloping_bed.BEACH_SHELF, device=device,
                                            ghost_velocity=velocity)
            except wsph.RunError as e:  # a run that stops is this row's failure, with its reason
                beaches.append({**row, "stopped": str(e), "holds": False, "wall_s": time.time() - t0})
                print(f"beach {angle:g} {velocity}: stopped: {e}", flush=True)
                continue
            holds, head = sloping_bed.beach_verdict(r)
            beaches.append({**row, "particles": r["particles"], "probes": [float(e) for e in r["probes"]],
                            "head_dx": head, "max_displacement_dx": max(d for _, _, d in r["rows"]),
                            "r_cut_dx": r["r_cut"] / sloping_bed.DX, "ke_first": r["rows"][0][1],
                            "ke_last": r["rows"][-1][1], "inside": r["inside"], "holds": holds,
                            "wall_s": time.time() - t0})
            print(f"beach {angle:g} {velocity}: probes within {head:.3f} dx of head, "
                  f"{beaches[-1]['max_displacement_dx']:.2f} dx, holds {holds}", flush=True)
    for angle in leaning_plate.ANGLES:
        t0 = time.time()
        r = leaning_plate.run(angle, leaning_plate.SPAN, loads_from=leaning_plate.LOADS_FROM, device=device)
        expected = leaning_plate.hydrostatic_loads(angle)
        plates.append({"angle": angle, "dx": leaning_plate.DX, "t_end": leaning_plate.SPAN,
                       "most_inside": r["most_inside"], "first_out_of_band": r["first_out_of_band"],
                       "loads": {str(f): list(v) for f, v in r["loads"].items()},
                       "expected": {str(f): list(v) for f, v in expected.items()}, "wall_s": time.time() - t0})
        print(f"leaning plate {angle:g}: inside {r['most_inside']}, loads {r['loads']}", flush=True)
    return {"case": "turned_walls", "device": wp.get_device(device).name, "bodies": bodies, "beaches": beaches,
            "plates": plates}


# -- wave flume --------------------------------------------------------------------------------
#: (T [s], h [m], H [m], Madsen term, flume length [m] or None for the size's)
FLUME_CASES = ((1.0, 0.3, 0.03, True, None), (1.5, 0.3, 0.03, True, None), (1.5, 0.3, 0.06, True, None),
               (1.5, 0.3, 0.06, False, None), (1.5, 0.2, 0.03, True, 6.0))


#: the flap flume's cases (``scenes/flap_flume.py``, first order): (T [s], h [m], H [m], the hinge's
#: height above the bed [m] (0: at the bed; < 0: below it), flume length [m] or None for the size's).
#: Three (T, h) pairs with the hinge at the bed, the second again with the hinge below the bed; the
#: third, in shallower water, in a 10 m flume (5-7 whole periods at every gauge before the far
#: wall's reflection returns; 1-2 in the piston's 6 m one).
FLAP_CASES = ((1.0, 0.3, 0.03, 0.0, None), (1.5, 0.3, 0.03, 0.0, None), (1.5, 0.3, 0.03, -0.15, None),
              (1.5, 0.2, 0.03, 0.0, 10.0))


def wave_flume(device, size, T, h, H, second_order, dx=None, L=None, depths=(2, 3, 4, 5, 6, 7, 8, 9, 10),
               numerics=None, hinge_height=None, matching="flux"):
    """A regular-wave flume: the piston (``scenes/wave_flume.py``) or, with ``hinge_height`` [m]
    given, the flap hinged that high above the bed (``scenes/flap_flume.py``; first order, no
    Madsen term); H at each gauge over whole periods before the far wall's reflection returns.
    The flume's artificial viscosity is ``wsph.numerics.FLUME_ALPHA`` (``numerics`` may set
    another): the rows measure the paddle's transfer function, not the viscosity's decay of the
    waves on their way to the gauges (docs/design.md, "Why the waves lose height along the flume")."""
    dx = dx or SIZES[size]["flume_dx"]
    L = L or SIZES[size]["flume_L"]
    depths = list(depths)
    k = waves.wave_number(T, h)
    cg = 0.5 * (2 * math.pi / T / k) * (1 + 2 * k * h / math.sinh(2 * k * h))
    ramp = 2.0
    t_end = min((2 * L - depths[0] * h) / cg - 0.5 * T, 40.0)
    common = dict(h=h, T=T, H=H, L=L, dx=dx, ramp_periods=ramp, t_end=round(t_end, 3), alpha=FLUME_ALPHA,
                  gauges_in_depths=",".join(str(d) for d in depths), probe_every=T / 40, output_every=0.5)
    if hinge_height is None:
        sc = case_scene("wave_flume.py", numerics, second_order=second_order, second_order_matching=matching,
                        **common)
    else:
        sc = case_scene("flap_flume.py", numerics, hinge_height=hinge_height, **common)
    sim = Simulation(sc, device=device, use_graph=USE_GRAPH)
    wall = time.time()
    sim.run()
    wall = time.time() - wall
    gz = sim.probes()["gauges"]
    t = gz["t"]
    rows = []
    for d in depths:
        x = d * h
        t0 = x / cg + (ramp + 1.0) * T
        t1 = (2 * L - x) / cg - 0.5 * T
        sel = (t >= t0) & (t <= t1)
        n_per = int(math.floor((min(t1, t[-1]) - t0) / T))
        if n_per < 1:
            rows.append({"x_over_h": d, "H": None, "a2": None, "periods": 0})
            continue
        half = 0.5 * (t[1] - t[0])
        t1 = min(t1, t[-1])
        sel = (t >= t1 - n_per * T - half) & (t <= t1 + half)
        amps = waves.harmonic_amplitudes(t[sel], gz[f"x{d:g}h"][sel], T, n_harmonics=3)
        amps = np.asarray(amps[0] if isinstance(amps, tuple) else amps)
        rows.append({"x_over_h": d, "H": float(2 * amps[0]), "a2": float(amps[1]), "periods": n_per})
    return {
        "case": "wave_flume" if hinge_height is None else "flap_flume", "T": T, "h": h, "H_target": H,
        "second_order": second_order, "dx": dx, "L": L, **({"matching": matching} if hinge_height is None else {}), **({} if hinge_height is None else {"hinge_height": hinge_height}),
        "particles": sim.solver.n, "steps": sim.solver.step_count, "wall_s": wall,
        "alpha": float(sim.solver.numerics.alpha), "device": wp.get_device(device).name, "gauges": rows,
        "a2_stokes": float(waves.stokes2_second_harmonic_amplitude(H, T, h)),
        "t": t.tolist(), "eta": {k_: gz[k_].tolist() for k_ in gz if k_ != "t"},
        "inside_solids": sim.particles_inside_solids(),
    }


def run(args):
    os.makedirs(args.out, exist_ok=True)
    wp.config.quiet = True
    only = set(args.only.split(","))
    res = []
    subset = only != set(CASES.split(","))
    path = os.path.join(args.out, f"results_{args.size}{'_' + '_'.join(sorted(only)) if subset else ''}{args.tag}.json")

    num = numerics_options(args.numerics)

    def save():  # after every case, so a run cut short keeps what it finished
        with open(path + ".tmp", "w") as f:
            json.dump({"device": args.device, "warp": wp.__version__, "size": args.size, "numerics": num,
                       "results": res}, f)
        os.replace(path + ".tmp", path)

    if "still" in only:
        finer = SIZES[args.size]["tank_dx_finer"]
        for diff, dx, gated in ([("hybrid", None, True), ("delta", None, True), ("mc", None, False)]
                                + ([("hybrid", finer, False), ("mc", finer, False)] if finer else [])):
            res.append(still_tank(args.device, args.size, diff, dx=dx, gated=gated, numerics=num))
            save()
            print(f"still tank {diff} dx = {res[-1]['dx']}: bottom error {res[-1]['p_bottom_error'] * 100:+.3f} %, "
                  f"max|dz| {res[-1]['max_abs_dz_over_dx']:.3f} dx, {res[-1]['wall_s']:.1f} s", flush=True)
    if "wall" in only:
        for ghosts, k in (("multi", 4), ("classical", 8)):
            res.append(thin_wall(args.device, args.size, ghosts, k, numerics=num))
            save()
            r = res[-1]
            print(f"thin wall {ghosts} dx = s/{k}: {r['particles']} particles, Fx error {r['Fx_error'] * 100:+.2f} %, "
                  f"{r['wall_s']:.1f} s", flush=True)
    if "dam" in only:
        res.append(dam_break(args.device, args.size, numerics=num))
        save()
        print(f"dam break: shift {res[-1]['time_shift']:+.3f}, max error {res[-1]['max_rel_error_T'] * 100:.2f} %, "
              f"{res[-1]['wall_s']:.1f} s", flush=True)
    if "turned" in only:
        res.append(turned_walls(args.device))
        save()
    if "impact" in only:
        res.append(dam_break_wall(args.device, args.size, numerics=num))
        save()
        st = res[-1]["stats"]
        print("dam break against a wall (peak, impulse): " + ", ".join(
            f"{k} {st[k]['peak']:.3f} {st[k]['impulse']:.3f}" for k in ("experiment", "probe", "wall_probe", "water"))
            + f"; {res[-1]['wall_s']:.1f} s", flush=True)
    if "sensors" in only:
        res.append(dam_break_sensors(args.device, args.size, numerics=num))
        save()
        st = res[-1]["stats"]
        print("dam break against four sensors (peak, impulse: experiment's median; wall estimate; water): " + ", ".join(
            f"{s} {st[s]['experiment']['median']['peak']:.2f} {st[s]['experiment']['median']['impulse']:.2f}; "
            f"{st[s]['wall_probe']['peak']:.2f} {st[s]['wall_probe']['impulse']:.2f}; "
            f"{st[s]['water']['peak']:.2f} {st[s]['water']['impulse']:.2f}" for s in st)
            + f"; {res[-1]['wall_s']:.1f} s", flush=True)
    if "flume" in only:
        cases = FLUME_CASES
        if args.flume_cases:
            cases = [tuple(float(v) for v in c.split(",")) for c in args.flume_cases.split(";")]
            cases = [(T, h, H, bool(so), None) for T, h, H, so in cases]
        depths = [float(d) for d in args.flume_depths.split(",")]
        for T, h, H, so, L in cases:
            L = args.flume_L or (L if args.size == "full" else None)
            r = wave_flume(args.device, args.size, T, h, H, so, dx=args.flume_dx, L=L, depths=depths, numerics=num,
                           matching=args.flume_matching)
            res.append(r)
            save()
            hs = [g["H"] for g in r["gauges"] if g["H"]]
            print(f"flume T={T} h={h} H={H} madsen={so}: H/H_target {np.round(np.array(hs) / H, 3).tolist()}, "
                  f"{r['wall_s']:.1f} s", flush=True)
    if "flap" in only:
        depths = [float(d) for d in args.flume_depths.split(",")]
        for T, h, H, hinge, L in FLAP_CASES:
            L = args.flume_L or (L if args.size == "full" else None)
            r = wave_flume(args.device, args.size, T, h, H, False, dx=args.flume_dx, L=L, depths=depths, numerics=num,
                           hinge_height=hinge)
            res.append(r)
            save()
            hs = [g["H"] for g in r["gauges"] if g["H"]]
            print(f"flap T={T} h={h} H={H} hinge={hinge:+g} m: H/H_target {np.round(np.array(hs) / H, 3).tolist()}, "
                  f"{r['wall_s']:.1f} s", flush=True)
    if "absorption" in only:
        from tools.validation.absorption import CASES as ABSORPTION_CASES, reflection_case

        for T, h, H in ABSORPTION_CASES:
            res.append(reflection_case(T, h, H, dx=args.flume_dx or SIZES[args.size]["flume_dx"],
                                       periods=SIZES[args.size]["absorption_periods"], device=args.device,
                                       numerics=num))
            save()
            print(f"absorption T={T} h={h}: Kr {res[-1]['Kr'] * 100:.2f} %, {res[-1]['wall_s']:.1f} s", flush=True)
    if "irregular" in only:
        from tools.validation.irregular_sea import irregular_case

        res.append(irregular_case(dx=args.flume_dx or SIZES[args.size]["flume_dx"],
                                  n_waves=SIZES[args.size]["irregular_waves"], device=args.device, numerics=num))
        save()
        e = res[-1]["errors"]
        print(f"irregular sea: Hm0 {e['Hm0'] * 100:+.2f} %, Tp {e['Tp'] * 100:+.2f} %, {res[-1]['wall_s']:.1f} s", flush=True)
    save()
    print("wrote", path)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.validation.validate")
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--device", default=None)
    r.add_argument("--size", default="full", choices=sorted(SIZES))
    r.add_argument("--out", default=os.path.join(REPO, "runs", "validation"))
    r.add_argument("--only", default=CASES)
    r.add_argument("--no-graph", action="store_true", help="CUDA: launch kernels one by one (no CUDA graph)")
    r.add_argument("--flume-cases", default=None, help='"T,h,H,madsen;..." (default: the four report cases)')
    r.add_argument("--flume-dx", type=float, default=None)
    r.add_argument("--flume-matching", choices=waves.SECOND_ORDER_MATCHINGS, default="flux",
                   help="the piston's second-order term: flux (Madsen 1971, the rows' default) or mode "
                        "(the free-mode projection; wsph.motion.PistonSine.for_wave)")
    r.add_argument("--flume-L", type=float, default=None)
    r.add_argument("--flume-depths", default="2,3,4,5,6,7,8,9,10", help="gauge distances from the paddle / h")
    r.add_argument("--tag", default="", help="suffix of the results file")
    r.add_argument("--numerics", action="append", default=[], metavar="NAME=VALUE",
                   help="a Numerics option for every case (cfl_acoustic=1.0, say; the walls at an angle keep theirs)")
    q = sub.add_parser("report")
    q.add_argument("--out", default=os.path.join(REPO, "runs", "validation"))
    q.add_argument("--size", default="full", choices=sorted(SIZES))
    args = p.parse_args(argv)
    if args.cmd == "run":
        global USE_GRAPH
        USE_GRAPH = not args.no_graph
        run(args)
    else:
        from tools.validation.report import write_report

        write_report(args.out, args.size)


if __name__ == "__main__":
    main()
