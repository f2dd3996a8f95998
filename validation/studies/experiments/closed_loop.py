"""P9-P14: the closed loop: on the model (Fig. 14), the reference steps at 2500 and
4500 rpm (Figs. 15-16), a wrong feedforward (Fig. 17), the bigger turbo (Fig. 18) and
lambda too small or too large (Sec. 4).
"""

from __future__ import annotations

from ...core.fmu import BIG_TURBO
from ...core.plots import LABELS, trace_panels
from ...core.report import result
from .context import characteristics, fmt, open_step, or_inf


def _closed_loop_steps(ctx, pid, title, steps, bands, paper, fig, lam=None, max_osc=1):
    """Shared body of P9-P11: run ``steps`` [(speed, r0, r1)], check overshoot bands."""
    mets, traces, checks = {}, [], {}
    for (n, a, b), (lo, hi) in zip(steps, bands):
        m, tr = ctx.step(n, a, b, lam=lam, t_post=10.0)
        key = f"{n:.0f} rpm {a:.0f}->{b:.0f}"
        mets[key] = m
        traces.append((key, tr))
        checks[f"{key}: overshoot {lo:g}-{hi:g} kPa"] = lo <= m["overshoot_kpa"] <= hi
        checks[f"{key}: ≤ {max_osc} oscillation"] = m["oscillations"] <= max_osc
    plot = ctx.plot(pid, title, trace_panels(traces, ("p_ac", "u_wg", "x_wg", "p_wg"), t_shift=1.0))
    ours = "; ".join(
        f"{k}: overshoot {v['overshoot_kpa']:.1f} kPa, rise {fmt(v['rise_time_s'], 2)} s, "
        f"settle {fmt(v['settling_time_s'], 2)} s, {v['oscillations']} osc."
        for k, v in mets.items()
    )
    lams = sorted({n for n, _, _ in steps})
    lam_note = ", ".join(
        f"{n:.0f} rpm {ctx.lam_label(ctx.base, n)}" if lam is None else f"λ = {lam:g} s"
        for n in lams
    )
    return result(
        pid,
        fig,
        paper,
        f"{lam_note}: {ours}",
        checks,
        mets,
        plot,
        note=_lambda_note(ctx, ctx.base, lams) if lam is None else "",
    )


def _lambda_note(ctx, design, speeds):
    """Why the nominal lambda misses the 5 kPa target at some speeds (empty if it does not)."""
    if ctx.nominal_lambda != "calibrated":
        return ""
    bad = [n for n in speeds if not design.extra[f"lambda@{float(n):g}"]["met_target"]]
    if not bad:
        return ""
    parts = []
    for n in bad:
        e = design.extra[f"lambda@{float(n):g}"]
        f = design.fit(n)
        parts.append(
            f"{n:.0f} rpm: {e['metrics']['overshoot_kpa']:.1f} kPa at λ = {e['lambda']:g} s (ζ = {f.zeta:.2f})"
        )
    return (
        "no λ in 0.25-8 s keeps a 30 kPa step within 5 kPa ("
        + "; ".join(parts)
        + "): the identified "
        "plant is underdamped, so the feedforward jump alone overshoots; λ only trades the integrator's "
        "extra overshoot against slower settling. The λ with the least overshoot is used; "
        "`calibrate` adds a feedforward low-pass to meet the target"
    )


def p9(ctx):
    """Fig. 14: closed loop on the model at two speeds (3000 and 5000 rpm, 150 -> 180 kPa)."""
    return _closed_loop_steps(
        ctx,
        "P9",
        "closed loop on the model (cf. Fig. 14)",
        [(3000.0, 150.0, 180.0), (5000.0, 150.0, 180.0)],
        [(1.0, 8.0)] * 2,
        "smooth, overshoot near 5 kPa (7 and 3 kPa at two speeds)",
        "Fig. 14",
    )


def p10(ctx):
    """Fig. 15: 2500 rpm, 150 -> 180 and 170 -> 180 kPa."""
    return _closed_loop_steps(
        ctx,
        "P10",
        "2500 rpm reference steps (cf. Fig. 15)",
        [(2500.0, 150.0, 180.0), (2500.0, 170.0, 180.0)],
        [(3.0, 7.0), (1.0, 5.0)],
        "overshoot ≈ 5 kPa (150→180), ≈ 3 kPa (170→180), no significant oscillation",
        "Fig. 15",
    )


def p11(ctx):
    """Fig. 16: 4500 rpm, 160 -> 180 and 170 -> 180 kPa."""
    return _closed_loop_steps(
        ctx,
        "P11",
        "4500 rpm reference steps (cf. Fig. 16)",
        [(4500.0, 160.0, 180.0), (4500.0, 170.0, 180.0)],
        [(3.0, 7.0), (1.0, 5.0)],
        "overshoot ≈ 5 kPa (160→180), ≈ 3 kPa (170→180), never above 5 kPa, "
        "no significant oscillation",
        "Fig. 16",
    )


