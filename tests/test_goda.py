"""wsph.goda against numbers worked out by hand from the extended Goda formula (Goda 2000; Takahashi 2002).

The hand numbers below are written out step by step (4 to 5 significant digits), so the test checks
the formula's transcription, not the code against itself.
"""
import math

import numpy as np
import pytest

from wsph import waves
from wsph.goda import goda_pressures

RG = 1000.0 * 9.81  # unit weight of fresh water [N/m^3]


def test_plain_goda_paper_flume():
    """The paper's perforated-caisson flume: H_D = 0.1 m, h = 0.4 m, T = 1.15 s, a wall on the flat bed.

    By hand: the dispersion relation gives L = 1.8196 m (checked below: w^2 = g k tanh kh).
    4 pi h / L = 2.7624, sinh(2.7624) = 7.8877, ratio 0.35022, squared 0.12265
    a1 = 0.6 + 0.5 * 0.12265 = 0.66133
    no mound: d = h' = h_b = h -> a2 = 0, a3 = 1 / cosh(2 pi h / L) = 1 / cosh(1.3812) = 1 / 2.1155
    p1 = 0.5 (1 + 1)(a1 + 0) rho g H = 0.66133 * 9810 * 0.1 = 648.76 Pa
    p2 = p3 = 648.76 / 2.1155 = 306.67 Pa;  eta* = 0.75 * 2 * 0.1 = 0.15 m
    crown 0.2 m above SWL > eta*: p4 = 0;  pu = a1 a3 rho g H = 648.76 / 2.1155 = 306.67 Pa
    profile: z = +0.05 m: 648.76 (1 - 0.05/0.15) = 432.51 Pa;  z = -0.2 m (mid depth): (648.76 + 306.67)/2 = 477.72 Pa
    force: 0.5 (648.76 + 306.67) 0.4 + 0.5 * 648.76 * 0.15 = 191.09 + 48.66 = 239.74 N/m
    """
    L = waves.wavelength(1.15, 0.4)
    assert L == pytest.approx(1.8196, abs=1e-4)
    k, w = 2 * math.pi / L, 2 * math.pi / 1.15
    assert w**2 == pytest.approx(9.81 * k * math.tanh(k * 0.4), rel=1e-10)
    g = goda_pressures(0.1, 0.4, T=1.15, h_c=0.2, rho=1000.0)
    rel = 2e-4
    assert g.alpha1 == pytest.approx(0.66133, rel=rel)
    assert g.alpha2 == 0.0
    assert g.alpha3 == pytest.approx(1 / 2.1155, rel=rel)
    assert g.p1 == pytest.approx(648.76, rel=rel)
    assert g.p2 == pytest.approx(306.67, rel=rel)
    assert g.p3 == pytest.approx(306.67, rel=rel)
    assert g.p4 == 0.0
    assert g.pu == pytest.approx(306.67, rel=rel)
    assert g.eta_star == pytest.approx(0.15, rel=1e-12)
    assert g.profile(0.0) == pytest.approx(648.76, rel=rel)
    assert g.profile(0.05) == pytest.approx(432.51, rel=rel)
    assert g.profile(-0.2) == pytest.approx(477.72, rel=rel)
    assert g.profile(-0.4) == pytest.approx(306.67, rel=rel)
    assert g.profile(0.15) == pytest.approx(0.0, abs=1e-9)
    assert g.profile(0.19) == 0.0
    assert math.isnan(g.profile(-0.41))
    assert g.horizontal_force() == pytest.approx(239.74, rel=rel)
    # arrays broadcast, and the distribution is linear between its corners
    z = np.array([-0.4, -0.3, 0.0, 0.075, 0.3])
    np.testing.assert_allclose(g.profile(z), [306.67, 306.67 + 0.25 * (648.76 - 306.67), 648.76, 324.38, 0.0], rtol=rel,
                               atol=1e-9)


def test_crown_below_eta_star():
    """Crown h_c = 0.1 m < eta* = 0.15 m: p4 = p1 (1 - 0.1/0.15) = 648.76 / 3 = 216.25 Pa; nothing above the crown."""
    g = goda_pressures(0.1, 0.4, T=1.15, h_c=0.1)
    assert g.p4 == pytest.approx(216.25, rel=2e-4)
    assert g.profile(0.1) == pytest.approx(216.25, rel=2e-4)
    assert g.profile(0.12) == 0.0
    # force: 191.09 + 0.5 (648.76 + 216.25) 0.1 = 191.09 + 43.25 = 234.34 N/m
    assert g.horizontal_force() == pytest.approx(234.34, rel=2e-4)


def test_mound_coefficients():
    """A mound: h = 0.4, d = 0.3, h' = 0.35, h_b = 0.45 m, H_D = 0.1 m, L = 1.8196 m.

    a2 = min((0.45 - 0.3) / (3 * 0.45) (0.1 / 0.3)^2, 2 * 0.3 / 0.1) = min(0.11111 * 0.11111, 6) = 0.012346
    a3 = 1 - (0.35 / 0.4)(1 - 1 / 2.1155) = 1 - 0.875 * 0.52730 = 0.53861
    p1 = (0.66133 + 0.012346) 981 = 660.87 Pa;  p3 = 0.53861 * 660.87 = 355.95 Pa;  pu = 0.66133 * 0.53861 * 981 = 349.43 Pa
    """
    g = goda_pressures(0.1, 0.4, L=1.8196, d=0.3, h_prime=0.35, h_b=0.45)
    rel = 2e-4
    assert g.alpha2 == pytest.approx(0.012346, rel=rel)
    assert g.alpha3 == pytest.approx(0.53861, rel=rel)
    assert g.p1 == pytest.approx(660.87, rel=rel)
    assert g.p3 == pytest.approx(355.95, rel=rel)
    assert g.pu == pytest.approx(349.43, rel=rel)
    # the profile passes through p3 at the base of the upright section
    assert g.profile(-0.35) == pytest.approx(355.95, rel=rel)


def test_goda_md_regression_case():
    """Goda's worked example (Goda 2000, p. 140), extended formula with a_I = 0.3223:
    p1 = 97644.84, p3 = 87211.93, p4 = 69674.10, pu = 65739.31 Pa.

    a* = a_I here (a2 = 0.315 < a_I whatever h_b: with H_1/3 = H_D/1.8 and slope 1/100, h_b = 10.32 m).
    pu does not involve a* and matches to 1e-7; p1, p3, p4 match to 2e-5, the rounding of
    a_I = 0.3223 (the printed p1 implies a_I = 0.32228).
    """
    g = goda_pressures(8.050, 10.1, T=11.4, d=5.6, h_prime=7.1, h_c=3.4, h_b=10.1 + 5 * 8.050 / 1.8 / 100,
                       beta_deg=15.0, alpha_I=0.3223, rho=1030.0, g=9.81)
    assert g.alpha2 < 0.3223 and g.alpha_star == 0.3223
    assert g.pu == pytest.approx(65739.31, rel=1e-7)
    assert g.p1 == pytest.approx(97644.84, rel=2e-5)
    assert g.p3 == pytest.approx(87211.93, rel=2e-5)
    assert g.p4 == pytest.approx(69674.10, rel=2e-5)


def test_bad_input():
    with pytest.raises(ValueError):
        goda_pressures(0.0, 0.4, T=1.15)
    with pytest.raises(ValueError):
        goda_pressures(0.1, 0.4)  # neither T nor L
