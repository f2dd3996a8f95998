"""An identification as numbers: the estimates with their intervals, the summary of
``PARAMS.fit.json`` and the text of ``PARAMS.report.txt``.
"""

from __future__ import annotations

from ..actuator import ACTUATOR_KEYS, opening_pressure
from .identification import Identification
from .rates import X_RATE_QS, lag_model_limit


def estimates(r: Identification) -> dict[str, tuple[float, float]]:
    """Identified value and 95 % half-width per JSON key, in JSON units."""
    f = ACTUATOR_KEYS
    out = {
        "u_min": (r.eq4.u_min, r.eq4.ci["u_min"]),
        "u_max": (r.eq4.u_max, r.eq4.ci["u_max"]),
        "kappa": (r.eq4.kappa, r.eq4.ci["kappa"]),
        "k_wg": (r.static.k / f["k_wg"], r.static.ci["k"] / f["k_wg"]),
        "p0_ref": (r.static.p0_ref / f["p0_ref"], r.static.ci["p0_ref"] / f["p0_ref"]),
        "p0_slope": (r.static.p0_slope / f["p0_slope"], r.static.ci["p0_slope"] / f["p0_slope"]),
        "amp_a": (r.static.amp, r.static.ci["amp"]),
    }
    if r.dyn is not None:
        out["beta_wg"] = (r.dyn.beta, r.dyn.ci["beta"])
        out["t_wg"] = (r.dyn.t_const, r.dyn.ci["T"])
    return out


def fit_summary(r: Identification) -> dict:
    """The identification as data (PARAMS.fit.json): estimates with 95 % half-widths
    in JSON units, per-speed eq. 1 fits, fit quality per submodel."""
    st = r.static
    out = {
        "estimates": {k: {"value": v, "ci95": c} for k, (v, c) in estimates(r).items()},
        "per_speed": [
            {
                "speed_rpm": f.speed,
                "k_pct_per_kPa": f.k,
                "p0_kPa": f.p0,
                "A_pct": f.amp,
                "ci95": f.ci,
                **f.stats,
            }
            for f in st.per_speed
        ],
        "fit": {
            "eq4_p_wg_kPa": r.eq4.stats,
            "eq1_3_x_wg_pct": st.stats,
            "eq2_3_near_closing_pct": st.closing_stats,
        },
        "notes": st.notes,
        "warnings": r.warnings,
        "eq1_3_with_eq6": st.dynamic,
    }
    if r.dyn is not None:
        out["ramp_rate_limit_pct_per_s"] = {
            "quasi_static": X_RATE_QS,
            "lag_modelled": lag_model_limit(r.dyn),
        }
    if r.dyn is not None:
        out["fit"]["eq6_" + ("x_wg_pct" if r.dyn.signal == "x_wg" else "p_ac_kPa")] = r.dyn.stats
    return out


def report_text(r: Identification) -> str:
    """The short text report: parameters with 95 % intervals, fit quality per submodel."""
    display = {
        "u_min": ("u_min", "%", 1.0),
        "u_max": ("u_max", "%", 1.0),
        "kappa": ("kappa", "-", 1.0),
        "k_wg": ("k", "%/kPa", 1e3),
        "p0_ref": ("p0_ref", "kPa", 1e-3),
        "p0_slope": ("p0 slope", "kPa/1000 rpm", 1.0),
        "amp_a": ("A", "%", 1.0),
        "beta_wg": ("beta", "-", 1.0),
        "t_wg": ("T", "s", 1.0),
    }
    lines = [
        "Actuator identification (paper eqs. 1-6); 95 % confidence intervals",
        "",
        f"{'parameter':<10} {'value':>10} {'± 95 %':>9}  unit          JSON key",
    ]
    for key, (v, ci) in estimates(r).items():
        name, unit, fac = display[key]
        lines.append(f"{name:<10} {v * fac:>10.4g} {ci * fac:>9.2g}  {unit:<13} {key}")
    st = r.static
    lines += [
        "",
        f"eq. 1 per speed (p0(N) form: p0_ref up to {st.n_lo:.0f} rpm, linear to "
        f"{st.n_hi:.0f} rpm, constant above)",
        f"{'N [rpm]':>8} {'k [%/kPa]':>14} {'p0 [kPa]':>15} {'A [%]':>12} {'model p0':>9}"
        f" {'RMS [%]':>8}",
    ]
    for f in st.per_speed:
        p0m = opening_pressure(f.speed, st.p0_ref, st.p0_slope, st.n_lo, st.n_hi)
        lines.append(
            f"{f.speed:>8.0f} {f.k:>7.4f} ±{f.ci['k']:<6.2g} {f.p0:>7.2f} ±{f.ci['p0']:<6.2g}"
            f" {f.amp:>5.2f} ±{f.ci['amp']:<5.2g} {float(p0m):>9.2f} {f.stats['rms']:>8.3f}"
        )
    lines += ["", "fit quality", f"{'submodel':<42} {'RMS':>10} {'R²':>8} {'samples':>8}"]

    def row(name: str, s: dict, unit: str) -> str:
        return f"{name:<42} {s['rms']:>6.3f} {unit:<3} {s['r2']:>8.5f} {s['n']:>8d}"

    lines.append(row("eq. 4  p_wg(u_wg, p_ac, p_bc)", r.eq4.stats, "kPa"))
    lines.append(
        row(
            "eqs. 1-3  x_wg(p_wg, N), all ramp samples" + (" (+ eq. 6)" if st.dynamic else ""),
            st.stats,
            "%",
        )
    )
    if st.closing_stats:
        lines.append(row("eqs. 2-3  near closing (|x̄| < 2A)", st.closing_stats, "%"))
    if r.dyn is not None and r.dyn.signal == "x_wg":
        lines.append(row("eq. 6  x_wg step responses", r.dyn.stats, "%"))
    elif r.dyn is not None:
        lines.append(row("eq. 6  p_ac step responses (FMU, no x_wg)", r.dyn.stats, "kPa"))
    else:
        lines.append("eq. 6  not identified (no --steps): beta_wg, t_wg kept from the starting set")
    for n in st.notes:
        lines.append(f"note: {n}")
    for w in r.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines) + "\n"
