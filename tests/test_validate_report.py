"""tools/validation/report.py: how the still-tank rows are gated and merged (no simulation)."""
import json
import os

import pytest

from tools.validation.report import write_report

pytest.importorskip("matplotlib")


def still_row(diffusion, dx, max_dz, gated=True, bottom=0.005, drift=0.02):
    return {"case": "still_tank", "diffusion": diffusion, "dx": dx, "gated": gated, "particles": 10, "steps": 5,
            "wall_s": 1.0, "t": [0.0, 1.0], "p_bottom": [2943.0, 2943.0], "rho0gH": 2943.0,
            "p_bottom_error": bottom, "max_abs_dz_over_dx": max_dz, "max_abs_dz_interior_over_dx": max_dz,
            "max_abs_row_drift_over_dx": drift, "max_abs_dz_below_2R_over_dx": max_dz, "inside_solids": 0,
            "history": [[0.5, max_dz / 2, 1e-4], [1.0, max_dz, 2e-4]], "device": "cpu"}


def write(tmp_path, name, rows):
    with open(tmp_path / name, "w") as f:
        json.dump({"device": "cpu", "warp": "1.19.0", "size": "full", "results": rows}, f)


def verdicts(tmp_path):
    write_report(str(tmp_path), "full")
    text = (tmp_path / "report.md").read_text()
    return {(c[1].strip(), c[2].strip()): c[-2].strip() for c in
            (line.split("|") for line in text.splitlines() if line.startswith("| hybrid") or line.startswith("| mc")
             or line.startswith("| delta"))}


def test_still_rows_gate_every_particle_at_dx_over_10_and_show_the_finer_rows(tmp_path):
    """A gated row fails on any particle beyond dx/10 (not only the deep ones) or a bottom error
    over 1 %; rows marked not gated and mc rows are shown; rows of two dx for one diffusion are two
    comparisons, both kept by the merge."""
    write(tmp_path, "results_full_still.json", [
        still_row("hybrid", 0.01, 0.05), still_row("delta", 0.01, 0.12), still_row("mc", 0.01, 0.5),
        still_row("hybrid", 0.005, 0.8, gated=False)])
    v = verdicts(tmp_path)
    assert v == {("hybrid", "0.01"): "PASS", ("delta", "0.01"): "FAIL", ("mc", "0.01"): "shown",
                 ("hybrid", "0.005"): "shown"}
    write(tmp_path, "results_full_still_b.json", [still_row("delta", 0.01, 0.05, bottom=0.011)])
    os.utime(tmp_path / "results_full_still_b.json", (2e9, 2e9))  # the newer file replaces the case
    assert verdicts(tmp_path)[("delta", "0.01")] == "FAIL"
    assert (tmp_path / "still_tank.png").stat().st_size > 0


def test_numerics_options_of_a_validation_run():
    """``validate run --numerics NAME=VALUE``: numbers, booleans and words, applied to every case
    by ``Scene.set_numerics`` (which refuses an unknown name)."""
    from tools.options import numerics_options

    assert numerics_options(["cfl_acoustic=1.5", "wall_contact=false", "diffusion=delta", "kernel_tail_order=2"]) == {
        "cfl_acoustic": 1.5, "wall_contact": False, "diffusion": "delta", "kernel_tail_order": 2}
    assert numerics_options([]) == {} and numerics_options(None) == {}


def test_a_validation_runs_numerics_options_reach_the_absorption_and_irregular_cases(tmp_path, monkeypatch):
    """``validate run --numerics``: the damping zone's and the irregular sea's cases get the options
    too (their flumes set them on the scene, ``absorption.flume_record``), as every other case does."""
    from tools.validation import absorption, irregular_sea, validate

    seen = []

    def reflection(T, h, H, numerics=None, **kw):
        seen.append(("absorption", numerics))
        return {"case": "absorption", "Kr": 0.05, "wall_s": 0.0}

    def irregular(numerics=None, **kw):
        seen.append(("irregular", numerics))
        return {"case": "irregular", "errors": {"Hm0": 0.0, "Tp": 0.0}, "wall_s": 0.0}

    monkeypatch.setattr(absorption, "reflection_case", reflection)
    monkeypatch.setattr(irregular_sea, "irregular_case", irregular)
    validate.main(["run", "--device", "cpu", "--size", "smoke", "--only", "absorption,irregular", "--out", str(tmp_path),
                   "--numerics", "ghost_velocity=mls"])
    assert seen and all(n == {"ghost_velocity": "mls"} for _, n in seen)
    assert {k for k, _ in seen} == {"absorption", "irregular"}


