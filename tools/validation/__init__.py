"""Reproducible results: each tool here regenerates a published figure or number.

* ``validate``: run (warp, numpy, wsph only) and report the validation of the wall model: still
  tank, thin wall, dam break (Martin & Moyce 1952), piston wave flume; ``make validate``;
* ``report``: turns validate's results into ``report.md`` and one PNG per comparison (matplotlib);
* ``drop_convergence``: convergence of Monaghan's elliptical drop with resolution;
* ``paper_cases``: the paper's horizontal deck (Figs. 4-6) and perforated breakwater (Figs. 7-10),
  run headless and resumable, then reported;
* ``deck_forcing``: the deck's wave, clock and rear-deck peak per stroke and paddle start, from
  ``paper_cases`` runs (the table of docs/known-issues.md, "Horizontal deck");
* ``compare_ghosts``: the paper's cost comparison of multi-node and classical ghosts on the
  breakwater;
* ``fingerprint``: a bitwise fingerprint of every scene at CI size on the CPU, compared with an
  earlier one (``docs/validation/fingerprint_cpu_e219f54.json``: the code before the package's
  reorganisation) to show that a change leaves the numerics as they were;
* ``ghost_figure``: the README's figure of a thin plate's multi-node ghosts (paper Figs. 2-3).
"""
