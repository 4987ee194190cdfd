"""Wave theory for the wavemaker, the analytic references and gauge analysis (pure numpy).

Symbols: g gravity, h still-water depth, T period, w = 2 pi / T, k wave number, L = 2 pi / k,
H wave height, z up from the still water level (bed at z = -h).  Biesel (1951), Madsen (1971), Dean & Dalrymple (1991).
Scalar inputs give floats; numpy arrays broadcast.  Written to stay finite for large kh (no
cosh/sinh overflow): hyperbolic ratios are evaluated through exp(-x).
"""
import numpy as np

G = 9.81
URSELL_LIMIT = 8.0 * np.pi**2 / 3.0  # Madsen (1971) validity bound on H L^2 / h^3 (about 26.3)


def _out(x):
    return float(x) if np.ndim(x) == 0 else x


def _positive(name, x):
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(x <= 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {x}")
    return x


def _cosh_over_sinh(a, b):
    """cosh(a) / sinh(b) for b > 0, a >= 0, evaluated without overflow."""
    return (np.exp(a - b) + np.exp(-a - b)) / -np.expm1(-2.0 * b)


def _sinh_over_sinh(a, b):
    """sinh(a) / sinh(b) for b > 0, evaluated without overflow."""
    return (np.exp(a - b) - np.exp(-a - b)) / -np.expm1(-2.0 * b)


def _inv_sinh2(x):
    """1 / sinh^2(x) for x > 0 without overflow."""
    e = np.exp(-2.0 * x)
    return 4.0 * e / np.expm1(-2.0 * x) ** 2


def wave_number(T, h, g=G, rtol=1e-14, max_iter=50):
    """Wave number k of the linear dispersion relation  w^2 = g k tanh(k h),  w = 2 pi / T.

    Newton iteration on f(k) = g k tanh(kh) - w^2, f'(k) = g tanh(kh) + g k h sech^2(kh), started
    from Eckart's (1952) approximation k0 = w^2 / (g sqrt(tanh(w^2 h / g))) (within ~5 % for all kh),
    iterated until every relative step is below ``rtol`` (typically 3-5 iterations).
    Source: Airy linear theory, e.g. Dean & Dalrymple (1991), eq. 4.32.  Vectorised over T and h.
    Raises ValueError for T <= 0 or h <= 0 (or non-finite), RuntimeError if Newton does not converge.
    """
    T, h = np.broadcast_arrays(_positive("T", T), _positive("h", h))
    g = float(_positive("g", g))
    w2 = (2.0 * np.pi / T) ** 2
    k = w2 / (g * np.sqrt(np.tanh(w2 * h / g)))
    for _ in range(max_iter):
        kh = k * h
        th = np.tanh(kh)
        sech2 = 4.0 * np.exp(-2.0 * kh) / (1.0 + np.exp(-2.0 * kh)) ** 2
        dk = (g * k * th - w2) / (g * th + g * kh * sech2)
        k = k - dk
        if np.all(np.abs(dk) <= rtol * np.abs(k)):
            return _out(k)
    raise RuntimeError("wave_number: Newton iteration did not converge")


def wavelength(T, h, g=G):
    """Linear wavelength L = 2 pi / k with k from :func:`wave_number` (Airy theory)."""
    return _out(2.0 * np.pi / np.asarray(wave_number(T, h, g)))


def biesel_height_to_stroke(k, h):
    """First-order piston wavemaker transfer function (Biesel 1951), S the full stroke:

        H / S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh) = 4 sinh^2 kh / (sinh 2kh + 2kh)
              = 2 tanh(kh) / (1 + 2kh / sinh 2kh)          (form evaluated here, stable for all kh).

    Limits: shallow water H/S -> kh, deep water H/S -> 2.
    """
    kh = _positive("k", k) * _positive("h", h)
    x = 2.0 * kh
    ratio = 2.0 * x * np.exp(-x) / -np.expm1(-2.0 * x)  # 2kh / sinh(2kh), -> 1 as kh -> 0
    return _out(2.0 * np.tanh(kh) / (1.0 + ratio))


def piston_stroke_for_height(H, T, h, g=G):
    """Full piston stroke S = H / m1 producing a far-field height H (Biesel 1951); m1 = H/S above.

    This is S0 of Madsen (1971); the paddle motion is x_p(t) = (S0/2) sin(w t) [+ e2 sin(2 w t)].
    """
    H = _positive("H", H)
    return _out(H / np.asarray(biesel_height_to_stroke(wave_number(T, h, g), h)))


def madsen_second_order_amplitude(H, T, h, g=G):
    """Amplitude e2 of the second-order piston correction (Madsen 1971), x_p = (S0/2) sin wt + e2 sin 2wt:

        e2 = [H^2 / (32 h)] (3 cosh(kh) / sinh^3(kh) - 2 / m1),   m1 = Biesel H/S.

    It suppresses the spurious free second harmonic the paddle radiates otherwise.  e2 is an
    amplitude (half the second-harmonic stroke), in metres.
    """
    H, h = _positive("H", H), _positive("h", h)
    k = np.asarray(wave_number(T, h, g))
    kh = k * h
    m1 = np.asarray(biesel_height_to_stroke(k, h))
    return _out(H**2 / (32.0 * h) * (3.0 * _inv_sinh2(kh) / np.tanh(kh) - 2.0 / m1))


def madsen_validity(H, T, h, g=G):
    """Ursell-type number U = H L^2 / h^3 and whether U < 8 pi^2 / 3 (~26.3), the range of validity
    of Madsen's (1971) second-order wavemaker theory.  Returns (U, valid)."""
    H, h = _positive("H", H), _positive("h", h)
    U = H * np.asarray(wavelength(T, h, g)) ** 2 / h**3
    valid = U < URSELL_LIMIT
    return _out(U), (bool(valid) if np.ndim(valid) == 0 else valid)


def stokes2_second_harmonic_amplitude(H, T, h, g=G):
    """Bound second-harmonic amplitude of a progressive Stokes 2nd-order wave (Dean & Dalrymple 1991):

        a2 = (k H^2 / 16) (3 coth^3 kh - coth kh) = (pi H^2 / 8L) cosh kh (2 + cosh 2kh) / sinh^3 kh.
    """
    H, h = _positive("H", H), _positive("h", h)
    k = np.asarray(wave_number(T, h, g))
    c = 1.0 / np.tanh(k * h)
    return _out(k * H**2 / 16.0 * (3.0 * c**3 - c))


def stokes2_elevation(x, t, H, T, h, g=G):
    """Free-surface elevation of a progressive Stokes 2nd-order wave (Dean & Dalrymple 1991):

        eta = (H/2) cos(theta) + (k H^2/16)(3 coth^3 kh - coth kh) cos(2 theta),  theta = k x - w t.
    """
    k = np.asarray(wave_number(T, h, g))
    theta = k * np.asarray(x, dtype=float) - 2.0 * np.pi / T * np.asarray(t, dtype=float)
    a2 = stokes2_second_harmonic_amplitude(H, T, h, g)
    return _out(0.5 * H * np.cos(theta) + a2 * np.cos(2.0 * theta))


def stokes2_velocity(x, z, t, H, T, h, g=G):
    """Orbital velocity (u, v) of a progressive Stokes 2nd-order wave, z up from SWL, bed at z = -h
    (Dean & Dalrymple 1991, eqs. 11.31-11.32), theta = k x - w t:

        u = (H/2) w cosh k(h+z) / sinh kh cos(theta) + (3/4)(pi H/L)^2 (w/k) cosh 2k(h+z) / sinh^4 kh cos(2 theta)
        v = (H/2) w sinh k(h+z) / sinh kh sin(theta) + (3/4)(pi H/L)^2 (w/k) sinh 2k(h+z) / sinh^4 kh sin(2 theta)

    (v is the vertical component matching u.)  Returns the tuple (u, v).
    """
    H = _positive("H", H)
    k = np.asarray(wave_number(T, h, g))
    w = 2.0 * np.pi / T
    kh, a = k * h, k * (h + np.asarray(z, dtype=float))
    theta = k * np.asarray(x, dtype=float) - w * np.asarray(t, dtype=float)
    c2 = 0.75 * (0.5 * H * k) ** 2 * (w / k)  # (3/4)(pi H / L)^2 (w/k), pi/L = k/2
    # cosh(2a)/sinh^4(kh) = [cosh(2a)/sinh(2kh)] * 2 coth(kh) / sinh^2(kh)
    f4 = 2.0 / np.tanh(kh) * _inv_sinh2(kh)
    u = (0.5 * H * w * _cosh_over_sinh(a, kh) * np.cos(theta)
         + c2 * _cosh_over_sinh(2.0 * a, 2.0 * kh) * f4 * np.cos(2.0 * theta))
    v = (0.5 * H * w * _sinh_over_sinh(a, kh) * np.sin(theta)
         + c2 * _sinh_over_sinh(2.0 * a, 2.0 * kh) * f4 * np.sin(2.0 * theta))
    return _out(u), _out(v)


def _series(t, eta):
    t, eta = np.asarray(t, dtype=float).ravel(), np.asarray(eta, dtype=float).ravel()
    if t.size != eta.size or t.size < 4:
        raise ValueError("t and eta must have the same length (>= 4)")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(eta))) or np.any(np.diff(t) <= 0.0):
        raise ValueError("t must be finite and strictly increasing, eta finite")
    return t, eta


