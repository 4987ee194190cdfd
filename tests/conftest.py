"""Shared test set-up. The repository root is on the import path (pyproject.toml's pytest
``pythonpath``), so the tests import wsph from this tree (wsph maps kernels/ as wsph.kernels
there by itself), and ``tools`` and ``tests.cases`` as packages."""
import os

# pytest-xdist (make test runs two workers): each worker compiles into a kernel cache of its own,
# so that two processes never write one module at the same time.
if os.environ.get("PYTEST_XDIST_WORKER") and "WARP_CACHE_PATH" not in os.environ:
    os.environ["WARP_CACHE_PATH"] = os.path.join(os.path.expanduser("~"), ".cache", "warp-tests",
                                                 os.environ["PYTEST_XDIST_WORKER"])


def pytest_collection_modifyitems(items):
    """The tests marked ``slow`` first (a stable sort, the same on every worker): pytest-xdist hands
    out tests in collection order, and the longest one (the breakwater's CI case, about 6 minutes
    on a core) started late would hold ``make test`` past its time while the other worker idles."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
