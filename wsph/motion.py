"""Prescribed body motions (the piston wavemaker), sampled into tables for the device.

A motion is anything with ``sample(t) -> (disp (N, 2), vel (N, 2), acc (N, 2))``
for an array of times t [s] and ``table() -> (step, span, wrap_start, wrap_period)``;
the solver samples it finely once and the kernels interpolate linearly (wrapping
periodic motions), so every motion runs through the same device code.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .waves import (biesel_height_to_stroke, irregular_components, madsen_second_order_amplitude,
                    stokes2_second_harmonic_amplitude, wave_number)


def _ramp(t, t_ramp):
    """Smooth start-up ramp r(t) = (1 - cos(pi t / t_ramp)) / 2 for t < t_ramp, 1 after; and r', r''."""
    t = np.asarray(t, dtype=np.float64)
    if t_ramp <= 0:
        one = np.ones_like(t)
        return one, 0 * one, 0 * one
    q = np.clip(t / t_ramp, 0.0, 1.0)
    inside = (t >= 0) & (t < t_ramp)
    r = np.where(t < 0, 0.0, 0.5 * (1 - np.cos(np.pi * q)))
    dr = np.where(inside, 0.5 * np.pi / t_ramp * np.sin(np.pi * q), 0.0)
    ddr = np.where(inside, 0.5 * (np.pi / t_ramp) ** 2 * np.cos(np.pi * q), 0.0)
    return r, dr, ddr


#: how a periodic paddle starts (``PistonSine.start``)
PISTON_STARTS = ("sine", "rest")


@dataclass
class PistonSine:
    """A horizontal piston x_p(t) = r(t) f(t) with the periodic law X(t) = (S0/2) sin(w t) + e2 sin(2 w t)
    and the smooth ramp r (docs/design.md, "Ghosts": moving bodies).

    start "sine": f(t) = X(t). The paddle leaves x = 0 at its largest speed S0/2 w, which the
              ramp (default two periods) softens.
    start "rest": f(t) = X(t + t0) - X(t0), with t0 the phase where X has its minimum (X'(t0) = 0,
              t0 = -T/4 for e2 = 0): the same periodic motion, started at one end of the stroke
              at rest, so x(0) = 0 and v(0) = 0 without a ramp (default none). For e2 = 0,
              f = (S0/2)(1 - cos w t): the paddle swings over [0, S0] and the steady crests come
              T/4 later than with "sine".

    stroke     full stroke S0 [m]
    period     T [s]
    ramp       start-up ramp duration [s], r = (1 - cos(pi t / ramp)) / 2 (default: 2 T for
               "sine", 0 for "rest")
    e2         second-order (Madsen 1971) amplitude [m]; 0 for first order
    start      "sine" or "rest"
    """

    stroke: float
    period: float
    ramp: float | None = None
    e2: float = 0.0
    start: str = "sine"

    def __post_init__(self):
        if not (self.stroke > 0 and self.period > 0):
            raise InputError(f"piston: stroke and period must be > 0, got {self.stroke}, {self.period}")
        if self.start not in PISTON_STARTS:
            raise InputError(f"piston: start must be one of {PISTON_STARTS}, got {self.start!r}")
        if self.ramp is None:
            self.ramp = 2.0 * self.period if self.start == "sine" else 0.0
        if not (math.isfinite(self.ramp) and self.ramp >= 0):
            raise InputError(f"piston: ramp must be >= 0 s, got {self.ramp}")

    @classmethod
    def for_wave(cls, H, T, h, second_order=True, ramp=None, start="sine", g=9.81) -> "PistonSine":
        """The stroke that makes waves of height H in depth h (Biesel), with Madsen's e2 if asked."""
        k = wave_number(T, h, g)
        stroke = H / biesel_height_to_stroke(k, h)
        e2 = madsen_second_order_amplitude(H, T, h, g) if second_order else 0.0
        return cls(stroke=stroke, period=T, ramp=ramp, e2=e2, start=start)

    def design_wave(self, h, g=9.81) -> dict:
        """The wave this paddle makes in depth h: {"H": stroke x Biesel's H/S, "T", "second_order": e2 != 0}
        (for the scene's checks, ``wsph.scene.Scene.wave_warnings``)."""
        H = self.stroke * biesel_height_to_stroke(wave_number(self.period, h, g), h)
        return {"H": float(H), "T": self.period, "second_order": self.e2 != 0.0, "what": "H"}

    def target_elevation(self, t, h, g=9.81) -> np.ndarray:
        """eta_T(t) [m]: the progressive wave this paddle makes, at its face, by linear theory
        (Biesel), r(t) [(H/2) cos(w (t + t0)) + a2 cos(2 w (t + t0))], H = stroke x Biesel's H/S,
        a2 the bound Stokes second harmonic when the paddle has Madsen's term (else 0), r the ramp,
        t0 ``phase_time`` (the crest comes with the paddle's largest forward speed): what an
        absorbing paddle compares its face's elevation with (``wsph.absorption``)."""
        t = np.asarray(t, dtype=np.float64)
        H = self.design_wave(h, g)["H"]
        a2 = stokes2_second_harmonic_amplitude(H, self.period, h, g) if self.e2 != 0.0 else 0.0
        w = 2 * math.pi / self.period
        q = t + self.phase_time
        return _ramp(t, self.ramp)[0] * (0.5 * H * np.cos(w * q) + a2 * np.cos(2 * w * q))

    @property
    def phase_time(self) -> float:
        """t0 [s]: 0 for "sine"; for "rest" the time in (-T/2, 0] of X's minimum, where X' = a1 w
        cos(w t) + 2 w e2 cos(2 w t) = 0 (Newton from -T/4; exactly -T/4 when e2 = 0)."""
        if self.start == "sine":
            return 0.0
        a1, a2 = 0.5 * self.stroke, self.e2
        theta = -0.5 * math.pi
        for _ in range(50):  # X'(theta) / w and its derivative in theta
            f = a1 * math.cos(theta) + 2 * a2 * math.cos(2 * theta)
            df = -a1 * math.sin(theta) - 4 * a2 * math.sin(2 * theta)
            step = f / df
            theta -= step
            if abs(step) < 1e-15:
                break
        return theta * self.period / (2 * math.pi)

    def table(self):
        """(step, span, wrap_start, wrap_period): after the ramp the motion repeats with period T."""
        start = math.ceil(self.ramp / self.period - 1e-9) * self.period
        return self.period / 2000.0, start + 2 * self.period, start, self.period

    def _law(self, t):
        """X(t), X'(t), X''(t) of the periodic law."""
        w = 2 * math.pi / self.period
        a1, a2 = 0.5 * self.stroke, self.e2
        f = a1 * np.sin(w * t) + a2 * np.sin(2 * w * t)
        df = a1 * w * np.cos(w * t) + 2 * w * a2 * np.cos(2 * w * t)
        ddf = -a1 * w * w * np.sin(w * t) - 4 * w * w * a2 * np.sin(2 * w * t)
        return f, df, ddf

    def sample(self, t):
        t = np.asarray(t, dtype=np.float64)
        t0 = self.phase_time
        f, df, ddf = self._law(t + t0)
        if self.start == "rest":
            f = f - self._law(np.float64(t0))[0]
        r, dr, ddr = _ramp(t, self.ramp)
        x = r * f
        v = dr * f + r * df
        a = ddr * f + 2 * dr * df + r * ddf
        z = np.zeros_like(t)
        return np.c_[x, z], np.c_[v, z], np.c_[a, z]


