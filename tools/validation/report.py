"""Turn the results of ``python -m tools.validation.validate run`` into runs/validation/report.md with one
PNG per comparison (``python -m tools.validation.validate report``; matplotlib, imported only here)."""
from __future__ import annotations

import glob
import json
import os

import numpy as np

#: Martin & Moyce (1952), Table 2 (2:1 column, n^2 = 2): surge front Z = x / a at T = t sqrt(2 g / a)
MM_T = [0.41, 0.84, 1.19, 1.43, 1.63, 1.83, 1.98, 2.20, 2.32, 2.51, 2.65, 2.83, 2.98, 3.11, 3.33]
MM_Z = [1.11, 1.22, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67, 3.89, 4.11]


def _fig(ncols=1):
    """A figure with one axes (returned alone) or ``ncols`` side by side (returned as a tuple)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4 if ncols == 1 else 4.8 * ncols, 4.0), dpi=110)
    FigureCanvasAgg(fig)
    axes = tuple(fig.add_subplot(1, ncols, i + 1) for i in range(ncols))
    return fig, axes[0] if ncols == 1 else axes


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)


def _verdict(ok):
    return "PASS" if ok else "FAIL"


def still_section(res, out):
    lines = ["## Still tank (hydrostatics)", "",
             "Tank 0.5 m x 0.3 m of water, 20 sqrt(H/g) simulated; bottom probe = MLS at (L/2, 0).",
             "Criteria (rows marked gated: delta and hybrid at the flume's resolution, H/dx = 30): bottom "
             "pressure (mean over the last 20 %) within 1 % of rho0 g H; every particle within dx/10 of its "
             "rest height; no particle inside a solid. The mean displacement of each particle row away from "
             "the side walls and the largest displacement deeper than 2R under the surface are listed too.",
             "", "Rows marked shown are not gated: `mc`, and H/dx = 60 (dx = 5 mm). There the particles "
             "keep still for about a second, then single particles rearrange by up to 0.8 dx within a "
             "quarter of a second while the row means and the bottom pressure stay put: an instability of "
             "the square lattice under pressure, whose onset comes earlier the finer dx is "
             "(docs/known-issues.md, \"Still tank: the square lattice rearranges at fine resolution\"). "
             "The right-hand plot shows when.", "",
             "| diffusion | dx [m] | H/dx | particles | steps | wall [s] | bottom error | max dz (all) | max dz (interior) | max row drift | max dz below 2R | inside solids | device | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    fig, (ax, ax2) = _fig(2)
    for r in res:
        gated = r.get("gated", True) and r["diffusion"] != "mc"
        ok = r["inside_solids"] == 0
        drift = r.get("max_abs_row_drift_over_dx", float("nan"))
        deep = r.get("max_abs_dz_below_2R_over_dx", float("nan"))
        ok &= abs(r["p_bottom_error"]) <= 0.01 and r["max_abs_dz_over_dx"] <= 0.1
        lines.append(f"| {r['diffusion']} | {r['dx']} | {0.3 / r['dx']:.0f} | {r['particles']} | {r['steps']} | {r['wall_s']:.1f} | "
                     f"{r['p_bottom_error'] * 100:+.3f} % | {r['max_abs_dz_over_dx']:.3f} dx | "
                     f"{r['max_abs_dz_interior_over_dx']:.3f} dx | {drift:.3f} dx | {deep:.3f} dx | {r['inside_solids']} | "
                     f"{r.get('device', '')} | {_verdict(ok) if gated else 'shown'} |")
        label = f"{r['diffusion']}, dx = {r['dx']:g} m"
        ax.plot(r["t"], np.array(r["p_bottom"]) / r["rho0gH"], label=label, lw=1)
        if r.get("history"):
            hist = np.array(r["history"])
            ax2.semilogy(hist[:, 0], hist[:, 1], marker=".", label=label, lw=1)
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="rho0 g H")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("p_bottom / (rho0 g H)")
    ax.set_ylim(0.95, 1.05)
    ax.legend(fontsize=7)
    ax2.axhline(0.1, color="k", lw=0.8, ls="--", label="dx/10")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("max |z - z0| / dx")
    ax2.legend(fontsize=7)
    _save(fig, os.path.join(out, "still_tank.png"))
    lines += ["", "`mc` (Molteni-Colagrossi) is shown for comparison: Antuono et al. "
              "(2012) describe its drift of the free surface and loss of potential energy.", "",
              "![still tank](still_tank.png)", ""]
    return lines


def dam_section(r, out):
    ok = r["max_rel_error_T"] <= 0.05 and r["inside_solids"] == 0
    imp = r.get("impact")
    fig, ax = _fig()
    ax.plot(MM_T, MM_Z, "ko", label="Martin & Moyce (1952), n^2 = 2")
    ax.plot(r["T"], r["Z"], "-", label="wsph")
    ax.plot(np.array(r["T"]) + r["time_shift"], r["Z"], "--", label=f"wsph, shifted by {r['time_shift']:+.3f}")
    ax.set_xlabel("T = t sqrt(2g/a)")
    ax.set_ylabel("Z = x_front / a")
    ax.legend()
    _save(fig, os.path.join(out, "dam_break.png"))
    return ["## Dam break (Martin & Moyce 1952, Table 2)", "",
            f"Column a = 0.1 m, 2a high, n = {r['n']} particles across (dx = {r['dx']:.4g} m, {r['particles']} "
            f"particles, {r['steps']} steps, {r['wall_s']:.1f} s on {r['device']}).",
            f"One fitted time shift {r['time_shift']:+.3f} (the experiment's gate opened in finite time); "
            f"largest error in T for Z >= 1.44: {r['max_rel_error_T'] * 100:.2f} % (criterion 5 %): "
            f"**{_verdict(ok)}**. Particles inside solids or through a wall, most at once over the {len(r['T'])} "
            f"samples: {r['inside_solids']} (criterion 0).", ""] + ([
            f"The surge at the far wall, T = {imp['T'][0]:.1f} to {imp['T'][-1]:.1f} every 0.1 (impact at about "
            f"T = 4.3, run-up and fall): run-up to z = {r['runup_max']:.2f} a"
            + (f" (the tank's walls {r['tank_height']:g} a high)" if "tank_height" in r else "")
            + "; particles inside a solid or through a "
            f"wall, most at any sample: {r['impact_inside_solids']} (criterion 0): "
            f"**{_verdict(r['impact_inside_solids'] == 0)}**.", ""] if imp else []) + [
            "![dam break](dam_break.png)", ""]


#: criteria of the dam break against a wall (the experiment states no scatter: these are ours)
IMPACT_ARRIVAL_TOL, IMPACT_PEAK_TOL, IMPACT_IMPULSE_TOL, PROBE_WATER_TOL = 0.03, 0.20, 0.10, 0.10


def impact_section(r, out):
    """Buchner's sensor P1 against the wall probe at its place and the water beside it."""
    from tools.validation.wall_impact import (IMPACT_IMPULSE_SPAN, IMPACT_PEAK_SPAN, IMPACT_SMOOTHING,
                                              impact_reference, impact_sph_reference, smoothed)

    st = r["stats"]
    ex = st["experiment"]

    def rel(a, b):
        return a / b - 1 if b else float("nan")

    rows, ok_all = [], r["inside_solids"] == 0
    series = [("probe", "wall probe P1, MLS (the paper's)"), ("wall_probe", "wall probe P1, wall estimate"),
              ("water", "water beside it (patch)")]
    series = [(k, lab) for k, lab in series if k in st]
    for key, label in series:
        s = st[key]
        checks = [s["arrival"] is not None and abs(rel(s["arrival"], ex["arrival"])) <= IMPACT_ARRIVAL_TOL,
                  abs(rel(s["peak"], ex["peak"])) <= IMPACT_PEAK_TOL,
                  abs(rel(s["impulse"], ex["impulse"])) <= IMPACT_IMPULSE_TOL]
        ok_all &= all(checks)
        arr = f"{s['arrival']:.3f} ({rel(s['arrival'], ex['arrival']) * 100:+.1f} %)" if s["arrival"] else "none"
        rows.append(f"| {label} | {arr} | {s['peak']:.3f} at {s['t_peak']:.2f} ({rel(s['peak'], ex['peak']) * 100:+.0f} %) | "
                    f"{s['impulse']:.3f} ({rel(s['impulse'], ex['impulse']) * 100:+.0f} %) | {_verdict(all(checks))} |")
    apart = {k: [abs(rel(st[k]["peak"], st["water"]["peak"])), abs(rel(st[k]["impulse"], st["water"]["impulse"]))]
             for k, _ in series if k != "water"}
    ok_pw = min(max(v) for v in apart.values()) <= PROBE_WATER_TOL
    sph = st.get("sph_reference")
    code_rows, ok_code = [], True
    if sph:
        for key, label in series:
            d = rel(st[key]["impulse"], sph["impulse"])
            ok_code &= abs(d) <= IMPACT_IMPULSE_TOL
            code_rows.append(f"| {label} | {st[key]['impulse']:.3f} ({d * 100:+.1f} %) | "
                             f"{_verdict(abs(d) <= IMPACT_IMPULSE_TOL)} |")
    t = np.array(r["t"])
    rt, rp = impact_reference()
    fig, ax = _fig()
    ax.plot(rt, rp, "k-", lw=1.6, label="Buchner (2002), P1")
    if sph:
        ct, cp = impact_sph_reference()
        ax.plot(ct, cp, "k--", lw=1.2, label="TrixiParticles.jl, dx = H/320, same sensor")
    ax.plot(t, smoothed(t, r["probe"]), lw=0.9, label="wsph, wall probe P1 (MLS)")
    if "wall_probe" in r:
        ax.plot(t, smoothed(t, r["wall_probe"]), lw=0.9, label="wsph, wall probe P1 (wall estimate)")
    ax.plot(t, smoothed(t, r["water"]), lw=0.9, label="wsph, water beside it")
    for span in (IMPACT_PEAK_SPAN, IMPACT_IMPULSE_SPAN):
        ax.axvspan(*span, color="0.9", zorder=0)
    ax.set_xlim(2.0, 7.0)
    ax.set_ylim(-0.5, 2.0)
    ax.set_xlabel("t sqrt(g / H)")
    ax.set_ylabel("p / (rho g H)")
    ax.set_title(f"dam break against a wall, H = 0.6 m, n = {r['n']} (running mean over {IMPACT_SMOOTHING})", fontsize=9)
    ax.legend(fontsize=8)
    _save(fig, os.path.join(out, "dam_break_wall.png"))
    return ["## Dam break against a wall with a pressure sensor (Zhou et al. 1999; Buchner 2002)", "",
            f"Column 1.2 m x 0.6 m (H), tank 3.22 m, sensor P1 on the far wall centred 0.1555 m above the bed; n = "
            f"{r['n']} particles over H (dx = {r['dx'] * 1e3:.2f} mm, {r['particles']} particles, c0 = {r['c0']:.1f} m/s, "
            f"density band {r['density_band']:.2f}, {r['steps']} steps, {r['wall_s']:.1f} s on {r['device']}). "
            f"Every series smoothed by a running mean over {IMPACT_SMOOTHING} sqrt(H/g); the experiment's curve as read "
            f"off its figure. Criteria (the thesis states no scatter, so these are wsph's): arrival (p >= 0.1 rho g H) "
            f"within {IMPACT_ARRIVAL_TOL * 100:.0f} %, the first impact's peak (t sqrt(g/H) in {IMPACT_PEAK_SPAN}) within "
            f"{IMPACT_PEAK_TOL * 100:.0f} % and the impulse over {IMPACT_IMPULSE_SPAN} (the impact and the run-up's "
            f"plateau, before the plunging wave's second impact) within {IMPACT_IMPULSE_TOL * 100:.0f} % of the "
            f"experiment; a probe and the water within {PROBE_WATER_TOL * 100:.0f} % of each other in peak and impulse; "
            "no particle inside a solid or through a wall at any 0.1 sqrt(H/g).", "",
            "| series | arrival | first impact's peak | impulse | verdict |", "|---|---|---|---|---|",
            f"| Buchner (2002), P1 | {ex['arrival']:.3f} | {ex['peak']:.3f} at {ex['t_peak']:.2f} | {ex['impulse']:.3f} | |",
            *rows, "",
            "Probe against water: " + "; ".join(f"{dict(series)[k_]}: peaks {v[0] * 100:.1f} % apart, impulses "
                                                 f"{v[1] * 100:.1f} %" for k_, v in apart.items())
            + f" (at least one within {PROBE_WATER_TOL * 100:.0f} % in both): **{_verdict(ok_pw)}**. "
            f"Particles inside a solid or through a wall, most at any sample: {r['inside_solids']} (criterion 0). "
            f"Overall, against the experiment: **{_verdict(ok_all and ok_pw)}**.", "",
            *(["The same sensor computed by an independent SPH code (TrixiParticles.jl: weakly-compressible SPH, "
               "Wendland kernel, dummy boundary particles, dx = H/320; `tools/validation/reference/"
               "dam_break_wall_P1_sph.csv`): its impulse over "
               f"{IMPACT_IMPULSE_SPAN} is {sph['impulse']:.3f} (arrival {sph['arrival']:.2f}, sampled every 0.081); "
               f"criterion: within {IMPACT_IMPULSE_TOL * 100:.0f} %.", "",
               "| series | impulse (against the SPH code) | verdict |", "|---|---|---|", *code_rows, "",
               f"Against the SPH code: **{_verdict(ok_code)}**.", ""] if sph else []),
            "![dam break against a wall](dam_break_wall.png)", ""]


