"""Output writers of wsph on plain numpy arrays (no Warp here).

A particle snapshot is a mapping of 1-D numpy arrays of length N with keys ``x, z``
[m] (x horizontal, z up), ``u, w`` [m/s], ``rho`` [kg/m^3], ``p`` [Pa] and optional
``id`` (int). pyvista, pxr and matplotlib are imported only where needed: the VTK
writer falls back to a built-in XML writer without pyvista; USD and PNG need pxr and
matplotlib. All files are written atomically (see :mod:`wsph.output.atomic`).

Run-folder files (docs/design.md, "Contracts"): ``vtk/particles_NNNNNN.vtp`` + ``vtk/particles.pvd``
(:class:`VTKSeries`), ``particles.usd`` (:class:`USDPoints`), ``probes/*.csv``
(:class:`ProbeCSV`), ``figures/*.png`` (:func:`render_particles_png`). :class:`OutputWriter` is the
thread a run writes them on.
"""
from .atomic import atomic_path, atomic_write_bytes, atomic_write_json, atomic_write_text
from .figures import FIELD_LABELS, render_particles_png
from .probes_csv import ProbeCSV, read_probe_csv
from .usd import USDPoints, require_usd
from .vtk import SNAPSHOT_KEYS, VTKSeries, check_snapshot
from .writer import OutputWriter

__all__ = [
    "atomic_path", "atomic_write_bytes", "atomic_write_text", "atomic_write_json",
    "VTKSeries", "check_snapshot", "SNAPSHOT_KEYS",
    "USDPoints", "require_usd",
    "ProbeCSV", "read_probe_csv",
    "render_particles_png", "FIELD_LABELS",
    "OutputWriter",
]