def harmonic_amplitudes(t, eta, T, n_harmonics=4, return_phase=False):
    """Amplitudes A_n of the harmonics n/T (n = 1..n_harmonics) of a gauge series eta(t).

    The series is cut to its last whole number of periods, [t_end - N T, t_end] with
    N = floor((t_end - t_0) / T) >= 1, and fitted by linear least squares to
        eta(t) ~ c0 + sum_n [a_n cos(n w t) + b_n sin(n w t)],   w = 2 pi / T,
    so A_n = hypot(a_n, b_n) and eta_n = A_n cos(n w t - phi_n), phi_n = atan2(b_n, a_n).
    Over whole periods the basis is (near-)orthogonal, so this equals a Fourier projection but
    also accepts non-uniform sampling.  The mean c0 is fitted and discarded.
    Returns A (shape (n_harmonics,)), or (A, phi) when ``return_phase``.
    """
    t, eta = _series(t, eta)
    T = float(_positive("T", T))
    if int(n_harmonics) < 1:
        raise ValueError("n_harmonics must be >= 1")
    n_per = np.floor((t[-1] - t[0]) / T * (1.0 + 1e-12))
    if n_per < 1:
        raise ValueError("series shorter than one period T")
    sel = t >= t[-1] - n_per * T - 1e-9 * T
    ts, es = t[sel], eta[sel]
    n = np.arange(1, int(n_harmonics) + 1)
    ph = 2.0 * np.pi / T * np.outer(ts, n)
    A = np.column_stack([np.ones_like(ts), np.cos(ph), np.sin(ph)])
    if A.shape[0] < A.shape[1]:
        raise ValueError("too few samples in the fitted window for n_harmonics")
    coef = np.linalg.lstsq(A, es, rcond=None)[0]
    a, b = coef[1:1 + n.size], coef[1 + n.size:]
    amp = np.hypot(a, b)
    return (amp, np.arctan2(b, a)) if return_phase else amp


