"""Cases that tests need and that the studies of tools/studies/ run with a CLI around them: one
definition of each (``from tests.cases.corner_jet import build``, the repository root on the import path,
as pyproject.toml's pytest ``pythonpath`` and ``python -m`` from the root give)."""

#: depth [m] below which a particle counts as on a face, not inside the solid: positions are
#: float32, and a particle that ``Numerics.keep_out`` put on a face sits up to a float32 rounding
#: of the face's coordinate (~1e-8 m in these cases) behind it in ``wsph.bodies.penetration``'s
#: float64 arithmetic
ON_FACE = 1e-6
