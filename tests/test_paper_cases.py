"""CI-size versions of the paper's two cases (coarse dx, short span; full runs: scenes/ on a GPU).

Waves reach the structure, the front-wall pressures are finite and positive under the crest,
and no fluid particle ends up inside a solid.
"""
import os

import numpy as np
import pytest
import warp as wp

import wsph
from wsph.simulation import Simulation

wp.config.quiet = True
SCENES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes")


@pytest.mark.parametrize("start", ["rest", "sine"])
def test_horizontal_deck_paddle_start_is_gentle(start):
    """The deck's start-ups keep the paddle within the steady motion's speed S0/2 w and within
    1.5 x its acceleration S0/2 w^2. From rest (the default) the paddle follows (S0/2)(1 - cos w t)
    from t = 0; the ramped sine (ramp 0.5 T) follows S0/2 sin w t exactly after its ramp (the 0.1 T
    ramp of an earlier default overshot to 1.24 m/s and 19.6 m/s^2, and a particle at the paddle
    face left the density band at t = 0.25 s on the H100). Checked on the motion table the solver
    interpolates (T / 2000 steps)."""
    sc = wsph.load_scene(os.path.join(SCENES, "horizontal_deck.py"), dx=0.02, t_end=3.6, paddle_start=start)
    motion = [b.motion for b in sc.bodies if b.motion is not None][0]
    t = np.arange(0.0, 3.6, motion.period / 2000.0)
    _, v, a = motion.sample(t)
    w = 2 * np.pi / motion.period
    a1 = 0.5 * motion.stroke
    assert a1 == pytest.approx(0.125)  # S0 = 0.25 m: the stroke that makes the paper's second-order wave
    assert np.abs(v[:, 0]).max() <= a1 * w * 1.001
    assert np.abs(a[:, 0]).max() <= 1.5 * a1 * w * w
    late = t >= motion.ramp
    x, _, _ = motion.sample(t[late])
    law = a1 * (1 - np.cos(w * t[late])) if start == "rest" else a1 * np.sin(w * t[late])
    np.testing.assert_allclose(x[:, 0], law, atol=1e-12)  # no phase lag after the ramp


def test_paper_scenes_set_c0_and_band_from_the_speeds_they_state():
    """c0 = 10 U and the density band max(0.05, 1.5 U / c0) from the largest speed each paper
    scene expects (the jets of the deck's slams at 8 m/s, 2.7 x 8 m/s; the breakwater's jets
    through its openings, sqrt(2 g (h + H)))."""
    deck = wsph.load_scene(os.path.join(SCENES, "horizontal_deck.py"), dx=0.02)
    assert deck.numerics().c0 == pytest.approx(10 * 2.7 * 8.0) and deck.density_band == pytest.approx(0.15)
    bw = wsph.load_scene(os.path.join(SCENES, "perforated_breakwater.py"), dx=0.02)
    u = (2 * 9.81 * (0.4 + 0.1)) ** 0.5
    assert bw.numerics().c0 == pytest.approx(10 * u) and bw.density_band == pytest.approx(0.15)
    calm = wsph.load_scene(os.path.join(SCENES, "horizontal_deck.py"), dx=0.02, slam_speed=0.0)
    assert calm.numerics().c0 == pytest.approx(10 * (9.81 * 0.65) ** 0.5) and calm.density_band == 0.05


def test_paper_scenes_keep_the_papers_ghost_velocity():
    """The solver's default ghost velocity is "conditioned" (MLS where the node's fit is well
    conditioned, docs/design.md "Decisions"); the paper's two cases keep the paper's MLS, with which
    their published runs were made, and take the other through their ``ghost_velocity`` parameter."""
    from wsph.numerics import Numerics

    assert Numerics(dx=0.02).ghost_velocity == "conditioned"
    for name in ("horizontal_deck.py", "perforated_breakwater.py"):
        assert wsph.load_scene(os.path.join(SCENES, name), dx=0.02).numerics().ghost_velocity == "mls"
        other = wsph.load_scene(os.path.join(SCENES, name), dx=0.02, ghost_velocity="conditioned")
        assert other.numerics().ghost_velocity == "conditioned"
    assert wsph.load_scene(os.path.join(SCENES, "wave_flume.py"), dx=0.03).numerics().ghost_velocity == "conditioned"