@dataclass
class TimeSeries:
    """A user displacement series x(t) [m] at times t [s] (horizontal), held at its ends.

    Velocity and acceleration are central differences of the series. ``ramp`` [s] > 0 multiplies
    the series by the smooth ramp r(t) = (1 - cos(pi t / ramp)) / 2 over its first ``ramp``
    seconds, so that a series that does not start at rest (x(0) or x'(0) not 0) does; 0 (default)
    plays it as given.
    """

    t: np.ndarray
    x: np.ndarray
    ramp: float = 0.0
    #: the sea it makes, if known (``irregular_piston``): (Hm0 [m], Tp [s]) for the scene's checks
    sea: tuple | None = None
    #: the elevation eta_T [m] it makes at its face, on the times t, if known (``irregular_piston``;
    #: zeros for a paddle that only absorbs): what an absorbing paddle compares with
    eta: np.ndarray | None = None

    def __post_init__(self):
        self.t = np.asarray(self.t, dtype=np.float64)
        self.x = np.asarray(self.x, dtype=np.float64)
        if self.t.ndim != 1 or self.t.shape != self.x.shape or len(self.t) < 3:
            raise InputError("time series: t and x must be 1-D of the same length (>= 3)")
        if np.any(np.diff(self.t) <= 0):
            raise InputError("time series: t must increase strictly")
        if not (math.isfinite(self.ramp) and self.ramp >= 0):
            raise InputError(f"time series: ramp must be >= 0 s, got {self.ramp}")
        if self.eta is not None:
            self.eta = np.asarray(self.eta, dtype=np.float64)
            if self.eta.shape != self.t.shape or not np.all(np.isfinite(self.eta)):
                raise InputError("time series: eta must be finite and of the shape of t")

    def design_wave(self, h, g=9.81) -> dict | None:
        """{"H": Hm0, "T": Tp, "second_order": False} of the sea it was made for, or None."""
        if self.sea is None:
            return None
        return {"H": float(self.sea[0]), "T": float(self.sea[1]), "second_order": False, "what": "Hm0"}

    def target_elevation(self, t, h=None, g=9.81):
        """eta_T(t) [m] at the face (the series' ``eta``, ramped like x; 0 after its end), or None."""
        if self.eta is None:
            return None
        t = np.asarray(t, dtype=np.float64)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        return np.where(inside, np.interp(t, self.t, self.eta), 0.0) * _ramp(t - self.t[0], self.ramp)[0]

    def table(self):
        """Sampled at a quarter of the finest spacing over the series; held after its end."""
        step = max(float(np.min(np.diff(self.t))) / 4.0, (self.t[-1] - self.t[0]) / 2.0e5)
        return step, float(self.t[-1]) + 2 * step, 0.0, 0.0

    def sample(self, t):
        t = np.asarray(t, dtype=np.float64)
        v_s = np.gradient(self.x, self.t)
        a_s = np.gradient(v_s, self.t)
        f = np.interp(t, self.t, self.x)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        df = np.where(inside, np.interp(t, self.t, v_s), 0.0)
        ddf = np.where(inside, np.interp(t, self.t, a_s), 0.0)
        r, dr, ddr = _ramp(t - self.t[0], self.ramp)
        x = r * f
        v = dr * f + r * df
        a = ddr * f + 2 * dr * df + r * ddf
        z = np.zeros_like(t)
        return np.c_[x, z], np.c_[v, z], np.c_[a, z]


