"""Scene scripts: the builder API and ``load_scene``.

A scene script is a Python file defining ``build(**params) -> Scene`` whose
keyword parameters have physical defaults. ``load_scene(path, **params)``
imports it, checks the parameters against ``build``'s signature and returns the
Scene, with ``scene.params`` holding every parameter actually used.

Geometry and physics go in the Scene; numerics overrides go through
``Scene.set_numerics`` and are checked against :class:`wsph.numerics.Numerics`.
Describing a scene imports no warp: only ``wsph.Simulation`` reaches the device.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import inspect
import math
import os
import re
import warnings
from dataclasses import dataclass, field

import numpy as np

from .absorption import DEFAULT_DAMPING_STRENGTH, ActivePaddle, DampingZone
from .bodies import SLIP, BodySpec, ContainerSpec, Layout, check_solids, holds_site, start_pose, world_points
from .catalogue import find_scene
from .errors import InputError, SceneWarning
from .geometry import Polygon, lattice_in_box
from .limits import time_count
from .motion import PistonSine, motion_table, turns
from .run_folder import PROBE_MOMENT_UNIT, PROBE_UNITS
from .numerics import SOLVER_DENSITY_BAND, Numerics
from .packing import off_lattice_faces, pack_near_faces


def _finite(name, v, positive=False):
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {v!r}") from None
    if not math.isfinite(v) or (positive and v <= 0):
        raise InputError(f"{name} must be {'> 0' if positive else 'finite'}, got {v!r}")
    return v


@dataclass
class FluidBlock:
    """Fluid particles added by the scene: positions (N, 2) [m], velocities (N, 2) [m/s],
    initial pressure (N,) [Pa] (the density follows from the state equation), or, for
    hydrostatic blocks, the depth (N,) [m] below the block's surface."""

    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    label: str = "fluid"
    depth: np.ndarray | None = None  # hydrostatic depth below the surface [m], NaN where p is given


#: how a probe estimates the pressure at its point (``kernels/measure.py::pressure_at_points``):
#: "mls", the first-order MLS fit of the paper's wall-pressure measurements; "wall", the kernel
#: mean of the neighbours' pressures carried to the point along the hydrostatic gradient (for a
#: probe on a wall at rest, where the water is on one side of it)
PROBE_ESTIMATES = ("mls", "wall")


@dataclass
class ProbeSpec:
    """A pressure probe at (x, z) [m]; ``estimate`` one of PROBE_ESTIMATES."""

    name: str
    x: float
    z: float
    estimate: str = "mls"


@dataclass
class PatchSpec:
    """A box (xmin, xmax, zmin, zmax) [m] whose fluid particles' mean pressure is recorded."""

    name: str
    box: tuple


@dataclass
class GaugeSpec:
    """A wave gauge at x [m]."""

    name: str
    x: float


@dataclass
class OvertoppingSpec:
    """The volume per metre of water crossing the vertical line x [m] above z_crest [m] (positive towards +x)."""

    name: str
    x: float
    z_crest: float


@dataclass
class LoadSpec:
    """Force and moment on the body named ``body``."""

    body: str


@dataclass
class OutputSchedule:
    """Output times and what is written at them.

    every    interval between outputs [s] (t = 0 is written too)
    at       extra output times [s] (the paper's snapshot instants, say)
    figures  number of output times (evenly spread, always the last) with a PNG,
             or, when ``figure_at`` is given, PNGs at exactly those times
    field    field coloured in the PNG figures: "p", "rho", "u", "w", "speed"
    quiver   velocity arrows on the figures
    vtk/usd  write the VTK series / the USD points file
    """

    every: float = 0.1
    figures: int = 4
    field: str = "p"
    vtk: bool = True
    usd: bool = True
    at: tuple = ()
    figure_at: tuple = ()
    quiver: bool = False

    def times(self, t_end: float, t_start: float = 0.0) -> list:
        n = time_count(t_end, self.every, "output")  # refused above wsph.limits.MAX_TIMES
        ts = [round(k * self.every, 12) for k in range(n + 1)]
        if t_end - ts[-1] > 1e-9 * max(1.0, t_end):
            ts.append(t_end)
        extra = [round(float(t), 12) for t in tuple(self.at) + tuple(self.figure_at) if 0 < t <= t_end]
        ts = sorted(set(ts) | set(extra))
        return [t for t in ts if t > t_start + 1e-12 * max(1.0, t_end)]


