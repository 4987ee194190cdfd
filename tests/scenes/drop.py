"""Test scene: a small elliptical drop (Monaghan 1994) with knobs the tests need.

n particles per radius (n = 10: 316 particles), c0 [m/s], output and checkpoint
intervals [s] (checkpoint_every = 0: only the scene's wall-clock default), a
domain half-width of ``box`` R0 (a small box makes the stretching drop leave it), and
probe_every [s] > 0: two pressure probes (centre, half-way out) sampled at that interval.
"""
import wsph


def build(n=10, R0=1.0, A0=1.0, c0=10.0, t_end=0.2, output_every=0.05, checkpoint_every=0.0,
          box=3.0, figures=2, vtk=True, usd=True, probe_every=0.0):
    dx = R0 / n
    scene = wsph.Scene(name="test_drop", dx=dx, t_end=t_end, gravity=0.0, expected_speed=A0 * R0)
    scene.set_numerics(c0=c0, diffusion="delta")
    p0 = 0.5 * 1000.0 * A0**2 * R0**2
    scene.fluid_disc((0.0, 0.0), R0, velocity=lambda x, z: (-A0 * x, A0 * z),
                     pressure=lambda x, z: p0 * (1.0 - (x**2 + z**2) / R0**2))
    scene.set_domain(-box * R0, box * R0, -box * R0, box * R0)
    scene.set_output(every=output_every, figures=figures, field="p", vtk=vtk, usd=usd)
    if checkpoint_every > 0:
        scene.set_checkpoints(every_sim=checkpoint_every)
    if probe_every > 0:
        scene.probe("centre", 0.0, 0.0).probe("side", 0.5 * R0, 0.0).set_probes(every=probe_every)
    return scene
