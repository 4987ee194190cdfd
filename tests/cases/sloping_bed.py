"""Still water over a container whose bed slopes at an angle that is not a lattice direction
(docs/known-issues.md, "Walls at an angle"; docs/design.md, "Ghosts": the container's contact layer).

The container is a flume 0.9 m long, H = 0.3 m of water, dx = 15 mm (H/20), c0 = 10 sqrt(2 g H):
a flat bed from x = 0 to the toe at 0.15 m, then a slope at ``angle`` degrees up to a shelf at
``shelf`` (default 0.15 m, under water: no shoreline) that runs to the end wall, an open top. The
water fills the container below H (``Scene.fluid_block`` carves the walls' contact layers), with
probes every dx along the slope. ``shelf`` above H puts the shoreline on the slope (the beach of
``python -m tools.studies.sloping_bed --shelf 0.45``). Used by tests/test_turned_walls.py.
"""
import math

import numpy as np

import wsph

DX, L, H, G = 0.015, 0.9, 0.3, 9.81
X_TOE = 0.15
#: slopes run for 20 sqrt(H/g) by make validate: 1:2, 1:3 and a steep one
ANGLES = (26.565, 18.435, 40.0)
#: the shelf of a beach [m]: above the water (H), so the slope runs up through the surface
BEACH_SHELF = 0.45
#: the beaches the validation report shows: the three slopes and a mild 1:10 one (5.71 degrees), whose
#: last 10 dx before the shoreline are a film one particle thick that no ghost velocity holds at
#: rest (docs/known-issues.md, "Walls at an angle")
BEACH_ANGLES = ANGLES + (5.7106,)
#: a beach's criteria (the shoreline's wedge is not at rest at the start: its tip particle, without
#: full support from either side, is pushed up the slope 1-2 dx, docs/known-issues.md "Walls at an
#: angle"): every probe's mean over the second half within rho g dx/4 of hydrostatic (the head of
#: a surface displaced by a quarter particle), the kinetic energy at the end below BEACH_KE_GROWTH
#: times its value after the start (t/10: the start's disturbance settles instead of growing), no
#: particle displaced by more than the kernel's radius R, nothing inside the bed
BEACH_HEAD_DX, BEACH_KE_GROWTH = 0.25, 2.0


def beach_verdict(res):
    """(holds, the largest probe error as a head [dx]) of a ``still_water`` run of a beach."""
    head = max(abs(e) * d for e, d in zip(res["probes"], res["depths"])) / DX
    ke = [k for _, k, _ in res["rows"]]
    holds = (head <= BEACH_HEAD_DX and ke[-1] < BEACH_KE_GROWTH * ke[0]
             and max(d for _, _, d in res["rows"]) * DX <= res["r_cut"] and res["inside"] == 0)
    return bool(holds), float(head)


def slope_ends(angle, shelf=0.15):
    """(toe, top) of the slope's face [m]."""
    return np.array([X_TOE, 0.0]), np.array([X_TOE + shelf / math.tan(math.radians(angle)), shelf])


def build(angle=26.565, t_end=0.5, shelf=0.15, **numerics):
    """The scene; returns (scene, probe names along the slope under water)."""
    sc = wsph.Scene(name="sloping_bed", dx=DX, t_end=t_end, still_water=H)
    shelf = sc.snap(shelf)
    toe, top = slope_ends(angle, shelf)
    top_z = max(0.6, shelf + 2 * DX)
    if top[0] < L:
        verts = [(0.0, 0.0), tuple(toe), tuple(top), (L, shelf), (L, top_z), (0.0, top_z)]
    else:  # the slope reaches the end wall's height: a beach
        verts = [(0.0, 0.0), tuple(toe), tuple(top), (0.0, shelf)]
    sc.set_container(verts, open_faces=(len(verts) - 2,))
    x_end = max(v[0] for v in verts)
    sc.set_domain(-4 * DX, x_end + 4 * DX, -4 * DX, 4 * top_z)
    n = int(round(np.linalg.norm(top - toe) / DX))
    names = []
    for k in range(n):
        q = toe + (k + 0.5) / n * (top - toe)
        if q[1] < H - 3 * DX:  # under the surface layer, whose probes read the film's extrapolation
            names.append(f"s{k:03d}")
            sc.probe(names[-1], float(q[0]), float(q[1]))
    sc.set_numerics(c0=10 * math.sqrt(2 * G * H), **numerics)
    sc.fluid_block(0.0, x_end, 0.0, H)
    sc.set_output(every=t_end, vtk=False, usd=False, figures=0)
    sc.set_probes(t_end / 10)
    return sc, names


def bed_height(x, angle, shelf=0.15):
    """The bed's height [m] under x [m]: flat to the toe, the slope (``slope_ends``), then the shelf."""
    toe, top = slope_ends(angle, shelf)
    return np.interp(np.asarray(x, dtype=float), [toe[0], top[0]], [toe[1], top[1]])


def still_water(angle, t_end, shelf=0.15, samples=10, device="cpu", states=False, **numerics):
    """Run still water over the slope: {"rows": [(t [s], kinetic energy [J/m], largest displacement
    since t = 0 [dx])] at ``samples`` even times up to t_end, "faces": [the slope's probes' mean of
    (mean pressure over the second half) / (rho0 g (H - z)) - 1], "probes": each probe's,
    "depths": each probe's H - z [m], "r_cut": the run's kernel radius R [m], "worst":
    (x, z) at t = 0 [m] and displacement [dx] of the particle that moved most, "inside": particles
    inside a solid at the end, "particles"}; with ``states`` also "states": [(t, the fluid's
    arrays (``Simulation.fluid``))] at the same times."""
    sc, names = build(angle, t_end, shelf, **numerics)
    sim = wsph.Simulation(sc, device=device)
    d0 = sim.fluid()
    rows, worst, kept = [], None, []
    for t in np.linspace(t_end / samples, t_end, samples):
        sim.run(t_end=float(t))
        d = sim.fluid()
        if states:
            kept.append((float(t), d))
        ke = 0.5 * float(np.sum(d["mass"] * (d["u"] ** 2 + d["w"] ** 2)))
        disp = np.hypot(d["x"] - d0["x"], d["z"] - d0["z"]) / DX
        k = int(np.argmax(disp))
        if worst is None or disp[k] >= worst[2]:
            worst = (float(d0["x"][k]), float(d0["z"][k]), float(disp[k]))
        rows.append((float(t), ke, float(disp[k])))
    pr = sim.probes()["pressure"]
    late = pr["t"] >= 0.5 * t_end
    z = {p.name: p.z for p in sc.probes}
    err = [pr[n][late].mean() / (1000.0 * G * (H - z[n])) - 1 for n in names]
    return {"rows": rows, "faces": [float(np.mean(err))], "probes": err, "depths": [H - z[n] for n in names],
            "r_cut": sim.solver.numerics.r_cut,
            "worst": worst,
            "inside": sim.particles_inside_solids(), "particles": len(d0["x"]),
            **({"states": kept} if states else {})}
