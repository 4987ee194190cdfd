"""Investigations: each module states its question and what it found (the figures as in
docs/known-issues.md and docs/design.md), and stays to rerun or extend the question.

* ``corner_jet``: a jet over the corner of a thin piece (the breakwater's entries; why
  ``ghosts="auto"`` is multi-node for every static body);
* ``slam_plate``: a block slammed against the underside of a plate (the deck's entries);
* ``ghost_coverage``: how completely fluid and ghosts fill the kernel support near solids;
* ``lattice_stiffness``: the row-slide stiffness and Bloch modes of the pressed square lattice
  (the still tank at H/dx = 60);
* ``still_tank_kernels``: the still tank for several kernel tails;
* ``diag_failure``: frames of particles and ghost slots before a density-band failure.

The cases that tests need too live under tests/cases/ and are imported from there.
"""
