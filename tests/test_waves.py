"""Tests of wsph.waves against reference values: linear dispersion, Biesel (1951), Madsen (1971), Stokes."""
import numpy as np
import pytest

from wsph import waves

G = 9.81

# linear dispersion w^2 = g k tanh(kh), solved to machine precision: T, h, k, L
DISPERSION_TABLE = [
    (2.0, 0.66, 1.38895827, 4.523667),
    (1.0, 0.50, 4.15284525, 1.512983),
    (2.0, 0.20, 2.32090098, 2.707218),
    (2.0, 1.00, 1.20474324, 5.215373),
    (5.0, 6.00, 0.19519933, 32.188560),
]


@pytest.mark.parametrize("T,h,k_ref,L_ref", DISPERSION_TABLE)
def test_dispersion_table(T, h, k_ref, L_ref):
    k = waves.wave_number(T, h, G)
    assert isinstance(k, float)
    assert k == pytest.approx(k_ref, rel=1e-7)
    assert waves.wavelength(T, h, G) == pytest.approx(L_ref, rel=1e-6)


def test_dispersion_vectorised_matches_table():
    T = np.array([r[0] for r in DISPERSION_TABLE])
    h = np.array([r[1] for r in DISPERSION_TABLE])
    k = waves.wave_number(T, h)
    np.testing.assert_allclose(k, [r[2] for r in DISPERSION_TABLE], rtol=1e-7)
    np.testing.assert_allclose(waves.wavelength(T, h), [r[3] for r in DISPERSION_TABLE], rtol=1e-6)


def test_dispersion_residual_wide_range():
    T, h = np.meshgrid(np.geomspace(0.1, 30.0, 40), np.geomspace(1e-3, 1e3, 40))
    k = waves.wave_number(T, h)
    w2 = (2 * np.pi / T) ** 2
    assert k.shape == T.shape
    kh = k * h
    assert kh.min() < 1e-2 and kh.max() > 1e2  # shallow to deep
    assert np.max(np.abs(G * k * np.tanh(kh) - w2) / w2) < 1e-12


def test_dispersion_broadcasts_scalar_period_over_depths():
    h = np.array([0.2, 0.66, 1.0])
    np.testing.assert_allclose(waves.wave_number(2.0, h), [2.32090098, 1.38895827, 1.20474324], rtol=1e-7)


@pytest.mark.parametrize("T,h", [(0.0, 1.0), (-1.0, 1.0), (1.0, 0.0), (1.0, -0.5), (np.nan, 1.0),
                                 (np.array([1.0, -1.0]), 1.0), (1.0, np.array([0.5, 0.0]))])
def test_dispersion_bad_input(T, h):
    with pytest.raises(ValueError):
        waves.wave_number(T, h)
    with pytest.raises(ValueError):
        waves.wavelength(T, h)


# ---- Biesel (1951) -------------------------------------------------------------------------------

def test_biesel_limits():
    # shallow: H/S -> kh (relative error O(kh^4), ~1e-14 at kh = 1e-3);
    # deep: H/S -> 2 (2 - H/S ~ (4 + 8kh) e^{-2kh} ~ 1.7e-7 at kh = 10)
    assert waves.biesel_height_to_stroke(1e-3, 1.0) == pytest.approx(1e-3, rel=1e-10)
    assert waves.biesel_height_to_stroke(0.5e-3, 2.0) == pytest.approx(1e-3, rel=1e-10)
    assert waves.biesel_height_to_stroke(10.0, 1.0) == pytest.approx(2.0, rel=1e-7)
    assert waves.biesel_height_to_stroke(1e4, 1.0) == 2.0  # no overflow far in deep water


def test_biesel_both_forms_of_the_formula():
    kh = np.geomspace(0.05, 5.0, 30)
    form1 = 2 * (np.cosh(2 * kh) - 1) / (np.sinh(2 * kh) + 2 * kh)
    form2 = 4 * np.sinh(kh) ** 2 / (np.sinh(2 * kh) + 2 * kh)
    got = waves.biesel_height_to_stroke(kh, 1.0)
    np.testing.assert_allclose(got, form1, rtol=1e-12)
    np.testing.assert_allclose(got, form2, rtol=1e-12)
    assert np.all(np.diff(got) > 0) and np.all(got < 2)


def test_biesel_bad_input():
    for k, h in [(0.0, 1.0), (1.0, 0.0), (-1.0, 1.0)]:
        with pytest.raises(ValueError):
            waves.biesel_height_to_stroke(k, h)


# ---- Madsen (1971) worked example: H = 0.15, T = 2, h = 0.66 -------------------------------------

H_EX, T_EX, h_EX = 0.15, 2.0, 0.66


def test_madsen_worked_example():
    k = waves.wave_number(T_EX, h_EX)
    assert round(k, 6) == 1.388958
    assert round(k * h_EX, 6) == 0.916712
    m1 = waves.biesel_height_to_stroke(k, h_EX)
    assert round(m1, 6) == 0.904532
    S0 = waves.piston_stroke_for_height(H_EX, T_EX, h_EX)
    assert round(S0, 6) == 0.165832
    assert S0 == pytest.approx(H_EX / m1, rel=1e-14)
    e2 = waves.madsen_second_order_amplitude(H_EX, T_EX, h_EX)
    assert round(e2, 6) == 0.001642
    U, valid = waves.madsen_validity(H_EX, T_EX, h_EX)
    assert round(U, 2) == 10.68
    assert valid is True