#: criteria of the dam break against four sensors: the arrival within the experiment's timing
#: scatter (its impacts' times spread by 12 ms over the runs, under 3 % of their median), the first
#: impact's peak and the impulse within the experiment's 2.5 % and 97.5 % levels
SENSORS_ARRIVAL_TOL = 0.03


def sensors_section(r, out):
    """Lobovsky et al.'s sensors S1-S4 against the wall probes at their places and the water beside them."""
    from tools.validation.wall_impact import (IMPACT_IMPULSE_SPAN, IMPACT_PEAK_SPAN, IMPACT_SMOOTHING,
                                              LOBOVSKY_PEAK_SENSORS, LOBOVSKY_SENSORS, lobovsky_bands,
                                              lobovsky_peaks, smoothed, within_band)

    peaks = lobovsky_peaks()
    labels = [("wall_probe", "wall estimate"), ("water", "water beside it"), ("probe", "MLS (the paper's)")]
    rows, ok_exp, ok_pw, apart_at = [], r["inside_solids"] == 0, True, {}
    for s in LOBOVSKY_SENSORS:
        st = r["stats"][s]
        ex = st["experiment"]
        lo, med, hi = ex["p2.5"], ex["median"], ex["p97.5"]
        rows.append(f"| {s} ({peaks[s]['z'] * 1e3:.0f} mm) | experiment: 2.5 % / median / 97.5 % | {med['arrival']:.3f} | "
                    f"{lo['peak']:.2f} / {med['peak']:.2f} / {hi['peak']:.2f} | "
                    f"{lo['impulse']:.2f} / {med['impulse']:.2f} / {hi['impulse']:.2f} | "
                    f"{peaks[s]['p2.5']:.2f} / {peaks[s]['median']:.2f} / {peaks[s]['p97.5']:.2f} | |")
        for key, label in labels:
            m = st[key]
            arr_ok = m["arrival"] is not None and abs(m["arrival"] / med["arrival"] - 1) <= SENSORS_ARRIVAL_TOL
            peak_ok = within_band(m["peak"], lo["peak"], hi["peak"]) if s in LOBOVSKY_PEAK_SENSORS else None
            imp_ok = within_band(m["impulse"], lo["impulse"], hi["impulse"])
            ok = arr_ok and imp_ok and peak_ok is not False
            judged = key != "probe"  # the wall estimate and the water are judged; MLS is shown
            if judged:
                ok_exp &= ok
            arr = f"{m['arrival']:.3f} ({(m['arrival'] / med['arrival'] - 1) * 100:+.1f} %)" if m["arrival"] else "none"
            pk = f"{m['peak']:.2f} at {m['t_peak']:.2f}" + ("" if peak_ok is not None else " (not judged)")
            rows.append(f"| | {label} | {arr} | {pk} | {m['impulse']:.2f} | | "
                        f"{_verdict(ok) if judged else 'shown'} |")
        apart = {k: max(abs(st[k]["peak"] / st["water"]["peak"] - 1), abs(st[k]["impulse"] / st["water"]["impulse"] - 1))
                 for k in ("wall_probe", "probe")}
        ok_pw &= min(apart.values()) <= PROBE_WATER_TOL
        apart_at[s] = apart
    bands = lobovsky_bands()
    t = np.array(r["t"])
    fig, axes = _fig(len(LOBOVSKY_SENSORS))
    for ax, s in zip(axes, LOBOVSKY_SENSORS):
        b = bands[s]
        ax.fill_between(b["t"], smoothed(b["t"], b["p2.5"]), smoothed(b["t"], b["p97.5"]), color="0.8",
                        label="experiment, 2.5-97.5 %")
        ax.plot(b["t"], smoothed(b["t"], b["median"]), "k-", lw=1.2, label="experiment, median")
        for key, label in labels:
            ax.plot(t, smoothed(t, r["series"][s][key]), lw=0.9, label=f"wsph, {label}")
        ax.set_xlim(2.0, 7.0)
        ax.set_xlabel("t sqrt(g / H)")
        ax.set_title(f"{s}, {peaks[s]['z'] * 1e3:.0f} mm", fontsize=9)
    axes[0].set_ylabel("p / (rho g H)")
    axes[0].legend(fontsize=7)
    _save(fig, os.path.join(out, "dam_break_sensors.png"))
    pw = "; ".join(f"{s}: wall estimate {apart_at[s]['wall_probe'] * 100:.1f} %, MLS {apart_at[s]['probe'] * 100:.1f} %"
                   for s in LOBOVSKY_SENSORS)
    return ["## Dam break against a wall with four pressure sensors (Lobovsky et al. 2014)", "",
            f"Column 0.6 m x 0.3 m (H), tank 1.61 m, sensors S1-S4 on the far wall centred 3, 15, 30 and 80 mm above "
            f"the bed; the experiment repeated 100 times. n = {r['n']} particles over H (dx = {r['dx'] * 1e3:.2f} mm, "
            f"{r['particles']} particles, c0 = {r['c0']:.1f} m/s, density band {r['density_band']:.2f}, {r['steps']} "
            f"steps, {r['wall_s']:.1f} s on {r['device']}). The experiment's levels at every instant (2.5 %, median, "
            f"97.5 % over the runs) and every wsph series go through the same running mean over {IMPACT_SMOOTHING} "
            "sqrt(H/g) before their statistics are taken. Criteria: the arrival (p >= 0.1 rho g H) within "
            f"{SENSORS_ARRIVAL_TOL * 100:.0f} % of the median's (the experiment's impact times spread by under 3 % of "
            f"their median); the first impact's peak (t sqrt(g/H) in {IMPACT_PEAK_SPAN}, at "
            f"{', '.join(LOBOVSKY_PEAK_SENSORS)}: at S4 the median is still rising when the second impact comes) and the "
            f"impulse over {IMPACT_IMPULSE_SPAN} between the 2.5 % and the 97.5 % levels' (the levels are taken at "
            "each instant, so their impulses bracket the runs' impulses more widely than the runs' own 2.5-97.5 % "
            "would); the wall estimate and the water beside it are judged, the MLS probe is shown. The last column "
            "but one is each run's peak as the paper tabulates it (2.5 % / median / 97.5 %, unsmoothed: beside, "
            f"not judged). A probe and the water within {PROBE_WATER_TOL * 100:.0f} % of each other in peak and "
            "impulse at every sensor; no particle inside a solid or through a wall at any 0.1 sqrt(H/g).", "",
            "| sensor | series | arrival | first impact's peak | impulse | runs' peaks (paper) | verdict |",
            "|---|---|---|---|---|---|---|", *rows, "",
            f"Probe against water (the larger of the peak's and the impulse's difference): {pw} (at least one "
            f"within {PROBE_WATER_TOL * 100:.0f} % at every sensor): **{_verdict(ok_pw)}**. Particles inside a solid "
            f"or through a wall, most at any sample: {r['inside_solids']} (criterion 0). Overall, against the "
            f"experiment: **{_verdict(ok_exp and ok_pw)}**.", "",
            "![dam break against four sensors](dam_break_sensors.png)", ""]


