"""The paper's wastegate actuator model (eqs. 1-6) in Python, for identification.

The FMU is the reference implementation (``fmu-src/engine/src/plant/actuator.rs``);
this module evaluates the same chain on measured signals, vectorised, so that the
identification (:mod:`validation.models.identify`) can fit it and the generator
(:mod:`validation.models.synth`) can add what the FMU averages away. ``tests/test_identify.py``
checks that this chain and the FMU agree.

Units as in the paper and the parameter JSON: duty cycle u_wg and positions in %,
pressures in **kPa** here (the JSON keeps Pa; :class:`Actuator` converts), speed in
rpm, time in s.

- eq. 4  p_wg = p_ac for u < u_min, p_bc for u > u_max, and in between
  p_ac + (p_bc - p_ac)·((1 + κ)·s - κ·s²), s = (u - u_min)/(u_max - u_min):
  the quadratic a·u² + b·u + c with both continuity constraints built in.
- eq. 1  x̄ = k·(p_wg - p0(N)), p0(N) = p0_ref + slope·(N_c - N_lo),
  N_c = clamp(N, N_lo, N_hi) (k constant in speed, the model's form).
- eqs. 2-3  x_s = mean over one period of max(0, x̄ + A·sin θ): the position
  oscillation of amplitude A saturated at the seat, averaged.
- eq. 6  x_wg = clamp(H(s)·x_s, 0, 100), H(s) = (β·T·s + 1)/(T·s + 1)².
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal
from scipy.linalg import expm

#: JSON keys of the actuator parameters, with the factor from the JSON unit to
#: the unit used here (k: %/Pa -> %/kPa, p0: Pa -> kPa, slope: Pa/rpm -> kPa/rpm).
ACTUATOR_KEYS: dict[str, float] = {
    "u_min": 1.0,
    "u_max": 1.0,
    "kappa": 1.0,
    "k_wg": 1e3,
    "p0_ref": 1e-3,
    "p0_slope": 1e-3,
    "n_p0_lo": 1.0,
    "n_p0_hi": 1.0,
    "amp_a": 1.0,
    "beta_wg": 1.0,
    "t_wg": 1.0,
}

#: Upper position limit [%] (fully open).
X_MAX = 100.0


@dataclass
class Actuator:
    """Actuator parameters in identification units (kPa, %, rpm, s)."""

    u_min: float
    u_max: float
    kappa: float
    k_wg: float  # %/kPa
    p0_ref: float  # kPa
    p0_slope: float  # kPa/rpm
    n_p0_lo: float  # rpm
    n_p0_hi: float  # rpm
    amp_a: float  # %
    beta_wg: float
    t_wg: float  # s

    @classmethod
    def from_json(cls, params: dict) -> "Actuator":
        """From a parameter-set dict (JSON units: Pa, %/Pa, Pa/rpm)."""
        return cls(**{k: float(params[k]) * f for k, f in ACTUATOR_KEYS.items()})

    def to_json(self) -> dict[str, float]:
        """The actuator keys in JSON units."""
        return {k: float(getattr(self, k)) / f for k, f in ACTUATOR_KEYS.items()}

    def p0(self, speed: np.ndarray | float) -> np.ndarray:
        """Opening pressure p0(N) [kPa] (eq. 1, the model's speed form)."""
        return opening_pressure(speed, self.p0_ref, self.p0_slope, self.n_p0_lo, self.n_p0_hi)

    def static(
        self, u: np.ndarray, p_ac: np.ndarray, p_bc: np.ndarray, speed: np.ndarray | float
    ) -> np.ndarray:
        """x_s [%]: eq. 4 -> eq. 1 -> eqs. 2-3."""
        p_wg = actuator_pressure(u, p_ac, p_bc, self.u_min, self.u_max, self.kappa)
        return small_opening(self.k_wg * (p_wg - self.p0(speed)), self.amp_a)


def opening_pressure(speed, p0_ref: float, slope: float, n_lo: float, n_hi: float) -> np.ndarray:
    """p0(N) = p0_ref + slope·(clamp(N, n_lo, n_hi) - n_lo) [kPa]."""
    return p0_ref + slope * (np.clip(np.asarray(speed, float), n_lo, n_hi) - n_lo)


def shape(u: np.ndarray, u_min: float, u_max: float, kappa: float) -> np.ndarray:
    """G(u) = (p_wg - p_ac)/(p_bc - p_ac) of eq. 4: 0 below u_min, 1 above u_max."""
    u = np.asarray(u, float)
    s = np.clip((u - u_min) / (u_max - u_min), 0.0, 1.0)
    return np.where(u > u_max, 1.0, (1.0 + kappa) * s - kappa * s * s)


def actuator_pressure(u, p_ac, p_bc, u_min: float, u_max: float, kappa: float) -> np.ndarray:
    """Eq. 4: p_wg [same unit as p_ac, p_bc]."""
    p_ac = np.asarray(p_ac, float)
    return p_ac + (np.asarray(p_bc, float) - p_ac) * shape(u, u_min, u_max, kappa)


def small_opening(x_bar, amp: float) -> np.ndarray:
    """Eqs. 2-3: x_s = x̄ + Δx, the period mean of max(0, x̄ + A·sin θ) [%].

    m = clamp(x̄, -A, A), φ = arccos(-m/A), Δx = (A·sin φ + m·φ)/π - m,
    x_s = max(0, x̄ + Δx); A = 0 gives max(0, x̄).
    """
    x_bar = np.asarray(x_bar, float)
    if amp <= 0.0:
        return np.maximum(x_bar, 0.0)
    m = np.clip(x_bar, -amp, amp)
    phi = np.arccos(np.clip(-m / amp, -1.0, 1.0))
    dx = (amp * np.sin(phi) + m * phi) / np.pi - m
    return np.maximum(x_bar + dx, 0.0)


def position_filter(beta: float, t_const: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 6, H(s) = (β·T·s + 1)/(T·s + 1)², discretised exactly for an input held
    over each step h [s] (zero-order hold): (b, a) for :func:`scipy.signal.lfilter`.

    Realisation T·ż1 = x_s - z1, T·ż2 = z1 - z2, y = β·z1 + (1 - β)·z2 (as the FMU);
    with Φ = e^{A·h}, Γ = A⁻¹(Φ - I)·B the transfer function is
    C·(zI - Φ)⁻¹·Γ = [det(zI - Φ + Γ·C) - det(zI - Φ)]/det(zI - Φ).
    """
    a_c = np.array([[-1.0, 0.0], [1.0, -1.0]]) / t_const
    b_c = np.array([[1.0], [0.0]]) / t_const
    c = np.array([[beta, 1.0 - beta]])
    phi = expm(a_c * h)
    gamma = np.linalg.solve(a_c, (phi - np.eye(2)) @ b_c)
    den = np.poly(phi)
    num = np.poly(phi - gamma @ c) - den
    return num, den


def position_response(x_s: np.ndarray, beta: float, t_const: float, h: float) -> np.ndarray:
    """Eq. 6 on a sequence x_s[n] held over [n·h, (n+1)·h), starting at rest at
    x_s[0]: x_wg[n] at t = n·h, clamped to [0, 100] % like the FMU's output."""
    b, a = position_filter(beta, t_const, h)
    zi = signal.lfilter_zi(b, a) * x_s[0]
    y, _ = signal.lfilter(b, a, x_s, zi=zi)
    return np.clip(y, 0.0, X_MAX)


def position_unclamped(x_s: np.ndarray, beta: float, t_const: float, h: float) -> np.ndarray:
    """As :func:`position_response`, without the output clamp (the valve's own motion)."""
    b, a = position_filter(beta, t_const, h)
    zi = signal.lfilter_zi(b, a) * x_s[0]
    return signal.lfilter(b, a, x_s, zi=zi)[0]
