"""A synthetic plant for the unit tests of the controller pieces (no FMU).

Boost p_ac [kPa] follows T^2 y'' + 2 T zeta y' + y = p_ss(u_wg, N), with the
static map p_ss taken from docs/validation.md §2.1 (WOT, 2500 and 4500 rpm, linear in
speed between), integrated exactly per communication step. Only p_ac and
x_wg/p_wg (crude) are meaningful; it implements the runner protocol of
:class:`validation.core.fmu.RunnerBase`.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from validation.core.fmu import OUTPUTS, RunnerBase

U_TAB = np.array([0, 12.5, 20, 30, 40, 44, 50, 60, 100.0])
P_2500 = np.array([146.8, 146.8, 152.7, 162.7, 176.5, 183.6, 197.3, 227.9, 246.3])
P_4500 = np.array([152.3, 152.3, 158.8, 169.7, 184.2, 191.4, 204.1, 230.5, 278.2])


def p_ss(u, speed):
    """Static boost [kPa] of the synthetic plant."""
    a = np.interp(u, U_TAB, P_2500)
    b = np.interp(u, U_TAB, P_4500)
    w = (speed - 2500.0) / 2000.0
    return float(a + w * (b - a))


class SyntheticRunner(RunnerBase):
    """Second-order boost plant with zeta, T [s] (constant over speed)."""

    guid = "synthetic"
    digest = "synthetic"

    def __init__(self, zeta=0.7, T=0.2):
        self.zeta, self.T = zeta, T
        self.inputs = [0.0, 100.0, 2500.0]
        self.time = 0.0
        self.x = np.zeros(2)
        self._cache = {}

    def _phi(self, h):
        if h not in self._cache:
            z, T = self.zeta, self.T
            A = np.array([[0.0, 1.0], [-1.0 / T**2, -2.0 * z / T]])
            B = np.array([0.0, 1.0 / T**2])
            M = np.zeros((3, 3))
            M[:2, :2], M[:2, 2] = A * h, B * h
            E = expm(M)
            self._cache[h] = (E[:2, :2], E[:2, 2])
        return self._cache[h]

    def reset(self, u_wg, throttle=100.0, speed=2500.0, params=None):
        self.inputs = [float(u_wg), float(throttle), float(speed)]
        self.x = np.array([p_ss(u_wg, speed), 0.0])
        self.time = 0.0
        return self.read()

    def set_inputs(self, u_wg=None, throttle=None, speed=None):
        for i, v in enumerate((u_wg, throttle, speed)):
            if v is not None:
                self.inputs[i] = float(v)

    def step(self, h):
        Ad, Bd = self._phi(round(h, 12))
        self.x = Ad @ self.x + Bd * p_ss(self.inputs[0], self.inputs[2])
        self.time += h

    def read_vector(self):
        y = np.zeros(len(OUTPUTS))
        y[OUTPUTS.index("p_ac")] = self.x[0]
        y[OUTPUTS.index("p_bc")] = 95.0
        y[OUTPUTS.index("x_wg")] = max(0.0, 50.0 - self.inputs[0] / 2)
        y[OUTPUTS.index("p_wg")] = self.x[0] - self.inputs[0] * 0.5
        return y