def _breakwater_first_waves(sc, n_outputs, t_after):
    """Run a coarse breakwater scene on the CPU and check what its first waves do at the slotted wall."""
    sim = Simulation(sc, device="cpu")
    assert all(b.mode == "multi" for b in sim.solver.solids.blocks[2:])
    records = []
    sim.run(progress=lambda p: records.append(p.record) if p.record is not None else None)
    pr = sim.probes()
    t = pr["gauges"]["t"]
    front = pr["gauges"]["front"]
    # the waves have reached the wall: at 3 dx per wave height the crest is damped on the way (the
    # full-resolution run has H / dx = 22), so only a quarter of H is asked for here
    assert np.nanmax(front[t > t_after]) > 0.25 * 0.06
    sea = {k: v for k, v in pr["pressure"].items() if k.startswith("front_sea_")}
    z = np.array([sc.probes[[p.name for p in sc.probes].index(k)].z for k in sea])
    vals = np.array(list(sea.values()))  # (probes, times)
    crest = int(np.argmax(front))
    submerged = z < sc.still_water
    p_crest = vals[submerged, crest]
    assert np.all(np.isfinite(vals))
    assert np.all(p_crest > 0)
    # under the crest the seaward face carries more than the still-water pressure at mid-depth
    dyn = pr["dynamic_pressure"]
    mid = min(sea, key=lambda k: abs(z[list(sea).index(k)] - 0.5 * sc.still_water))
    assert dyn[mid][crest] > 0
    # no particle inside a solid at any output (docs/design.md, "Ghosts": the contact). With the
    # paper's wall (wall_contact=False) the jets through the 4-dx openings let single particles
    # graze the slotted wall's corners here (0.06-0.22 dx deep, 1-3 particles by t = 3.5 s)
    assert len(records) == n_outputs and [r["particles_inside_solids"] for r in records] == [0] * n_outputs
    assert sim.particles_inside_solids() == 0
    loads = pr["loads"]
    assert np.nanmax(np.abs(loads["front_0.Fx"])) > 0


@pytest.mark.slow
def test_perforated_breakwater_ci_size():
    """dx = 0.02 m with a 0.08 m (4 dx) front wall, one 0.08 m opening above a 0.08 m piece on the bed, a 0.3 m
    chamber in 0.24 m of water, H = 0.06 m (3 dx), T = 0.8 s after a half-period ramp: the first
    crests reach the slotted wall by 1.8 s (the smallest flume that does within the make-test
    budget; the 4 m paper-like layout at this dx is the validate test below).
    c0 = 10 sqrt(2 g (h + H)) = 23.9 m/s (the scene's rule)."""
    sc = wsph.load_scene(os.path.join(SCENES, "perforated_breakwater.py"), s=0.08, dx=0.02, L=1.6, B=0.3,
                         depth=0.24, wall_top=0.4, d2=0.08, openings="0.08", t_end=2.0, ramp_periods=0.5, T=0.8,
                         H=0.06, output_every=0.5, probe_every=0.01,
                         density_band=0.05)  # the solver's strict band, not the paper run's
    _breakwater_first_waves(sc, n_outputs=5, t_after=1.0)


@pytest.mark.validate
def test_perforated_breakwater_coarse_paper_layout():
    """dx = 0.02 m with a 0.08 m (4 dx) front wall and 0.08 m openings, 0.6 m chamber, H = 0.06 m, T = 1.15 s,
    in the paper's 0.4 m depth over a 3 m flume (about six minutes on a core).

    c0 = 10 sqrt(2 g (h + H)) = 31 m/s: at this coarse dx the jets through the openings leave the
    5 % density band with the default 20 m/s.
    """
    sc = wsph.load_scene(os.path.join(SCENES, "perforated_breakwater.py"), s=0.08, dx=0.02, L=3.0, B=0.6,
                         d2=0.08, openings="0.16,0.34", t_end=3.5, ramp_periods=1.0, output_every=0.5, c0=31.0, H=0.06,
                         probe_every=0.01, density_band=0.05)  # the solver's strict band, not the paper run's
    _breakwater_first_waves(sc, n_outputs=8, t_after=2.0)


