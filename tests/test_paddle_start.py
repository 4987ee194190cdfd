"""How a piston starts (``wsph.motion.PistonSine.start``, ``TimeSeries.ramp``): each law against its
formula, and in a short flume the steady crests of a start from rest arrive T/4 after those of the
ramped sine."""
import math
import os

import numpy as np
import pytest

import wsph
from wsph import waves
from wsph.motion import PistonSine, TimeSeries

SCENES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes")


def ramp(t, tr):
    q = np.clip(t / tr, 0, 1)
    return 0.5 * (1 - np.cos(np.pi * q)), np.where(t < tr, 0.5 * np.pi / tr * np.sin(np.pi * q), 0.0)


def test_rest_start_first_order_is_one_minus_cosine():
    """start="rest", e2 = 0, no ramp (its default): x = (S0/2)(1 - cos w t), v = (S0/2) w sin w t,
    a = (S0/2) w^2 cos w t exactly, so x(0) = v(0) = 0."""
    m = PistonSine(stroke=0.25, period=2.0, start="rest")
    assert m.ramp == 0.0 and m.phase_time == pytest.approx(-0.5, abs=1e-15)
    t = np.linspace(0.0, 6.0, 2401)
    d, v, a = m.sample(t)
    w, a1 = math.pi, 0.125
    np.testing.assert_allclose(d[:, 0], a1 * (1 - np.cos(w * t)), atol=1e-15)
    np.testing.assert_allclose(v[:, 0], a1 * w * np.sin(w * t), atol=1e-14)
    np.testing.assert_allclose(a[:, 0], a1 * w * w * np.cos(w * t), atol=1e-13)
    assert d[0, 0] == 0.0 and abs(v[0, 0]) < 1e-16
    assert d[:, 0].min() >= 0.0 and d[:, 0].max() == pytest.approx(0.25)  # swings over [0, S0]


def test_rest_start_with_madsen_term_is_the_same_motion_from_its_turning_point():
    """With e2 > 0 the "rest" law is X(t + t0) - X(t0), X the sine law, t0 its turning point:
    still x(0) = v(0) = 0, and after any ramp the same periodic motion as "sine" shifted by t0."""
    sine = PistonSine(stroke=0.2, period=1.5, e2=0.01, ramp=0.0)
    rest = PistonSine(stroke=0.2, period=1.5, e2=0.01, start="rest")
    t0 = rest.phase_time
    w = 2 * math.pi / 1.5
    assert -0.75 < t0 < 0 and 0.1 * w * math.cos(w * t0) + 2 * 0.01 * w * math.cos(2 * w * t0) == pytest.approx(0, abs=1e-14)
    t = np.linspace(0.0, 4.5, 901)
    d, v, _ = rest.sample(t)
    ds, vs, _ = sine.sample(t + t0 + 1.5)  # the sine law one period on: no ramp, so X itself
    x0 = sine.sample(np.array([t0 + 1.5]))[0][0, 0]
    np.testing.assert_allclose(d[:, 0], ds[:, 0] - x0, atol=1e-14)
    np.testing.assert_allclose(v[:, 0], vs[:, 0], atol=1e-13)
    assert abs(d[0, 0]) < 1e-16 and abs(v[0, 0]) < 1e-14


def test_ramped_starts_multiply_the_law_by_the_ramp():
    """A ramp r(t) over tr multiplies either law: x = r f, v = r' f + r f'."""
    tr = 0.7
    t = np.linspace(0.0, 3.0, 601)
    w, a1 = 2 * math.pi, 0.05
    r, dr = ramp(t, tr)
    for start, f, df in (("sine", a1 * np.sin(w * t), a1 * w * np.cos(w * t)),
                         ("rest", a1 * (1 - np.cos(w * t)), a1 * w * np.sin(w * t))):
        d, v, _ = PistonSine(stroke=0.1, period=1.0, ramp=tr, start=start).sample(t)
        np.testing.assert_allclose(d[:, 0], r * f, atol=1e-15)
        np.testing.assert_allclose(v[:, 0], dr * f + r * df, atol=1e-14)
    assert PistonSine(stroke=0.1, period=1.0).ramp == 2.0  # "sine" keeps its default of two periods


def test_time_series_ramp_starts_a_moving_series_from_rest():
    t = np.linspace(0.0, 2.0, 2001)
    x = 0.02 + 0.01 * np.sin(3 * t)  # neither at 0 nor at rest at t = 0
    tr = 0.5
    d, v, _ = TimeSeries(t, x, ramp=tr).sample(t)
    r, dr = ramp(t, tr)
    np.testing.assert_allclose(d[:, 0], r * x, atol=1e-15)
    # the series' velocity is a central difference (error ~ 0.03 * 9 * dt^2 / 6 at dt = 1e-3)
    np.testing.assert_allclose(v[1:-1, 0], (dr * x + r * 0.03 * np.cos(3 * t))[1:-1], atol=1e-6)
    assert d[0, 0] == 0 and v[0, 0] == 0
    d0, _, _ = TimeSeries(t, x).sample(t)  # ramp 0: as given
    np.testing.assert_allclose(d0[:, 0], x, atol=1e-15)


@pytest.mark.parametrize("bad", [dict(start="cosine"), dict(ramp=-1.0)])
def test_bad_start_is_an_input_error(bad):
    with pytest.raises(wsph.InputError):
        PistonSine(stroke=0.1, period=1.0, **bad)


@pytest.mark.validate  # long: make validate runs it (pytest -m validate), make test does not
def test_crests_of_a_start_from_rest_come_a_quarter_period_later():
    """Short flume (h = 0.3 m, T = 1 s, H = 0.03 m, dx = 0.03 m, L = 1.5 m), both starts with the
    same one-period ramp: the phase of the first harmonic over the period [2, 3] s at gauges h and
    2h from the paddle lags by T/4 with start="rest" (x_rest(t) = x_sine(t - T/4) + S0/2 once both
    ramps are over, and the flume is linear at H/h = 0.1). Measured -0.241 T and -0.232 T (CPU);
    gauge samples every T/50 and the coarse dx bound the tolerance, T/20."""
    from wsph.simulation import Simulation

    phase = {}
    for start in ("sine", "rest"):
        sc = wsph.load_scene(os.path.join(SCENES, "wave_flume.py"), h=0.3, T=1.0, H=0.03, L=1.5, dx=0.03,
                             ramp_periods=1.0, start=start, gauges_in_depths="1,2", t_end=3.0, output_every=3.0,
                             probe_every=0.02)
        sim = Simulation(sc, device="cpu")
        sim.run()
        g = sim.probes()["gauges"]
        sel = g["t"] >= 2.0 - 1e-9
        phase[start] = [waves.harmonic_amplitudes(g["t"][sel], g[k][sel], 1.0, n_harmonics=1, return_phase=True)[1][0]
                        for k in ("x1h", "x2h")]
    for ps, pr in zip(phase["sine"], phase["rest"]):
        lag = ((ps - pr) / (2 * math.pi) + 0.5) % 1.0 - 0.5  # in periods
        assert lag == pytest.approx(-0.25, abs=0.05)
