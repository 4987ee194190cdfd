"""Wave absorption: damping zones that relax the fluid's velocity towards rest (docs/design.md,
"Wave flume"). Warp-free description; the device side is ``kernels/absorption.py``.

A damping zone from x0 to x1 adds the relaxation du/dt = -sigma(x) u, with

    sigma(x) = strength * xi^2,   xi = (x - x0) / (x1 - x0) clipped to [0, 1], 0 before x0,

a rate that grows smoothly (zero with zero slope at x0) to ``strength`` at x1: the quadratic ramp
of the DualSPHysics damping zone (Altomare et al. 2017, Coastal Engineering 127, sec. 3.3). x1 <
x0 makes a zone that grows towards -x. No particle is removed or created: the mass is exact,
only momentum and energy leave.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError

#: a damping zone's default largest relaxation rate [1/s] (``DampingZone.strength``)
DEFAULT_DAMPING_STRENGTH = 10.0


@dataclass
class DampingZone:
    """A damping zone over x0 -> x1 [m] with largest rate ``strength`` [1/s] at x1."""

    x0: float
    x1: float
    strength: float = DEFAULT_DAMPING_STRENGTH

    def __post_init__(self):
        for name in ("x0", "x1", "strength"):
            v = getattr(self, name)
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise InputError(f"damping zone: {name} must be a number, got {v!r}") from None
            if not math.isfinite(v):
                raise InputError(f"damping zone: {name} must be finite, got {v!r}")
            setattr(self, name, v)
        if self.x0 == self.x1:
            raise InputError(f"damping zone: x0 and x1 must differ, got {self.x0}")
        if self.strength <= 0:
            raise InputError(f"damping zone: strength must be > 0 [1/s], got {self.strength}")

    def rate(self, x) -> np.ndarray:
        """sigma(x) [1/s] (the formula of the module docstring; ``kernels.absorption.damping_rate``)."""
        xi = (np.asarray(x, dtype=np.float64) - self.x0) / (self.x1 - self.x0)
        return np.where(xi > 0.0, self.strength * np.clip(xi, 0.0, 1.0) ** 2, 0.0)

    def record(self) -> dict:
        return {"x0": self.x0, "x1": self.x1, "strength": self.strength}