@pytest.mark.slow
def test_horizontal_deck_ci_size():
    """dx = 0.02 m with the deck 4 dx thick, its bottom 2 cm above the still water, a gentler stroke
    (S0/2 = 5 cm, one-period ramp) in 0.3 m of water in a 2 m flume (a third of the paper flume's
    particles at this dx, and c0 = 17 m/s instead of 25: the make-test budget): the first waves
    reach and load the deck. (At this dx the paper's 0.25 m stroke drives water through the 4-dx
    deck: the full case needs dx = H_d/4 on a GPU.)"""
    sc = wsph.load_scene(os.path.join(SCENES, "horizontal_deck.py"), dx=0.02, depth=0.3, deck_thickness=0.08,
                         L=2.0, deck_x=1.0, deck_top_above_swl=0.1, stroke_half=0.05, paddle_start="sine",
                         ramp_periods=1.0, t_end=2.6, output_every=0.4, probe_every=0.01,
                         slam_speed=0.0, density_band=0.05)  # strict: no slam here, c0 = 10 sqrt(g h)
    sim = Simulation(sc, device="cpu")
    assert sim.solver.solids.blocks[-1].mode == "multi"
    sim.run()
    pr = sim.probes()
    assert np.nanmax(pr["gauges"]["front"]) > 0.03
    fz = pr["loads"]["deck.Fz"]
    assert np.all(np.isfinite(fz)) and np.nanmax(np.abs(fz)) > 1.0  # the wave loads the deck [N/m]
    rear = pr["patch"]["rear_deck"]
    assert np.all(np.isfinite(rear[~np.isnan(rear)]))
    assert sim.particles_inside_solids() == 0


def test_report_counts_particles_inside_solids():
    """tools/validation/paper_cases.py report lists, per snapshot, the particles inside each static
    body and the deepest of them (in dx): exact for points at known depths in a rotated square."""
    from tools.validation import paper_cases

    dx, c, s = 0.01, np.array([1.0, 0.5]), 0.1  # a square of side s centred at c, turned by 30 degrees
    a = np.radians(30.0)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    corners = [c + rot @ np.array(v) for v in ((-s / 2, -s / 2), (s / 2, -s / 2), (s / 2, s / 2), (-s / 2, s / 2))]
    geometry = {"bodies": {"block": [list(v) for v in corners], "piston": [[0, 0], [0.1, 0], [0.1, 1], [0, 1]]}}
    # inside at 0.3 dx and 2.0 dx from the nearest face; outside at 0.5 dx; one in the piston's rest box
    pts = [c + rot @ np.array([0.0, s / 2 - 0.3 * dx]), c + rot @ np.array([s / 2 - 2.0 * dx, 0.0]),
           c + rot @ np.array([0.0, s / 2 + 0.5 * dx]), np.array([0.05, 0.5])]
    snap = {"x": np.array([p[0] for p in pts]), "z": np.array([p[1] for p in pts])}
    found = paper_cases.inside_solids(geometry, snap, dx)
    assert list(found) == ["block"]
    count, deepest = found["block"]
    assert count == 2 and deepest == pytest.approx(2.0, abs=1e-9)


def test_report_gives_the_weakly_compressible_regime():
    """The paper-case report takes the largest max |u| / c0 and the largest shares beyond 1 % and 5 %
    of the hydrostatic density over the log's outputs, each with its time; older logs without them
    give no row."""
    from tools.validation import paper_cases

    recs = [{"t": 0.0, "mach_max": 0.0, "density_share_over_1pc": 0.0, "density_share_over_5pc": 0.0},
            {"t": 1.0, "mach_max": 0.25, "density_share_over_1pc": 0.02, "density_share_over_5pc": 1e-5},
            {"t": 2.0, "mach_max": 0.1, "density_share_over_1pc": 0.03, "density_share_over_5pc": 0.0}]
    rows = dict(paper_cases._compressibility_rows(recs))
    assert rows["max |u| / c0 at the outputs (log.jsonl): largest"] == "0.250 at t = 1.000 s"
    assert rows["share of particles beyond 1 % of the hydrostatic density (log.jsonl): largest"] == "0.03 at t = 2.000 s"
    assert rows["share of particles beyond 5 % of the hydrostatic density (log.jsonl): largest"] == "1e-05 at t = 1.000 s"
    assert paper_cases._compressibility_rows([{"t": 0.0}]) == []