def test_flume_absorption_and_irregular_rows(tmp_path):
    """The damping zone's rows pass below Kr = 10 % over 20 periods; the irregular sea's within 5 %
    over 200 waves; shorter records are shown, not judged."""
    ab = {"case": "absorption", "T": 1.5, "h": 0.3, "H_target": 0.03, "dx": 0.01, "zone": [4.5, 6.7], "strength": 10.0,
          "periods": 20, "particles": 20000, "steps": 1000, "wall_s": 30.0, "H_incident": 0.03, "Kr": 0.04,
          "mass_change": 0.0, "device": "H100"}
    irr = {"case": "irregular_sea", "Hm0_target": 0.04, "Tp_target": 1.0, "h": 0.3, "dx": 0.01, "waves": 200,
           "zero_crossing_waves": 260, "particles": 17000, "steps": 5e5, "wall_s": 160.0, "Hm0": 0.041, "Tp": 1.0,
           "errors": {"Hm0": 0.025, "Tp": 0.0, "Hm0_incident": 0.01}, "Kr": 0.05, "H13": 0.039, "Hmax": 0.07,
           "passed": True, "device": "H100"}
    write(tmp_path, "results_full_flume.json", [ab, dict(ab, T=1.0, Kr=0.12), dict(ab, T=2.0, periods=10), irr])
    write_report(str(tmp_path), "full")
    text = (tmp_path / "report.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| 1.5 |") or line.startswith("| 1.0 |")
            or line.startswith("| 2.0 |") or line.startswith("| 0.04 |")]
    assert [r.split("|")[-2].strip() for r in rows] == ["PASS", "FAIL", "shown (fewer than 20 periods)", "PASS"]


def test_flap_rows_against_the_flap_transfer_function(tmp_path):
    """A flap row passes with every gauge two or more depths out within 5 % of Biesel's flap H and
    nothing inside a solid; the verdict needs two (T, h) pairs with every case passing: one failing
    case fails its pair."""
    def row(T, hinge, ratios, inside=0):
        return {"case": "flap_flume", "T": T, "h": 0.3, "H_target": 0.03, "second_order": False, "hinge_height": hinge,
                "dx": 0.01, "L": 8.0, "particles": 24000, "steps": 1000, "wall_s": 30.0, "device": "H100",
                "inside_solids": inside,
                "gauges": [{"x_over_h": 2 + k, "H": 0.03 * q, "a2": 0.0, "periods": 3} for k, q in enumerate(ratios)]}
    rows = [row(1.0, 0.0, [0.97, 1.02]), row(1.5, 0.0, [0.99, 0.96]), row(1.5, -0.15, [1.06, 1.0])]
    write(tmp_path, "results_full_flap.json", rows)
    write_report(str(tmp_path), "full")
    text = (tmp_path / "report.md").read_text()
    flap = text[text.index("## Flap wave flume"):]
    verdicts = [line.split("|")[-2].strip() for line in flap.splitlines() if line.startswith("| 1.")]
    assert verdicts == ["PASS", "PASS", "FAIL"]
    assert "(1 s, 0.3 m) of 2: **FAIL**" in flap
    write(tmp_path, "results_full_flap.json", [rows[0], rows[1], row(1.5, -0.15, [1.04, 1.0])])
    write_report(str(tmp_path), "full")
    assert "(1 s, 0.3 m), (1.5 s, 0.3 m) of 2: **PASS**" in (tmp_path / "report.md").read_text()


