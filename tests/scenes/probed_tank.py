"""Test scene: a small tank of still water with a submerged block, carrying every probe group
(pressure probes, a patch, wave gauges, the load on the block, an overtopping line) at a coarse spacing ``dx`` [m]:
the input of ``wsph plot``'s tests."""
import wsph


def build(dx=0.04, L=0.8, H=0.4, t_end=0.1, output_every=0.05, probe_every=0.01):
    scene = wsph.Scene(name="probed_tank", dx=dx, t_end=t_end, still_water=H)
    scene.tank(0.0, L, 0.0, 1.5 * H)
    scene.body("block", [(0.5 * L - 2 * dx, 2 * dx), (0.5 * L + 2 * dx, 2 * dx),
                         (0.5 * L + 2 * dx, 4 * dx), (0.5 * L - 2 * dx, 4 * dx)])
    scene.fluid_block(0.0, L, 0.0, H)
    scene.probe("bottom", 0.25 * L, 0.0)
    scene.probe("mid_depth", 0.25 * L, 0.5 * H)
    scene.patch("bed_patch", 0.75 * L - 2 * dx, 0.75 * L + 2 * dx, 0.0, 3 * dx)
    scene.gauge("eta_left", 0.2 * L)
    scene.gauge("eta_right", 0.8 * L)
    scene.load("block")
    scene.overtopping("over_block", 0.5 * L, 2 * dx)
    scene.set_probes(every=probe_every)
    scene.set_output(every=output_every, figures=0, field="p")
    return scene