@dataclass
class Scene:
    """What a scene script builds: fluid, domain, numerics overrides, outputs.

    name            used for the default run folder
    dx              particle spacing [m]
    t_end           default simulated span [s]
    gravity         |g| [m/s^2] (along -z)
    domain          (xmin, xmax, zmin, zmax) [m]: fluid outside it stops the run (unless it left
                    through an open face of the container: retired, see escape_limit)
    still_water     still-water level z_SWL [m] (dynamic pressure, c0); None: fluid top
    expected_speed  largest flow speed expected [m/s] (sets c0 with the depth)
    density_band    run stops when |rho/rho0 - 1| exceeds it (weakly compressible)
    escape_limit    run stops when the water retired as spray that left the flume through an open
                    face of the container exceeds this fraction of the initial fluid mass; default
                    1e-3 (0.1 %: beyond that it is no longer spray but water lost, a leak or a
                    scene whose flume is too short or too low); in [0, 1], 0 stops at the first
                    retirement (docs/design.md, "Spray that leaves the flume")
    checkpoint_every_sim / checkpoint_every_wall   checkpoint intervals [s]
    """

    name: str
    dx: float
    t_end: float
    gravity: float = 9.81
    domain: tuple | None = None
    still_water: float | None = None
    expected_speed: float = 0.0
    density_band: float = SOLVER_DENSITY_BAND
    escape_limit: float = 1e-3
    checkpoint_every_sim: float | None = None
    checkpoint_every_wall: float = 600.0
    output: OutputSchedule = field(default_factory=OutputSchedule)
    container: object = None
    bodies: list = field(default_factory=list)
    probes: list = field(default_factory=list)
    patches: list = field(default_factory=list)
    gauges: list = field(default_factory=list)
    loads: list = field(default_factory=list)
    overtopping_lines: list = field(default_factory=list)
    damping_zones: list = field(default_factory=list)
    active_paddles: list = field(default_factory=list)
    flaps: dict = field(default_factory=dict)  # flap paddle name -> its bed z0 [m] (``flap``)
    probe_every: float | None = None
    figure_bounds: tuple | None = None  # (xmin, xmax, zmin, zmax) of the PNG figures; None: all fluid
    numerics_overrides: dict = field(default_factory=dict)
    fluids: list = field(default_factory=list)
    params: dict = field(default_factory=dict)
    source: str | None = None
    _warned: set = field(default_factory=set, repr=False, compare=False)

    def __post_init__(self):
        self.dx = _finite("dx", self.dx, positive=True)
        self.t_end = _finite("t_end", self.t_end, positive=True)
        self.gravity = _finite("gravity", self.gravity)

    # -- builder ----------------------------------------------------------------
    def set_domain(self, xmin, xmax, zmin, zmax) -> "Scene":
        b = tuple(_finite(n, v) for n, v in zip(("xmin", "xmax", "zmin", "zmax"), (xmin, xmax, zmin, zmax)))
        if not (b[0] < b[1] and b[2] < b[3]):
            raise InputError(f"domain: need xmin < xmax and zmin < zmax, got {b}")
        self.domain = b
        return self

    def set_numerics(self, **overrides) -> "Scene":
        known = {f.name for f in dataclasses.fields(Numerics)} - {"dx", "gravity"}
        bad = sorted(set(overrides) - known)
        if bad:
            raise InputError(f"set_numerics: unknown parameter(s) {bad}; known: {sorted(known)}")
        self.numerics_overrides.update(overrides)
        return self

    def set_output(self, every=None, figures=None, field=None, vtk=None, usd=None, at=None, figure_at=None,
                   quiver=None) -> "Scene":
        o = self.output
        if at is not None:
            o.at = tuple(_finite("output time", t, positive=True) for t in at)
        if figure_at is not None:
            o.figure_at = tuple(_finite("figure time", t, positive=True) for t in figure_at)
        if quiver is not None:
            o.quiver = bool(quiver)
        if every is not None:
            o.every = _finite("output every", every, positive=True)
        if figures is not None:
            o.figures = int(figures)
        if field is not None:
            o.field = str(field)
        if vtk is not None:
            o.vtk = bool(vtk)
        if usd is not None:
            o.usd = bool(usd)
        return self

    def set_checkpoints(self, every_sim=None, every_wall=None) -> "Scene":
        if every_sim is not None:
            self.checkpoint_every_sim = _finite("checkpoint every_sim", every_sim, positive=True)
        if every_wall is not None:
            self.checkpoint_every_wall = _finite("checkpoint every_wall", every_wall, positive=True)
        return self

    def snap(self, v: float) -> float:
        """v rounded to a multiple of dx: walls there sit dx/2 from the nearest particles."""
        return round(float(v) / self.dx) * self.dx

    # -- solids ---------------------------------------------------------------------
    def set_container(self, vertices, open_faces=(), slip="free") -> "Scene":
        """The fluid region: inside of the polygon ``vertices`` (either orientation); ``open_faces``
        (indices k of the edges vertices[k] -> vertices[k+1] in the order given) carry no wall."""
        poly = _polygon("container", vertices)
        open_faces = _face_indices(poly, open_faces, "container: open_faces")
        for k, (a, b) in enumerate(zip(poly.a, poly.b)):
            if k in open_faces:
                continue
            for axis in (0, 1):
                if abs(a[axis] - b[axis]) < 1e-12 and abs(a[axis] / self.dx - round(a[axis] / self.dx)) > 1e-6:
                    name = "x" if axis == 0 else "z"
                    raise InputError(
                        f"container wall {name} = {a[axis]:.6g} m is not on the particle lattice (a multiple of "
                        f"dx = {self.dx:.6g} m): the ghosts and the fluid would not be dx/2 from it; use "
                        f"scene.snap({a[axis]:.6g}) = {self.snap(a[axis]):.6g}")
        if slip not in SLIP:
            raise InputError(f"container slip must be one of {SLIP}, got {slip!r}")
        self.container = ContainerSpec(poly, open_faces, slip)
        return self

    def tank(self, x0, x1, z0, z1, slip="free") -> "Scene":
        """A rectangular tank (or flume) [x0, x1] x [z0, z1] with an open top.

        Walls are snapped to multiples of dx (``snap``). Unless set, the domain is the tank widened by one kernel radius into its walls (a
        particle beyond that has escaped) and four times its height above.
        """
        x0, x1, z0 = self.snap(x0), self.snap(x1), self.snap(z0)
        self.set_container([(x0, z0), (x1, z0), (x1, z1), (x0, z1)], open_faces=(2,), slip=slip)
        if self.domain is None:
            m = 4 * self.dx
            self.set_domain(x0 - m, x1 + m, z0 - m, z1 + 4 * (z1 - z0))
        return self

    def body(self, name, vertices, ghosts="auto", slip="free", motion=None, wet_faces=None, pivot=None) -> "Scene":
        """A convex solid body (any orientation). ghosts: "auto" | "multi" | "classical";
        ``wet_faces``: indices k of the edges vertices[k] -> vertices[k+1] in the order given;
        ``pivot`` (x, z) [m]: the point a turning motion (``FlapSine``, ``FlapSeries``) turns the
        body about (docs/design.md, "Rotating bodies")."""
        if any(b.name == name for b in self.bodies):
            raise InputError(f"two bodies are named {name!r}")
        poly = _polygon(f"body '{name}'", vertices)
        if wet_faces is not None:
            wet_faces = _face_indices(poly, wet_faces, f"body '{name}': wet_faces")
        self.bodies.append(BodySpec(str(name), poly, ghosts, slip, motion, wet_faces, pivot))
        return self

    def rectangle(self, name, x0, x1, z0, z1, **kw) -> "Scene":
        """An axis-aligned rectangular body [x0, x1] x [z0, z1]."""
        return self.body(name, [(x0, z0), (x1, z0), (x1, z1), (x0, z1)], **kw)

    def piston(self, x_face, z0, z1, motion, name="piston", absorbing=False) -> "Scene":
        """A vertical piston wavemaker whose wetted face is at x = x_face at rest (fluid on its right).

        It reaches R = 4 dx below z0 so the corner with the bed has a full ghost support
        (those ghosts take their node through the corner point). ``absorbing``: active
        absorption, the paddle's velocity corrected from the elevation at its face so that
        waves coming back leave through it (``wsph.absorption.ActivePaddle``; the motion must
        know the elevation it makes: ``PistonSine``, ``irregular_piston``).
        """
        d = self.dx
        self.body(name, [(x_face - 6 * d, z0 - 4 * d), (x_face, z0 - 4 * d), (x_face, z1),
                         (x_face - 6 * d, z1)], ghosts="classical", motion=motion, wet_faces=(1,))
        if absorbing:
            if getattr(motion, "target_elevation", None) is None or (
                    getattr(motion, "eta", 0) is None):
                raise InputError(f"piston '{name}': absorbing=True needs a motion that knows the elevation it makes "
                                 f"(PistonSine, irregular_piston, or a TimeSeries with eta)")
            self.active_paddles.append(ActivePaddle(str(name), float(x_face)))
        return self

    def flap(self, x_face, z0, z1, motion, name="flap") -> "Scene":
        """A flap wavemaker: the piston's plate (its wetted face at x = x_face at rest, fluid on its
        right, 6 dx thick, reaching R = 4 dx below the bed z0 up to z1) turning about its hinge
        (x_face, z0 + l), l = ``motion.hinge_height`` the hinge's height above the bed (0: at the
        bed, the classical flap; < 0: below it; 0 < l < h: inside the water column, the plate
        below the hinge moving against the part above; ``wsph.motion.FlapSine``, ``FlapSeries``).

        Refused (InputError) here: a motion that does not turn the paddle about its hinge, z0 >= z1,
        a hinge at or above ``Scene(still_water=...)``; and when the scene is validated
        (``_validate_flaps``): a hinge at or above the still-water level, and over the motion's
        whole swing a plate beyond the container's horizontal extent or with its lower corners
        less than dx/2 below the bed (the water would pass under it). A positive lean moves the
        top towards the water (``FlapSine``).
        """
        if not (turns(motion) and hasattr(motion, "hinge_height")):
            raise InputError(f"flap '{name}': the motion must turn the paddle about its hinge (FlapSine, FlapSeries), "
                             f"got {type(motion).__name__}")
        x_face, z0, z1 = _finite("flap x_face", x_face), _finite("flap z0", z0), _finite("flap z1", z1)
        if not z1 > z0:
            raise InputError(f"flap '{name}': need z0 < z1, got {z0}, {z1}")
        z_hinge = z0 + float(motion.hinge_height)
        if self.still_water is not None and not z_hinge < self.still_water:
            raise InputError(f"flap '{name}': the hinge at z = {z_hinge:.6g} m ({motion.hinge_height:g} m above the "
                             f"bed) must be below the still-water level z = {self.still_water:.6g} m: in the water "
                             f"column or below the bed")
        d = self.dx
        self.body(name, [(x_face - 6 * d, z0 - 4 * d), (x_face, z0 - 4 * d), (x_face, z1),
                         (x_face - 6 * d, z1)], ghosts="classical", motion=motion, wet_faces=(1,),
                  pivot=(x_face, z_hinge))
        self.flaps[str(name)] = z0
        return self

    def _validate_flaps(self):
        """The checks of ``flap`` that need the whole scene, for every flap paddle: the hinge below
        the still water, and the plate's sweep over its motion's table inside the container
        (corners within its horizontal extent, the corners below the bed z0 at rest kept dx/2
        below it)."""
        for b in self.bodies:
            if b.name not in self.flaps:
                continue
            z0 = self.flaps[b.name]
            z_swl = self.water_level()
            if not b.pivot[1] < z_swl:
                raise InputError(f"flap '{b.name}': the hinge at z = {b.pivot[1]:.6g} m must be below the still-water "
                                 f"level z = {z_swl:.6g} m: in the water column or below the bed")
            theta = motion_table(b.motion)[1][:, 2]
            v = b.polygon.vertices
            low = v[:, 1] < z0
            x_lo, x_hi = (self.container.polygon.vertices[:, 0].min(), self.container.polygon.vertices[:, 0].max()) \
                if self.container is not None else (-np.inf, np.inf)
            for th in np.unique(np.r_[np.linspace(theta.min(), theta.max(), 65), theta.min(), theta.max()]):
                p = world_points(v, (0.0, 0.0, th), b.pivot)
                if p[:, 0].min() < x_lo or p[:, 0].max() > x_hi:
                    raise InputError(
                        f"flap '{b.name}': turned by {np.degrees(-th):.3g} degrees its plate reaches x = "
                        f"{p[:, 0].min():.4g}..{p[:, 0].max():.4g} m, beyond the container ({x_lo:.4g}..{x_hi:.4g} m): "
                        f"lower the angle or give it room behind the paddle")
                if p[low, 1].max() > z0 - 0.5 * self.dx:
                    raise InputError(
                        f"flap '{b.name}': turned by {np.degrees(-th):.3g} degrees its lower end rises to z = "
                        f"{p[low, 1].max():.4g} m, less than dx/2 below the bed z = {z0:.4g} m, so the water would "
                        f"pass under the paddle: lower the angle")

    # -- wave absorption ---------------------------------------------------------------
    def damping_zone(self, x0, x1, strength=DEFAULT_DAMPING_STRENGTH) -> "Scene":
        """A damping zone (passive absorption, ``wsph.absorption``): over x0 -> x1 [m] the velocity
        relaxes towards rest at a rate growing from 0 at x0 to ``strength`` [1/s] at x1 as
        ((x - x0) / (x1 - x0))^2; no particle is removed (the mass is exact). Put it at the far
        end of a flume, about one wavelength long (x1 at the end wall), so that the waves are
        absorbed there rather than reflected."""
        self.damping_zones.append(DampingZone(x0, x1, strength))
        return self

    # -- measurements ----------------------------------------------------------------
    def _new_name(self, name):
        name = str(name)
        taken = ({p.name for p in self.probes} | {p.name for p in self.patches} | {g.name for g in self.gauges}
                 | {o.name for o in self.overtopping_lines})
        if not name or name in taken or any(c in name for c in ',\n"') or name == "t":
            raise InputError(f"measurement name {name!r} is empty, taken or has a comma/quote")
        return name

    def probe(self, name, x, z, estimate="mls") -> "Scene":
        """A pressure probe; on a body face it sees that face's side only. ``estimate``: "mls"
        (the paper's first-order MLS at the point) or "wall" (the mean of the water beside it
        carried along the hydrostatic gradient: for a wall at rest; docs/design.md,
        "Measurements")."""
        if estimate not in PROBE_ESTIMATES:
            raise InputError(f"probe {name!r}: estimate must be one of {PROBE_ESTIMATES}, got {estimate!r}")
        self.probes.append(ProbeSpec(self._new_name(name), _finite("probe x", x), _finite("probe z", z), estimate))
        return self

    def face_probes(self, body, face, prefix=None, spacing=None, estimate="mls") -> list:
        """Probes every ``spacing`` (default dx) along face ``face`` of ``body`` (its index in the
        vertices as given), with ``estimate`` as for ``probe``; returns their names."""
        b = next((b for b in self.bodies if b.name == body), None)
        if b is None:
            raise InputError(f"face_probes: no body named {body!r}")
        try:
            f = b.polygon.face_index(face)
        except InputError as e:
            raise InputError(f"face_probes on body '{body}': {e}") from None
        a, e = b.polygon.a[f], b.polygon.b[f]
        if b.polygon.reversed:
            a, e = e, a
        length = float(np.linalg.norm(e - a))
        n = max(1, int(round(length / (spacing or self.dx))))
        names = []
        for k in range(n):
            q = a + (k + 0.5) / n * (e - a)
            names.append(f"{prefix or body + '.f' + str(face)}_{k:03d}")
            self.probe(names[-1], q[0], q[1], estimate)
        return names

    def patch(self, name, x0, x1, z0, z1) -> "Scene":
        """Mean pressure of the fluid particles inside the box (the paper's rear-deck pressure)."""
        self.patches.append(PatchSpec(self._new_name(name), (float(x0), float(x1), float(z0), float(z1))))
        return self

    def gauge(self, name, x) -> "Scene":
        """A wave gauge: free-surface elevation above z_SWL at x [m]."""
        self.gauges.append(GaugeSpec(self._new_name(name), _finite("gauge x", x)))
        return self

    def overtopping(self, name, x, z_crest) -> "Scene":
        """Overtopping: the volume per metre [m^3/m] of water that has crossed the vertical line
        x [m] above z_crest [m] (a structure's crest) since t = 0, positive towards +x, recorded
        at the probe times as probes/overtopping.csv (column ``name``); the log's last probes
        record holds the total. Each particle is counted, with its volume m/rho, when its path
        between two probe times crosses the line above z_crest (docs/design.md, "Wave flume")."""
        self.overtopping_lines.append(OvertoppingSpec(self._new_name(name), _finite("overtopping x", x),
                                                      _finite("overtopping z_crest", z_crest)))
        return self

    def load(self, body) -> "Scene":
        """Force and moment on ``body`` (and per face) from the pressure on its wetted faces."""
        if any(ld.body == str(body) for ld in self.loads):
            raise InputError(f"load on body {str(body)!r} asked twice (each body's load is recorded once)")
        self.loads.append(LoadSpec(str(body)))
        return self

    def set_probes(self, every) -> "Scene":
        """Sampling interval of probes, patches, gauges and loads [s] (default: the output interval)."""
        self.probe_every = _finite("probe every", every, positive=True)
        return self

    def add_fluid(self, x, u=None, p=None, label="fluid", depth=None) -> "Scene":
        """Add fluid particles at x (N, 2) [m] with velocity u (N, 2) and pressure p (N,).

        depth (N,) [m], if given, makes the initial state hydrostatic: rho = rho0 exp(g d / c0^2),
        the density for which c0^2 drho/dz = -rho g holds exactly (p then follows from rho).
        """
        x = np.asarray(x, dtype=np.float64).reshape(-1, 2)
        n = len(x)
        u = np.zeros((n, 2)) if u is None else np.broadcast_to(np.asarray(u, dtype=np.float64), (n, 2)).copy()
        p = np.zeros(n) if p is None else np.broadcast_to(np.asarray(p, dtype=np.float64), (n,)).copy()
        for name, a in (("positions", x), ("velocities", u), ("pressures", p)):
            if not np.all(np.isfinite(a)):
                raise InputError(f"fluid '{label}': non-finite {name}")
        if depth is not None:
            depth = np.broadcast_to(np.asarray(depth, dtype=np.float64), (n,)).copy()
        self.fluids.append(FluidBlock(x, u, p, label, depth))
        return self

    def lattice(self, x0, x1, z0, z1):
        """Points of the scene's lattice, (i + 1/2, j + 1/2) dx from the origin, inside [x0, x1] x [z0, z1].

        Walls placed on multiples of dx then sit dx/2 from the nearest particles,
        and ghost lattices continue the fluid's.
        """
        pts = lattice_in_box((x0, z0), (x1, z1), self.dx, what=f"fluid block [{x0}, {x1}] x [{z0}, {z1}]")
        if len(pts) == 0:
            raise InputError(f"fluid block [{x0}, {x1}] x [{z0}, {z1}] holds no particle at dx = {self.dx}",
                             quantity="dx")
        return pts

    def fluid_block(self, x0, x1, z0, z1, velocity=(0.0, 0.0), hydrostatic=True, surface=None,
                    label="block", carve=True) -> "Scene":
        """A rectangle of water, hydrostatic below ``surface`` (default z1) if asked (``add_fluid``).

        carve: leave out the lattice points outside the container and inside the bodies added so
        far, with their contact layers (``fluid_outside_solids``): a block may then reach across a
        sloping bed or a beach.
        """
        x = self.lattice(x0, x1, z0, z1)
        if carve:
            x = self.fluid_outside_solids(x)
        zs = z1 if surface is None else surface
        depth = np.maximum(zs - x[:, 1], 0.0) if hydrostatic else None
        return self.add_fluid(x, velocity, None, label, depth=depth)

    def fluid_disc(self, center, radius, velocity=None, pressure=None, label="disc") -> "Scene":
        """A disc of water; velocity(x, z) -> (u, w) and pressure(x, z) -> p are callables."""
        cx, cz = center
        x = self.lattice(cx - radius, cx + radius, cz - radius, cz + radius)
        x = x[np.hypot(x[:, 0] - cx, x[:, 1] - cz) < radius]
        u = None if velocity is None else np.stack(velocity(x[:, 0], x[:, 1]), axis=-1)
        p = None if pressure is None else pressure(x[:, 0], x[:, 1])
        return self.add_fluid(x, u, p, label)

    # -- derived ------------------------------------------------------------------
    def fluid_arrays(self):
        """(x, u, p) of all fluid blocks, concatenated."""
        if not self.fluids:
            raise InputError(f"scene '{self.name}' has no fluid")
        return tuple(np.concatenate([getattr(f, k) for f in self.fluids]) for k in ("x", "u", "p"))

    def initial_density(self, num) -> np.ndarray:
        """rho (N,) [kg/m^3]: rho0 exp(g d / c0^2) for hydrostatic blocks, rho0 + p / c0^2 otherwise."""
        out = []
        for f in self.fluids:
            if f.depth is not None:
                out.append(num.hydrostatic_density(f.depth))
            else:
                out.append(num.rho0 + f.p / num.c0**2)
        return np.concatenate(out)

    def water_level(self) -> float:
        """The still-water level z_SWL [m]; without one, the top of the initial fluid (its highest
        particle + dx/2)."""
        if self.still_water is not None:
            return self.still_water
        x, _, _ = self.fluid_arrays()
        return x[:, 1].max() + 0.5 * self.dx

    def water_depth(self) -> float:
        """The still water's depth h [m]: the water level above the bottom of the initial fluid
        (its lowest particle - dx/2): what c0, the paddles' wave checks and the gauge analysis use."""
        x, _, _ = self.fluid_arrays()
        return self.water_level() - (x[:, 1].min() - 0.5 * self.dx)

    def geometry_record(self) -> dict:
        """The solids as config.json records them [m]: the container's vertices, counter-clockwise,
        with its open faces (face k runs from vertex k to vertex k + 1) and slip, and each body's
        name, vertices at rest (counter-clockwise), ghost kind, slip and whether it moves."""
        c = self.container
        return {
            "container": None if c is None else {"vertices": c.polygon.vertices.tolist(),
                                                  "open_faces": sorted(int(k) for k in c.open_faces), "slip": c.slip},
            "bodies": [{"name": b.name, "vertices": b.polygon.vertices.tolist(), "ghosts": b.ghosts, "slip": b.slip,
                        "moving": b.motion is not None, **({"pivot": list(b.pivot)} if b.pivot is not None else {})}
                       for b in self.bodies],
            "damping_zones": [z.record() for z in self.damping_zones],
            "absorbing_paddles": [p.record() for p in self.active_paddles],
        }

    def outlines(self) -> list:
        """The solids as outlines for the VTK and USD files (``wsph.output.outlines``): the
        container's walls, then each body's polygon; empty without solids."""
        from .output.outlines import outlines_of

        return outlines_of(self.geometry_record()) if self.container is not None or self.bodies else []

    def measurements_record(self) -> dict:
        """Every measurement's place and unit, as config.json records them (the sidecar of
        probes/<group>.csv, whose columns carry these names): probes (x, z) [m] and their
        estimate, patches' boxes (xmin, xmax, zmin, zmax) [m], gauges' x [m] (the surface
        elevation above the still water), the bodies with loads (columns BODY.faceK.Fx/Fz and
        BODY.Fx/Fz [N/m], BODY.My [N m/m] about the body's vertex mean)."""
        return {
            "units": dict(PROBE_UNITS, moments=PROBE_MOMENT_UNIT),
            "probes": [{"name": p.name, "x": p.x, "z": p.z, "estimate": p.estimate} for p in self.probes],
            "patches": [{"name": p.name, "box": list(p.box)} for p in self.patches],
            "gauges": [{"name": g.name, "x": g.x} for g in self.gauges],
            "overtopping": [{"name": o.name, "x": o.x, "z_crest": o.z_crest} for o in self.overtopping_lines],
            "loads": [ld.body for ld in self.loads],
        }

    def numerics(self) -> Numerics:
        """Numerics with c0 resolved from the depth and the expected speed (docs/design.md, "Model")."""
        try:
            num = Numerics(dx=self.dx, gravity=abs(self.gravity), **self.numerics_overrides)
        except TypeError as e:
            raise InputError(f"set_numerics: {e}") from None
        _, u, _ = self.fluid_arrays()
        depth = self.water_depth()
        speed = max(self.expected_speed, float(np.max(np.hypot(u[:, 0], u[:, 1]), initial=0.0)))
        return num.with_sound_speed(depth if self.gravity else 0.0, speed)

    def validate(self):
        """Every check that needs no device; raises InputError."""
        x, _, _ = self.fluid_arrays()
        self.numerics()
        self.check_time_counts(self.t_end)
        if self.domain is None:
            pad = 10 * self.dx
            lo, hi = x.min(axis=0), x.max(axis=0)
            span = max(hi[0] - lo[0], hi[1] - lo[1])
            self.domain = (lo[0] - span - pad, hi[0] + span + pad, lo[1] - span - pad, hi[1] + span + pad)
        xmin, xmax, zmin, zmax = self.domain
        out = (x[:, 0] < xmin) | (x[:, 0] > xmax) | (x[:, 1] < zmin) | (x[:, 1] > zmax)
        if out.any():
            k = np.flatnonzero(out)[:3]
            pts = ", ".join(f"({x[i, 0]:.4g}, {x[i, 1]:.4g})" for i in k)
            raise InputError(f"{int(out.sum())} fluid particle(s) outside the domain {self.domain}, e.g. {pts}")
        if self.bodies or self.container is not None:
            self._validate_solids(x)
        self._validate_flaps()
        self._validate_measurements()
        if not (0 < self.density_band < 1):
            raise InputError(f"density_band must be in (0, 1), got {self.density_band}")
        limit = self.escape_limit
        if (isinstance(limit, bool) or not isinstance(limit, (int, float, np.floating, np.integer))
                or not (0 <= float(limit) <= 1)):
            raise InputError(f"escape_limit must be a number in [0, 1] (a fraction of the initial fluid mass), "
                             f"got {limit!r}", quantity="escape_limit")
        if self.output.field not in ("p", "rho", "u", "w", "speed"):
            raise InputError(f"output field must be p, rho, u, w or speed, got {self.output.field!r}")
        for message in self.wave_warnings() + self.shoreline_warnings():
            if message not in self._warned:  # once per scene (load_scene and Simulation both validate)
                self._warned.add(message)
                warnings.warn(message, SceneWarning, stacklevel=3)

    #: particles per wave height below which a scene is warned (``wave_warnings``)
    MIN_PARTICLES_PER_HEIGHT = 10
    #: the artificial viscosity's loss of wave height on the way to the farthest gauge beyond which
    #: a scene is warned (``wave_warnings``; the flume validation's 5 % tolerance)
    MAX_VISCOUS_HEIGHT_LOSS = 0.05

    def wave_warnings(self) -> list:
        """One line per doubtful choice for the waves of each paddle (a moving body whose motion
        knows its design wave: ``PistonSine``, ``irregular_piston``), in the still-water depth h:
        H above Miche's or McCowan's breaking limit (``wsph.waves.miche_limit``, ``mccowan_limit``),
        outside the range of the paddle's theory (linear, or second order with Madsen's term:
        ``wsph.waves.wave_theory_range``), fewer than MIN_PARTICLES_PER_HEIGHT particles per H,
        or c0 below 10 x the largest speed expected (the crest's orbital speed (H/2) w / tanh kh,
        the paddle's largest speed, the scene's expected_speed and, for a breaking wave, its
        celerity w/k), or a height lowered by more than MAX_VISCOUS_HEIGHT_LOSS by the artificial
        viscosity on the way from the paddle to the farthest wave gauge (to the start of a damping
        zone, or to the water's far end, where there is none; ``wsph.waves.viscous_height_decay``).
        Each names the parameter to change. An irregular sea is judged by Hm0, Tp."""
        from . import waves

        out = []
        x, _, _ = self.fluid_arrays()
        h = self.water_depth()
        if h <= 0 or not self.gravity:
            return out
        num = None
        for b in self.bodies:
            wave = b.motion.design_wave(h, abs(self.gravity)) if hasattr(b.motion, "design_wave") else None
            if not wave:
                continue
            H, T, name = wave["H"], wave["T"], wave["what"]
            g = abs(self.gravity)
            change = self._setting_hint((name, "H", "Hm0", "T", "Tp"))
            rng = waves.wave_theory_range(H, T, h, g)
            Lw = waves.wavelength(T, h, g)
            k = 2 * math.pi / Lw
            miche, mccowan = waves.miche_limit(T, h, g), waves.mccowan_limit(h)
            where = f"paddle '{b.name}'"
            if H >= miche:
                out.append(f"{where}: {name} = {H:.4g} m is above Miche's breaking limit 0.142 L tanh(kh) = "
                           f"{miche:.4g} m (T = {T:g} s, h = {h:.4g} m): the waves break; lower {name} or lengthen T{change}")
            if H >= mccowan:
                out.append(f"{where}: {name} = {H:.4g} m is above McCowan's breaking limit 0.78 h = {mccowan:.4g} m: "
                           f"the waves break; lower {name} or deepen h{change}")
            if H < min(miche, mccowan):
                if wave["second_order"] and not rng["second_order"]:
                    out.append(f"{where}: Ursell number H L^2/h^3 = {rng['ursell']:.3g} >= {waves.URSELL_LIMIT:.3g}: "
                               f"beyond Madsen's second-order paddle theory (Le Mehaute: cnoidal waves); lower {name} "
                               f"or T{change}")
                elif not wave["second_order"] and not rng["linear"]:
                    also = (", or use the second-order paddle (PistonSine.for_wave(second_order=True))"
                            if isinstance(b.motion, PistonSine) else
                            ", or use the second-order paddle (irregular_piston(second_order=True))"
                            if getattr(b.motion, "sea", None) is not None else "")
                    out.append(f"{where}: the bound second harmonic is {rng['harmonic_ratio'] * 100:.0f} % of the first "
                               f"(Ursell number {rng['ursell']:.3g}): outside linear paddle theory (Le Mehaute); lower "
                               f"{name}{also}{change}")
            if H / self.dx < self.MIN_PARTICLES_PER_HEIGHT:
                out.append(f"{where}: {name} / dx = {H / self.dx:.3g}: fewer than {self.MIN_PARTICLES_PER_HEIGHT} particles "
                           f"per wave height; lower dx to {H / self.MIN_PARTICLES_PER_HEIGHT:.3g} m or below"
                           f"{self._setting_hint('dx')}")
            w = 2 * math.pi / T
            speeds = [0.5 * H * w / math.tanh(k * h), self._paddle_speed(b, np.linspace(0.0, min(self.t_end, 50 * T), 4001)),
                      self.expected_speed]
            if H >= min(miche, mccowan):
                speeds.append(w / k)
            u_max = max(speeds)
            num = num or self.numerics()
            if num.c0 < 10 * u_max:
                out.append(f"{where}: c0 = {num.c0:.3g} m/s is below 10 x the largest speed expected, {u_max:.3g} m/s "
                           f"(the waves' crests, the paddle, expected_speed): raise c0 to {10 * u_max:.3g} m/s "
                           f"(scene.set_numerics(c0=...) or Scene(expected_speed=...)){self._setting_hint('c0')}")
            span, to = self._wave_run(b, x)
            loss = 1.0 - float(waves.viscous_height_decay(T, h, num.artificial_viscosity, span, g)) if span > 0 else 0.0
            if loss > self.MAX_VISCOUS_HEIGHT_LOSS:
                out.append(f"{where}: the artificial viscosity (nu = alpha h c0 / 8 = {num.artificial_viscosity:.3g} "
                           f"m^2/s) lowers the waves' height by {loss * 100:.1f} % over the {span:.3g} m to {to} "
                           f"(exp(-2 nu k^2 x / c_g) at T = {T:g} s): lower alpha (scene.set_numerics(alpha=...)"
                           f"{', --set alpha=VALUE' if 'alpha' in self.params else ''}, now {num.alpha:g}) or dx"
                           f"{self._setting_hint('dx')}")
        return out

    #: the mildest beach slope (rise / run) whose still water holds at rest in the validation (1:3;
    #: 1:5, 1:7 and 1:10 do not: docs/known-issues.md, "Walls at an angle")
    MILDEST_BEACH_AT_REST = 1.0 / 3.0

    def shoreline_warnings(self) -> list:
        """One line per wall of the container or of a static body that rises through the still-water
        level under the water (a beach: the water above it) more gently than MILDEST_BEACH_AT_REST:
        its shoreline starts as a film thinner than the kernel, which settles at the start and sends
        a small wave out to sea (docs/known-issues.md, "Walls at an angle")."""
        out = []
        if not self.gravity:
            return out
        z_swl = self.water_level()
        walls = []
        if self.container is not None:
            cp = self.container.polygon
            walls += [("the container", cp, -cp.normals[k], k) for k in range(cp.n_faces)
                      if k not in self.container.open_faces]
        for b in self.bodies:
            if b.motion is None:
                walls += [(f"body '{b.name}'", b.polygon, b.polygon.normals[k], k) for k in range(b.polygon.n_faces)]
        for what, poly, n_water, k in walls:
            a, b_ = poly.a[k], poly.b[k]
            run, rise = abs(b_[0] - a[0]), abs(b_[1] - a[1])
            crosses = min(a[1], b_[1]) < z_swl < max(a[1], b_[1])
            if crosses and n_water[1] > 0 and run > 0 and rise / run < self.MILDEST_BEACH_AT_REST:
                out.append(f"{what}: the wall from ({a[0]:.4g}, {a[1]:.4g}) to ({b_[0]:.4g}, {b_[1]:.4g}) m meets the "
                           f"still water at 1:{run / rise:.3g} ({math.degrees(math.atan2(rise, run)):.3g} degrees), "
                           f"a beach milder than 1:{1 / self.MILDEST_BEACH_AT_REST:g}: its shoreline starts as a film "
                           f"thinner than the kernel, which settles and sends a wave of a few mm out to sea "
                           f"(docs/known-issues.md, 'Walls at an angle'); to end a flume use a damping zone or "
                           f"active absorption, or steepen the slope")
        return out

    def _wave_run(self, b, x) -> tuple:
        """(distance [m], what is there) from paddle b's face to the farthest wave gauge on its
        side of the water; without gauges to the nearest damping zone's start, else to the water's
        far end. The paddle's face is the side of its outline towards the water's middle."""
        xs = b.polygon.vertices[:, 0]
        mid = 0.5 * (x[:, 0].min() + x[:, 0].max())
        face, sign = (xs.max(), 1.0) if xs.mean() < mid else (xs.min(), -1.0)
        ahead = [sign * (gg.x - face) for gg in self.gauges if sign * (gg.x - face) > 0]
        if ahead:
            return max(ahead), "the farthest gauge"
        zones = [sign * ((z.x0 if sign > 0 else z.x1) - face) for z in self.damping_zones]
        zones = [d for d in zones if d > 0]
        if zones:
            return min(zones), "the damping zone"
        return float(sign * ((x[:, 0].max() if sign > 0 else x[:, 0].min()) - face)), "the water's far end"

    def _paddle_speed(self, b, t) -> float:
        """The largest speed of body b's wetted points over the times t [s]: its pivot's
        horizontal speed plus, for a turning body, |omega| times the farthest of its vertices
        from the pivot, those above the still water taken at the still-water level."""
        speed = np.abs(np.asarray(b.motion.sample(t)[1])[:, 0])
        if turns(b.motion):
            v = b.polygon.vertices.copy()
            v[:, 1] = np.minimum(v[:, 1], self.water_level())
            speed = speed + np.abs(b.motion.sample_angle(t)[1]) * float(np.max(np.linalg.norm(v - b.pivot, axis=1)))
        return float(np.max(speed))

    def _setting_hint(self, quantity) -> str:
        """'; to change X: --set NAME=VALUE (now ...)' for a derived quantity (``remedy``) or, for a
        tuple of names, the first that is a parameter of the scene; '' when none is."""
        if isinstance(quantity, tuple):
            names = [n for n in quantity if n in self.params]
            return f" (--set {names[0]}=VALUE, now {self.params[names[0]]!r})" if names else ""
        how = remedy(quantity, self.params) if self.params else ""
        return f"; {how}" if how else ""


    def check_time_counts(self, t_end):
        """Refuse a span whose output or probe times would be more than ``wsph.limits.MAX_TIMES``."""
        time_count(t_end, self.output.every, "output")
        if self.probes or self.patches or self.gauges or self.loads or self.overtopping_lines:
            time_count(t_end, self.probe_every or self.output.every, "probe")

    def _validate_measurements(self):
        xmin, xmax, zmin, zmax = self.domain
        for p in self.probes:
            if not (xmin <= p.x <= xmax and zmin <= p.z <= zmax):
                raise InputError(f"probe '{p.name}' at ({p.x}, {p.z}) is outside the domain {self.domain}")
            if self.container is not None and not (self.container.polygon.contains([(p.x, p.z)], tol=-1e-9)[0]
                                                   or self.container.polygon.segment_distance([(p.x, p.z)]).min()
                                                   <= 0.5 * self.dx):
                raise InputError(f"probe '{p.name}' at ({p.x}, {p.z}) is outside the container")
            for b in self.bodies:
                if np.max(b.polygon.signed([(p.x, p.z)])) < -0.5 * self.dx:
                    raise InputError(f"probe '{p.name}' at ({p.x}, {p.z}) is inside body '{b.name}'")
        for g in self.gauges:
            if not (xmin <= g.x <= xmax):
                raise InputError(f"gauge '{g.name}' at x = {g.x} is outside the domain {self.domain}")
        for o in self.overtopping_lines:
            if not (xmin < o.x < xmax and zmin <= o.z_crest < zmax):
                raise InputError(f"overtopping line '{o.name}' at x = {o.x}, z_crest = {o.z_crest} is outside the "
                                 f"domain {self.domain}")
        for pa in self.patches:
            if not (pa.box[0] < pa.box[1] and pa.box[2] < pa.box[3]):
                raise InputError(f"patch '{pa.name}': need x0 < x1 and z0 < z1, got {pa.box}")
        names = {b.name for b in self.bodies}
        for ld in self.loads:
            if ld.body not in names:
                raise InputError(f"load on unknown body {ld.body!r}; bodies: {sorted(names)}")

    def _validate_solids(self, x):
        check_solids(self.container, self.bodies, self.dx)  # overlaps, bodies outside or across a wall
        if self.container is not None:
            inside = self.container.polygon.contains(x)
            if not inside.all():
                i = np.flatnonzero(~inside)[:3]
                pts = ", ".join(f"({x[k, 0]:.4g}, {x[k, 1]:.4g})" for k in i)
                raise InputError(f"{int((~inside).sum())} fluid particle(s) outside the container, e.g. {pts}")
        for b in self.bodies:
            # inside the body (a moving body where it is at t = 0); a static body's contact layer may hold water
            into = (holds_site(b, x, self.dx, at_start=True) if b.motion is not None
                    else np.all(b.polygon.signed(x) < 0, axis=1))
            if into.any():
                k = np.flatnonzero(into)[0]
                raise InputError(f"{int(into.sum())} fluid particle(s) overlap body '{b.name}', "
                                 f"e.g. ({x[k, 0]:.4g}, {x[k, 1]:.4g}): remove the fluid there")
        num = self.numerics()
        lay = Layout(self.container, self.bodies, self.dx, num.r_cut)
        for b in self.bodies:
            lay.body_mode(b)  # refuses classical ghosts on a body thinner than 2R

    def fluid_outside_solids(self, x, pack=False):
        """Keep the points of x (a block of the lattice, ``Scene.lattice``) inside the container,
        outside every body and outside the contact layer of the container's walls and of a static
        body (``wsph.bodies.holds_site``): those lattice sites are the solid's ghosts, so water and
        ghosts fill one lattice (docs/design.md, "Ghosts"). A container added after the fluid does
        not carve it (its check refuses water outside it).
        A moving body is where its motion has it at t = 0 (``wsph.bodies.start_pose``).

        pack: relax the points near body faces that are not lattice lines (tilted or off the
        multiples of dx) until their number density is uniform up to the faces, the block's
        other edges (walls, free surface) held as they are (``wsph.packing``; docs/design.md,
        "Packing next to a face off the lattice"). Off by default: beside a static body the
        unbroken lattice is already at rest, and packing would move the water off it.
        """
        x = np.asarray(x, dtype=np.float64).reshape(-1, 2)
        keep = np.ones(len(x), bool) if self.container is None else ~holds_site(self.container, x, self.dx)
        for b in self.bodies:
            keep &= ~holds_site(b, x, self.dx, at_start=True)
        block = x
        x = x[keep]
        # the bodies where they are at t = 0 (a moving body by its motion's start pose)
        placed = [b.polygon if b.motion is None else Polygon(world_points(b.polygon.vertices, start_pose(b), b.pivot))
                  for b in self.bodies]
        if not pack or len(x) == 0 or not off_lattice_faces(placed, self.dx):
            return x
        try:
            num = Numerics(dx=self.dx, **self.numerics_overrides)
        except TypeError as e:
            raise InputError(f"set_numerics: {e}") from None
        half = 0.5 * self.dx
        (x0, z0), (x1, z1) = block.min(axis=0) - half, block.max(axis=0) + half
        region = Polygon(np.array([(x0, z0), (x1, z0), (x1, z1), (x0, z1)]))
        packed, _, _ = pack_near_faces(x, region, placed, self.dx, num.h, num.r_cut, num.w_norm)
        return packed


