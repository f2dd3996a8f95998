"""The linear model of the engine FMU at an operating point (Model Exchange).

``linearize(path, speed, u_wg, throttle)`` puts the FMU (instantiated as Model
Exchange) at the steady state of the inputs and returns A, B, C, D of

    dx/dt = A·dx + B·du,   dy = C·dx + D·du

with x the FMU's 15 continuous states (SI: Pa, K, rad/s, %), u = (u_wg [%],
throttle [%], speed [rpm]) and y its 14 outputs (SI). The Jacobians come from the
FMU's ``fmi2GetDirectionalDerivative`` when the FMU declares
``providesDirectionalDerivative``, else from central differences of
``fmi2GetDerivatives`` and the outputs (steps of 1e-5 of each state's nominal,
1e-3 % and 1e-2 rpm on the inputs); ``jacobian`` in the result says which.

From A, B, C, D: the poles (eigenvalues of A), the DC gain and the transfer function
u_wg -> p_ac [kPa/%], a Bode plot, and the reduction to the paper's eq. 7
G(s) = K/(T^2 s^2 + 2 T zeta s + 1): K = the DC gain; the two dominant modes are
those of largest |r_i/lambda_i| (r_i = residue of mode i in u_wg -> p_ac, i.e. its
share of the DC gain), and T, zeta follow from their product and sum:
T = 1/sqrt(l1 l2), zeta = -(l1 + l2)/(2 sqrt(l1 l2)).

``check(...)`` compares the linear model with the FMU: a +1 % duty-cycle step over
5 s (Co-Simulation) against the linear step response, the DC gain against the
slope of the stationary map (steady states at u_wg +- 0.5 %), and the dominant
poles against the eq. 7 fit of the same step (:mod:`validation.models.step_model`);
beside them the IMC PID gains (eq. 8, :mod:`validation.control.imc`) of both reductions.
"""

from __future__ import annotations

import shutil
from ctypes import c_double
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.signal
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

from ..control.imc import DEFAULT_LAMBDA, imc_gains
from ..core.fmu import shared_callbacks
from ..core.plots import plt
from ..models.step_model import fit_step

INPUTS = ("u_wg", "throttle", "speed")
#: Input steps of the central differences [%, %, rpm].
INPUT_STEPS = (1e-3, 1e-3, 1e-2)
#: State steps of the central differences, relative to each state's nominal.
STATE_STEP = 1e-5


