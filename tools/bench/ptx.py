"""The neighbour passes' PTX, counted on a machine without a GPU: instructions, registers, and the
instructions of each pair body.

    python -m tools.bench.ptx [--arch 90] [--diffusion hybrid] [--search cells] [--out runs/bench/ptx.json]

compiles the step's neighbour kernels for one CUDA architecture with ``wp.compile_aot_module(...,
use_ptx=True)`` (Warp's NVRTC works without a driver) and counts, for each kernel's forward entry:

* ``instructions``: its PTX instructions (labels, directives and comments left out);
* ``global_loads``, ``barriers`` (``bar.sync``: a tile reduction's broadcast to the block ends
  between two), ``int64_multiplies`` (``mul.lo.s64``: an array index times its stride, one per
  array read where the compiler cannot follow the index), ``divisions`` (``div``) and
  ``exponentials`` (``ex2``: one a pair, the kernel's exp);
* ``pair_blocks``: the instructions of each basic block that holds an ``ex2``, the body of a pair
  within R (the fluid's loop, in the rates and density-gradient passes; the kernel W of the MLS
  sums in the ghosts');
* with ``ptxas`` on the PATH (any CUDA toolkit), the registers and spills it assigns.

PTX is what NVRTC hands to the driver, not the machine code (SASS) the card runs, so the counts are
a model, good for comparing two trees or two variants of a pass, not a measurement: the time is
the bench's (``tools.bench.bench``). README "Performance" reads the rates pass's counts against
the card's issue rate. The kernels: the frozen and the first-stage rates, the density gradient
(with ghosts, the shifted Gaussian: ``kernel_tail_order`` 0) and the ghost refresh (the node slots'
sums, then their ghost values), for the
neighbour search ``--search`` (``Numerics.neighbour_search``; "list": the passes that read the
particles' neighbour lists, their row-span loop for an overflowing particle compiled in beside).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import tempfile

import warp as wp

from wsph.numerics import NEIGHBOUR_SEARCHES

#: a PTX line that is not an instruction: blank, a label, a directive, a brace, a comment
_NOT_INSTRUCTION = re.compile(r"^\s*($|\$|\.|\{|\}|\)|//)")


def kernels(diffusion: str, search: str) -> dict:
    """name -> the kernel, for the step's neighbour passes with ghosts (the trees before the passes
    took ``tail`` are counted too: ``PYTHONPATH=OLD_TREE python tools/bench/ptx.py``)."""
    import inspect

    from wsph.kernels import fluid as kfluid
    from wsph.kernels import ghosts as kghosts

    tail = (False,) if "tail" in inspect.signature(kfluid.rates_pass).parameters else ()
    passes = {
        "rates_frozen": kfluid.rates_pass(diffusion, True, True, search, *tail),
        "rates_first": kfluid.rates_pass(diffusion, False, True, search, *tail),
        "density_gradient": kfluid.density_gradient_pass(True, search, *tail),
        "node_slot_sums": kghosts.node_slot_sums(search),
        "update_ghosts": kghosts.update_ghosts("conditioned"),
    }
    # the ghost nodes' sums are launched tiled, one warp a node slot: compiled for that block size
    # (its block reduction's single-warp path; Warp's default of 256 threads compiles the multi-warp one)
    from wsph.solids import SolidSet

    passes["node_slot_sums"].module.options["block_dim"] = SolidSet.GHOST_LANES
    if search == "list":  # the lists' build, once a step
        from wsph.kernels import neighbours as kneighbours

        passes["build_neighbour_list"] = kneighbours.build_neighbour_list
    return passes


def forward_entry(ptx: str, name: str | None = None) -> str:
    """The body of the module's forward kernel entry (after its parameter list's brace): the first
    one, or that of the kernel function ``name`` in a module of several kernels."""
    at = ptx.index("cuda_kernel_forward(")
    if name is not None:
        at = re.search(rf"\.entry \w*?{re.escape(name)}_[0-9a-f]+_cuda_kernel_forward\(", ptx).end()
    start = ptx.index("\n{\n", at)
    return ptx[start + 3:ptx.index("\n}\n", start)]


def basic_blocks(body: str) -> list[list[str]]:
    """The entry's instructions cut into basic blocks at its labels and after its branches."""
    blocks, current = [], []
    for line in body.splitlines():
        if line.startswith("$"):
            if current:
                blocks.append(current)
            current = []
            continue
        if _NOT_INSTRUCTION.match(line):
            continue
        current.append(line.strip())
        if re.match(r"(@%p\d+\s+)?bra", line.strip()):
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    return blocks


