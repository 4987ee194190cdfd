"""Waves on a horizontal deck above the still-water level (the paper's first case, Figs. 4-6).

A 9 m flume, 0.65 m deep, piston stroke amplitude S0/2 = 0.25 m and T = 2 s; the deck is
0.61 m long and H_d = 0.0115 m thick, its top 0.0525 m above the still-water level and its
leading edge 2 m from the paddle (Gomez-Gesteira et al. 2005). The deck is thinner than two
kernel radii, so it gets multi-node ghosts at the paper's dx = H_d / 4 = 2.875 mm (about 700 k
particles: a GPU case). Faces are snapped to multiples of dx. Outputs: snapshots coloured by u with arrows at the paper's instants
(Fig. 5), the rear-deck pressure as the mean over the fluid in a square of side H_d at the rear
face (Fig. 6), the vertical load on the deck, and a gauge in front of it for the spectrum.

    wsph run scenes/horizontal_deck.py --device cuda
    wsph run scenes/horizontal_deck.py --set deck_thickness=0.08 --set dx=0.02 --t-end 4   # coarse look

Start-up: the paddle's displacement is ramped in over ``ramp_periods`` T = 1 s, r(t) = (1 - cos(pi t
/ t_r)) / 2. After the ramp the paddle follows S0/2 sin(w t) exactly (no phase lag), so the
paper's clock holds for the waves made after it (those at the deck from about 2.5 s). Started at
full speed (S0/2 w = 0.79 m/s at t = 0) the acoustic front it sends along the bed left the 5 %
density band within 0.03 s (H100, dx = H_d/4); a ramp of 0.1 T drives the paddle at up to 19.6 m/s^2
and 1.24 m/s (the ramp's own term r' f), and a particle at the paddle face left the band at
t = 0.25 s, just after the ramp's 19.6 m/s^2 deceleration (H100, dx = H_d/4);
0.5 T keeps the paddle within 3.4 m/s^2 and 0.79 m/s (the steady motion's 2.5 m/s^2).

Note on the stroke: with S0/2 = 0.25 m (a 0.5 m full stroke) Biesel's transfer function gives
H of about 0.45 m in 0.65 m of water, a steep wave near breaking; the paper's text gives S0/2.
"""
import wsph
from wsph.motion import PistonSine

SNAPSHOTS = (3.15, 3.27, 3.39, 3.45, 3.53)


def build(dx=None, depth=0.65, L=9.0, stroke_half=0.25, T=2.0, paddle_start="sine", ramp_periods=None,
          deck_length=0.61,
          deck_thickness=0.0115, deck_top_above_swl=0.0525, deck_x=2.0, ghosts="auto", t_end=3.6,
          output_every=0.05, probe_every=0.005, diffusion="hybrid", density_band=0.3, c0=None,
          keep_out=False, wall_contact=True):
    """dx [m] (default deck_thickness / 4), depth [m], L [m] flume length, stroke_half [m] = S0/2,
    T [s], paddle_start "sine" (ramped sine) or "rest" ((S0/2)(1 - cos w t), ``wsph.motion.PistonSine``),
    ramp_periods: the start-up ramp in periods (default 0.5 for "sine", none for "rest"), deck_* [m] the deck's size and place, ghosts for the deck, density_band: the run stops
    when a particle's |rho/rho0 - 1| exceeds it, c0 [m/s] sound speed (default 10 max(sqrt(g
    depth), 2 w S0/2) = 25.3 m/s), keep_out: put particles found inside the deck back on its
    faces after each step (``Numerics.keep_out``, not in the paper; off in the published run),
    wall_contact: the wall model's contact (``Numerics.wall_contact``; False: the paper's wall,
    as in the published run).

    density_band 0.3 (the solver's default is 0.05): the crest slams into the deck and breaks
    behind it at up to 6-8 m/s against c0 = 25.3 m/s, and an impact at U raises the density by
    about rho0 U / c0 for a moment, whatever the solver. Measured at dx = H_d/4 (H100): with 0.05
    the run stopped at 2.55 s at the deck's leading edge, with 0.15 at 2.63 s (one particle in the
    jet under the deck at 8.5 m/s, rho/rho0 - 1 = -0.20); with 0.3 it ran to 3.6 s, its largest
    deviation at the outputs 0.196 (t = 3.40 s, in the breaking crest 1.5 m behind the deck).
    Those speeds put the slam at a Mach number of 0.3, where the paper's rule (c0 such that the
    density varies by less than 1 %) asks for c0 of about 80 m/s (`--set c0=80`, dt 3.2 x smaller,
    not run at full resolution). The micro-case `tools/studies/slam_plate.py` suggests that it would not
    by itself keep water out of the deck. The default keeps the published run's c0.
    """
    dx = dx if dx is not None else deck_thickness / 4
    if ramp_periods is None:
        ramp_periods = 0.5 if paddle_start == "sine" else 0.0
    motion = PistonSine(stroke=2 * stroke_half, period=T, ramp=ramp_periods * T, start=paddle_start)
    scene = wsph.Scene(name="horizontal_deck", dx=dx, t_end=t_end, still_water=depth,
                       expected_speed=2 * 3.1416 / T * stroke_half * 2, density_band=density_band)
    back = stroke_half + 8 * dx
    L = scene.snap(L)
    top = scene.snap(depth + 0.6)
    scene.set_container([(-back, 0.0), (L, 0.0), (L, top), (-back, top)], open_faces=(2, 3))
    scene.set_domain(-back - 10 * dx, L + 4 * dx, -4 * dx, top + 1.0)
    scene.piston(0.0, 0.0, top, motion)
    z1 = scene.snap(depth + deck_top_above_swl)  # faces on multiples of dx (fluid at dx/2 from them)
    z0 = z1 - scene.snap(deck_thickness)
    x0, x1 = scene.snap(deck_x), scene.snap(deck_x + deck_length)
    scene.rectangle("deck", x0, x1, z0, z1, ghosts=ghosts)
    scene.set_numerics(diffusion=diffusion, keep_out=bool(keep_out), wall_contact=bool(wall_contact),
                       **({"c0": float(c0)} if c0 else {}))
    scene.fluid_block(0.0, L, 0.0, depth)
    scene.patch("rear_deck", x1, x1 + deck_thickness, z0, z1)
    scene.load("deck")
    scene.gauge("front", deck_x - 0.5)
    scene.gauge("leading_edge", x0 - 4 * dx)  # the crest's arrival at the deck (paper: about 3.15 s)
    scene.gauge("mid_flume", 1.0)
    scene.set_probes(every=probe_every)
    scene.set_output(every=output_every, field="u", quiver=True, figure_at=[t for t in SNAPSHOTS if t <= t_end],
                     at=SNAPSHOTS)
    scene.figure_bounds = (x0 - 0.6, x1 + 0.6, depth - 0.35, z1 + 0.3)
    return scene
