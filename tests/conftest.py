"""Shared test set-up: run from a source checkout too (no editable install), e.g. on the GPU machine."""
import os
import sys

# pytest-xdist (make test runs two workers): each worker compiles into a kernel cache of its own,
# so that two processes never write one module at the same time.
if os.environ.get("PYTEST_XDIST_WORKER") and "WARP_CACHE_PATH" not in os.environ:
    os.environ["WARP_CACHE_PATH"] = os.path.join(os.path.expanduser("~"), ".cache", "warp-tests",
                                                 os.environ["PYTEST_XDIST_WORKER"])

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
import checkout  # noqa: E402,F401  (maps kernels/ to wsph.kernels when wsph is not installed)