def test_madsen_validity_limit():
    assert waves.URSELL_LIMIT == pytest.approx(8 * np.pi**2 / 3)
    assert round(waves.URSELL_LIMIT, 1) == 26.3
    U, valid = waves.madsen_validity(0.15, 5.0, 0.3)  # long wave in shallow water
    assert U > waves.URSELL_LIMIT and valid is False
    U, valid = waves.madsen_validity(np.array([0.15, 0.15]), np.array([2.0, 5.0]), np.array([0.66, 0.3]))
    assert list(valid) == [True, False]


def test_madsen_bad_input():
    for args in [(0.0, 2.0, 0.66), (0.15, 0.0, 0.66), (0.15, 2.0, -1.0)]:
        with pytest.raises(ValueError):
            waves.madsen_second_order_amplitude(*args)
        with pytest.raises(ValueError):
            waves.madsen_validity(*args)
        with pytest.raises(ValueError):
            waves.piston_stroke_for_height(*args)


# ---- Stokes second order -------------------------------------------------------------------------

def test_stokes2_second_harmonic_example():
    a2 = waves.stokes2_second_harmonic_amplitude(H_EX, T_EX, h_EX)
    assert round(a2, 6) == 0.012722
    # equivalent Dean & Dalrymple form (pi H^2 / 8L) cosh kh (2 + cosh 2kh) / sinh^3 kh
    k = waves.wave_number(T_EX, h_EX)
    kh, L = k * h_EX, 2 * np.pi / k
    assert a2 == pytest.approx(np.pi * H_EX**2 / (8 * L) * np.cosh(kh) * (2 + np.cosh(2 * kh)) / np.sinh(kh) ** 3,
                               rel=1e-12)


def test_stokes2_elevation_and_its_harmonics():
    L = waves.wavelength(T_EX, h_EX)
    a2 = waves.stokes2_second_harmonic_amplitude(H_EX, T_EX, h_EX)
    assert waves.stokes2_elevation(0.0, 0.0, H_EX, T_EX, h_EX) == pytest.approx(H_EX / 2 + a2, rel=1e-14)
    assert waves.stokes2_elevation(L / 2, 0.0, H_EX, T_EX, h_EX) == pytest.approx(-H_EX / 2 + a2, rel=1e-12)
    t = np.linspace(0.0, 10 * T_EX, 4001)
    eta = waves.stokes2_elevation(1.234, t, H_EX, T_EX, h_EX)
    amp = waves.harmonic_amplitudes(t, eta, T_EX, n_harmonics=3)
    np.testing.assert_allclose(amp, [H_EX / 2, a2, 0.0], atol=1e-10)


def test_stokes2_velocity():
    k = waves.wave_number(T_EX, h_EX)
    w, kh = 2 * np.pi / T_EX, k * h_EX
    L = 2 * np.pi / k
    z = np.linspace(-h_EX, 0.05, 9)
    u, v = waves.stokes2_velocity(0.0, z, 0.0, H_EX, T_EX, h_EX)  # crest: theta = 0
    ref = (H_EX / 2 * w * np.cosh(k * (h_EX + z)) / np.sinh(kh)
           + 0.75 * (np.pi * H_EX / L) ** 2 * (w / k) * np.cosh(2 * k * (h_EX + z)) / np.sinh(kh) ** 4)
    np.testing.assert_allclose(u, ref, rtol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    assert v.shape == z.shape
    # bed: no vertical velocity at any phase; first order matches (H/2) g k / w cosh k(h+z)/cosh kh
    _, vb = waves.stokes2_velocity(0.3, -h_EX, np.linspace(0, T_EX, 7), H_EX, T_EX, h_EX)
    np.testing.assert_allclose(vb, 0.0, atol=1e-15)
    u1 = H_EX / 2 * G * k / w * np.cosh(k * (h_EX + z)) / np.cosh(kh)
    u2 = 0.75 * (np.pi * H_EX / L) ** 2 * (w / k) * np.cosh(2 * k * (h_EX + z)) / np.sinh(kh) ** 4
    np.testing.assert_allclose(u - u2, u1, rtol=1e-12)  # first-order term, via the dispersion relation
    # quarter period later at x = 0: theta = -pi/2, u = -second-harmonic term, v = first-order term
    u, v = waves.stokes2_velocity(0.0, -0.2, T_EX / 4, H_EX, T_EX, h_EX)
    c2 = 0.75 * (np.pi * H_EX / L) ** 2 * (w / k)
    assert u == pytest.approx(-c2 * np.cosh(2 * k * (h_EX - 0.2)) / np.sinh(kh) ** 4, rel=1e-12)
    assert v == pytest.approx(-H_EX / 2 * w * np.sinh(k * (h_EX - 0.2)) / np.sinh(kh), rel=1e-12)


# ---- gauge analysis ------------------------------------------------------------------------------

def test_harmonic_amplitudes_synthetic_two_harmonics():
    T, A1, A2 = 1.15, 0.05, 0.007
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0.0, 13.7 * T, 3000))  # non-uniform, not a whole number of periods
    eta = 0.01 + A1 * np.cos(2 * np.pi * t / T - 0.3) + A2 * np.sin(4 * np.pi * t / T + 1.1)
    amp, phi = waves.harmonic_amplitudes(t, eta, T, n_harmonics=4, return_phase=True)
    assert amp.shape == (4,)
    np.testing.assert_allclose(amp, [A1, A2, 0.0, 0.0], atol=1e-6)
    assert phi[0] == pytest.approx(0.3, abs=1e-6)
    # with noise: still within the noise floor
    eta_n = eta + 1e-4 * rng.standard_normal(t.size)
    np.testing.assert_allclose(waves.harmonic_amplitudes(t, eta_n, T, 2), [A1, A2], atol=2e-5)


