"""wsph: 2D weakly-compressible delta-SPH for waves meeting coastal structures, on NVIDIA Warp.

    import wsph
    scene = wsph.load_scene("scenes/elliptical_drop.py", n=40)
    sim = wsph.Simulation(scene, device="cpu", out="runs/drop")
    sim.run(t_end=0.5)
    sim.fluid()["p"]
"""
__version__ = "0.1.0"

from .errors import InputError, RunError  # noqa: E402
from .numerics import Numerics  # noqa: E402
from .scene import Scene, load_scene, parse_sets  # noqa: E402


def __getattr__(name):
    # Simulation imports warp; keep `import wsph` light for the scene scripts.
    if name == "Simulation":
        from .simulation import Simulation

        return Simulation
    raise AttributeError(name)


__all__ = ["InputError", "RunError", "Numerics", "Scene", "load_scene", "parse_sets", "Simulation", "__version__"]