def spectrum(t, eta):
    """One-sided amplitude spectrum (f, |A(f)|) of a gauge series, Hann window, numpy rFFT.

    A non-uniform series is first resampled linearly onto a uniform grid with the same number of
    points.  Amplitudes are normalised by the window's coherent gain sum(w): a sinusoid of
    amplitude A centred on a bin reads A (2 |X_k| / sum(w); DC and Nyquist bins are not doubled).
    The mean is not removed.  f in Hz, f_k = k / (n dt).
    """
    t, eta = _series(t, eta)
    dt = np.diff(t)
    if np.max(np.abs(dt - dt.mean())) > 1e-6 * dt.mean():
        tu = np.linspace(t[0], t[-1], t.size)
        eta, dt = np.interp(tu, t, eta), np.diff(tu)
    n, d = t.size, float(dt.mean())
    win = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)  # periodic Hann
    amp = 2.0 * np.abs(np.fft.rfft(eta * win)) / win.sum()
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    return np.fft.rfftfreq(n, d), amp


def zero_up_crossing_heights(t, eta):
    """The individual wave heights of a gauge record eta(t) by the zero-up-crossing method
    (Goda, Random Seas and Design of Maritime Structures, 3rd ed. 2010, sec. 2.1): the zero is
    the record's mean level; a wave runs from one up-crossing (eta - mean < 0 at one sample,
    >= 0 at the next) to the next one, and its height is the highest minus the lowest elevation
    in between, H_i = max eta - min eta over [t_i, t_(i+1)). Samples that are not finite (a dry
    gauge) are dropped. Returns the heights in the record's order (empty: fewer than two
    up-crossings, less than one whole wave)."""
    t, eta = np.asarray(t, dtype=float).ravel(), np.asarray(eta, dtype=float).ravel()
    if t.size != eta.size:
        raise ValueError("t and eta must have the same length")
    keep = np.isfinite(t) & np.isfinite(eta)
    eta = eta[keep]
    if eta.size < 3:
        return np.zeros(0)
    d = eta - eta.mean()
    up = np.flatnonzero((d[:-1] < 0.0) & (d[1:] >= 0.0)) + 1  # first sample of each wave
    return np.array([eta[a:b].max() - eta[a:b].min() for a, b in zip(up[:-1], up[1:])])
