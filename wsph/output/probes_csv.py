"""Probe time series as CSV: header ``t,<name1>,<name2>,...``, one row per time.

``t`` is in seconds; the values are in whatever unit the probe measures (Pa for
pressure probes, m for wave gauges, N/m for 2-D loads): put the unit in the name,
e.g. ``P1_Pa``. Numbers are written with ``repr`` (shortest exact round trip; NaN as
``nan``).

Rows are appended and flushed one by one or a block at a time (``append_rows``; ``fsync=True``
also fsyncs each write). Every write ends in a newline, so the only damage a crash
can do is an unterminated last line; :func:`read_probe_csv` and
:meth:`ProbeCSV.open` ignore such a line. The header and every resume truncation are
written atomically.
"""
from __future__ import annotations

import os
from typing import Sequence

import numpy as np

from .atomic import atomic_write_text

__all__ = ["ProbeCSV", "read_probe_csv"]


def _check_names(names: Sequence[str]) -> list[str]:
    names = [str(n) for n in names]
    for n in names:
        if not n or any(c in n for c in ',\n\r"') or n == "t":
            raise ValueError(f"invalid probe column name {n!r} (empty, 't', or has , \" or newline)")
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate probe column names in {names}")
    return names


def _read_lines(path: str) -> tuple[list[str], list[str]]:
    """Return (names, complete data lines including their newline)."""
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            lines = f.readlines()
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text (byte {e.start})") from None
    if not lines or not lines[0].endswith("\n"):
        raise ValueError(f"{path}: no complete CSV header")
    head = lines[0].rstrip("\r\n").split(",")
    if head[0] != "t":
        raise ValueError(f"{path}: header must start with 't', got {head[0]!r}")
    rows = lines[1:]
    if rows and not rows[-1].endswith("\n"):
        rows.pop()  # unterminated last line: a write cut off by a crash
    return head[1:], [r for r in rows if r.strip()]


def _parse(path: str, names: list[str], rows: list[str]) -> np.ndarray:
    data = np.empty((len(rows), len(names) + 1), np.float64)
    for i, r in enumerate(rows):
        fields = r.rstrip("\r\n").split(",")
        if len(fields) != len(names) + 1:
            raise ValueError(f"{path}: row {i + 2} has {len(fields)} fields, expected {len(names) + 1}")
        try:
            data[i] = [float(v) for v in fields]
        except ValueError as e:
            raise ValueError(f"{path}: row {i + 2}: {e}") from None
    return data


def read_probe_csv(path: str | os.PathLike) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Read a probe CSV: ``(names, t (M,) [s], values (M, K))``."""
    path = os.fspath(path)
    names, rows = _read_lines(path)
    data = _parse(path, names, rows)
    return names, data[:, 0].copy(), data[:, 1:].copy()


class ProbeCSV:
    """Append-only probe CSV. ``ProbeCSV(path, names)`` starts a new file (an old one
    is replaced); ``ProbeCSV.open(path, t_max=...)`` continues one after a resume.
    Use as a context manager or call :meth:`close`."""

    def __init__(self, path: str | os.PathLike, names: Sequence[str], fsync: bool = False,
                 _rows: Sequence[str] = (), _last_t: float = -np.inf) -> None:
        self.path = os.fspath(path)
        self.names = _check_names(names)
        self.fsync = fsync
        self.last_t = _last_t
        atomic_write_text(self.path, "t," + ",".join(self.names) + "\n" + "".join(_rows))
        self._f = open(self.path, "a", encoding="utf-8", newline="")

    def append(self, t: float, values: Sequence[float]) -> None:
        """Append the row (``t`` [s], values in column order) and flush it."""
        vals = np.asarray(values, dtype=np.float64).ravel()
        if vals.shape[0] != len(self.names):
            raise ValueError(f"{self.path}: {vals.shape[0]} values for {len(self.names)} columns")
        self.append_rows([t], vals.reshape(1, -1))

    def append_rows(self, t, values) -> None:
        """Append M rows (``t`` (M,) [s], ``values`` (M, K) in column order) in one write, then flush."""
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        vals = np.asarray(values, dtype=np.float64).reshape(len(t), -1)
        if len(t) == 0:
            return
        if vals.shape[1] != len(self.names):
            raise ValueError(f"{self.path}: {vals.shape[1]} values for {len(self.names)} columns")
        if t[0] < self.last_t or np.any(np.diff(t) < 0):
            raise ValueError(f"{self.path}: time {t[0]} .. {t[-1]} s is before the last row {self.last_t} s "
                             f"or not increasing")
        text = "".join(",".join(map(repr, [tk] + row)) + "\n" for tk, row in zip(t.tolist(), vals.tolist()))
        try:
            self._f.write(text)
            self._f.flush()
            if self.fsync:
                os.fsync(self._f.fileno())
        except OSError as e:
            if e.filename is None:
                e.filename = self.path  # disk full...: name the file
            raise
        self.last_t = float(t[-1])

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()

    def __enter__(self) -> "ProbeCSV":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @classmethod
    def open(cls, path: str | os.PathLike, t_max: float | None = None,
             names: Sequence[str] | None = None, fsync: bool = False) -> "ProbeCSV":
        """Continue an existing CSV, dropping rows with t > ``t_max`` [s] (relative
        tolerance 1e-12) by an atomic rewrite. ``names``, if given, must match the
        header; a missing file starts a new one (``names`` then required)."""
        path = os.fspath(path)
        if not os.path.exists(path):
            if names is None:
                raise FileNotFoundError(f"{path} does not exist and no names were given")
            return cls(path, names, fsync=fsync)
        old, rows = _read_lines(path)
        if names is not None and _check_names(names) != old:
            raise ValueError(f"{path}: columns {old} differ from requested {list(names)}")
        t = _parse(path, old, rows)[:, 0]
        keep = len(rows)
        if t_max is not None:
            later = np.nonzero(t > t_max + 1e-12 * max(1.0, abs(t_max)))[0]
            keep = int(later[0]) if later.size else len(rows)  # rows are in time order
        last = float(t[keep - 1]) if keep else -np.inf
        return cls(path, old, fsync=fsync, _rows=rows[:keep], _last_t=last)
