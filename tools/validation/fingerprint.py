"""A bitwise fingerprint of every scene in scenes/ at CI size on the CPU (or on CUDA: ``--device``):
does a change leave the numerics as they were?

    python -m tools.validation.fingerprint --out before.json        # on the old commit
    python -m tools.validation.fingerprint --out after.json --compare before.json
    python -m tools.validation.fingerprint --out now.json --compare docs/validation/fingerprint_cpu_e219f54.json

Each scene runs a short span (0.2-0.3 s, a few hundred steps) at a coarse dx through the public
API (``wsph.load_scene``, ``Simulation.run``); the record holds the particle and step counts, a
sha256 of the final x, z, u, w, rho (id order) and one sha256 per probe column (so that a new
gauge shows as a new column, not as a changed state), with the kinetic energy and the largest
density deviation of the last output for reading. On CUDA a fingerprint compares with one of the
same card only (the CPU's and the GPU's float32 sums round otherwise: docs/design.md, "Devices: CPU/CUDA agreement,
float32"). ``--compare`` prints, per scene, whether the
state is the same bit for bit and which probe columns differ, are new or are gone; it exits 1 if
a state or a common column differs.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys

import numpy as np

import tools

#: (scene file, parameters): coarse, short, and covering walls, a piston, bodies, probes
CASES = {
    "dam_break": ("dam_break.py", dict(n=8, t_end=0.2, output_every=0.025, probe_every=0.005)),
    "elliptical_drop": ("elliptical_drop.py", dict(n=10, t_end=0.2, output_every=0.025)),
    "still_tank": ("still_tank.py", dict(dx=0.03, t_end=0.2, output_every=0.025, probe_every=0.005)),
    "thin_wall_tank": ("thin_wall_tank.py", dict(s=0.08, t_end=0.2, output_every=0.025, probe_every=0.005)),
    "wave_flume": ("wave_flume.py", dict(dx=0.03, L=2.0, gauges_in_depths="1,2", t_end=0.3, output_every=0.05,
                                         probe_every=0.01)),
    "breakwater": ("perforated_breakwater.py", dict(s=0.08, dx=0.02, L=3.0, B=0.6, d2=0.08, openings="0.16,0.34",
                                                    t_end=0.2, output_every=0.025, c0=31.0, H=0.06,
                                                    probe_every=0.005)),
    "deck": ("horizontal_deck.py", dict(dx=0.03, deck_thickness=0.12, L=3.0, deck_x=1.0, stroke_half=0.05,
                                        t_end=0.2, output_every=0.025, probe_every=0.005)),
}


def _sha(a) -> str:
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()[:16]


def fingerprint(name: str, scenes: str | None = None, device: str = "cpu") -> dict:
    import warp as wp

    import wsph
    from wsph.simulation import Simulation

    wp.config.log_level = wp.LOG_WARNING
    path, params = CASES[name]
    sim = Simulation(wsph.load_scene(os.path.join(scenes or os.path.join(tools.REPO, "scenes"), path), **params),
                     device=device)
    rec = sim.run()
    d = sim.fluid()
    pr = sim.probes()
    return {"particles": int(len(d["x"])), "steps": sim.solver.step_count,
            "state": _sha(np.stack([d[k] for k in ("x", "z", "u", "w", "rho")])),
            "probes": {f"{g}.{c}": _sha(np.asarray(pr[g][c], dtype=np.float64)) for g in sorted(pr) for c in sorted(pr[g])},
            "kinetic_energy": rec["kinetic_energy"], "density_deviation_max": rec["density_deviation_max"]}


def compare(new: dict, old: dict) -> bool:
    same_all = True
    for name in sorted(set(new) | set(old)):
        if name not in new or name not in old:
            print(f"{name}: only in {'the new' if name in new else 'the old'} fingerprint")
            continue
        a, b = new[name], old[name]
        same = all(a[k] == b[k] for k in ("particles", "steps", "state"))
        common = sorted(set(a["probes"]) & set(b["probes"]))
        differ = [c for c in common if a["probes"][c] != b["probes"][c]]
        same_all &= same and not differ
        print(f"{name}: state {'bitwise the same' if same else 'DIFFERS'}; {len(common)} common probe columns, "
              f"{len(differ)} differ{' (' + ', '.join(differ) + ')' if differ else ''}; "
              f"new {sorted(set(a['probes']) - set(b['probes']))}, gone {sorted(set(b['probes']) - set(a['probes']))}")
    return same_all


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="where to write the fingerprint (JSON)")
    ap.add_argument("--compare", default=None, help="an earlier fingerprint to compare with")
    ap.add_argument("--only", default=",".join(CASES), help="comma-separated scene names")
    ap.add_argument("--scenes", default=None, help="the scenes folder (default: this checkout's)")
    ap.add_argument("--device", default="cpu", help="cpu or cuda (compare with a fingerprint of the same device)")
    args = ap.parse_args(argv)
    out = {}
    for name in args.only.split(","):
        out[name] = fingerprint(name, args.scenes, args.device)
        print(name, out[name]["particles"], "particles,", out[name]["steps"], "steps, state", out[name]["state"],
              flush=True)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    if args.compare:
        with open(args.compare) as f:
            return 0 if compare(out, json.load(f)) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
