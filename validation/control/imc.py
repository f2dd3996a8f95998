"""IMC tuning (paper eq. 8) and speed scheduling of the PID gains.

With G(s) = K/(T^2 s^2 + 2 T zeta s + 1) and the desired closed loop
G_d = 1/(lambda s + 1) the IMC controller is the ideal PID

    F(s) = (T^2 s^2 + 2 zeta T s + 1) / (lambda K s)

so Kp = 2 T zeta/(lambda K) [%/kPa], Ki = 1/(lambda K) [%/(kPa s)],
Kd = T^2/(lambda K) [% s/kPa]. lambda [s] is the desired closed-loop time
constant; the paper starts from lambda = 2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_LAMBDA = 2.0


@dataclass(frozen=True)
class Gains:
    """PID gains: Kp [%/kPa], Ki [%/(kPa s)], Kd [% s/kPa]; lam [s] that produced them."""

    Kp: float
    Ki: float
    Kd: float
    lam: float = float("nan")

    def to_dict(self):
        return {"Kp": self.Kp, "Ki": self.Ki, "Kd": self.Kd, "lambda": self.lam}


def imc_gains(K: float, zeta: float, T: float, lam: float) -> Gains:
    """Eq. 8: the PID gains for model (K [kPa/%], zeta, T [s]) and lambda [s]."""
    if lam <= 0 or K == 0:
        raise ValueError("lambda must be > 0 and K != 0")
    d = lam * K
    return Gains(Kp=2.0 * T * zeta / d, Ki=1.0 / d, Kd=T * T / d, lam=lam)


class GainSchedule:
    """Gains over speed: eq. 8 at each identified speed, linear interpolation between.

    ``models``: sequence of (speed [rpm], K, zeta, T); ``lam``: a number or a
    callable speed -> lambda [s] or a sequence (one lambda per model speed).
    Outside the identified speeds the end values are held.
    """

    def __init__(self, models, lam=DEFAULT_LAMBDA):
        models = sorted(models, key=lambda m: m[0])
        self.speeds = np.array([m[0] for m in models], float)
        self.models = [(float(m[1]), float(m[2]), float(m[3])) for m in models]
        if callable(lam):
            lams = [float(lam(s)) for s in self.speeds]
        elif np.ndim(lam) == 0:
            lams = [float(lam)] * len(self.speeds)
        else:
            lams = [float(x) for x in lam]
            if len(lams) != len(self.speeds):
                raise ValueError("one lambda per model speed")
        self.lams = np.array(lams)
        g = [imc_gains(K, z, T, lam) for (K, z, T), lam in zip(self.models, self.lams)]
        self._Kp = np.array([x.Kp for x in g])
        self._Ki = np.array([x.Ki for x in g])
        self._Kd = np.array([x.Kd for x in g])

    def __call__(self, speed: float) -> Gains:
        """Interpolated gains at ``speed`` [rpm]."""
        return Gains(
            Kp=float(np.interp(speed, self.speeds, self._Kp)),
            Ki=float(np.interp(speed, self.speeds, self._Ki)),
            Kd=float(np.interp(speed, self.speeds, self._Kd)),
            lam=float(np.interp(speed, self.speeds, self.lams)),
        )

    def with_lambda(self, lam) -> "GainSchedule":
        """The same models with another lambda (number, callable or sequence)."""
        return GainSchedule([(s, *m) for s, m in zip(self.speeds, self.models)], lam)

    def table(self):
        """Rows (speed, K, zeta, T, lambda, Kp, Ki, Kd) for reports."""
        return [
            dict(
                speed=float(s),
                K=m[0],
                zeta=m[1],
                T=m[2],
                lam=float(lam),
                Kp=float(p),
                Ki=float(i),
                Kd=float(d),
            )
            for s, m, lam, p, i, d in zip(
                self.speeds, self.models, self.lams, self._Kp, self._Ki, self._Kd
            )
        ]
