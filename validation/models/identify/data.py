"""Reading the measurements: CSV files with a unit per column (:func:`read_csv`), split
into one :class:`Measurement` per contiguous run at one speed (:func:`load`); bad data
raises :class:`DataError` with one line naming the problem.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Unit factors to the units used here (s, rpm, %, kPa).
UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "speed": {"rpm": 1.0, "1/min": 1.0},
    "u_wg": {"%": 1.0},
    "x_wg": {"%": 1.0},
    "p_ac": {"Pa": 1e-3, "kPa": 1.0, "bar": 100.0},
    "p_bc": {"Pa": 1e-3, "kPa": 1.0, "bar": 100.0},
    "p_wg": {"Pa": 1e-3, "kPa": 1.0, "bar": 100.0},
}
RAMP_COLUMNS = ("time", "speed", "u_wg", "p_ac", "p_bc", "p_wg", "x_wg")
STEP_COLUMNS = ("time", "speed", "u_wg", "p_ac", "p_bc")


class DataError(ValueError):
    """Measurements that cannot be used; the message names the problem in one line."""


@dataclass
class Measurement:
    """One contiguous run at one speed, in s, rpm, %, kPa."""

    source: str
    speed: float
    data: dict[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    @property
    def t(self) -> np.ndarray:
        return self.data["time"]


_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")


def read_csv(
    path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> dict[str, np.ndarray]:
    """Read a measurement CSV into arrays in s, rpm, %, kPa (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: no such file")
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip()
    names: dict[str, tuple[int, str | None]] = {}
    for i, col in enumerate(header.split(",")):
        m = _HEADER.match(col)
        if m is None:
            raise DataError(f"{path}: cannot read column header {col!r} (write 'name [unit]')")
        names[m.group(1)] = (i, None if m.group(2) is None else m.group(2).strip())
    missing = [c for c in required if c not in names]
    if missing:
        raise DataError(
            f"{path}: missing column(s) {', '.join(missing)} (have: {', '.join(names) or 'none'})"
        )
    try:
        raw = np.loadtxt(path, delimiter=",", skiprows=1, dtype=float, ndmin=2)
    except ValueError as exc:
        raise DataError(
            f"{path}: non-numeric or missing value: {str(exc).splitlines()[-1].strip()}"
        ) from None
    if raw.size == 0:
        raise DataError(f"{path}: no data rows")
    out: dict[str, np.ndarray] = {}
    for name in required + tuple(o for o in optional if o in names):
        i, unit = names[name]
        if unit is None:
            raise DataError(
                f"{path}: column {name!r} has no unit (write e.g. "
                f"'{name} [{next(iter(UNITS[name]))}]')"
            )
        if unit not in UNITS[name]:
            raise DataError(
                f"{path}: unknown unit {unit!r} for {name!r} (known: {', '.join(UNITS[name])})"
            )
        col = raw[:, i] * UNITS[name][unit]
        bad = np.flatnonzero(~np.isfinite(col))
        if bad.size:
            raise DataError(
                f"{path}: non-finite value in column {name!r} at data row "
                f"{bad[0] + 1} ({bad.size} such rows)"
            )
        out[name] = col
    t = out["time"]
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 2
        raise DataError(f"{path}: time is not strictly increasing (data row {k})")
    return out


def split_by_speed(path: str | Path, data: dict[str, np.ndarray]) -> list[Measurement]:
    """The contiguous runs of one engine speed (to 1 %) in a file."""
    n = data["speed"]
    edges = [0]
    for k in range(1, len(n)):
        if abs(n[k] - n[edges[-1]]) > 0.01 * max(abs(n[edges[-1]]), 1.0):
            edges.append(k)
    edges.append(len(n))
    runs = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b - a < 10:
            raise DataError(f"{path}: only {b - a} samples at {n[a]:.0f} rpm (rows {a + 1}-{b})")
        runs.append(
            Measurement(str(path), float(np.mean(n[a:b])), {k: v[a:b] for k, v in data.items()})
        )
    return runs


def load(
    paths: list[str | Path], required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> list[Measurement]:
    """All runs of all files."""
    return [m for p in paths for m in split_by_speed(p, read_csv(p, required, optional))]


def is_uniform(m: Measurement) -> bool:
    """Sampled at a constant rate (to 1 %): eq. 6 is applied to such ramps only."""
    dt = np.diff(m.t)
    h = float(np.median(dt))
    return bool(np.max(np.abs(dt - h)) <= 0.01 * h)
