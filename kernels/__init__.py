"""Warp kernels of wsph: every ``@wp.func`` and ``@wp.kernel`` lives here.

Installed as ``wsph.kernels``. This package imports :mod:`warp` and, for the names of the
diffusion forms, the warp-free ``wsph.numerics``; the host side (``wsph``) owns the arrays and
launches these passes. A module here and the host module that launches it have the same name
(``kernels/ghosts.py`` and ``wsph/ghosts.py``...; docs/design.md, "Architecture").

Modules
-------
numerics       ``FluidParams``, ``StepControl``: the constants one run hands to every kernel.
smoothing      the 2D Gaussian kernel W cut at R and its gradient.
equations      the pair terms of paper eq. 1-9 and the state equation as ``@wp.func`` formulas.
neighbours     cell grids of the fluid and of the ghosts; the sort by cell.
bodies         the ``Solids`` struct: faces, sectors, signed distance of convex bodies.
motion         prescribed body motion at a stage time (motion tables).
interpolation  first-order MLS with Shepard fallback at a point; Shepard sums.
ghosts         fixed ghost particles with multi-node slots: the boundary model.
fluid          the neighbour passes (renormalisation, rates) built from those formulas.
integrate      RK4 stage updates.
absorption     damping zones (the velocity relaxed towards rest after each step) and the absorbing
               paddles' velocity correction.
reduce         device-side maxima and the time step.
measure        probes, gauges and patches at sampling times.
checks         run-time validity; the optional keep-out step.
"""