@dataclass
class Linearization:
    """A, B, C, D at one operating point, with names (SI units)."""

    speed: float
    u_wg: float
    throttle: float
    states: list
    inputs: list
    outputs: list
    x0: np.ndarray
    y0: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    jacobian: str
    checks: dict = field(default_factory=dict)

    def _p(self) -> int:
        return self.outputs.index("p_ac")

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def dc_gain(self) -> float:
        """Static gain u_wg -> p_ac [kPa/%]: D - C A^-1 B."""
        p = self._p()
        g = self.D[p, 0] - self.C[p] @ np.linalg.solve(self.A, self.B[:, 0])
        return float(g) / 1e3

    def transfer_function(self):
        """(num, den) of u_wg -> p_ac [kPa/%], highest power first."""
        p = self._p()
        num, den = scipy.signal.ss2tf(
            self.A, self.B[:, [0]], self.C[[p]] / 1e3, self.D[[p]][:, [0]] / 1e3
        )
        return num[0], den

    def dominant(self) -> dict:
        """The eq. 7 reduction (see the module doc): K, T, zeta and the two poles."""
        lam, V = np.linalg.eig(self.A)
        p = self._p()
        r = (self.C[p] @ V) * np.linalg.solve(V, self.B[:, 0])
        share = np.abs(r / lam)
        i, j = np.argsort(share)[::-1][:2]
        l1, l2 = lam[i], lam[j]
        prod, total = (l1 * l2).real, (l1 + l2).real
        T = 1.0 / np.sqrt(prod)
        return {
            "poles": [complex(l1), complex(l2)],
            "K": self.dc_gain(),
            "T": float(T),
            "zeta": float(-total * T / 2.0),
            "share": float((share[i] + share[j]) / share.sum()),
        }

    def step(self, t: np.ndarray, du: float = 1.0) -> np.ndarray:
        """Linear p_ac response [kPa] to a u_wg step du [%] at t = 0 (samples at t)."""
        dt = float(t[1] - t[0])
        n = len(self.x0)
        p = self._p()
        M = np.zeros((n + 1, n + 1))
        M[:n, :n] = self.A * dt
        M[:n, n] = self.B[:, 0] * dt
        E = scipy.linalg.expm(M)
        phi, gam = E[:n, :n], E[:n, n]
        x = np.zeros(n)
        out = np.empty(len(t))
        for k in range(len(t)):
            out[k] = (self.C[p] @ x + self.D[p, 0] * du) / 1e3
            x = phi @ x + gam * du
        return out

    def to_dict(self) -> dict:
        num, den = self.transfer_function()
        cplx = lambda z: {"re": float(np.real(z)), "im": float(np.imag(z))}  # noqa: E731
        dom = self.dominant()
        return {
            "speed_rpm": self.speed,
            "u_wg_pct": self.u_wg,
            "throttle_pct": self.throttle,
            "jacobian": self.jacobian,
            "units": "SI (Pa, K, rad/s, %, rpm); tf and gains kPa/%",
            "states": self.states,
            "inputs": self.inputs,
            "outputs": self.outputs,
            "x0": self.x0.tolist(),
            "y0": self.y0.tolist(),
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "poles": [cplx(z) for z in sorted(self.poles(), key=lambda z: -z.real)],
            "dc_gain_kpa_per_pct": self.dc_gain(),
            "tf_u_wg_p_ac": {"num": num.tolist(), "den": den.tolist()},
            "eq7": {
                "K": dom["K"],
                "T": dom["T"],
                "zeta": dom["zeta"],
                "poles": [cplx(z) for z in dom["poles"]],
                "dc_share": dom["share"],
            },
            "checks": self.checks,
        }


def _model(path: str):
    md = read_model_description(path)
    if md.modelExchange is None:
        raise ValueError(f"{path} has no Model Exchange interface")
    unzipdir = extract(path)
    m = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="linearize",
    )
    m.instantiate(callbacks=shared_callbacks(), loggingOn=False)
    return md, m, unzipdir


def linearize(path: str, speed: float, u_wg: float, throttle: float = 100.0) -> Linearization:
    """A, B, C, D at the steady state of (u_wg, throttle, speed); see the module doc."""
    md, m, unzipdir = _model(path)
    try:
        vr = {v.name: v.valueReference for v in md.modelVariables}
        states = [d.variable.derivative.name for d in md.derivatives]
        ders = [d.variable.name for d in md.derivatives]
        outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        nominal = np.array([float(d.variable.derivative.nominal or 1.0) for d in md.derivatives])
        n, ny, nu = len(states), len(outputs), len(INPUTS)
        u0 = [u_wg, throttle, speed]
        m.setupExperiment(startTime=0.0)
        m.enterInitializationMode()
        m.setReal([vr[k] for k in INPUTS], u0)
        m.exitInitializationMode()
        m.newDiscreteStates()
        m.enterContinuousTimeMode()
        buf = (c_double * n)()
        m.getContinuousStates(buf, n)
        x0 = np.array(buf)
        y0 = np.array(m.getReal([vr[k] for k in outputs]))
        knowns = [vr[k] for k in states] + [vr[k] for k in INPUTS]
        unknowns = [vr[k] for k in ders] + [vr[k] for k in outputs]
        J = np.empty((n + ny, n + nu))
        if md.modelExchange.providesDirectionalDerivative:
            jacobian = "directional derivatives (fmi2GetDirectionalDerivative)"
            for j in range(n + nu):
                seed = [0.0] * (n + nu)
                seed[j] = 1.0
                J[:, j] = m.getDirectionalDerivative(unknowns, knowns, seed)
        else:
            jacobian = "central differences of fmi2GetDerivatives and the outputs"

            def evaluate(x, u):
                for i in range(n):
                    buf[i] = x[i]
                m.setContinuousStates(buf, n)
                m.setReal([vr[k] for k in INPUTS], list(u))
                d = (c_double * n)()
                m.getDerivatives(d, n)
                return np.concatenate([np.array(d), m.getReal([vr[k] for k in outputs])])

            for j in range(n + nu):
                x, u = x0.copy(), np.array(u0, float)
                h = STATE_STEP * nominal[j] if j < n else INPUT_STEPS[j - n]
                if j < n:
                    x[j] += h
                    fp = evaluate(x, u)
                    x[j] -= 2 * h
                    fm = evaluate(x, u)
                else:
                    u[j - n] += h
                    fp = evaluate(x, u)
                    u[j - n] -= 2 * h
                    fm = evaluate(x, u)
                J[:, j] = (fp - fm) / (2 * h)
            evaluate(x0, u0)
        m.terminate()
    finally:
        m.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
    return Linearization(
        speed,
        u_wg,
        throttle,
        states,
        list(INPUTS),
        outputs,
        x0,
        y0,
        J[:n, :n],
        J[:n, n:],
        J[n:, :n],
        J[n:, n:],
        jacobian,
    )