def p12(ctx, ff_error=0.13):
    """Fig. 17: the feedforward map 13 % wrong at the target, 2500 rpm 150 -> 180 kPa.

    The map is right at 150 kPa and wrong by -13 % (reads low) and +13 % (high)
    at 180 kPa, linearly in between; the loop starts bumplessly at 150 kPa."""
    mets, traces = {}, []
    for e in (0.0, -ff_error, ff_error):
        m, tr = ctx.step(2500.0, 150.0, 180.0, ff_error=e, t_post=12.0)
        key = f"ff error {e * 100:+.0f} %"
        mets[key] = m
        traces.append((key, tr))
    m0, mlo, mhi = (mets[k] for k in mets)
    checks = {
        "+13 %: visibly slower (settling ≥ 1.2× the exact map's)": or_inf(mhi["settling_time_s"])
        >= 1.2 * or_inf(m0["settling_time_s"]),
        "+13 %: overshoots more (≥ 1 kPa more)": mhi["overshoot_kpa"] >= m0["overshoot_kpa"] + 1.0,
        "the integrator removes the error (|e| < 0.5 kPa at the end, both signs)": abs(
            mlo["final_error_kpa"]
        )
        < 0.5
        and abs(mhi["final_error_kpa"]) < 0.5,
    }
    note = (
        "u_ff scaled by (1 ± 0.13) at 180 kPa, exact at 150 kPa, linear in between. The paper does "
        "not give the sign of its error. -13 % (map low): first entry into the ±2 % band "
        f"{fmt(mlo['time_to_band_s'], 2)} s vs {fmt(m0['time_to_band_s'], 2)} s with the exact map, "
        f"settling {fmt(mlo['settling_time_s'], 2)} vs {fmt(m0['settling_time_s'], 2)} s"
        + (
            " — not slower by settling time: with the exact map the feedforward and the integrator "
            "together overshoot, and a low map offsets that"
            if or_inf(mlo["settling_time_s"]) < 1.2 * or_inf(m0["settling_time_s"])
            else ""
        )
    )
    panels = trace_panels(traces, ("p_ac", "u_wg", "x_wg"), t_shift=1.0)
    panels.insert(
        2,
        {
            "ylabel": "u_ff and I [%]",
            "xlabel": "t [s]",
            "lines": [
                (tr.t - 1.0, tr.extra["u_ff"], f"u_ff ({k})", {"color": f"C{i}"})
                for i, (k, tr) in enumerate(traces)
            ]
            + [
                (tr.t - 1.0, tr.extra["I"], f"I ({k})", {"linestyle": "--", "color": f"C{i}"})
                for i, (k, tr) in enumerate(traces)
            ],
        },
    )
    plot = ctx.plot(
        "P12", "13 % feedforward error at 180 kPa, 2500 rpm 150 -> 180 kPa (cf. Fig. 17)", panels
    )
    ours = "; ".join(
        f"{k}: settling {fmt(v['settling_time_s'], 2)} s, overshoot {v['overshoot_kpa']:.1f} kPa, "
        f"IAE {v['iae_kpa_s']:.1f} kPa·s, final error {v['final_error_kpa']:.2f} kPa"
        for k, v in mets.items()
    )
    return result(
        "P12",
        "Fig. 17",
        "13 % FF error at 180 kPa: the integrator removes it, but the "
        "response is visibly slower (or overshoots more)",
        ours,
        checks,
        mets,
        plot,
        note=note,
    )


