"""Sizes checked before anything is built or any step is taken (docs/design.md, "Contracts").

* ``time_count``: how many output or probe times a span makes; more than ``MAX_TIMES`` is an
  end time or an interval off by orders of magnitude (their list alone would not fit).
* ``check_lattice``: a lattice's point count from its box and dx, against the host's memory,
  before its arrays exist.
* ``check_device_memory``: the fluid particles and ghosts of a scene against the memory of the
  device the solver would allocate them on.

Host memory is the machine's physical memory (psutil if present, else ``os.sysconf``), not its
free share: a size below it can still fail when other processes hold memory, a size above it
cannot succeed. Warp-free except ``check_device_memory``, which asks warp for a CUDA device's size.
"""
from __future__ import annotations

import math
import os

from .errors import InputError

#: the most output or probe times one run may have
MAX_TIMES = 10_000_000

#: host bytes per lattice point while a scene is laid out: the lattice (its mesh, the stacked
#: points, the kept subset), the fluid block's arrays and the scene's containment checks, which
#: hold (points, faces) float64 temporaries. Measured as the tracemalloc peak of ``load_scene``
#: per fluid particle: 336 B for ``scenes/still_tank.py`` (600 k particles) and 334 B for
#: ``scenes/thin_wall_tank.py`` (980 k) at dx = 0.5 mm; 50 B of it stays held by the scene
HOST_BYTES_PER_POINT = 340

#: device bytes per fluid particle or ghost: README "Performance" measures 161-326 B per fluid
#: particle on the device (ghosts and the particle records included; the most at small sizes),
#: and the ghost nodes' sums add 104 B a node slot in use (``SolidSet.slot_sums``: 12 B a fluid
#: particle in the walls bench at 20 k, its CPU tracked peak 191 -> 202 B), rounded up
DEVICE_BYTES_PER_PARTICLE = 340

#: device bytes per fluid particle that the "hashgrid" neighbour search adds (``Numerics.
#: neighbour_search``): the points (x, z, 0), the grid's cell and id arrays (Warp reserves 1.5 n of
#: each, twice for its sort): 36 B, and its buckets. Measured as the tracked peak of the walls bench
#: (``tools/bench/bench.py --quick --sizes 5e3 --neighbours cells hashgrid``, CPU): 239 B against 199 B
HASH_GRID_BYTES_PER_PARTICLE = 40


def list_bytes_per_particle(numerics) -> int:
    """Device bytes per fluid particle that the "list" neighbour search adds (``Numerics.
    neighbour_search``): its count and ``wsph.neighbours.list_capacity`` entries of 4 B each."""
    from .neighbours import list_capacity

    return 4 * (1 + list_capacity(numerics.r_list, numerics.dx))


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def host_memory() -> int | None:
    """The host's physical memory [bytes], or None where it cannot be read."""
    try:
        import psutil

        return int(psutil.virtual_memory().total)
    except ImportError:
        pass
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def time_count(t_end: float, every: float, what: str = "output") -> int:
    """The number of times k * every in [0, t_end] (k >= 1), refused above ``MAX_TIMES``."""
    n = t_end / every
    if not n <= MAX_TIMES:
        raise InputError(f"t_end = {t_end:g} s with {what}s every {every:g} s makes {n:.4g} {what} times, more "
                         f"than the limit of {MAX_TIMES:,}: shorten t_end or lengthen the {what} interval",
                         quantity=("t_end", f"{what}_every"))
    return int(math.floor(n + 1e-9))


def check_lattice(lo, hi, dx: float, what: str = "a lattice") -> None:
    """Refuse a lattice of spacing dx over the box [lo, hi] whose layout would not fit the host's
    memory (``HOST_BYTES_PER_POINT`` per point), before its arrays exist."""
    nx = max(float(hi[0]) - float(lo[0]), 0.0) / dx + 3.0  # lattice_in_box's grid: one row of margin each side
    nz = max(float(hi[1]) - float(lo[1]), 0.0) / dx + 3.0
    n = nx * nz
    mem = host_memory()
    need = n * HOST_BYTES_PER_POINT
    if mem is not None and not need <= mem:
        raise InputError(f"{what} at dx = {dx:g} m would hold {n:.3g} lattice points, about {_gib(need)} of host "
                         f"memory to lay out ({HOST_BYTES_PER_POINT} B per point), more than this host's "
                         f"{_gib(mem)}: use a coarser dx or a smaller region", quantity="dx")


def estimate_ghosts(container, bodies, dx: float, r_cut: float) -> int:
    """Ghosts of a scene's solids, estimated before they are laid out: ceil(R / dx) layers behind
    the container's walls and every face of every body (corners and thin bodies ignored)."""
    layers = math.ceil(r_cut / dx - 1e-6)
    length = 0.0
    if container is not None:
        poly = container.polygon
        for k in range(poly.n_faces):
            if k not in container.open_faces:
                length += float(((poly.b[k] - poly.a[k]) ** 2).sum() ** 0.5)
    for b in bodies:
        poly = b.polygon
        length += float((((poly.b - poly.a) ** 2).sum(axis=1) ** 0.5).sum())
    return int(math.ceil(layers * length / dx - 1e-9))


def check_device_memory(scene, numerics, device: str) -> None:
    """Refuse a scene whose fluid particles and ghosts (``DEVICE_BYTES_PER_PARTICLE`` each, and
    ``HASH_GRID_BYTES_PER_PARTICLE`` more per fluid particle with the "hashgrid" search,
    ``list_bytes_per_particle`` more with the "list" search) do not fit
    the device's memory (a CUDA device's total memory, the host's on the CPU), before the solver
    allocates anything."""
    import warp as wp

    d = wp.get_device(device)
    mem = int(d.total_memory) if d.is_cuda else host_memory()
    if not mem:
        return
    n = len(scene.fluid_arrays()[0])
    g = estimate_ghosts(scene.container, scene.bodies, scene.dx, numerics.r_cut)
    search = numerics.neighbour_search
    # what a search adds to each fluid particle beyond the cells' sort
    extra = {"hashgrid": HASH_GRID_BYTES_PER_PARTICLE, "list": list_bytes_per_particle(numerics)}.get(search, 0)
    per_fluid = DEVICE_BYTES_PER_PARTICLE + extra
    each = f"{DEVICE_BYTES_PER_PARTICLE} B each"
    if extra:
        each = f"{per_fluid} B a fluid particle with the {search} search, {DEVICE_BYTES_PER_PARTICLE} B a ghost"
    need = n * per_fluid + g * DEVICE_BYTES_PER_PARTICLE
    if need > mem:
        raise InputError(f"scene '{scene.name}': {n:,} fluid particles and about {g:,} ghosts need about "
                         f"{_gib(need)} on {device} ({each}), more than its "
                         f"{_gib(mem)} of memory: use a coarser dx or a device with more memory", quantity="dx")
