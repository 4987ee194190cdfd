"""Warnings when a scene is built (``wsph.scene.Scene.wave_warnings``, ``wsph.errors.SceneWarning``):
a paddle wave beyond breaking or beyond its theory, too few particles per wave height, a c0 too
low: one line each, naming the parameter; a scene inside every limit gets none."""
import math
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
    # gauges to 3 h only: at dx = 0.018 m the viscosity's loss to the default 8 h (5.4 %) would be a second warning
    w = scene_warnings(H=0.18, dx=0.018, gauges_in_depths="2,3")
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


def test_group_velocity_and_viscous_decay_in_their_limits():
    """c_g -> sqrt(g h) in shallow water and g / (2 w) in deep water; the viscous decay of the
    height over d in deep water is exp(-2 nu k^2 d / c_g) with k = w^2 / g, c_g = g / (2 w):
    exp(-4 nu w^5 d / g^3); none without viscosity."""
    g = 9.81
    assert waves.group_velocity(60.0, 0.2) == pytest.approx((g * 0.2) ** 0.5, rel=1e-3)
    w = 2 * math.pi / 0.8
    assert waves.group_velocity(0.8, 50.0) == pytest.approx(g / (2 * w), rel=1e-12)
    nu, d = 3e-4, 2.5
    deep = math.exp(-4 * nu * w**5 * d / g**3)
    assert waves.viscous_height_decay(0.8, 50.0, nu, d) == pytest.approx(deep, rel=1e-10)
    assert waves.viscous_height_decay(0.8, 0.3, 0.0, d) == 1.0
    with pytest.raises(ValueError):
        waves.viscous_height_decay(0.8, 0.3, -1e-4, d)


def test_artificial_viscosity_damping_the_waves_to_the_far_gauge():
    """A 6 m flume at dx = 0.01 m (T = 1 s, h = 0.3 m, H = 0.1 m with Madsen's term: inside every
    other limit) with gauges to 16 h: the artificial viscosity nu = alpha h c0 / 8 lowers the
    height by 1 - exp(-2 nu k^2 d / c_g) = 6.0 % on the way to the farthest gauge, 4.8 m from the
    paddle's face: one warning naming alpha and dx, with that loss; with alpha / 4 (1.5 %) or
    gauges to 3 h only (1.1 %) none."""
    kw = dict(H=0.1, dx=0.01, T=1.0, h=0.3, second_order=True, L=6.0, gauges_in_depths="2,8,16")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneWarning)
        sc = wsph.load_scene(FLUME, **kw)
    num = sc.numerics()
    assert num.artificial_viscosity == pytest.approx(num.alpha * num.h * num.c0 / 8)
    face = max(v[0] for v in sc.bodies[0].polygon.vertices)
    span = max(gg.x for gg in sc.gauges) - face
    assert span == pytest.approx(16 * 0.3)
    loss = 1 - waves.viscous_height_decay(1.0, 0.3, num.artificial_viscosity, span)
    assert 0.055 < loss < 0.065
    w = scene_warnings(**kw)
    assert len(w) == 1 and "artificial viscosity" in w[0] and f"by {loss * 100:.1f} % over the 4.8 m" in w[0]
    assert "set_numerics(alpha=...), --set alpha=VALUE, now 0.01" in w[0] and "--set dx=VALUE (now 0.01)" in w[0]
    assert 1 - waves.viscous_height_decay(1.0, 0.3, num.artificial_viscosity / 4, span) < 0.05
    sc.set_numerics(alpha=0.0025)  # the scene's own warnings came at its load; what it warns of now
    assert sc.wave_warnings() == []
    assert scene_warnings(**{**kw, "gauges_in_depths": "2,3"}) == []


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


def test_a_beach_milder_than_one_in_three_is_warned_once():
    """``Scene.shoreline_warnings``: a wall rising through the still water under it more gently
    than 1:3 (``Scene.MILDEST_BEACH_AT_REST``, the mildest beach whose still water holds in the
    validation) gets one line naming the wall and its slope, whether the container's or a static
    body's; the 1:2 and 1:3 beaches, a 1:10 slope under the water and the wave flume get none."""
    from tests.cases import sloping_bed

    def warned(sc):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sc.validate()
            sc.validate()  # once per scene
        return [str(w.message) for w in caught if issubclass(w.category, SceneWarning)]

    for angle, slope in ((5.7106, "1:10"), (11.3099, "1:5")):
        w = warned(sloping_bed.build(angle, 0.5, sloping_bed.BEACH_SHELF)[0])
        assert len(w) == 1 and w[0].startswith("the container: the wall from (0.15, 0)") and slope in w[0]
        assert "damping zone" in w[0]
    for angle in (26.565, 18.435):
        assert warned(sloping_bed.build(angle, 0.5, sloping_bed.BEACH_SHELF)[0]) == []
    assert warned(sloping_bed.build(5.7106, 0.5, 0.075)[0]) == []  # the slope's top under 0.225 m of water
    # a static body as the beach: a wedge on a flat tank's bed rising 1:10 through the surface
    def wedge(rise):
        sc = wsph.Scene(name="wedge_beach", dx=0.015, t_end=0.5, still_water=0.15)
        sc.tank(0.0, 2.4, 0.0, 0.3)
        sc.body("beach", [(0.3, 0.0), (2.4, 0.0), (2.4, rise)], ghosts="classical")
        sc.fluid_block(0.0, 2.4, 0.0, 0.15)
        return warned(sc)

    w = wedge(0.21)
    assert len(w) == 1 and w[0].startswith("body 'beach': ") and "1:10" in w[0]
    assert wedge(0.84) == []  # 1:2.5
    assert not any("beach" in m for m in scene_warnings(H=0.03, dx=0.005))  # its walls: vertical and the bed
