"""Goda's wall-pressure formula (Goda 2000), with Takahashi's (2002) extension as an option (pure numpy).

For comparison plots of SPH wall pressures: the equations are those of
the extended Goda formula (Goda 2000; Takahashi 2002), in this notation:

    eta*  = 0.75 (1 + cos b) l1 H_D                                  (elevation where p vanishes)
    p1    = 0.5 (1 + cos b) (l1 a1 + l2 a* cos^2 b) rho g H_D          (at the SWL)
    p2    = p1 / cosh(2 pi h / L)                                     (at the bed)
    p3    = a3 p1                                                     (at the base of the upright section)
    p4    = p1 (1 - h_c / eta*) if eta* > h_c else 0                  (at the crown)
    pu    = 0.5 (1 + cos b) l3 a1 a3 rho g H_D                        (uplift at the seaward toe)
    a1    = 0.6 + 0.5 [(4 pi h / L) / sinh(4 pi h / L)]^2
    a2    = min((h_b - d) / (3 h_b) (H_D / d)^2, 2 d / H_D)
    a3    = 1 - (h'/h) (1 - 1 / cosh(2 pi h / L))
    a*    = max(a2, a_I)   (Takahashi's impulsive coefficient a_I; plain Goda: a* = a2, l1 = l2 = l3 = 1)

Symbols: H_D design wave height [m], b angle of incidence, h depth in front of the wall, h_b depth
at 5 H_1/3 seaward, d depth above the berm (armour) of the mound, h' depth of the base of the
upright section below the SWL, h_c crest freeboard (crown above the SWL), L wavelength at depth h
(linear dispersion, :func:`wsph.waves.wavelength`, unless given), rho g the unit weight.

The pressure on the upright section (:meth:`GodaPressures.profile`) is Goda's piecewise-linear
distribution through those values: p3 at z = -h', p1 at the SWL, then linear to zero at
z = eta*, cut at the crown z = h_c (where it equals p4). z is measured up from the SWL.

Without a rubble mound (a vertical wall standing on a flat bed, as in the paper's flume),
d = h' = h and h_b = h, so a2 = 0, a3 = 1 / cosh(2 pi h / L) and p3 = p2.

Plain Goda has l1 = l2 = l3 = 1 and no a_I. Takahashi's phase-dependent factors for perforated
caissons and the corrections of Tabet-Aoul & Lambert (2003) are *not* implemented (the
extended formula does not give them): a curve from here on a perforated caisson is "Goda (plain)".
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .waves import G, wavelength

__all__ = ["GodaPressures", "goda_pressures"]


@dataclass(frozen=True)
class GodaPressures:
    """Goda's characteristic pressures [Pa] and coefficients for one wall (see the module docstring)."""

    eta_star: float  # [m] above the SWL
    p1: float
    p2: float
    p3: float
    p4: float
    pu: float
    alpha1: float
    alpha2: float
    alpha3: float
    alpha_star: float
    L: float  # [m]
    h: float
    h_prime: float
    h_c: float

    def profile(self, z):
        """Wave pressure [Pa] on the upright section at elevation z [m] above the SWL (arrays broadcast).

        Linear from p3 at z = -h' to p1 at z = 0, then p1 (1 - z / eta*) up to min(eta*, h_c);
        0 above that; NaN below the base (z < -h').
        """
        z = np.asarray(z, dtype=float)
        below = self.p3 + (self.p1 - self.p3) * (z + self.h_prime) / self.h_prime
        top = min(self.eta_star, self.h_c)
        above = np.where(z <= top, self.p1 * (1.0 - z / self.eta_star), 0.0)
        out = np.where(z < -self.h_prime, np.nan, np.where(z <= 0.0, below, above))
        return float(out) if out.ndim == 0 else out

    def horizontal_force(self) -> float:
        """Integral of :meth:`profile` over the upright section [N/m]:
        0.5 (p1 + p3) h' + 0.5 (p1 + p4*) min(eta*, h_c), p4* the pressure at min(eta*, h_c)."""
        top = min(self.eta_star, self.h_c)
        p_top = self.p1 * (1.0 - top / self.eta_star)
        return 0.5 * (self.p1 + self.p3) * self.h_prime + 0.5 * (self.p1 + p_top) * top


def goda_pressures(H_D, h, T=None, L=None, d=None, h_prime=None, h_c=math.inf, h_b=None, beta_deg=0.0,
                   lambdas=(1.0, 1.0, 1.0), alpha_I=None, rho=1000.0, g=G) -> GodaPressures:
    """Goda's pressures on a vertical wall (Goda 2000; Takahashi 2002); plain Goda by default.

    H_D [m] design wave height; h [m] depth in front of the wall; T [s] period (gives L by the
    linear dispersion relation at depth h) or L [m] directly; d [m] depth above the berm
    (default h: no mound); h_prime [m] depth of the base of the upright section (default d);
    h_c [m] crest freeboard (default: no crown cut); h_b [m] depth at 5 H_1/3 seaward (default h);
    beta_deg angle of incidence [deg]; lambdas (l1, l2, l3) Takahashi's factors (plain: 1);
    alpha_I Takahashi's impulsive coefficient (None: plain Goda, a* = a2); rho [kg/m^3]; g [m/s^2].
    """
    H_D, h = float(H_D), float(h)
    if not (H_D > 0 and h > 0):
        raise ValueError(f"goda_pressures: H_D and h must be > 0, got {H_D}, {h}")
    if L is None:
        if T is None:
            raise ValueError("goda_pressures: give the period T or the wavelength L")
        L = wavelength(T, h, g)
    L = float(L)
    d = h if d is None else float(d)
    h_prime = d if h_prime is None else float(h_prime)
    h_b = h if h_b is None else float(h_b)
    l1, l2, l3 = (float(v) for v in lambdas)
    b = math.radians(float(beta_deg))
    cb = math.cos(b)
    x = 4.0 * math.pi * h / L
    a1 = 0.6 + 0.5 * (x / math.sinh(x)) ** 2
    a2 = min((h_b - d) / (3.0 * h_b) * (H_D / d) ** 2, 2.0 * d / H_D)
    ch = math.cosh(2.0 * math.pi * h / L)
    a3 = 1.0 - (h_prime / h) * (1.0 - 1.0 / ch)
    a_star = a2 if alpha_I is None else max(a2, float(alpha_I))
    w = rho * g
    eta_star = 0.75 * (1.0 + cb) * l1 * H_D
    p1 = 0.5 * (1.0 + cb) * (l1 * a1 + l2 * a_star * cb**2) * w * H_D
    p2 = p1 / ch
    p3 = a3 * p1
    p4 = p1 * (1.0 - h_c / eta_star) if eta_star > h_c else 0.0
    pu = 0.5 * (1.0 + cb) * l3 * a1 * a3 * w * H_D
    return GodaPressures(eta_star=eta_star, p1=p1, p2=p2, p3=p3, p4=p4, pu=pu, alpha1=a1, alpha2=a2, alpha3=a3,
                         alpha_star=a_star, L=L, h=h, h_prime=h_prime, h_c=float(h_c))
