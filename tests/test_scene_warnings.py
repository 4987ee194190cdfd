"""Warnings when a scene is built (``wsph.scene.Scene.wave_warnings``, ``wsph.errors.SceneWarning``):
a paddle wave beyond breaking or beyond its theory, too few particles per wave height, a c0 too
low: one line each, naming the parameter; a scene inside every limit gets none."""
import os
import warnings

import pytest

import wsph
from wsph import waves
from wsph.errors import SceneWarning

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FLUME = os.path.join(ROOT, "scenes", "wave_flume.py")


def scene_warnings(path=FLUME, numerics=None, **params):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sc = wsph.load_scene(path, **params)
        if numerics:
            sc.set_numerics(**numerics)
            sc.validate()
    return [str(w.message) for w in caught if issubclass(w.category, SceneWarning)]


def test_breaking_limits():
    """Miche: H_b = 0.142 L tanh kh; McCowan: H_b = 0.78 h. T = 1 s, h = 0.3 m: L = 1.37295 m,
    kh = 1.37292, H_b(Miche) = 0.1714 m; a 3 s wave in 0.1 m breaks by depth first (0.078 m)."""
    assert waves.miche_limit(1.0, 0.3) == pytest.approx(0.142 * 1.37295 * 0.879357, rel=1e-5)
    assert waves.mccowan_limit(0.1) == pytest.approx(0.078)
    w = scene_warnings(H=0.18, dx=0.018)
    assert len(w) == 1 and "Miche" in w[0] and "--set H=VALUE" in w[0]
    w = scene_warnings(H=0.085, T=3.0, h=0.1, dx=0.0085, L=3.0)
    assert any("McCowan" in m and "--set H=VALUE" in m for m in w)


def test_outside_the_paddle_theory():
    """First order with a2/a1 = 19 % (T = 1 s, h = 0.3 m, H = 0.1 m) is outside linear theory;
    with Madsen's term the same wave is inside (U = 7 < 26.3), and a long wave in shallow water
    (T = 3 s, h = 0.2 m, H = 0.06 m: U = 94) is beyond second order."""
    assert waves.wave_theory_range(0.1, 1.0, 0.3)["harmonic_ratio"] == pytest.approx(0.19, abs=0.01)
    w = scene_warnings(H=0.1, dx=0.01, second_order=False)
    assert len(w) == 1 and "linear paddle theory" in w[0] and "second_order=True" in w[0]
    assert scene_warnings(H=0.1, dx=0.01, second_order=True) == []
    w = scene_warnings(H=0.06, T=3.0, h=0.2, dx=0.006, L=3.0)
    assert len(w) == 1 and "Ursell" in w[0]


def test_particles_per_height_and_sound_speed():
    w = scene_warnings(H=0.03, dx=0.01)
    assert len(w) == 1 and "fewer than 10 particles per wave height" in w[0] and "--set dx=VALUE (now 0.01)" in w[0]
    # c0 = 0.5 m/s against the crests' orbital speed (H/2) w / tanh kh = 0.11 m/s and the paddle's
    w = scene_warnings(H=0.03, dx=0.003, numerics={"c0": 0.5})
    assert len(w) == 1 and "c0 = 0.5 m/s" in w[0] and "set_numerics(c0=" in w[0]


def test_irregular_sea_is_judged_by_hm0():
    w = scene_warnings(os.path.join(ROOT, "scenes", "irregular_flume.py"), Hm0=0.04, Tp=1.2, dx=0.004)
    assert w == []
    w = scene_warnings(os.path.join(ROOT, "scenes", "irregular_flume.py"), Hm0=0.04, Tp=1.2, dx=0.01)
    assert len(w) == 1 and "Hm0 / dx = 4" in w[0]


def test_cli_prints_one_warning_line(tmp_path, capsys):
    """`wsph run` shows each as one `wsph: warning:` line on stderr, the run going on."""
    from wsph import cli

    assert cli.main(["run", FLUME, "--set", "H=0.18", "--set", "dx=0.03", "--set", "L=1.2", "--set", "gauges_in_depths=1", "--t-end", "0.01",
                     "--device", "cpu", "--out", str(tmp_path / "run"), "--quiet"]) == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("wsph: warning:")]
    assert len(lines) == 2
    assert any("Miche" in ln for ln in lines) and any("particles per wave height" in ln for ln in lines)
    # `wsph plot` rebuilds the run's scene for its outlines: the run gave the warnings, plot does not
    assert cli.main(["plot", str(tmp_path / "run"), "--out", str(tmp_path / "figs")]) == 0
    assert "wsph: warning:" not in capsys.readouterr().err