def _face_indices(poly, faces, what: str) -> tuple:
    """Face indices given in the order of the user's vertices, as the (counter-clockwise) polygon
    stores them (``Polygon.face_index``), sorted."""
    try:
        return tuple(sorted({poly.face_index(k) for k in faces}))
    except TypeError:
        raise InputError(f"{what} must be face indices, got {faces!r}") from None
    except InputError as e:
        raise InputError(f"{what}: {e}") from None


def _polygon(what: str, vertices) -> Polygon:
    try:
        return Polygon(vertices)
    except InputError as e:
        raise InputError(f"{what}: {e}") from None


# -- loading scene scripts -------------------------------------------------------
def parse_sets(items) -> dict:
    """``["name=value", ...]`` (the ``--set`` options of the CLI and the tools) -> {name: "value"};
    the values stay text, converted to each parameter's type by ``load_scene``."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise InputError(f"--set {item!r}: expected name=value")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def scene_parameters(build) -> dict:
    """name -> default of build's keyword parameters."""
    out = {}
    for name, prm in inspect.signature(build).parameters.items():
        if prm.kind in (prm.VAR_POSITIONAL, prm.VAR_KEYWORD):
            continue
        out[name] = None if prm.default is inspect.Parameter.empty else prm.default
    return out


def _split_top_level(text: str, separators: str = ",;") -> list:
    """[(separator before, piece)] of ``text`` cut at the separators outside brackets and quotes."""
    pieces, depth, quote, start, sep = [], 0, None, 0, ""
    for i, ch in enumerate(text):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"`":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth = max(depth - 1, 0)
        elif ch in separators and depth == 0:
            pieces.append((sep, text[start:i]))
            sep, start = ch, i + 1
    pieces.append((sep, text[start:]))
    return pieces


