"""The PTX counts of ``tools.bench.ptx`` (the neighbour passes compiled for sm_90 by Warp's NVRTC,
which needs no GPU): the parser on a known fragment, and the kernels' own properties it reads.

* A basic block ends at a label or after a branch; a pair body is a block that holds an ``ex2``.
* The shifted Gaussian's passes are compiled without the tail terms (``smoothing_kernel(False)``):
  the frozen rates pass then has fewer instructions than with them (``True``), the same kernel
  otherwise; one ``ex2`` a pair body either way (W and grad W share the exp).
* The fluid pair reads its neighbour through one record (``ParticleRecord``): in the frozen rates
  pass the fluid's pair body holds no 64-bit index multiply (its loads are offsets of the
  candidate's address, computed once in the distance test) and no division but the viscous
  term's (V_j = m_j / rho_j is in the record).
* A ghost node slot's lanes are combined in one block reduction (``kernels/ghosts.py::SlotSums``):
  compiled for one warp, the refresh holds the two barriers of one reduction's broadcast.
"""
import pytest
import warp as wp

from tools.bench import ptx

FRAGMENT = """
.visible .entry k_cuda_kernel_forward(
	.param .u64 k_param_0
)
{
	.reg .f32 	%f<9>;
	ld.global.f32 	%f1, [%rd1];
	@%p1 bra 	$L__BB0_2;

	mul.lo.s64 	%rd2, %rd1, %rd3;
	ex2.approx.ftz.f32 	%f2, %f1;
	div.approx.ftz.f32 	%f3, %f2, %f1;
$L__BB0_2:
	// a comment
	ret;
}
"""


def test_the_parser_cuts_blocks_at_labels_and_branches():
    c = ptx.count(FRAGMENT)
    assert c["instructions"] == 6  # ld, bra, mul, ex2, div, ret
    assert (c["global_loads"], c["int64_multiplies"], c["divisions"], c["exponentials"]) == (1, 1, 1, 1)
    assert c["pair_blocks"] == [3]


def compiled(kernel, block_dim: int | None = None) -> str:
    """The PTX of ``kernel``'s module (``block_dim``: compiled for that tiled launch's block)."""
    wp.init()
    if block_dim is not None:
        kernel.module.options["block_dim"] = block_dim
    try:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            path = wp.compile_aot_module(kernel.module, arch=90, use_ptx=True, module_dir=tmp)[0]
            with open(path, "rb") as f:
                return f.read().replace(b"\0", b"").decode("utf-8")
    except RuntimeError as e:  # a Warp build without NVRTC
        pytest.skip(f"no PTX compiler in this Warp: {e}")


def test_the_tail_terms_are_compiled_out_and_the_pair_reads_one_record():
    from wsph.kernels import fluid as kfluid

    without = ptx.count(compiled(kfluid.rates_pass("hybrid", True, True, "cells", False)))
    with_tail = ptx.count(compiled(kfluid.rates_pass("hybrid", True, True, "cells", True)))
    print("pair blocks without / with the tail:", without["pair_blocks"], with_tail["pair_blocks"])
    # the fluid's pair bodies (two copies of the loop, one per sign of the lanes' stride) and the ghosts'
    assert len(without["pair_blocks"]) == len(with_tail["pair_blocks"]) == 3
    assert without["instructions"] < with_tail["instructions"]
    assert without["exponentials"] == with_tail["exponentials"] == 3
    body = ptx.fluid_pair_body(compiled(kfluid.rates_pass("hybrid", True, True, "cells", False)))
    assert not any(x.startswith("mul.lo.s64") for x in body)
    assert sum(1 for x in body if x.startswith("div.")) == 1  # pi_ij's


def test_the_list_search_adds_its_loop_around_the_same_pair_body():
    """The rates pass of the "list" search (``Numerics.neighbour_search``) holds the list's loop
    (two copies, one per sign of the lanes' stride, as the row spans') beside the row spans' loop
    that an overflowing particle walks: two more fluid pair bodies, each the same instructions as
    the cells' (the pair's physics is written once, ``add_fluid_pair``)."""
    from wsph.kernels import fluid as kfluid

    cells = ptx.count(compiled(kfluid.rates_pass("hybrid", True, True, "cells", False)))
    listed = ptx.count(compiled(kfluid.rates_pass("hybrid", True, True, "list", False)))
    print("pair blocks, cells / list:", cells["pair_blocks"], listed["pair_blocks"])
    assert len(listed["pair_blocks"]) == len(cells["pair_blocks"]) + 2
    assert sorted(set(listed["pair_blocks"])) == sorted(set(cells["pair_blocks"]))
    assert listed["exponentials"] == cells["exponentials"] + 2


def test_a_ghost_slot_is_combined_in_one_block_reduction():
    """The node slots' sums for one warp a slot (``SolidSet.GHOST_LANES``): one tile reduction,
    whose result reaches the block through shared memory between two barriers (fourteen
    reductions, one a field, held 28); the ghost values from them (``update_ghosts``, a thread a
    slot) hold no tile operation and no kernel evaluation."""
    from wsph.kernels import ghosts as kghosts
    from wsph.solids import SolidSet

    c = ptx.count(compiled(kghosts.node_slot_sums("cells"), SolidSet.GHOST_LANES), "node_slot_sums")
    print("node_slot_sums:", c["instructions"], "instructions,", c["barriers"], "barriers")
    assert c["barriers"] == 2
    assert c["exponentials"] == 2  # the node's and the foot's kernel W, one a pair
    v = ptx.count(compiled(kghosts.update_ghosts("conditioned")), "update_ghosts")
    print("update_ghosts:", v["instructions"], "instructions")
    assert v["barriers"] == 0 and v["exponentials"] == 0
