"""The run folder (docs/design.md, "Contracts"): config, log, checkpoints; every file written atomically.

    DIR/config.json        resolved parameters, versions, device, command line
    DIR/log.jsonl          one JSON line per output time
    DIR/checkpoints/       ckpt_<steps>.npz (state arrays + bookkeeping), last few kept
    DIR/vtk/ DIR/particles.usd DIR/figures/ DIR/probes/   written by wsph.output
"""
from __future__ import annotations

import glob
import io
import json
import os

import numpy as np

from .errors import InputError
from .output.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text

SUBFOLDERS = ("vtk", "figures", "probes", "checkpoints")


class RunFolder:
    """One run's folder on disk."""

    def __init__(self, path: str):
        self.path = os.path.abspath(path)
        self.log: list = []

    def sub(self, *parts) -> str:
        return os.path.join(self.path, *parts)

    # -- creation --------------------------------------------------------------
    @classmethod
    def check_writable(cls, path: str, overwrite: bool = False) -> None:
        """Raise InputError unless ``path`` can hold a new run (nothing is created)."""
        path = os.path.abspath(path)
        if os.path.exists(path) and not os.path.isdir(path):
            raise InputError(f"output folder {path} exists and is not a folder")
        if os.path.isfile(os.path.join(path, "config.json")) and not overwrite:
            raise InputError(f"output folder {path} already holds a run: use `wsph resume {path}`, "
                             f"another --out, or --overwrite")
        parent = path
        while not os.path.exists(parent):
            parent = os.path.dirname(parent)
        if not os.path.isdir(parent):
            raise InputError(f"output folder {path} cannot be created: {parent} is not a folder")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise InputError(f"output folder {path} cannot be written (no write permission on {parent})")

    @classmethod
    def create(cls, path: str, overwrite: bool = False) -> "RunFolder":
        cls.check_writable(path, overwrite)
        rf = cls(path)
        try:
            os.makedirs(rf.path, exist_ok=True)
            probe = rf.sub(".write-test")
            with open(probe, "w") as f:
                f.write("ok")
            os.remove(probe)
        except OSError as e:
            raise InputError(f"output folder {rf.path} cannot be written: {e}") from None
        if overwrite:
            for name in ("config.json", "log.jsonl", "particles.usd"):
                if os.path.exists(rf.sub(name)):
                    os.remove(rf.sub(name))
            for folder in SUBFOLDERS:
                for f in glob.glob(rf.sub(folder, "*")):
                    if os.path.isfile(f):
                        os.remove(f)
            rf.remove_stale_temporaries()
        for folder in SUBFOLDERS:
            os.makedirs(rf.sub(folder), exist_ok=True)
        return rf

    @classmethod
    def open(cls, path: str) -> "RunFolder":
        """An existing run folder (resume); temporary files left by a killed run are removed."""
        rf = cls(path)
        if not os.path.isfile(rf.sub("config.json")):
            raise InputError(f"{rf.path} is not a wsph run folder (no config.json)")
        rf.remove_stale_temporaries()
        return rf

    def stale_temporaries(self) -> list:
        """Temporary files (``.NAME.tmp-<hex>.EXT``, see wsph.output.atomic) in the folder and
        its subfolders: what a run killed in the middle of an atomic write leaves behind."""
        found = glob.glob(self.sub(".*.tmp-*"))
        for folder in SUBFOLDERS:
            found += glob.glob(self.sub(folder, ".*.tmp-*"))
        return sorted(f for f in found if os.path.isfile(f))

    def remove_stale_temporaries(self) -> None:
        for f in self.stale_temporaries():
            try:
                os.remove(f)
            except FileNotFoundError:
                pass

    # -- config and log ------------------------------------------------------------
    def write_config(self, cfg: dict) -> None:
        atomic_write_json(self.sub("config.json"), cfg)

    def read_config(self) -> dict:
        with open(self.sub("config.json")) as f:
            return json.load(f)

    def append_log(self, record: dict) -> None:
        self.log.append(record)
        atomic_write_text(self.sub("log.jsonl"), "".join(json.dumps(r) + "\n" for r in self.log))

    def load_log(self, t_max: float) -> None:
        """Read log.jsonl keeping the lines with t <= t_max (resume)."""
        self.log = []
        if os.path.exists(self.sub("log.jsonl")):
            with open(self.sub("log.jsonl")) as f:
                for line in f:
                    try:
                        r = json.loads(line)
                    except json.JSONDecodeError:
                        continue
                    if r["t"] <= t_max * (1 + 1e-12) + 1e-15:
                        self.log.append(r)
        atomic_write_text(self.sub("log.jsonl"), "".join(json.dumps(r) + "\n" for r in self.log))

    # -- checkpoints -----------------------------------------------------------------
    def save_checkpoint(self, state: dict, meta: dict, keep: int = 2) -> str:
        """Write checkpoints/ckpt_<steps>.npz atomically; keep the newest ``keep``."""
        buf = io.BytesIO()
        np.savez(buf, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8), **state)
        path = self.sub("checkpoints", f"ckpt_{int(state['steps'][0]):010d}.npz")
        atomic_write_bytes(path, buf.getvalue())
        for old in self.checkpoints()[:-keep]:
            os.remove(old)
        return path

    def checkpoints(self) -> list:
        return sorted(glob.glob(self.sub("checkpoints", "ckpt_*.npz")))

    def load_checkpoint(self, path: str | None = None):
        """(state arrays, meta) of the given or the newest checkpoint."""
        cks = self.checkpoints()
        if path is None:
            if not cks:
                raise InputError(f"{self.path} holds no checkpoint to resume from")
            path = cks[-1]
        with np.load(path) as z:
            state = {k: z[k].copy() for k in z.files if k != "meta"}
            meta = json.loads(z["meta"].tobytes().decode())
        return state, meta
