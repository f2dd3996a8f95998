"""Static feedforward map u_ff(p_ref, N) from stationary runs (paper Sec. 3.2).

For each speed of a grid, the plant's steady boost p_ac [kPa] is measured at a
grid of duty cycles u_wg [%]. Per speed, the strictly increasing part of
p_ac(u) is inverted with a monotone (PCHIP) interpolant; between speeds the map
is interpolated linearly. Outside the measured boost range or speed grid the map
clamps and warns (:class:`FeedforwardWarning`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

DEFAULT_SPEEDS = tuple(float(s) for s in range(1500, 5501, 500))
DEFAULT_DUTIES = (
    0.0,
    12.5,
    16.0,
    20.0,
    25.0,
    30.0,
    35.0,
    40.0,
    45.0,
    50.0,
    55.0,
    60.0,
    70.0,
    80.0,
    94.5,
    100.0,
)


class FeedforwardWarning(UserWarning):
    """A feedforward look-up outside the measured grid (the value is clamped)."""


def stationary_grid(
    runner,
    speeds=DEFAULT_SPEEDS,
    duties=DEFAULT_DUTIES,
    throttle=100.0,
    params=None,
    settle_check: float = 0.0,
):
    """Steady-state outputs over speeds x duties.

    Uses the FMU's initialisation at the steady state of its inputs. If
    ``settle_check`` > 0 the plant is also stepped that many seconds to confirm
    it is stationary (the drift is returned). Returns a dict with ``speeds``,
    ``duties`` and ``out[name]`` as arrays of shape (len(speeds), len(duties)),
    pressures in kPa.
    """
    out = {}
    drift = np.zeros((len(speeds), len(duties)))
    for i, n in enumerate(speeds):
        for j, u in enumerate(duties):
            y = runner.reset(u, throttle, n, params)
            if settle_check > 0:
                p0 = y["p_ac"]
                for _ in range(int(round(settle_check / 0.05))):
                    runner.step(0.05)
                y = runner.read()
                drift[i, j] = y["p_ac"] - p0
            for k, v in y.items():
                out.setdefault(k, np.zeros((len(speeds), len(duties))))[i, j] = v
    return {
        "speeds": np.asarray(speeds, float),
        "duties": np.asarray(duties, float),
        "out": out,
        "drift": drift,
    }


@dataclass
class FeedforwardMap:
    """u_ff(p_ref, N): duty cycle [%] for a boost reference [kPa] at speed [rpm].

    ``speeds`` (n,), ``duties`` (m,), ``p_ac`` (n, m) steady boost [kPa].
    """

    speeds: np.ndarray
    duties: np.ndarray
    p_ac: np.ndarray

    def __post_init__(self):
        self.speeds = np.asarray(self.speeds, float)
        self.duties = np.asarray(self.duties, float)
        self.p_ac = np.asarray(self.p_ac, float)
        self._inv = []
        self._range = []
        for row in self.p_ac:
            # keep the strictly increasing part (p_ac is flat below u_min)
            keep_p, keep_u = [row[0]], [self.duties[0]]
            for u, p in zip(self.duties[1:], row[1:]):
                if p > keep_p[-1] + 0.02:
                    keep_p.append(p)
                    keep_u.append(u)
                elif len(keep_p) == 1:  # flat start: move the anchor to the last flat duty
                    keep_u[0] = u
            if len(keep_p) < 2:  # no authority at this speed: boost independent of u_wg
                self._inv.append(lambda p, u=keep_u[0]: u)
            else:
                self._inv.append(PchipInterpolator(np.array(keep_p), np.array(keep_u)))
            self._range.append((keep_p[0], keep_p[-1]))

    @classmethod
    def from_grid(cls, grid):
        return cls(grid["speeds"], grid["duties"], grid["out"]["p_ac"])

    def to_dict(self):
        return {
            "speeds": self.speeds.tolist(),
            "duties": self.duties.tolist(),
            "p_ac": self.p_ac.tolist(),
        }

    @classmethod
    def from_dict(cls, d):
        return cls(d["speeds"], d["duties"], d["p_ac"])

    def authority(self, speed: float) -> float:
        """Span [kPa] of steady boost that u_wg can set at ``speed``."""
        lo, hi = self.boost_range(speed)
        return hi - lo

    def boost_range(self, speed: float):
        """(min, max) steady boost [kPa] reachable at ``speed`` (interpolated)."""
        lo = np.interp(speed, self.speeds, [r[0] for r in self._range])
        hi = np.interp(speed, self.speeds, [r[1] for r in self._range])
        return float(lo), float(hi)

    def _at_row(self, i, p, warn):
        lo, hi = self._range[i]
        if warn and (p < lo - 1e-6 or p > hi + 1e-6):
            warnings.warn(
                f"feedforward: p_ref = {p:.1f} kPa outside [{lo:.1f}, {hi:.1f}] kPa "
                f"at {self.speeds[i]:.0f} rpm; clamped",
                FeedforwardWarning,
                stacklevel=3,
            )
        return float(self._inv[i](min(max(p, lo), hi)))

    def __call__(self, p_ref: float, speed: float, warn: bool = True) -> float:
        """u_ff [%] for boost reference ``p_ref`` [kPa] at ``speed`` [rpm]."""
        s = self.speeds
        if warn and (speed < s[0] - 1e-9 or speed > s[-1] + 1e-9):
            warnings.warn(
                f"feedforward: speed {speed:.0f} rpm outside the grid "
                f"[{s[0]:.0f}, {s[-1]:.0f}] rpm; clamped",
                FeedforwardWarning,
                stacklevel=2,
            )
        speed = min(max(speed, s[0]), s[-1])
        j = int(np.searchsorted(s, speed))
        if j < len(s) and s[j] == speed:
            return self._at_row(j, p_ref, warn)
        j = max(1, min(j, len(s) - 1))
        w = (speed - s[j - 1]) / (s[j] - s[j - 1])
        return (1 - w) * self._at_row(j - 1, p_ref, warn) + w * self._at_row(j, p_ref, warn)

    def steady_boost(self, u_wg: float, speed: float) -> float:
        """Forward map: steady p_ac [kPa] at duty u_wg [%] and speed (linear interpolation)."""
        rows = np.array([np.interp(u_wg, self.duties, r) for r in self.p_ac])
        return float(np.interp(speed, self.speeds, rows))