_NAME = r"[A-Za-z_]\w*\*?"
_LEADING_NAMES = re.compile(rf"({_NAME}(?:\s*(?:/|\band\b)\s*{_NAME})*)(.*)", re.S)


def _leading_parameters(piece: str, names) -> tuple:
    """(parameters, rest) when ``piece`` starts with parameter names ("dx", "h1/h2", "a and b",
    "deck_*"), else ((), piece)."""
    m = _LEADING_NAMES.match(piece)
    if not m:
        return (), piece
    found = []
    for word in re.split(r"\s*(?:/|\band\b)\s*", m.group(1)):
        if word.endswith("*"):
            match = [n for n in names if n.startswith(word[:-1])]
        else:
            match = [word] if word in names else []
        if not match:
            return (), piece
        found += match
    return tuple(found), m.group(2)


#: what the parameters that the scenes coming with wsph share mean in all of them, for
#: ``parameter_notes`` where a scene's docstring does not say
COMMON_PARAMETER_NOTES = {
    "t_end": "[s] simulated end time (--t-end sets it too)",
    "output_every": "[s] interval between output times",
    "probe_every": "[s] interval between probe, patch, gauge and load records",
    "diffusion": "density diffusion: \"none\", \"mc\", \"delta\" or \"hybrid\" (Numerics.diffusion)",
}