#: criteria of the walls at an angle: still water (each face's mean pressure, the largest
#: displacement, the kinetic energy's decay) and the leaning plate's loads
TURNED_FACE_TOL, TURNED_DISPLACEMENT_DX, LEANING_LOAD_TOL = 0.01, 0.25, 0.03


def turned_section(r):
    lines = ["## Walls at an angle", "",
             "Still water (H = 0.3 m) beside a square, a triangle and a plate 4 dx thick, turned by angles off the "
             f"lattice's directions (45: faces through lattice sites), fixed at mid-depth, and over a container's bed "
             "sloping at such angles up to a shelf under water (its slope's probes as one face), "
             f"over {r['bodies'][0]['t_end']:g} s (20 sqrt(H/g)). Criteria: "
             f"every face's mean pressure over the second half within {TURNED_FACE_TOL * 100:.0f} % of hydrostatic, "
             f"no particle displaced more than {TURNED_DISPLACEMENT_DX} dx, the kinetic energy at the end below its "
             "value after the start (t/10), nothing inside.", "",
             "| body | angle | ghosts | dx | particles | faces (p / rho g (H - z) - 1) | largest displacement | "
             "kinetic energy t/10 -> end [J/m] | inside | wall [s] | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for b in r["bodies"]:
        ok = (max(abs(e) for e in b["faces"]) <= TURNED_FACE_TOL and b["max_displacement_dx"] <= TURNED_DISPLACEMENT_DX
              and b["ke_last"] < b["ke_first"] and b["inside"] == 0)
        lines.append(f"| {b['kind']} | {b['angle']:g} | {b['ghosts']} | {b['dx'] * 1e3:g} mm | {b['particles']} | "
                     f"{' '.join(f'{e * 100:+.2f} %' for e in b['faces'])} | {b['max_displacement_dx']:.3f} dx | "
                     f"{b['ke_first']:.1e} -> {b['ke_last']:.1e} | {b['inside']} | {b['wall_s']:.1f} | {_verdict(ok)} |")
    if r.get("beaches"):
        from tests.cases.sloping_bed import BEACH_HEAD_DX, BEACH_KE_GROWTH, BEACH_SHELF

        b0 = r["beaches"][0]
        lines += ["", f"The same slopes up through the surface (beaches: the shelf at {BEACH_SHELF:g} m, above the "
                  f"water) and a mild 1:10 slope, over {b0['t_end']:g} s, with each ghost velocity "
                  "(`Numerics.ghost_velocity`: the default, MLS where the node's fit is well conditioned and the "
                  "Shepard mean elsewhere; the paper's MLS; the Shepard mean). The shoreline's wedge is not at rest "
                  "at the start (its tip is pushed up the slope 1-2 dx; at 1:10 the last 10 dx are a film one "
                  "particle thick), so the criteria are: every probe's mean over the second half within "
                  f"rho g dx/{1 / BEACH_HEAD_DX:g} of hydrostatic, the kinetic energy at the end below "
                  f"{BEACH_KE_GROWTH:g} x its value after the start (t/10), no particle displaced more than the kernel "
                  "radius R, nothing inside.", "",
                  "| angle | ghost velocity | particles | probes (p / rho g (H - z) - 1) | worst as a head | "
                  "largest displacement | kinetic energy t/10 -> end [J/m] | inside | wall [s] | verdict |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for b in r["beaches"]:
            if "stopped" in b:  # the run stopped before its end: its reason in the probes' column
                lines.append(f"| {b['angle']:g} | {b['ghost_velocity']} | | stopped: {b['stopped']} | | | | | "
                             f"{b['wall_s']:.1f} | {_verdict(False)} |")
                continue
            lines.append(f"| {b['angle']:g} | {b['ghost_velocity']} | {b['particles']} | "
                         f"{min(b['probes']) * 100:+.2f} to {max(b['probes']) * 100:+.2f} % | {b['head_dx']:.3f} dx | "
                         f"{b['max_displacement_dx']:.2f} dx (R = {b['r_cut_dx']:g} dx) | "
                         f"{b['ke_first']:.1e} -> {b['ke_last']:.1e} | {b['inside']} | {b['wall_s']:.1f} | "
                         f"{_verdict(b['holds'])} |")
    lines += ["", "A plate 4 dx thick standing on the bed and piercing the surface, leaning by the angle from the "
              f"vertical (+: over the shallow side), water 0.3 m and 0.2 m deep on its sides, over {r['plates'][0]['t_end']:g} s: "
              "the horizontal and "
              "vertical loads on each long face (means over 0.5-1 s) against hydrostatics (rho g h^2 / 2 horizontally "
              f"whatever the angle, times tan(angle) vertically), within {LEANING_LOAD_TOL * 100:.0f} %; nothing inside "
              "the plate or through the bed, no particle out of the density band.", "",
              "| angle | deep face Fx, Fz (expected) [N/m] | shallow face Fx, Fz (expected) [N/m] | worst error | inside "
              "| wall [s] | verdict |", "|---|---|---|---|---|---|---|"]
    for p in r["plates"]:
        errs = [abs(p["loads"][f][k] / p["expected"][f][k] - 1) for f in ("1", "3") for k in (0, 1)
                if abs(p["expected"][f][k]) > 1e-9]
        ok = max(errs) <= LEANING_LOAD_TOL and p["most_inside"] == 0 and p["first_out_of_band"] is None

        def pair(f):
            return (f"{p['loads'][f][0]:.1f}, {p['loads'][f][1]:.1f} ({p['expected'][f][0]:.1f}, "
                    f"{p['expected'][f][1]:.1f})")
        lines.append(f"| {p['angle']:g} | {pair('3')} | {pair('1')} | {max(errs) * 100:.2f} % | {p['most_inside']} | "
                     f"{p['wall_s']:.1f} | {_verdict(ok)} |")
    return lines + [""]


def _alpha(r):
    """The artificial viscosity a flume row ran with: its own record, else its run's options."""
    a = r.get("alpha", r.get("numerics", {}).get("alpha"))
    return "the paper's" if a is None else f"{a:g}"


def _madsen(r):
    """The piston row's second-order term: True (Madsen's, flux matching), "mode" (the free-mode
    projection) or False."""
    return "mode" if r["second_order"] and r.get("matching") == "mode" else r["second_order"]


def flume_section(res, out):
    lines = ["## Piston wave flume (Biesel transfer function; Madsen second-order correction)", "",
             "Wave height H = 2 x first-harmonic amplitude, fitted over whole periods of steady waves "
             "before the reflection from the far wall returns. Criterion: within 5 % of the target (Biesel) "
             "at gauges two or more depths from the paddle. alpha: the artificial viscosity (`wsph.numerics.FLUME_ALPHA` "
             "by default), whose decay of the waves on their way to the gauges is not the paddle's.", ""]
    lines += ["| T [s] | h [m] | H [m] | Madsen | dx | alpha | particles | steps | wall [s] | H/H_target at the gauges (x/h) | max error | inside solids | device | verdict |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        hs = [(g["x_over_h"], g["H"]) for g in r["gauges"] if g["H"]]
        rel = [h / r["H_target"] for _, h in hs]
        err = max(abs(x - 1) for x in rel) if rel else float("nan")
        ok = err <= 0.05 and r["inside_solids"] == 0
        lines.append(f"| {r['T']} | {r['h']} | {r['H_target']} | {_madsen(r)} | {r['dx']} | {_alpha(r)} | {r['particles']} | "
                     f"{r['steps']} | {r['wall_s']:.1f} | ({hs[0][0]:g}..{hs[-1][0]:g}) {' '.join(f'{x:.3f}' for x in rel)} | "
                     f"{err * 100:.2f} % | "
                     f"{r['inside_solids']} | {r.get('device', '')} | {_verdict(ok)} |")
    fig, ax = _fig()
    for r in res:
        if r["H_target"] != 0.06:
            continue
        x = [g["x_over_h"] for g in r["gauges"] if g["a2"] is not None]
        a2 = [g["a2"] for g in r["gauges"] if g["a2"] is not None]
        ax.plot(x, np.array(a2) * 1000, "o-", label=f"Madsen term: {_madsen(r)}")
        ax.axhline(r["a2_stokes"] * 1000, color="k", ls="--", lw=0.8)
    ax.set_xlabel("distance from paddle x / h")
    ax.set_ylabel("second-harmonic amplitude [mm]")
    ax.set_title("T = 1.5 s, h = 0.3 m, H = 0.06 m (dashed: bound Stokes 2nd harmonic)")
    ax.legend()
    _save(fig, os.path.join(out, "wave_flume_second_harmonic.png"))
    var = {}
    for r in res:
        if r["H_target"] == 0.06:
            a2 = np.array([g["a2"] for g in r["gauges"] if g["a2"] is not None])
            var[_madsen(r)] = float((a2.max() - a2.min()) / a2.mean()) if len(a2) else float("nan")
    pairs = {}
    for r in res:
        hs = [g["H"] / r["H_target"] for g in r["gauges"] if g["H"]]
        ok = bool(hs) and max(abs(x - 1) for x in hs) <= 0.05 and r["inside_solids"] == 0
        pairs.setdefault((r["T"], r["h"]), []).append(ok)
    passing = sorted(k for k, v in pairs.items() if all(v))
    lines += ["", f"(T, h) pairs with every case within 5 %: {', '.join(f'({T:g} s, {h:g} m)' for T, h in passing) or 'none'}"
              f" of {len(pairs)}: **{_verdict(len(passing) >= 2)}** (at least two needed)."]
    if True in var and False in var:
        mode = f"; with the free-mode projection's term {var['mode']:.3f}" if "mode" in var else ""
        lines += ["", f"Second harmonic along the flume, (max - min)/mean: with Madsen {var[True]:.3f}, without "
                  f"{var[False]:.3f}{mode}: **{_verdict(var[True] < var[False])}** (with the term it must vary less).",
                  "", "![second harmonic](wave_flume_second_harmonic.png)", ""]
    fig, ax = _fig()
    r = res[0]
    t = np.array(r["t"])
    for name in list(r["eta"])[:3]:
        ax.plot(t, np.array(r["eta"][name]) * 1000, lw=0.8, label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("eta [mm]")
    ax.set_title(f"gauges, T = {r['T']} s, h = {r['h']} m, H = {r['H_target']} m")
    ax.legend()
    _save(fig, os.path.join(out, "wave_flume_gauges.png"))
    lines += ["![gauges](wave_flume_gauges.png)", ""]
    return lines


def flap_section(res, out):
    """The flap flume's rows: H at each gauge against Biesel's flap transfer function."""
    lines = ["## Flap wave flume (Biesel's transfer function for a flap)", "",
             "A flap paddle (`Scene.flap`, `wsph.motion.FlapSine`, first order) hinged at the bed or below it; its "
             "angle from `wsph.waves.biesel_flap_height_to_stroke` for the target H. Wave height H = 2 x "
             "first-harmonic amplitude, fitted over whole periods of steady waves before the reflection from the "
             "far wall returns. Criterion: within 5 % of the target at gauges two or more depths from the paddle, "
             "at two (T, h) pairs at least. alpha: the artificial viscosity.", "",
             "| T [s] | h [m] | H [m] | hinge above the bed [m] | dx | alpha | particles | steps | wall [s] | H/H_target at the gauges (x/h) | max error | inside solids | device | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    pairs = {}
    for r in res:
        hs = [(g["x_over_h"], g["H"]) for g in r["gauges"] if g["H"]]
        rel = [hh / r["H_target"] for _, hh in hs]
        err = max(abs(x - 1) for x in rel) if rel else float("nan")
        ok = bool(rel) and err <= 0.05 and r["inside_solids"] == 0
        pairs.setdefault((r["T"], r["h"]), []).append(ok)
        span = f"({hs[0][0]:g}..{hs[-1][0]:g}) " if hs else "(no whole period) "
        lines.append(f"| {r['T']} | {r['h']} | {r['H_target']} | {r['hinge_height']:g} | {r['dx']} | {_alpha(r)} | {r['particles']} | "
                     f"{r['steps']} | {r['wall_s']:.1f} | {span}{' '.join(f'{x:.3f}' for x in rel)} | {err * 100:.2f} % | "
                     f"{r['inside_solids']} | {r.get('device', '')} | {_verdict(ok)} |")
    passing = sorted(k for k, v in pairs.items() if all(v))
    lines += ["", f"(T, h) pairs with every case within 5 %: {', '.join(f'({T:g} s, {h:g} m)' for T, h in passing) or 'none'}"
              f" of {len(pairs)}: **{_verdict(len(passing) >= 2)}** (at least two needed).", ""]
    fig, ax = _fig()
    for r in res:
        x = [g["x_over_h"] for g in r["gauges"] if g["H"]]
        ax.plot(x, [g["H"] / r["H_target"] for g in r["gauges"] if g["H"]], "o-",
                label=f"T = {r['T']} s, h = {r['h']} m, hinge {r['hinge_height']:g} m")
    ax.axhspan(0.95, 1.05, color="0.9")
    ax.set_xlabel("distance from paddle x / h")
    ax.set_ylabel("H / H_target (Biesel, flap)")
    ax.legend()
    _save(fig, os.path.join(out, "flap_flume_heights.png"))
    return lines + ["![flap heights](flap_flume_heights.png)", ""]


def absorption_section(res):
    from tools.validation.absorption import KR_LIMIT

    lines = ["## Passive absorption: a damping zone one wavelength long (reflection coefficient)", "",
             "Regular waves (first-order piston, H = 0.03 m) in a flume of two wavelengths of water before a damping "
             "zone one wavelength long (`scene.damping_zone`, quadratic ramp). Three gauges one wavelength from the "
             "paddle, Mansard & Funke (1980) separation of the first harmonic over the last whole periods, once the "
             f"zone's reflection has come back. Criterion: Kr < {KR_LIMIT * 100:.0f} %.", "",
             "| T [s] | h [m] | dx | zone [m] | strength [1/s] | periods | particles | steps | wall [s] | incident H [m] | Kr | mass change | device | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        ok = r["Kr"] < KR_LIMIT and r["periods"] >= 20
        lines.append(f"| {r['T']} | {r['h']} | {r['dx']} | {r['zone'][0]:.3f}-{r['zone'][1]:.3f} | {r['strength']:g} | "
                     f"{r['periods']} | {r['particles']} | {r['steps']} | {r['wall_s']:.1f} | {r['H_incident']:.4f} | "
                     f"{r['Kr'] * 100:.2f} % | {r['mass_change']:.1e} | {r.get('device', '')} | "
                     f"{_verdict(ok) if r['periods'] >= 20 else 'shown (fewer than 20 periods)'} |")
    return lines + [""]


def irregular_section(res):
    from tools.validation.irregular_sea import TOLERANCE

    lines = ["## Irregular sea (JONSWAP piston signal; Hm0 and Tp near the paddle)", "",
             "A JONSWAP sea (gamma 3.3) from `wsph.motion.irregular_piston` (Biesel per component, seeded random "
             "phases) in a flume with a damping zone (`scenes/irregular_flume.py`; each row names the artificial "
             "viscosity alpha it ran with); the gauge 2 h from the paddle over one whole "
             f"repeat period of the sea. Criterion: Hm0 and Tp within {TOLERANCE * 100:.0f} % of the target over at least 200 waves.", "",
             "| Hm0 target [m] | Tp target [s] | h [m] | dx | alpha | waves (zero-crossing) | particles | steps | wall [s] | Hm0 | Tp | incident Hm0 | Kr | H1/3 | Hmax | device | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        e = r["errors"]
        enough = r["waves"] >= 200
        # the artificial viscosity the sea ran with (rows of older runs name only the options they set)
        alpha = _alpha(r)
        lines.append(f"| {r['Hm0_target']} | {r['Tp_target']} | {r['h']} | {r['dx']} | {alpha} | {r['waves']} ({r['zero_crossing_waves']}) | "
                     f"{r['particles']} | {r['steps']} | {r['wall_s']:.1f} | {r['Hm0']:.4f} ({e['Hm0'] * 100:+.2f} %) | "
                     f"{r['Tp']:.3f} ({e['Tp'] * 100:+.2f} %) | {e['Hm0_incident'] * 100:+.2f} % | {r['Kr']:.3f} | "
                     f"{r['H13']:.4f} | {r['Hmax']:.4f} | {r.get('device', '')} | "
                     f"{_verdict(r['passed']) if enough else 'shown (fewer than 200 waves)'} |")
    return lines + [""]


def wall_section(res, out):
    lines = ["## Thin wall between two reservoirs (multi-node ghosts; the paper's cost argument)", "",
             "A wall of thickness s on the bed, water 0.30 m on the left and 0.20 m on the right, 3 s. "
             "Multi-node ghosts at dx = s/4 against classical ghosts at dx = s/8 (classical is refused at s/4). "
             "Criteria: each side hydrostatic within 1 %, levels held within dx/2, net horizontal load within "
             "2 % of rho g (h1^2 - h2^2)/2, nothing inside a solid.", "",
             "| ghosts | s [m] | dx | particles | ghosts | steps | wall [s] | left bottom | right bottom | wall left | wall right | Fx error | level change | inside | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        e = r["errors"]
        lev = max(r["level_change_over_dx"].values())
        ok = all(abs(v) <= 0.01 for v in e.values()) and abs(r["Fx_error"]) <= 0.02 and lev < 0.5 \
            and r["inside_solids"] == 0
        lines.append(f"| {r['ghosts']} | {r['s']} | s/{round(r['s'] / r['dx'])} | {r['particles']} | "
                     f"{r['ghost_particles']} | {r['steps']} | {r['wall_s']:.1f} | {e['left_bottom'] * 100:+.2f} % | "
                     f"{e['right_bottom'] * 100:+.2f} % | {e['wall_left_0.25h1'] * 100:+.2f} % | "
                     f"{e['wall_right_0.25h2'] * 100:+.2f} % | {r['Fx_error'] * 100:+.2f} % | {lev:.3f} dx | "
                     f"{r['inside_solids']} | {_verdict(ok)} |")
    if len(res) == 2:
        m, c = res
        lines += ["", f"Particles: multi-node {m['particles']} against classical {c['particles']} "
                  f"({c['particles'] / m['particles']:.2f} x); steps {m['steps']} against {c['steps']}; wall time "
                  f"{m['wall_s']:.1f} s against {c['wall_s']:.1f} s ({m['wall_s'] / c['wall_s'] * 100:.1f} %). "
                  f"Load difference {abs(m['Fx'] / c['Fx'] - 1) * 100:.2f} %."]
    return lines + [""]


def _case_key(r):
    """What makes a result the same comparison (a later run of it replaces an earlier one)."""
    return json.dumps([r["case"], r.get("diffusion"), r.get("ghosts") if r["case"] == "thin_wall" else None,
                       r.get("T"), r.get("h"), r.get("H_target"), r.get("second_order"),
                       r.get("dx") if r["case"] == "still_tank" else None]
                      + ([r["hinge_height"]] if r["case"] == "flap_flume" else [])
                      + ([r.get("matching", "flux")] if r["case"] == "wave_flume" and r.get("second_order") else []))


def load_results(out, size):
    """Every results_<size>*.json in ``out`` (a full run, or runs of some cases: --only, --tag),
    oldest file first, so that a case run again replaces its earlier result."""
    paths = sorted(glob.glob(os.path.join(out, f"results_{size}*.json")), key=os.path.getmtime)
    if not paths:
        raise FileNotFoundError(f"no results_{size}*.json in {out}: run `python -m tools.validation.validate run` first")
    merged, meta, sources = {}, {}, []
    for path in paths:
        with open(path) as f:
            data = json.load(f)
        meta = data
        for r in data["results"]:  # each row keeps the numerics options of the run it came from
            merged[_case_key(r)] = dict(r, numerics=r.get("numerics", data.get("numerics") or {}))
        sources.append(f"`{os.path.basename(path)}` ({data.get('device')}, {len(data['results'])} case(s))")
    meta = dict(meta, sources=sources)
    return meta, list(merged.values())


def write_report(out, size="full"):
    data, res = load_results(out, size)
    lines = ["# wsph validation report", "", f"Size `{size}`, warp {data['warp']} (device per row). "
             "Reproduce with `make validate` (or `python -m tools.validation.validate run --size full --device cuda` "
             "then `python -m tools.validation.validate report`).", "",
             "Merged from (oldest first; a case run again replaces its earlier result): "
             + ", ".join(data["sources"]) + ".", ""]
    options = {json.dumps(r["numerics"], sort_keys=True) for r in res}
    if len(options) == 1 and res[0]["numerics"]:
        lines += ["Numerics options of every case (`--numerics`): "
                  + ", ".join(f"`{k} = {v}`" for k, v in res[0]["numerics"].items()) + ".", ""]
    elif len(options) > 1:
        lines += ["The rows come from runs with different numerics options (`--numerics`); each section "
                  "that depends on them names them per row.", ""]
    still = [r for r in res if r["case"] == "still_tank"]
    dam = [r for r in res if r["case"] == "dam_break"]
    impact = [r for r in res if r["case"] == "dam_break_wall"]
    sensors = [r for r in res if r["case"] == "dam_break_sensors"]
    turned = [r for r in res if r["case"] == "turned_walls"]
    flume = [r for r in res if r["case"] == "wave_flume"]
    flap = [r for r in res if r["case"] == "flap_flume"]
    wall = [r for r in res if r["case"] == "thin_wall"]
    absorption = [r for r in res if r["case"] == "absorption"]
    irregular = [r for r in res if r["case"] == "irregular_sea"]
    if still:
        lines += still_section(still, out)
    if dam:
        lines += dam_section(dam[0], out)
    if impact:
        lines += impact_section(impact[0], out)
    if sensors:
        lines += sensors_section(sensors[0], out)
    if turned:
        lines += turned_section(turned[0])
    if flume:
        lines += flume_section(flume, out)
    if flap:
        lines += flap_section(flap, out)
    if wall:
        lines += wall_section(wall, out)
    if absorption:
        lines += absorption_section(absorption)
    if irregular:
        lines += irregular_section(irregular)
    tmp = os.path.join(out, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(out, "report.md"))
    print("wrote", os.path.join(out, "report.md"))
