"""The step grid's operating points and targets, shared by the grid (:mod:`validation.studies.grid`)
and the tuning of the two-degree-of-freedom controller (:mod:`validation.tuning.tables_calibration`): the
speeds, the reference band and its steps, the noise rows, the physical limits of any
controller (:func:`steady_duty`, :func:`full_effort_time`) and the targets per row
(:func:`targets`; the grid package's docstring states them)."""

from __future__ import annotations

import math

import numpy as np

from ..control.loop import run_closed_loop

GRID_SPEEDS = tuple(float(s) for s in range(2000, 5501, 250))
ROBUST_SPEEDS = (2500.0, 3000.0, 3500.0, 4000.0, 4500.0, 5000.0, 5500.0)
ROBUST_STEPS = ((150.0, 180.0), (170.0, 200.0), (200.0, 170.0), (180.0, 150.0))
T_PRE, T_POST = 1.0, 6.0
NOISE_KPA = 0.5
#: The second, larger sensor noise of the steady noise rows [kPa].
NOISE_HIGH_KPA = 1.0
#: Speeds below this are spool-limited (their own targets) [rpm].
SPOOL_LIMITED_BELOW = 2500.0


def noise_limits(speed, sigma=NOISE_KPA):
    """(u_wg std limit [%], true p_ac std limit [kPa]) with white noise of ``sigma`` kPa on
    the measured p_ac at a steady reference: at 0.5 kPa 0.75 % from 2500 rpm on, 2 % below
    (the engine's gain is small there), and 0.5 kPa of p_ac; at 1 kPa 1.5 % at every speed
    and p_ac within sigma (no limit cycle: the loop does not amplify the noise)."""
    if sigma <= NOISE_KPA:
        return (0.75 if speed >= SPOOL_LIMITED_BELOW else 2.0), 0.5
    return 1.5, sigma


#: Time to +-1 kPa of the nominal target at 2500-5500 rpm [s] (also the tuning's, tables_calibration.py).
NOMINAL_T1_S = 1.2

#: Length of a steady noise run [s] and the tail its statistics use [s].
NOISE_RUN_S, NOISE_TAIL_S = 8.0, 5.0


def reference_band(ctl, speed, lo_lim=150.0, hi_lim=200.0):
    """(a, b) [kPa]: the references the targets are stated for at ``speed``: inside
    [lo_lim, hi_lim] and the clamped reachable range; where that leaves less than 10 kPa
    (near 2000 rpm, where the turbo tops out at ~160 kPa) the whole reachable range."""
    lo, hi = ctl.reference_range(speed)
    a = max(lo_lim, lo)
    b = min(hi_lim, hi)
    if b - a < 10.0:
        a = lo
    return a, b


def steady_noise(
    runner, ctl, speed, p_ref, sigma, params=None, seed=0, t_end=NOISE_RUN_S, tail=NOISE_TAIL_S
):
    """(std of u_wg [%], std of the true p_ac [kPa], mean p_ac - p_ref [kPa], min and max
    u_wg [%]) over the last ``tail`` s of a run at the steady reference ``p_ref`` with white
    noise of ``sigma`` kPa on the measured p_ac (seeded)."""
    tr = run_closed_loop(
        runner, ctl, speed, lambda t: p_ref, t_end, params=params, noise_kpa=sigma, seed=seed
    )
    m = tr.t >= tr.t[-1] - tail + 1e-9
    u, y = tr["u_wg"][m], tr["p_ac"][m]
    return (
        float(np.std(u)),
        float(np.std(y)),
        float(np.mean(y) - p_ref),
        float(np.min(u)),
        float(np.max(u)),
    )


def noise_refs(ctl, speed):
    """Three steady references across :func:`reference_band`: its ends and its middle."""
    a, b = reference_band(ctl, speed)
    return [round(float(x), 3) for x in (a, 0.5 * (a + b), b)]