def check(
    lin: Linearization, runner, t_end: float = 5.0, dt: float = 0.01, lam: float | None = None
) -> dict:
    """Compare the linear model with the FMU (see the module doc); fills ``lin.checks``.

    Also the IMC PID gains of eq. 8 at ``lam`` [s] (default the paper's 2 s) from the
    eq. 7 reduction of the linear model and from the step fit, side by side."""

    lam = DEFAULT_LAMBDA if lam is None else lam

    u, thr, spd = lin.u_wg, lin.throttle, lin.speed
    tr = runner.run_open_loop(lambda t: u + 1.0, t_end, dt, throttle=thr, speed=spd, u0=u)
    dp_fmu = tr["p_ac"] - tr["p_ac"][0]
    dp_lin = lin.step(tr.t)
    amplitude = float(abs(dp_fmu[-1]))
    step_err = float(np.max(np.abs(dp_lin - dp_fmu)) / amplitude)
    hi = runner.reset(u + 0.5, thr, spd)["p_ac"]
    lo = runner.reset(u - 0.5, thr, spd)["p_ac"]
    slope = float(hi - lo)
    fit = fit_step(tr.t, tr["p_ac"], 1.0, y0=tr["p_ac"][0])
    dom = lin.dominant()
    lin.checks = {
        "step_amplitude_kpa": amplitude,
        "step_max_error_rel": step_err,
        "dc_gain_kpa_per_pct": lin.dc_gain(),
        "map_slope_kpa_per_pct": slope,
        "dc_gain_error_rel": float(abs(lin.dc_gain() - slope) / abs(slope)),
        "eq7_linear": {"K": dom["K"], "T": dom["T"], "zeta": dom["zeta"]},
        "eq7_step_fit": {"K": fit.K, "T": fit.T, "zeta": fit.zeta, "r2": fit.r2},
        "imc_linear": imc_gains(dom["K"], min(dom["zeta"], 1.0), dom["T"], lam).to_dict(),
        "imc_step_fit": imc_gains(fit.K, fit.zeta, fit.T, lam).to_dict(),
    }
    return lin.checks


def bode_plot(lin: Linearization, path: str) -> None:
    """Bode plot of u_wg -> p_ac [kPa/%] with the eq. 7 reduction beside it."""
    num, den = lin.transfer_function()
    w = np.logspace(-2, 3, 400)
    _, h = scipy.signal.freqs(num, den, worN=w)
    d = lin.dominant()
    _, h7 = scipy.signal.freqs([d["K"]], [d["T"] ** 2, 2 * d["T"] * d["zeta"], 1.0], worN=w)
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for resp, label in [(h, "linearised FMU"), (h7, "eq. 7 reduction")]:
        a1.semilogx(w, 20 * np.log10(np.abs(resp)), label=label)
        a2.semilogx(w, np.degrees(np.unwrap(np.angle(resp))), label=label)
    a1.set_ylabel("|G| [dB re 1 kPa/%]")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("ω [rad/s]")
    a1.set_title(
        f"u_wg → p_ac at {lin.speed:.0f} rpm, u_wg {lin.u_wg:.0f} %, throttle {lin.throttle:.0f} %"
    )
    a1.legend()
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
