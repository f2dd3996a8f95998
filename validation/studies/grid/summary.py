"""The grid's rows summed up: the worst cases per speed and per robustness case
(:func:`summary`), and as Markdown lines for report.md (:func:`summary_markdown`).
"""

from __future__ import annotations

import math

import numpy as np

from ...control import CONTROLLERS, PAPER_PID, TWO_DOF
from ...tuning.step_targets import NOISE_CASES

#: The feedforward-error robustness cases.
FF_CASES = ("ff+10%", "ff-10%")


def _worst(vals, key=max):
    vals = [math.inf if v is None else v for v in vals]
    return key(vals) if vals else None


def summary(rows) -> dict:
    """Worst cases per (controller, speed) of the nominal grid, and per (controller, case) of
    the robustness rows."""
    out = {"per_speed": {}, "robust": {}, "robust_per_speed": {}, "noise": {}}
    for kind in sorted({r["controller"] for r in rows}, key=CONTROLLERS.index):
        ps = {}
        for n in sorted(
            {r["speed"] for r in rows if r["controller"] == kind and r["case"] == "nominal"}
        ):
            rs = [
                r
                for r in rows
                if r["controller"] == kind and r["case"] == "nominal" and r["speed"] == n
            ]
            ps[n] = {
                "steps": len(rs),
                "worst_overshoot_kpa": _worst([r["overshoot_kpa"] for r in rs]),
                "worst_time_to_1kpa_s": _worst([r["time_to_1kpa_s"] for r in rs]),
                "worst_abs_error_at_5s_kpa": _worst(
                    [
                        None if r["error_at_5s_kpa"] is None else abs(r["error_at_5s_kpa"])
                        for r in rs
                    ]
                ),
                "max_oscillations": _worst([r["oscillations"] for r in rs]),
                "max_swings": _worst([r["swings"] for r in rs]),
                "passed": sum(r["pass"] for r in rs),
            }
            if n < 2500.0:
                ps[n]["worst_margin_to_full_effort_s"] = _worst(
                    [
                        (r["time_to_1kpa_s"] if r["time_to_1kpa_s"] is not None else math.inf)
                        - (
                            r.get("full_effort_s")
                            if r.get("full_effort_s") is not None
                            else math.nan
                        )
                        for r in rs
                    ]
                )
        out["per_speed"][kind] = ps
        rb = {}
        for case in ("ff+10%", "ff-10%", "big_turbo", "noise"):
            rs = [r for r in rows if r["controller"] == kind and r["case"] == case]
            if not rs:
                continue
            rb[case] = {
                "steps": len(rs),
                "worst_overshoot_kpa": _worst([r["overshoot_kpa"] for r in rs]),
                "worst_time_to_1kpa_s": _worst([r["time_to_1kpa_s"] for r in rs]),
                "max_oscillations": _worst([r["oscillations"] for r in rs]),
                "max_swings": _worst([r["swings"] for r in rs]),
                "passed": sum(r["pass"] for r in rs),
            }
            if case == "noise":
                rb[case]["u_std_pct_max"] = _worst([r["u_std_pct"] for r in rs])
                rb[case]["u_std_pct_mean"] = float(np.mean([r["u_std_pct"] for r in rs]))
        out["robust"][kind] = rb
        rs_speed = {}
        for r in rows:
            if r["controller"] == kind and r["case"] in FF_CASES:
                c = rs_speed.setdefault(r["speed"], {}).setdefault(
                    r["case"],
                    {
                        "steps": 0,
                        "worst_overshoot_kpa": 0.0,
                        "worst_time_to_1kpa_s": 0.0,
                        "passed": 0,
                    },
                )
                c["steps"] += 1
                c["worst_overshoot_kpa"] = max(c["worst_overshoot_kpa"], r["overshoot_kpa"])
                c["worst_time_to_1kpa_s"] = _worst([c["worst_time_to_1kpa_s"], r["time_to_1kpa_s"]])
                c["passed"] += bool(r["pass"])
        out["robust_per_speed"][kind] = dict(sorted(rs_speed.items()))
        nz = {}
        for n in sorted(
            {r["speed"] for r in rows if r["controller"] == kind and r["case"] in NOISE_CASES}
        ):
            cell = {}
            for case in NOISE_CASES:
                rs = [
                    r
                    for r in rows
                    if r["controller"] == kind and r["case"] == case and r["speed"] == n
                ]
                if rs:
                    cell[case] = {
                        "rows": len(rs),
                        "u_std_pct_max": max(r["u_std_pct"] for r in rs),
                        "p_ac_std_kpa_max": max(r["p_ac_std_kpa"] for r in rs),
                        "passed": sum(r["pass"] for r in rs),
                    }
            nz[n] = cell
        out["noise"][kind] = nz
    return out