def parameter_notes(build) -> dict:
    """name -> what ``build``'s docstring says of that parameter, for those it names.

    The scene scripts document their parameters in prose, in the docstring's first sentence:
    "L [m] tank length, H [m] water depth, dx [m] particle spacing (walls on multiples of dx)".
    That sentence is cut at the commas and semicolons outside brackets; a piece that starts with
    parameter names ("h1/h2 [m] ...", "tank_length and tank_height in units of a", "deck_* [m]
    ...") describes those, a bare name shares the next piece's description ("output_every,
    probe_every [s]"), and any other piece continues the one before. A parameter the prose does
    not name gets its ``COMMON_PARAMETER_NOTES`` entry, if any. ``wsph run SCENE --help`` shows
    these; a parameter without a note is shown with its default only.
    """
    names = list(scene_parameters(build))
    doc = inspect.getdoc(build) or ""
    text = " ".join(doc.strip().split("\n\n")[0].split())
    end = re.search(r"\.\s+(?=[A-Z])", text)  # the first sentence
    text = (text[:end.start()] if end else text).rstrip(". ")
    notes, waiting, last = {}, [], ()
    for sep, piece in _split_top_level(text):
        piece = piece.strip()
        lead, rest = _leading_parameters(piece, names)
        if not lead:
            for n in last:
                notes[n] = f"{notes[n]}{sep} {piece}"
            continue
        rest = rest.strip().removeprefix(":").strip()
        if not rest:
            waiting += lead
            continue
        for n in (*waiting, *lead):
            notes[n] = rest
        waiting, last = [], (*waiting, *lead)
    for n in names:
        if n not in notes and n in COMMON_PARAMETER_NOTES:
            notes[n] = COMMON_PARAMETER_NOTES[n]
    return notes