def test_harmonic_amplitudes_uses_last_whole_periods():
    T = 2.0
    t = np.linspace(0.0, 9.5 * T, 4000)
    # transient over the first 1.5 periods only: excluded, since the fit uses [t_end - 9T, t_end]
    eta = 0.1 * np.cos(2 * np.pi * t / T) + np.where(t < 0.5 * T, 1.0, 0.0)
    np.testing.assert_allclose(waves.harmonic_amplitudes(t, eta, T, 3), [0.1, 0.0, 0.0], atol=1e-6)


def test_harmonic_amplitudes_bad_input():
    t = np.linspace(0, 10, 200)
    with pytest.raises(ValueError):
        waves.harmonic_amplitudes(t, np.zeros(199), 1.0)
    with pytest.raises(ValueError):
        waves.harmonic_amplitudes(t, np.zeros(200), 20.0)  # shorter than one period
    with pytest.raises(ValueError):
        waves.harmonic_amplitudes(t, np.zeros(200), 0.0)
    with pytest.raises(ValueError):
        waves.harmonic_amplitudes(t, np.zeros(200), 1.0, n_harmonics=0)
    with pytest.raises(ValueError):
        waves.harmonic_amplitudes(t[::-1], np.zeros(200), 1.0)


def test_spectrum_peaks_at_harmonics():
    T, A1, A2, dt, n = 2.0, 0.075, 0.0127, 0.01, 4000  # 40 s = 20 periods: harmonics on bins
    t = np.arange(n) * dt
    eta = A1 * np.cos(2 * np.pi * t / T) + A2 * np.cos(4 * np.pi * t / T + 0.4)
    f, amp = waves.spectrum(t, eta)
    assert f.shape == amp.shape == (n // 2 + 1,)
    assert f[1] == pytest.approx(1 / (n * dt))
    i1, i2 = np.argmin(abs(f - 1 / T)), np.argmin(abs(f - 2 / T))
    assert amp[i1] == pytest.approx(A1, rel=1e-10)
    assert amp[i2] == pytest.approx(A2, rel=1e-10)
    assert np.argmax(amp) == i1
    # non-uniform sampling is resampled to the same result (to interpolation error)
    rng = np.random.default_rng(1)
    tj = t + np.concatenate([[0.0], rng.uniform(-0.2, 0.2, n - 2) * dt, [0.0]])
    ej = A1 * np.cos(2 * np.pi * tj / T) + A2 * np.cos(4 * np.pi * tj / T + 0.4)
    f2, amp2 = waves.spectrum(tj, ej)
    np.testing.assert_allclose(f2, f, rtol=1e-12)
    assert amp2[i1] == pytest.approx(A1, rel=1e-3) and amp2[i2] == pytest.approx(A2, rel=1e-2)


def test_spectrum_bad_input():
    with pytest.raises(ValueError):
        waves.spectrum(np.arange(10.0), np.zeros(9))
    with pytest.raises(ValueError):
        waves.spectrum(np.zeros(10), np.zeros(10))


def test_zero_up_crossing_heights_of_a_record():
    """Waves of heights 0.1, 0.2, 0.1 m (one period each, 1 s, sampled every 5 ms, the record starting
    a tenth of a period before the first up-crossing, mean level 0.02 m, a dry sample) read back
    within the sampling's error, H (1 - cos(pi dt / T)) < 1e-4 H; the last, unfinished wave is not
    counted, nor is any in a record shorter than one wave."""
    dt = 0.005
    t = np.arange(-0.1, 4.0 - dt / 2, dt)
    heights = np.array([0.1, 0.2, 0.1, 0.2])
    eta = 0.02 + 0.5 * heights[np.clip((t // 1.0).astype(int), 0, 3)] * np.sin(2 * np.pi * t)
    eta[300] = np.nan
    assert waves.zero_up_crossing_heights(t, eta) == pytest.approx([0.1, 0.2, 0.1], abs=1e-4 * 0.2)
    assert waves.zero_up_crossing_heights(t[:150], eta[:150]).size == 0