def steady_duty(runner, speed, p, params=None):
    """u_wg [%] whose steady boost is p [kPa] on ``params`` (bisection on the FMU's initialisation)."""
    lo, hi = 0.0, 100.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if runner.reset(mid, 100.0, speed, params)["p_ac"] < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def full_effort_time(runner, speed, r0, r1, u0, params=None, band=1.0):
    """Time [s] after the step for the plant with u_wg = 100 % (up) / 0 % (down) from the
    step on to come within ``band`` of r1: the physical limit of any controller."""
    u1 = 100.0 if r1 > r0 else 0.0
    tr = runner.run_open_loop(
        lambda t: u0 if t < T_PRE - 1e-9 else u1,
        T_PRE + T_POST,
        0.01,
        speed=speed,
        params=params,
        u0=u0,
    )
    k0 = int(round(T_PRE / 0.01))
    y = tr["p_ac"][k0:]
    idx = np.nonzero(np.abs(y - r1) <= band)[0]
    return float(idx[0] * 0.01) if len(idx) else None


#: The steady noise cases and their noise [kPa].
NOISE_CASES = {"noise_steady": NOISE_KPA, "noise_1kpa": NOISE_HIGH_KPA}


def grid_steps(ctl, speed):
    """(r0, r1) [kPa] of the grid at ``speed`` (see the module docstring)."""
    a, b = reference_band(ctl, speed)
    spacing = 10.0 if b - a >= 20.0 else 5.0
    levels = (
        [round(a, 1)]
        + [
            x
            for x in np.arange(math.ceil(a / spacing) * spacing, b + 1e-9, spacing)
            if x - a > 2.0 and b - x > 2.0
        ]
        + [round(b, 1)]
    )
    steps = []
    for x in levels:
        for y in levels:
            if 10.0 - 1e-6 <= abs(y - x) <= 40.0 + 1e-6:
                steps.append((float(x), float(y)))
    return steps


def robust_steps(ctl, speed):
    a, b = reference_band(ctl, speed)
    return [(x, y) for x, y in ROBUST_STEPS if a - 1e-9 <= min(x, y) and max(x, y) <= b + 1e-9]


def targets(row) -> dict:
    """name -> bool for the targets that apply to this row (module docstring)."""
    case, n = row["case"], row["speed"]
    if case in NOISE_CASES:
        u_lim, p_lim = noise_limits(n, NOISE_CASES[case])
        out = {f"u_std<={u_lim:g}": row["u_std_pct"] <= u_lim}
        if case == "noise_steady":
            out[f"p_std<={p_lim:g}"] = row["p_ac_std_kpa"] <= p_lim
        else:  # no limit cycle: the boost does not swing beyond the noise, u_wg off its limits
            out["no_limit_cycle"] = (
                row["p_ac_std_kpa"] <= p_lim and row["u_min_pct"] > 0.0 and row["u_max_pct"] < 100.0
            )
        return out
    t1, e5, os_, osc = (
        row["time_to_1kpa_s"],
        row["error_at_5s_kpa"],
        row["overshoot_kpa"],
        row["swings"],
    )
    if case == "nominal" and n >= 2500.0:
        return {
            "overshoot<=1.5": os_ <= 1.5,
            "t1<=1.2": t1 is not None and t1 <= NOMINAL_T1_S,
            "no_osc": osc == 0,
            "|e5|<=0.2": e5 is not None and abs(e5) <= 0.2,
        }
    if case == "nominal":
        fe = row.get("full_effort_s")
        return {
            "overshoot<=1": os_ <= 1.0,
            "no_osc": osc == 0,
            "t1<=full+0.5": t1 is not None and fe is not None and t1 <= fe + 0.5,
        }
    if case in ("ff+10%", "ff-10%"):
        return {"overshoot<=5": os_ <= 5.0, "t1<=1.5": t1 is not None and t1 <= 1.5}
    if case == "big_turbo":
        return {"overshoot<=3": os_ <= 3.0, "no_osc": osc == 0}
    if case == "noise":
        return {"overshoot<=1.5": os_ <= 1.5, "t1<=1.5": t1 is not None and t1 <= 1.5}
    return {}