def parse_value(name: str, text: str, default):
    """Convert a --set string to the type of the parameter's default."""
    kind = type(default)
    try:
        if isinstance(default, bool):
            low = text.strip().lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if isinstance(default, int):
            v = float(text)
            if not v.is_integer():
                raise ValueError
            return int(v)
        if isinstance(default, float):
            v = float(text)
            return v
        if default is None:  # dx=None, c0=None: "use the scene's rule" unless a number is given
            try:
                return float(text)
            except ValueError:
                return text
        if isinstance(default, str):
            return text
        if isinstance(default, (tuple, list)):
            return kind(float(s) for s in text.strip("()[] ").split(","))
    except ValueError:
        raise InputError(f"--set {name}={text}: expected {kind.__name__} (default {default!r})") from None
    return text


def _import_build(path: str):
    if not os.path.isfile(path):
        raise InputError(f"scene file not found: {path}")
    if os.path.splitext(path)[1] != ".py":
        raise InputError(f"scene file {path} does not end in .py: a scene is a Python file defining "
                         f"build(**params)")
    mod_name = "wsph_scene_" + os.path.splitext(os.path.basename(path))[0].replace("-", "_")
    spec = importlib.util.spec_from_file_location(mod_name, path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as e:  # a scene that fails to import
        raise InputError(f"scene {path}: importing it raised {type(e).__name__}: {e}") from e
    build = getattr(module, "build", None)
    if not callable(build):
        raise InputError(f"scene {path} defines no build(**params) function")
    return build


#: derived quantity -> the scene parameters that set it in the scenes coming with wsph (dx
#: directly, or n particles over a length), and where a scene without such a parameter sets it
_SETTERS = {
    "dx": (("dx", "n"), "the scene's Scene(dx=...)"),
    "t_end": (("t_end",), "--t-end"),
    "output_every": (("output_every",), "the scene's set_output(every=...)"),
    "probe_every": (("probe_every",), "the scene's set_probes(every=...)"),
    "c0": (("c0",), "the scene's set_numerics(c0=...)"),
    "density_band": (("density_band",), "the scene's Scene(density_band=...)"),
    "escape_limit": (("escape_limit",), "the scene's Scene(escape_limit=...)"),
}


def remedy(quantity, params: dict) -> str:
    """How to change the derived ``quantity`` (a name of ``_SETTERS`` or a tuple of them) of a
    scene built with ``params``: for each, the ``--set`` of the scene parameters that set it,
    with their values now ("to change dx: --set n=VALUE (now 20)"); "" for unknown quantities."""
    parts = []
    for q in (quantity,) if isinstance(quantity, str) else tuple(quantity or ()):
        if q not in _SETTERS:
            continue
        names, otherwise = _SETTERS[q]
        found = [f"--set {n}=VALUE (now {'the scene default' if params[n] is None else repr(params[n])})"
                 for n in names if n in params]
        if q == "t_end":
            found.insert(0, "--t-end")
        parts.append(f"to change {q}: " + " or ".join(found or [otherwise]))
    return "; ".join(parts)


def with_remedy(error: InputError, params: dict, prefix: str = "") -> InputError:
    """``error`` (an InputError) with ``prefix`` before its message and, where it names a
    derived quantity (``InputError.quantity``), ``remedy`` after it."""
    how = remedy(error.quantity, params) if error.quantity is not None else ""
    message = prefix + str(error)
    if how and how not in message:
        message += f"; {how}"
    return InputError(message, quantity=error.quantity)


def load_scene(path, _strings: dict | None = None, **params) -> Scene:
    """Import a scene script and call its ``build`` with checked parameters.

    ``path``: the script's path, or the name of a scene that comes with wsph ("still_tank":
    ``wsph.catalogue.find_scene``).
    ``params`` are Python values; ``_strings`` holds ``--set`` values as text,
    converted to each default's type. Unknown names are an InputError.
    """
    path = os.path.abspath(find_scene(path))
    build = _import_build(path)
    defaults = scene_parameters(build)
    given = dict(params)
    for name, text in (_strings or {}).items():
        if name in defaults:
            given[name] = parse_value(name, text, defaults[name])
        else:
            given[name] = text
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise InputError(f"scene {os.path.basename(path)}: unknown parameter(s) {unknown}; "
                         f"known: {', '.join(sorted(defaults))} (`wsph run {path} --help` says what they are)")
    resolved = {**defaults, **given}
    try:
        scene = build(**given)
    except InputError as e:
        raise with_remedy(e, resolved, f"scene {os.path.basename(path)}: ") from e
    except Exception as e:
        raise InputError(f"scene {os.path.basename(path)}: build raised {type(e).__name__}: {e}") from e
    if not isinstance(scene, Scene):
        raise InputError(f"scene {path}: build returned {type(scene).__name__}, not a wsph.Scene")
    scene.params = resolved
    scene.source = path
    try:
        scene.validate()
    except InputError as e:
        raise with_remedy(e, resolved) from e
    return scene