def _robust_per_speed_lines(summ, kinds, f) -> list:
    """Markdown lines: the feedforward +-10 % rows per speed (summary's robust_per_speed)."""
    rps = summ.get("robust_per_speed", {})
    rspeeds = sorted({n for k in kinds for n in rps.get(k, {})})
    if not rspeeds:
        return []
    cols = " | ".join(
        f"{k}: ff+10% overshoot [kPa] | {k}: ff+10% t ±1 kPa [s] | {k}: ff-10% overshoot [kPa] | "
        f"{k}: ff-10% t ±1 kPa [s] | {k}: pass"
        for k in kinds
    )
    lines = [
        "",
        "The feedforward ±10 % rows per speed (worst of the steps; targets: overshoot ≤ 5 kPa, "
        "within ±1 kPa ≤ 1.5 s):",
        "",
        f"| speed [rpm] | {cols} |",
        "|---|" + "---|" * (5 * len(kinds)),
    ]
    for n in rspeeds:
        cells = []
        for k in kinds:
            c = rps.get(k, {}).get(n, {})
            a, b = c.get("ff+10%"), c.get("ff-10%")
            if not a or not b:
                cells += ["-"] * 5
                continue
            cells += [
                f(a["worst_overshoot_kpa"]),
                f(a["worst_time_to_1kpa_s"]),
                f(b["worst_overshoot_kpa"]),
                f(b["worst_time_to_1kpa_s"]),
                f"{a['passed'] + b['passed']}/{a['steps'] + b['steps']}",
            ]
        lines.append(f"| {n:.0f} | " + " | ".join(cells) + " |")
    return lines


#: What the controller labels of the grid's tables and rows stand for.
LEGEND = (
    f"{TWO_DOF} = the two-degree-of-freedom controller (feedforward + IMC-PID), "
    "BoostController.fmu on its shipped tables "
    "(`fmu-src/controller/resources/controller-baseline.json`); "
    f"{PAPER_PID} = the paper's PID with the calibrated λ(N), τ_f(N) above."
)


def summary_markdown(summ, wall=None) -> list:
    """Markdown lines: the worst case per speed, the two-degree-of-freedom
    controller beside the paper's PID, then the robustness rows."""
    kinds = [k for k in CONTROLLERS if k in summ["per_speed"]]
    head = (
        "| speed [rpm] | "
        + " | ".join(
            f"{k}: overshoot [kPa] | {k}: t ±1 kPa [s] | {k}: abs(e) at 5 s [kPa] | {k}: pass"
            for k in kinds
        )
        + " |"
    )
    lines = [head, "|---|" + "---|" * (4 * len(kinds))]

    def f(x, nd=2):
        return (
            "never"
            if x is None or (isinstance(x, float) and not math.isfinite(x))
            else f"{x:.{nd}f}"
        )

    speeds = sorted({n for k in kinds for n in summ["per_speed"][k]})
    for n in speeds:
        cells = []
        for k in kinds:
            p = summ["per_speed"][k].get(n)
            if p is None:
                cells += ["-"] * 4
                continue
            cells += [
                f(p["worst_overshoot_kpa"]),
                f(p["worst_time_to_1kpa_s"]),
                f(p["worst_abs_error_at_5s_kpa"]),
                f"{p['passed']}/{p['steps']}",
            ]
        lines.append(f"| {n:.0f} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "| robustness | "
        + " | ".join(
            f"{k}: worst overshoot [kPa] | {k}: worst t ±1 kPa [s] | {k}: pass" for k in kinds
        )
        + " |",
        "|---|" + "---|" * (3 * len(kinds)),
    ]
    for case in ("ff+10%", "ff-10%", "big_turbo", "noise"):
        cells = []
        for k in kinds:
            p = summ["robust"].get(k, {}).get(case)
            if p is None:
                cells += ["-"] * 3
                continue
            extra = (
                f" (u_wg std max {p['u_std_pct_max']:.2f} %, mean {p['u_std_pct_mean']:.2f} %)"
                if case == "noise"
                else ""
            )
            cells += [
                f(p["worst_overshoot_kpa"]),
                f(p["worst_time_to_1kpa_s"]) + extra,
                f"{p['passed']}/{p['steps']}",
            ]
        lines.append(
            f"| {'noise (step, σ 0.5 kPa)' if case == 'noise' else case} | "
            + " | ".join(cells)
            + " |"
        )
    lines += _robust_per_speed_lines(summ, kinds, f)
    nz = summ.get("noise", {})
    nspeeds = sorted({n for k in kinds for n in nz.get(k, {})})
    if nspeeds:
        lines += [
            "",
            "Noise on the measured p_ac at steady references (the ends and the middle of the "
            "band; worst of the three): standard deviations of u_wg and of the true p_ac. Limits: "
            "σ 0.5 kPa: u_wg ≤ 0.75 % (2 % below 2500 rpm), p_ac ≤ 0.5 kPa; σ 1 kPa: u_wg ≤ 1.5 % "
            "at every speed, no limit cycle.",
            "",
            "| speed [rpm] | "
            + " | ".join(
                f"{k}: u_wg std σ 0.5 [%] | {k}: p_ac std σ 0.5 [kPa] | {k}: u_wg std σ 1 [%] | "
                f"{k}: p_ac std σ 1 [kPa] | {k}: pass"
                for k in kinds
            )
            + " |",
            "|---|" + "---|" * (5 * len(kinds)),
        ]
        for n in nspeeds:
            cells = []
            for k in kinds:
                c = nz.get(k, {}).get(n, {})
                a, b = c.get("noise_steady"), c.get("noise_1kpa")
                if not a or not b:
                    cells += ["-"] * 5
                    continue
                cells += [
                    f(a["u_std_pct_max"]),
                    f(a["p_ac_std_kpa_max"]),
                    f(b["u_std_pct_max"]),
                    f(b["p_ac_std_kpa_max"]),
                    f"{a['passed'] + b['passed']}/{a['rows'] + b['rows']}",
                ]
            lines.append(f"| {n:.0f} | " + " | ".join(cells) + " |")
    if wall is not None:
        lines += ["", f"Grid wall time: {wall:.1f} s."]
    return lines
