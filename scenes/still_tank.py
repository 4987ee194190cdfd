"""A tank of still water: the hydrostatic check of the wall model (docs/design.md, "Ghosts"; Antuono et al. 2012).

After many sqrt(H/g) the bottom pressure should be rho0 g H and particles should
stay at rest; ``diffusion="mc"`` shows the Molteni-Colagrossi drift.

    wsph run scenes/still_tank.py --set diffusion=mc --t-end 5
"""
import wsph


def build(L=0.5, H=0.3, dx=0.01, diffusion="hybrid", t_end=3.5, output_every=0.1, probe_every=0.01):
    """L [m] tank length, H [m] water depth, dx [m] particle spacing (walls on multiples of dx)."""
    scene = wsph.Scene(name="still_tank", dx=dx, t_end=t_end, still_water=H)
    scene.tank(0.0, L, 0.0, 1.5 * H)
    scene.set_numerics(diffusion=diffusion)
    scene.fluid_block(0.0, L, 0.0, H)
    scene.probe("bottom", 0.5 * L, 0.0)
    scene.probe("mid_depth", 0.5 * L, 0.5 * H)
    scene.gauge("eta_mid", 0.5 * L)
    scene.patch("bottom_patch", 0.5 * L - 2 * dx, 0.5 * L + 2 * dx, 0.0, 4 * dx)
    scene.set_probes(every=probe_every)
    scene.set_output(every=output_every, figures=2, field="p")
    return scene