def test_report_gives_the_spray_retired_as_it_left_the_flume():
    """The paper-case report gives the last output's retired spray with its share of the water
    (mass in the flow + retired mass) and the first output that had any; a log without the
    counts (an older run) gives no row."""
    from tools.validation import paper_cases

    recs = [{"t": 0.0, "mass": 100.0, "particles_escaped": 0, "mass_escaped": 0.0},
            {"t": 0.5, "mass": 99.99, "particles_escaped": 7, "mass_escaped": 0.01},
            {"t": 1.0, "mass": 99.98, "particles_escaped": 14, "mass_escaped": 0.02}]
    rows = dict(paper_cases._escaped_rows(recs))
    assert rows["spray that left the flume, retired (log.jsonl): at the last output"] == \
        "14 particles, 0.02 kg/m (0.0002 of the water), the first by t = 0.500 s"
    assert dict(paper_cases._escaped_rows(recs[:1]))[
        "spray that left the flume, retired (log.jsonl): at the last output"] == "0 particles, 0 kg/m (0 of the water)"
    assert paper_cases._escaped_rows([{"t": 0.0, "mass": 1.0}]) == []


def test_paper_case_runs_take_numerics_options_and_keep_them(tmp_path, capsys):
    """``paper_cases run --numerics cfl_acoustic=1.5``: the run's config and plan record it (a
    resume keeps it: tests/test_resume.py), and a resume that asks for other numerics is refused."""
    import json

    from tools.validation import paper_cases as pc

    sets = ["--set", "s=0.08", "--set", "dx=0.02", "--set", "L=1.6", "--set", "B=0.3", "--set", "depth=0.24",
            "--set", "wall_top=0.4", "--set", "d2=0.08", "--set", "openings=0.08", "--set", "T=0.8",
            "--set", "H=0.06"]
    out = tmp_path / "bw"
    base = ["run", "--case", "breakwater", "--device", "cpu", "--out", str(out), "--t-end", "0.1", "--segment", "0.05",
            "--silent", *sets]
    assert pc.main(base + ["--numerics", "cfl_acoustic=1.5"]) == 0
    cfg = json.loads((out / "run" / "config.json").read_text())
    assert cfg["numerics"]["cfl_acoustic"] == 1.5
    assert json.loads((out / "plan.json").read_text())["numerics"] == {"cfl_acoustic": 1.5}
    capsys.readouterr()
    assert pc.main(base[:-len(sets)] + ["--numerics", "cfl_acoustic=0.5"]) == 2
    assert "--numerics {'cfl_acoustic': 1.5}" in capsys.readouterr().err


def test_a_resumed_paper_case_keeps_the_stopping_error_with_its_session(tmp_path):
    """A paper case stopped by an error and resumed (after the cause was fixed) ends complete with
    ``error`` null; the error stays in the record of the session it stopped."""
    import json

    from tools.validation import paper_cases as pc

    sets = ["--set", "s=0.08", "--set", "dx=0.02", "--set", "L=1.6", "--set", "B=0.3", "--set", "depth=0.24",
            "--set", "wall_top=0.4", "--set", "d2=0.08", "--set", "openings=0.08", "--set", "T=0.8",
            "--set", "H=0.06"]
    out = tmp_path / "bw"
    base = ["run", "--case", "breakwater", "--device", "cpu", "--out", str(out), "--t-end", "0.06", "--segment", "0.03",
            "--silent"]
    assert pc.main(base + sets + ["--wall-limit", "0"]) == pc.EXIT_INCOMPLETE  # stops before its first segment
    path = out / "summary.json"
    summary = json.loads(path.read_text())
    summary["error"] = "run stopped at t = 0.0 s: a stand-in for the error of the first session"
    path.write_text(json.dumps(summary))
    assert pc.main(base) == 0
    done = json.loads(path.read_text())
    assert done["complete"] is True and done["error"] is None and done["t"] == pytest.approx(0.06)
    assert [s.get("error") for s in done["sessions"]] == [summary["error"], None]


