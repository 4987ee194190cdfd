"""Tools of the wsph repository, grouped by purpose; each is a module run from the repository root:

    python -m tools.<group>.<name> [--help]

``python -m`` puts the current folder first on the import path, so ``import wsph`` finds this tree's
package (it maps the top-level ``kernels/`` as ``wsph.kernels`` itself there) and ``import tools``
and ``import scenes`` work as packages; with the editable install (``make``) wsph is found
anyway. On a machine without an install (the GPU machine) set ``PYTHONPATH=$PWD`` (plus the
folder warp was unpacked to). No tool changes the import path or loads another tool by file path.

* ``tools.validation``: what reproduces a published figure or result (validation report, drop
  convergence, the paper's two cases, the paper's cost comparison, the README's ghost figure);
* ``tools.bench``: the throughput benchmark and its C reference loop;
* ``tools.studies``: investigations of open or settled questions, each stating what it found;
* ``tools/gpu_session.sh``: the GPU session script (device tests, bench, paper cases, validation).
"""
import os

#: the repository root (the folder holding wsph/, kernels/, scenes/ and tools/)
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
