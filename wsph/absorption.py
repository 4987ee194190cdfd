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


@dataclass
class ActivePaddle:
    """Active absorption at a piston (``Scene.piston(..., absorbing=True)``): the linear
    shallow-water correction of Schaffer & Klopman (2000, eq. 5 with the shallow-water transfer
    function): the paddle's velocity gains

        u_c(t) = -sqrt(g / h) (eta_m(t) - eta_T(t)),

    eta_m the elevation measured at the face (a gauge ``gauge_offset`` in front of it, moving
    with it: a kernel radius, so that its kernel support does not reach the face), eta_T the
    elevation the paddle's own motion makes there (``target_elevation`` of the motion), h the
    still-water depth. A wave coming back to the paddle (eta_m - eta_T) is then met by the paddle
    velocity that a wave of that elevation carries towards it in shallow water, u = -eta sqrt(g/h),
    so it leaves through the paddle instead of being reflected. The correction's displacement,
    the integral of u_c, is added to the motion's. Exact for long waves (kh -> 0); for shorter
    waves the shallow-water transfer function over-corrects by kh / tanh(kh) (Schaffer & Klopman's
    filters are not applied).

    body          the piston's name
    x_face        its wetted face at rest [m]
    gauge_offset  distance of the face gauge in front of the face [m] (None: the kernel radius)
    """

    body: str
    x_face: float
    gauge_offset: float | None = None

    def resolve(self, scene, numerics) -> dict:
        """What the device needs: the body index, the gauge's x at rest and z points (every
        dx/4 over the container's height), z_SWL, the gain sqrt(g/h) and eta_T on the motion's
        table (``wsph.motion.target_table``). Raises InputError when the motion has no target."""
        from .motion import target_table

        k = next((i for i, b in enumerate(scene.bodies) if b.name == self.body), None)
        if k is None:
            raise InputError(f"active absorption: no body named {self.body!r}")
        motion = scene.bodies[k].motion
        x, _, _ = scene.fluid_arrays()
        bed = x[:, 1].min() - 0.5 * scene.dx
        z_swl = scene.water_level()
        h = z_swl - bed
        g = abs(scene.gravity)
        if h <= 0 or g <= 0:
            raise InputError(f"active absorption at '{self.body}' needs gravity and water (h = {h:g} m)")
        eta = target_table(motion, h, g) if hasattr(motion, "target_elevation") else None
        if eta is None:
            raise InputError(f"active absorption at '{self.body}': its motion does not know the elevation it makes "
                             f"(use PistonSine, irregular_piston or a TimeSeries with eta)")
        v = scene.container.polygon.vertices if scene.container is not None else np.array(scene.domain).reshape(2, 2).T
        zlo, zhi = float(v[:, 1].min()), float(v[:, 1].max())
        off = numerics.r_cut if self.gauge_offset is None else float(self.gauge_offset)
        return {"body": k + 1, "x": self.x_face + off, "z": np.arange(zlo, zhi + 0.25 * scene.dx, 0.25 * scene.dx),
                "z_swl": z_swl, "gain": math.sqrt(g / h), "eta": np.asarray(eta, dtype=np.float64)}

    def record(self) -> dict:
        return {"body": self.body, "x_face": self.x_face, "gauge_offset": self.gauge_offset}