def count(ptx: str, name: str | None = None) -> dict:
    """The counts of one module's forward entry (the module docstring's; ``name``: as in
    ``forward_entry``)."""
    blocks = basic_blocks(forward_entry(ptx, name))
    lines = [x for b in blocks for x in b]
    has = lambda op: sum(1 for x in lines if re.match(rf"(@%p\d+\s+)?{op}", x))  # noqa: E731
    return {
        "instructions": len(lines),
        "global_loads": has(r"ld\.global"),
        "int64_multiplies": has(r"mul\.lo\.s64"),
        "divisions": has(r"div\."),
        "exponentials": has(r"ex2\."),
        "barriers": has(r"bar\.sync"),
        "pair_blocks": [len(b) for b in blocks if any(x.startswith("ex2.") for x in b)],
    }


def fluid_pair_body(ptx: str) -> list[str]:
    """The instructions of the first pair body (``count``'s first pair block: the fluid's loop)."""
    return next(b for b in basic_blocks(forward_entry(ptx)) if any(x.startswith("ex2.") for x in b))


def registers(ptx: str, folder: str, arch: int, name: str | None = None) -> dict | None:
    """ptxas's registers and spills of the forward entry of ``ptx`` (the text, written into
    ``folder``), or None without ptxas. NVRTC may write a newer PTX ISA than the ptxas found: the
    text's version is then lowered to what ptxas says it takes."""
    exe = shutil.which("ptxas")
    if exe is None:
        return None
    path, out = os.path.join(folder, "k.ptx"), os.path.join(folder, "k.cubin")

    def assemble(text):
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return subprocess.run([exe, f"-arch=sm_{arch}", "-v", path, "-o", out], capture_output=True, text=True)

    run = assemble(ptx)
    m = re.search(r"current version is '(\d+\.\d+)'", run.stderr)
    if run.returncode != 0 and m:
        run = assemble(re.sub(r"^\.version \d+\.\d+", f".version {m.group(1)}", ptx, flags=re.M))
    if run.returncode != 0:
        return {"error": run.stderr.strip()[-300:]}
    lines = run.stderr.splitlines()
    entry = [k for k, x in enumerate(lines) if "Compiling entry function" in x and "forward" in x
             and (name is None or f"{name}_" in x)]
    tail = lines[entry[0]:entry[0] + 4] if entry else lines
    used = next((x for x in tail if "Used" in x), "")
    spill = next((x for x in tail if "spill" in x), "")
    reg = re.search(r"Used (\d+) registers", used)
    st = re.search(r"(\d+) bytes spill stores", spill)
    return {"registers": int(reg.group(1)) if reg else None, "spill_store_bytes": int(st.group(1)) if st else None,
            "ptxas": subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.strip().splitlines()[-1]}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tools.bench.ptx", description=__doc__.split("\n\n")[0])
    p.add_argument("--arch", type=int, default=90, help="CUDA architecture (90: H100, H200)")
    p.add_argument("--diffusion", default="hybrid")
    p.add_argument("--search", default="cells", choices=NEIGHBOUR_SEARCHES)
    p.add_argument("--out", default=os.path.join("runs", "bench", "ptx.json"))
    a = p.parse_args(argv)
    wp.config.quiet = True
    wp.init()
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, k in kernels(a.diffusion, a.search).items():
            path = str(wp.compile_aot_module(k.module, arch=a.arch, use_ptx=True, module_dir=os.path.join(tmp, name))[0])
            with open(path, "rb") as f:
                ptx = f.read().replace(b"\0", b"").decode("utf-8")
            entry = k.func.__name__
            rows[name] = {**count(ptx, entry), "ptxas": registers(ptx, os.path.dirname(path), a.arch, entry)}
    print(f"{'kernel':<21}{'instr':>7}{'ld.global':>10}{'mul.s64':>9}{'div':>5}{'ex2':>5}{'bar':>5}{'regs':>6}  pair blocks")
    for name, r in rows.items():
        regs = (r["ptxas"] or {}).get("registers")
        print(f"{name:<21}{r['instructions']:>7}{r['global_loads']:>10}{r['int64_multiplies']:>9}{r['divisions']:>5}"
              f"{r['exponentials']:>5}{r['barriers']:>5}{regs if regs is not None else '-':>6}  {r['pair_blocks']}")
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump({"warp_version": wp.__version__, "arch": a.arch, "diffusion": a.diffusion, "search": a.search,
                   "kernels": rows}, f, indent=2)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