def irregular_piston(Hm0, Tp, h, duration, band=None, gamma=3.3, seed=0, spectrum="jonswap", ramp=None,
                     repeat=None, samples_per_period=40, g=9.81) -> TimeSeries:
    """The piston motion of an irregular sea (``wsph.waves.irregular_components``) as a
    ``TimeSeries`` over [0, duration]: each component's stroke from Biesel's transfer function,

        x_p(t) = sum_n (a_n / m1(k_n h)) sin(2 pi f_n t + phi_n),   m1 = H/S (``biesel_height_to_stroke``),

    so that far from the paddle eta = sum_n a_n cos(2 pi f_n t - k_n x + phi_n) (the wave's crest
    comes with the paddle's largest forward speed). The components repeat after ``repeat``
    seconds (df = 1 / repeat; default ``duration``), so a record over a whole repeat period
    carries the target m0 exactly; the series covers [0, duration] (the run's span), is
    sampled ``samples_per_period`` times per period of the band's highest frequency and
    multiplied by the smooth ramp over ``ramp`` seconds (default 2 Tp). The second-order (bound
    long wave and sub/super-harmonic) paddle correction is not applied: the sea is linear.
    Bad input is an InputError.
    """
    try:
        f, a, phi = irregular_components(Hm0, Tp, duration if repeat is None else repeat, band, gamma, seed, spectrum)
        m1 = np.asarray(biesel_height_to_stroke(np.atleast_1d(wave_number(1.0 / f, h, g)), h))
    except ValueError as e:
        raise InputError(f"irregular sea: {e}") from None
    if not (samples_per_period >= 8):
        raise InputError(f"irregular sea: samples_per_period must be >= 8, got {samples_per_period}")
    if not (math.isfinite(duration) and duration > 0):
        raise InputError(f"irregular sea: duration must be > 0 s, got {duration}")
    step = 1.0 / (float(f.max()) * samples_per_period)
    t = np.arange(0.0, float(duration) + 0.5 * step, step)
    blocks = np.array_split(t, max(1, t.size // 4096))  # in blocks: an hour of waves has ~1e4 components
    x = np.concatenate([np.sin(2.0 * np.pi * np.outer(tb, f) + phi) @ (a / m1) for tb in blocks])
    eta = np.concatenate([np.cos(2.0 * np.pi * np.outer(tb, f) + phi) @ a for tb in blocks])  # at the face, x = 0
    return TimeSeries(t, x, ramp=2.0 * float(Tp) if ramp is None else float(ramp), sea=(float(Hm0), float(Tp)),
                      eta=eta)


def motion_table(motion):
    """(dt, disp (N, 2), vel, acc, wrap_start, wrap_period) sampled from t = 0 on the motion's own
    grid (independent of the run's end time, so a resumed run interpolates the same table)."""
    step, span, wrap_start, wrap_period = motion.table()
    d, v, a = motion.sample(_table_times(step, span))
    return step, d, v, a, wrap_start, wrap_period


def _table_times(step, span):
    return np.arange(int(math.ceil(span / step)) + 2) * step


def target_table(motion, h, g=9.81):
    """The target elevation eta_T (N,) [m] on ``motion_table``'s grid (for an absorbing paddle)."""
    step, span, _, _ = motion.table()
    return motion.target_elevation(_table_times(step, span), h, g)
