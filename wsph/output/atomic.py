"""Atomic file writes: a reader never sees a truncated or half-written file.

Every writer of :mod:`wsph.output` goes through :func:`atomic_path`. The data are
written to a temporary file in the target's folder (same file system, so the final
``os.replace`` is atomic on POSIX and Windows), fsync'ed, renamed over the target,
and the folder entry is fsync'ed too. If the body raises, the temporary file is
removed and the target is left exactly as it was.

Temporary names look like ``.NAME.tmp-<hex>.EXT``: they keep the target's extension
so that writers which choose their format from the extension (pyvista, matplotlib,
USD) still do the right thing, and they start with a dot so globs such as
``*.vtp`` or ``*.csv`` never match them.
"""
from __future__ import annotations

import contextlib
import json
import os
import uuid
from typing import Any, Iterator

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text", "atomic_write_json"]


def _tmp_name(path: str) -> str:
    folder, name = os.path.split(path)
    ext = os.path.splitext(name)[1]
    return os.path.join(folder, f".{name}.tmp-{uuid.uuid4().hex[:12]}{ext}")


def _fsync_file(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: str) -> None:
    """Best effort: make the rename itself durable (not possible on every OS)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary path next to ``path``; on success it replaces ``path``.

    The caller (or a library it calls) must create the file at the yielded path.
    The parent folder of ``path`` is created if missing. On any exception inside the
    ``with`` block the temporary file is deleted, ``path`` is untouched and the
    exception propagates (an ``OSError`` with ``filename`` = ``path`` when it named no file
    or the temporary one).

    Example::

        with atomic_path("out/fig.png") as tmp:
            fig.savefig(tmp)
    """
    path = os.path.abspath(os.fspath(path))
    folder = os.path.dirname(path)
    os.makedirs(folder, exist_ok=True)
    tmp = _tmp_name(path)
    try:
        yield tmp
        if not os.path.exists(tmp):
            raise FileNotFoundError(f"atomic_path: nothing was written to {tmp} for {path}")
        _fsync_file(tmp)
        os.replace(tmp, path)
    except BaseException as e:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        if isinstance(e, OSError) and (e.filename is None or e.filename == tmp):
            e.filename = path  # a failed write (disk full...) names its target, not the temporary
        raise
    _fsync_dir(folder)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "xb") as f:
            f.write(data)


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (no newline translation)."""
    atomic_write_bytes(path, text.encode(encoding))


def _json_default(obj: Any) -> Any:
    """Make numpy scalars/arrays and paths JSON-serialisable."""
    if hasattr(obj, "tolist"):  # numpy scalar or array
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, (set, frozenset)):
        return sorted(obj)
    raise TypeError(f"object of type {type(obj).__name__} is not JSON serialisable")


def atomic_write_json(path: str | os.PathLike, obj: Any, indent: int | None = 2,
                      **dumps_kwargs: Any) -> None:
    """Write ``obj`` as JSON (UTF-8, trailing newline) to ``path`` atomically.

    numpy scalars and arrays are converted with ``.tolist()``; paths become strings.
    Extra keyword arguments go to :func:`json.dumps`.
    """
    dumps_kwargs.setdefault("default", _json_default)
    text = json.dumps(obj, indent=indent, **dumps_kwargs) + "\n"
    atomic_write_text(path, text)