def test_a_branch_continues_a_run_in_another_summation_order(tmp_path, capsys):
    """``run --pause-at T`` stops resumably with a checkpoint at T; ``branch --order-seed S`` copies
    the run there with its particles in another order in memory (ids kept) and ``run`` continues
    both. Up to T the two are one run; after it they differ by float32 rounding only (a smooth
    flow at this size: positions within 1e-4 dx over 0.02 s), and the branch's plan and summary
    say where it branched. A branch at a time the run has no checkpoint is refused."""
    import json

    from tools.validation import paper_cases as pc
    from wsph.run_folder import RunFolder

    sets = ["--set", "s=0.08", "--set", "dx=0.02", "--set", "L=1.6", "--set", "B=0.3", "--set", "depth=0.24",
            "--set", "wall_top=0.4", "--set", "d2=0.08", "--set", "openings=0.08", "--set", "T=0.8",
            "--set", "H=0.06"]
    a, b = tmp_path / "a", tmp_path / "b"
    base = ["--case", "breakwater", "--device", "cpu", "--t-end", "0.04", "--segment", "0.04", "--silent"]
    assert pc.main(["run", "--out", str(a), "--pause-at", "0.02", *base, *sets]) == pc.EXIT_INCOMPLETE
    assert "(--pause-at)" in capsys.readouterr().err
    assert pc.main(["branch", str(a), "--out", str(b), "--order-seed", "3", "--at", "0.01"]) == 2
    assert "not at --at 0.01 s" in capsys.readouterr().err
    assert pc.main(["branch", str(a), "--out", str(b), "--order-seed", "3", "--at", "0.02"]) == 0
    state_a, _ = RunFolder.open(str(a / "run")).load_checkpoint()
    state_b, _ = RunFolder.open(str(b / "run")).load_checkpoint()
    assert not np.array_equal(state_a["ids"], state_b["ids"])  # another order in memory
    for s in (state_a, state_b):
        s["order"] = np.argsort(s["ids"])
    for k in ("x", "u", "rho", "mass"):  # the same particles in the same state
        np.testing.assert_array_equal(state_a[k][state_a["order"]], state_b[k][state_b["order"]])
    assert json.loads((b / "plan.json").read_text())["branch"]["t"] == pytest.approx(0.02)
    for d in (a, b):
        assert pc.main(["run", "--out", str(d), *base]) == 0
    end = [RunFolder.open(str(d / "run")).load_checkpoint()[0] for d in (a, b)]
    assert all(float(s["time"][0]) == pytest.approx(0.04) for s in end)
    xa, xb = (s["x"][np.argsort(s["ids"])] for s in end)
    assert np.abs(xa - xb).max() <= 1e-4 * 0.02
    summary = json.loads((b / "summary.json").read_text())
    assert summary["complete"] is True and summary["branch"]["order_seed"] == 3


def test_running_mean_keeps_the_length_of_a_series_shorter_than_its_window():
    """A series of 13 samples smoothed over 20 (a short run's T/20 window) gives 13 means, each of
    the samples within the window's half-width (at most all 13), NaN left out."""
    from tools.validation.series import running_mean

    v = np.arange(13, dtype=float)
    v[3] = np.nan
    m = running_mean(v, 20)
    assert m.shape == (13,)
    ok = np.isfinite(v)
    for i in range(13):
        lo, hi = max(0, i - 6), min(13, i + 7)  # np.convolve 'same' centres a 13-sample window
        assert m[i] == pytest.approx(v[lo:hi][ok[lo:hi]].mean())
    np.testing.assert_allclose(running_mean(v, 3)[5:8], [5.0, 6.0, 7.0])


def test_a_runs_report_draws_its_figures_beside_the_run_unless_told(tmp_path):
    """``paper_cases report`` without ``--figures`` draws into DATA/figures, never the repository's
    published docs/figures; a folder given is used as given."""
    from tools.validation import paper_cases

    data = tmp_path / "breakwater"
    assert paper_cases.figures_folder(str(data)) == str(data / "figures")
    assert paper_cases.figures_folder(str(data), str(tmp_path / "pub")) == str(tmp_path / "pub")
    assert not paper_cases.figures_folder(str(data)).startswith(os.path.join(paper_cases.REPO, "docs"))
    assert paper_cases._within(str(data / "figures" / "a.png"), str(data))
    assert not paper_cases._within(str(tmp_path / "pub" / "a.png"), str(data))