def test_each_row_names_the_artificial_viscosity_of_the_run_it_came_from(tmp_path):
    """Rows merged from runs with different ``--numerics`` keep their own: a flap row run with
    alpha = 0.0025 and one recorded with its alpha show them per row, an older row with neither
    shows the paper's, and the report does not claim one set of options for every case."""
    def row(T, **extra):
        return dict({"case": "flap_flume", "T": T, "h": 0.3, "H_target": 0.03, "second_order": False,
                     "hinge_height": 0.0, "dx": 0.01, "L": 8.0, "particles": 24000, "steps": 1000, "wall_s": 30.0,
                     "device": "H100", "inside_solids": 0,
                     "gauges": [{"x_over_h": 2, "H": 0.03, "a2": 0.0, "periods": 3}]}, **extra)
    write(tmp_path, "results_full_flap.json", [row(1.0), row(1.5, alpha=0.004)])
    with open(tmp_path / "results_full_flap_alpha.json", "w") as f:
        json.dump({"device": "cuda", "warp": "1.19.0", "size": "full", "numerics": {"alpha": 0.0025},
                   "results": [row(2.0)]}, f)
    write_report(str(tmp_path), "full")
    text = (tmp_path / "report.md").read_text()
    alphas = {line.split("|")[1].strip(): line.split("|")[6].strip() for line in text.splitlines()
              if line.startswith(("| 1.0 |", "| 1.5 |", "| 2.0 |"))}
    assert alphas == {"1.0": "the paper's", "1.5": "0.004", "2.0": "0.0025"}
    assert "Numerics options of every case" not in text and "different numerics options" in text


def test_a_beach_run_that_stops_is_a_failed_row_with_its_reason(tmp_path, monkeypatch):
    """``validate run --only turned``: a beach whose run stops (``wsph.RunError``) is recorded with the
    error and fails its row in the report; the other rows are still run and judged."""
    import wsph
    from tests.cases import leaning_plate, sloping_bed
    from tests.cases import turned_body as tb
    from tools.validation import validate

    def quiet(*a, **kw):  # still water within 0.1 % everywhere, decaying, nothing displaced
        return {"particles": 100, "faces": [0.001, -0.001], "probes": [0.001], "depths": [0.3], "r_cut": 0.045,
                "rows": [(0.1, 2e-3, 0.01), (1.0, 1e-3, 0.02)], "inside": 0}

    def slope(angle, t_end, shelf=None, ghost_velocity=None, **kw):
        if shelf is not None and ghost_velocity == "mls":
            raise wsph.RunError("run stopped at t = 0.856 s: 1 particle(s) invalid: id 2130 density outside band")
        return quiet()

    def plate(angle, t_end, **kw):
        return {"most_inside": 0, "first_out_of_band": None, "loads": leaning_plate.hydrostatic_loads(angle)}

    monkeypatch.setattr(tb, "still_water", quiet)
    monkeypatch.setattr(sloping_bed, "still_water", slope)
    monkeypatch.setattr(leaning_plate, "run", plate)
    validate.main(["run", "--device", "cpu", "--size", "full", "--only", "turned", "--out", str(tmp_path)])
    r = json.loads((tmp_path / "results_full_turned.json").read_text())["results"][0]
    stopped = [b for b in r["beaches"] if "stopped" in b]
    assert {b["ghost_velocity"] for b in stopped} == {"mls"}
    assert len(stopped) == len(sloping_bed.BEACH_ANGLES) and all("id 2130" in b["stopped"] for b in stopped)
    assert len(r["beaches"]) == len(sloping_bed.BEACH_ANGLES) * 3 and len(r["plates"]) == len(leaning_plate.ANGLES)
    write_report(str(tmp_path), "full")
    text = (tmp_path / "report.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and ("| mls |" in line
                                                                            or "| conditioned |" in line)]
    assert len(rows) == 2 * len(sloping_bed.BEACH_ANGLES)
    for line in rows:
        assert line.split("|")[-2].strip() == ("FAIL" if "| mls |" in line else "PASS")
        assert ("stopped: run stopped at t = 0.856 s" in line) == ("| mls |" in line)