def p13(ctx, speed=3500.0):
    """Fig. 18: the bigger turbo: slower open loop; a smaller lambda keeps the loop fast."""
    t63 = {}
    ol = []
    for name, runner in (("baseline", ctx.runner), (BIG_TURBO, ctx.runner.sibling(BIG_TURBO))):
        tr, k0 = open_step(ctx, speed, 30.0, 44.0, t_post=6.0, runner=runner)
        t63[name] = characteristics(tr, k0, "p_ac")[1]
        ol.append((f"{name}, open loop u 30->44 %", tr))
    big = ctx.big
    lam_base = ctx.lam(ctx.base, speed)
    lam_big = ctx.lam(big, speed)
    lo_b, hi_b = big.feedforward.boost_range(speed)
    lo_a, hi_a = ctx.base.feedforward.boost_range(speed)
    r1 = min(180.0, hi_b - 5.0, hi_a - 5.0)
    r0 = max(r1 - 30.0, lo_b + 2.0, lo_a + 2.0)
    m_base, tr_base = ctx.step(speed, r0, r1, lam=lam_base)
    m_big_nom, tr_big_nom = ctx.step(speed, r0, r1, design=big, lam=lam_base)
    m_big, tr_big = ctx.step(speed, r0, r1, design=big, lam=lam_big)
    ratio = t63["big_turbo"] / t63["baseline"]
    checks = {
        "open loop slower (t63 ≥ 1.5× baseline)": ratio >= 1.5,
        "a smaller λ is chosen for the big turbo": lam_big < lam_base,
        "big turbo, smaller λ: overshoot ≤ 5 kPa, ≤ 1 oscillation": m_big["overshoot_kpa"] <= 5.0
        and m_big["oscillations"] <= 1,
        "big turbo, smaller λ: still fast (rise ≤ the baseline λ's)": or_inf(m_big["rise_time_s"])
        <= or_inf(m_big_nom["rise_time_s"]),
    }
    cl = [
        (f"baseline, λ = {lam_base:.2g} s", tr_base),
        (f"big turbo, λ = {lam_base:.2g} s", tr_big_nom),
        (f"big turbo, λ = {lam_big:.2g} s", tr_big),
    ]
    panels = [
        {
            "ylabel": LABELS["p_ac"],
            "title": f"open loop, {speed:.0f} rpm",
            "lines": [(tr.t - 0.5, tr["p_ac"], lbl, {}) for lbl, tr in ol],
        }
    ]
    panels += trace_panels(cl, ("p_ac", "u_wg"), t_shift=1.0)
    panels[1]["title"] = f"closed loop {r0:.0f} -> {r1:.0f} kPa"
    plot = ctx.plot("P13", f"bigger turbo at {speed:.0f} rpm (cf. Fig. 18)", panels)
    metrics = {
        "t63_s": t63,
        "t63_ratio": ratio,
        "lambda_base": lam_base,
        "lambda_big": lam_big,
        "step": [r0, r1],
        "baseline": m_base,
        "big_nominal_lambda": m_big_nom,
        "big_small_lambda": m_big,
    }
    ours = (
        f"open-loop t63 {t63['baseline']:.2f} -> {t63['big_turbo']:.2f} s ({ratio:.1f}×); calibrated λ "
        f"{lam_base:.2g} (baseline) -> {lam_big:.2g} s (big): overshoot {m_big['overshoot_kpa']:.1f} kPa, rise "
        f"{fmt(m_big['rise_time_s'], 2)} s, IAE {m_big['iae_kpa_s']:.1f} kPa·s (big turbo with λ = {lam_base:.2g}: "
        f"{m_big_nom['overshoot_kpa']:.1f} kPa, rise {fmt(m_big_nom['rise_time_s'], 2)} s, IAE "
        f"{m_big_nom['iae_kpa_s']:.1f} kPa·s)"
    )
    return result(
        "P13",
        "Fig. 18",
        "bigger turbo: slower open-loop response; with a smaller λ the closed "
        "loop is still fast with small overshoot",
        ours,
        checks,
        metrics,
        plot,
        note=_lambda_note(ctx, ctx.base, [speed]),
    )


def p14(ctx, lams=(0.5, 2.0, 8.0), lam_osc=0.07):
    """Sec. 4: lambda too small / too large at 2500 rpm, 150 -> 180 kPa.

    The brief's values 0.5 / 2 / 8 s, plus ``lam_osc`` = 0.07 s: with T = 0.24 s at
    2500 rpm, 0.5 s is 'too small' by overshoot only; the loop starts to oscillate
    once lambda is below about T/2 (found by a sweep, see the report note)."""
    mets, traces = {}, []
    for lam in (lam_osc,) + tuple(lams):
        m, tr = ctx.step(2500.0, 150.0, 180.0, lam=lam, t_post=15.0)
        mets[f"{lam:g}"] = m
        traces.append((f"λ = {lam:g} s", tr))
    small, mid, large = (mets[f"{x:g}"] for x in lams)
    osc = mets[f"{lam_osc:g}"]
    checks = {
        f"λ = {lams[0]:g}: oscillates or overshoots more than λ = {lams[1]:g}": small[
            "oscillations"
        ]
        > mid["oscillations"]
        or small["overshoot_kpa"] > mid["overshoot_kpa"] + 0.5,
        f"λ = {lams[2]:g}: settles slower than λ = {lams[1]:g}": or_inf(large["settling_time_s"])
        > or_inf(mid["settling_time_s"]),
        f"λ = {lam_osc:g}: oscillates (≥ 3 excursions beyond ±1 kPa)": osc["oscillations"] >= 3,
    }
    plot = ctx.plot(
        "P14",
        "λ too small / too large, 2500 rpm 150 -> 180 kPa",
        trace_panels(traces, ("p_ac", "u_wg", "x_wg"), t_shift=1.0),
    )
    ours = "; ".join(
        f"λ={k}: overshoot {v['overshoot_kpa']:.1f} kPa, {v['oscillations']} osc., settle "
        f"{fmt(v['settling_time_s'], 2)} s"
        for k, v in mets.items()
    )
    note = (
        f"λ = {lams[0]:g} s overshoots ({small['overshoot_kpa']:.1f} kPa) but does not oscillate "
        f"({small['oscillations']} excursion); oscillations appear below λ ≈ 0.1 s (about T/2, T = "
        f"{ctx.base.fit(2500.0).T:.2f} s), shown with λ = {lam_osc:g} s ({osc['oscillations']} excursions, "
        f"u_wg saturating: {osc['saturated']})"
    )
    return result(
        "P14",
        "Sec. 4",
        "λ too small: oscillations; too large: slow",
        ours,
        checks,
        mets,
        plot,
        note=note,
    )
