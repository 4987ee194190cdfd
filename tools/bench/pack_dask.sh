#!/usr/bin/env bash
# Dask for a machine without a package index (the GPU machine: Python 3.12, linux x86_64): the
# wheels of dask, distributed and everything they import, downloaded here for that Python and
# unpacked into one folder, shipped as one tarball that `wsph sweep` and tools/bench/sweep_gpus.py
# use from PYTHONPATH.
#
#   bash tools/bench/pack_dask.sh [DEST, default .devdask]      (here, with pip and the network)
#   -> DEST/dask-cp312.tar.gz (about 10 MB) holding site/: the unpacked wheels
#
# On the device machine, from the repository root (the tarball carried there):
#   tar xzf .devdask/dask-cp312.tar.gz -C /tmp && export PYTHONPATH=/tmp/site:$PYTHONPATH:$PWD
#   python3 -c "import distributed; print(distributed.__version__)"
#
# Pure-python wheels unpack onto any Python; the compiled ones (msgpack, psutil, pyyaml, markupsafe,
# tornado's speedups) are cp312 (or abi3) manylinux wheels of linux x86_64, for CPython 3.12.
set -euo pipefail
DEST=${1:-.devdask}
PIP=${PIP:-python3 -m pip}
PY=${PY_VERSION:-3.12}
ABI=cp${PY/./}
# dask and distributed with their requirements (pip show dask distributed: Requires), and theirs
PACKAGES="dask distributed cloudpickle toolz partd locket fsspec packaging pyyaml click importlib_metadata zipp
          msgpack psutil sortedcontainers tblib tornado zict jinja2 markupsafe urllib3"
rm -rf "$DEST/wheels" "$DEST/site"
mkdir -p "$DEST/wheels" "$DEST/site"
# shellcheck disable=SC2086
$PIP download -q --no-deps --only-binary=:all: --python-version "$PY" --implementation cp \
    --abi "$ABI" --abi abi3 --abi none \
    --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 \
    --platform manylinux_2_5_x86_64 --platform manylinux1_x86_64 --platform any \
    -d "$DEST/wheels" $PACKAGES
python3 - "$DEST/wheels" "$DEST/site" <<'PY'
import pathlib, sys, zipfile
wheels, site = map(pathlib.Path, sys.argv[1:])
for w in sorted(wheels.glob("*.whl")):  # a wheel is a zip of its site-packages entries
    zipfile.ZipFile(w).extractall(site)
    print(w.name)
PY
find "$DEST/site" -name "__pycache__" -prune -exec rm -rf {} +
tar czf "$DEST/dask-$ABI.tar.gz" -C "$DEST" site
du -h "$DEST/dask-$ABI.tar.gz"
