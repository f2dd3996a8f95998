"""report.md and report.json from the experiment results."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np


def result(pid, fig, paper, ours, checks, metrics, plot, note=""):
    """Assemble an experiment's result dict."""
    checks = {k: bool(v) for k, v in checks.items()}
    passed = all(checks.values())
    failed = [k for k, v in checks.items() if not v]
    return {
        "id": pid,
        "figure": fig,
        "paper": paper,
        "ours": ours,
        "checks": checks,
        "passed": passed,
        "failed_checks": failed,
        "metrics": metrics,
        "plot": plot,
        "note": note,
    }


def json_safe(x):
    """JSON-safe copy: numpy -> Python, NaN/inf -> None, tuple keys -> strings."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def _cell(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def write_report(
    results: dict,
    out_dir: Path,
    header: dict,
    calibration: dict | None = None,
    grid: dict | None = None,
):
    """Write ``report.md`` and ``report.json`` into ``out_dir``; returns their paths.
    ``grid``: ``{"lines": markdown lines, "summary": ..., "legend": what its controller
    labels stand for}`` of :mod:`validation.studies.grid`."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    n_pass = sum(r["passed"] for r in results.values())
    lines = ["# Validation report: WastegateEngine FMU vs Thomasson et al. (IFAC 2009)", ""]
    for k, v in header.items():
        lines.append(f"- {k}: {v}")
    lines += [
        "",
        f"**{n_pass} / {len(results)} experiments pass.**",
        "",
        "| experiment | paper (figure / statement) | ours (FMU) | result |",
        "|---|---|---|---|",
    ]
    for pid, r in results.items():
        verdict = "pass" if r["passed"] else "**fail**: " + ", ".join(r.get("failed_checks", []))
        plot = f" ([plot]({Path(r['plot']).name}))" if r.get("plot") else ""
        lines.append(
            f"| {pid} | {_cell(r['figure'])}: {_cell(r['paper'])} | {_cell(r['ours'])}{plot} | "
            f"{_cell(verdict)} |"
        )
    lines += ["", "## Checks per experiment", ""]
    for pid, r in results.items():
        lines.append(f"### {pid} ({r['figure']})")
        for name, ok in r["checks"].items():
            lines.append(f"- [{'x' if ok else ' '}] {name}")
        if r.get("note"):
            lines.append(f"- note: {r['note']}")
        lines.append("")
    notes = [(pid, r["note"]) for pid, r in results.items() if r.get("note")]
    if notes:
        lines += ["## Where the FMU departs from the paper, and why", ""]
        lines += [f"- **{pid}**: {n}" for pid, n in notes]
        lines.append("")
    if calibration:
        lines += [
            "## Beyond the paper: calibrated λ(N) (≤ 5 kPa overshoot on a 30 kPa step, fastest rise)",
            "",
            "λ alone (the paper's knob) first; where no λ meets the target, a first-order low-pass "
            "on the feedforward (τ_f) is added (the plant alone overshoots after the feedforward jump).",
            "",
            "| speed [rpm] | λ alone: best overshoot [kPa] (λ) | λ [s] | τ_f [s] | design step [kPa] | overshoot [kPa] | rise [s] | grid steps | worst overshoot [kPa] | max osc. | ok |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for row in calibration["per_speed"]:
            if row.get("no_authority"):
                lines.append(
                    f"| {row['speed']:.0f} | - | - | - | - | - | - | 0 | - | - | no authority: {row['note']} |"
                )
                continue
            g = row.get("grid", {})
            m = row["metrics"]
            ds = row["design_step"]
            lo = row["lambda_only"]
            lines.append(
                f"| {row['speed']:.0f} | {lo['overshoot_kpa']:.1f} ({lo['lambda']:.2g}){' ✓' if lo['met'] else ''} | "
                f"{row['lambda']:.2f} | {row['ff_tau']:.2g} | {ds[0]:.0f}→{ds[1]:.0f} | "
                f"{m['overshoot_kpa']:.1f} | {m['rise_time_s'] if m['rise_time_s'] is None else round(m['rise_time_s'], 2)} | "
                f"{g.get('n', '-')} | {g.get('worst_overshoot_kpa', float('nan')):.1f} | "
                f"{g.get('max_oscillations', '-')} | {row['design_ok'] and g.get('passed', True)} |"
            )
        lines += [
            "",
            f"Calibration passed at every speed and grid step: **{calibration['passed']}**",
            "",
        ]
    if grid:
        lines += [
            "## Beyond the paper: the two-degree-of-freedom controller beside the paper's PID, over the step grid",
            "",
            grid["legend"] + " Worst case per speed over every grid step ([heat map](grid.png)):",
            "",
        ]
        lines += grid["lines"] + [""]
    md = out_dir / "report.md"
    md.write_text("\n".join(lines) + "\n")
    js = out_dir / "report.json"
    payload = {pid: dict(r) for pid, r in results.items()}
    payload["summary"] = {"header": header, "passed": n_pass, "total": len(results)}
    if calibration:
        payload["calibration"] = calibration
    if grid:
        payload["grid"] = grid["summary"]
    js.write_text(json.dumps(json_safe(payload), indent=1))
    return md, js
